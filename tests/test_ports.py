"""The suite's server ports: free, distinct, outside the range outgoing connections draw from."""

import os
import socket

from tests import ports


def test_ports_are_free_distinct_and_not_ephemeral():
    low, high = ports._ephemeral()
    chosen = ports.free_ports(9) + ports.free_ports(9)
    assert len(set(chosen)) == 18
    assert not any(low <= port <= high for port in chosen)
    for port in chosen:
        with socket.socket() as sock:
            sock.bind(("127.0.0.1", port))  # raises if the helper gave a port in use


def test_a_port_in_use_is_skipped(monkeypatch):
    monkeypatch.setattr(ports, "_given", set())  # as if this process had handed out none yet
    window = ports._slice(ports._window())
    start = os.getpid() % len(window)  # where this process's search starts
    with socket.socket() as held:
        for step in range(len(window)):  # the first port of the search that nobody holds: hold it
            port = window[(start + step) % len(window)]
            try:
                held.bind(("127.0.0.1", port))
                break
            except OSError:
                continue
        held.listen()
        chosen = ports.free_ports(3)
    assert port not in chosen and len(set(chosen)) == 3


def test_each_xdist_worker_has_its_own_slice(monkeypatch):
    window = ports._window()
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw0")
    zero = ports._slice(window)
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw1")
    one = ports._slice(window)
    assert len(zero) == len(one) == ports.SLICE and set(zero).isdisjoint(one)
    monkeypatch.delenv("PYTEST_XDIST_WORKER")
    assert ports._slice(window) == window


def test_with_every_port_ephemeral_the_kernel_chooses(monkeypatch):
    monkeypatch.setattr(ports, "_ephemeral", lambda: (1024, 65535))
    chosen = ports.free_ports(3)
    assert len(set(chosen)) == 3 and all(1024 <= port <= 65535 for port in chosen)
