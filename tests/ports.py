"""Ports for servers the tests start by number (a Ray head, a llama.cpp server).

A port the kernel hands out for ``bind(port 0)`` comes from the ephemeral range, the same range
every outgoing connection takes its local port from. Closed and passed to a server by number, it
can be taken in the seconds before that server binds it by any connection of another process
(Ray alone opens many): the server then fails to start. Measured: a Ray head whose
node-manager port is taken fails after Ray's fixed 30 s wait with "The current node timed out
during startup", as one run of the whole suite failed. So the ports come from below the
ephemeral range, where only an explicit bind can take one; each xdist worker has its own slice,
offset by the process id so that two suites run at once rarely meet, and each port is checked
free and never given twice by one process.
"""

from __future__ import annotations

import os
import socket
from pathlib import Path

LOWEST = 20_000  # above the ports Ray gives its workers (10002-19999 unless told otherwise)
SLICE = 1_000
_given: set[int] = set()


def _ephemeral() -> tuple[int, int]:
    try:
        low, high = Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split()
        return int(low), int(high)
    except (OSError, ValueError):
        return 32_768, 60_999  # Linux's default


def _window() -> range | None:
    low, high = _ephemeral()
    if low - LOWEST >= SLICE:
        return range(LOWEST, low)
    if 65_535 - high >= SLICE:
        return range(high + 1, 65_536)
    return None


def _slice(window: range) -> range:
    worker = os.environ.get("PYTEST_XDIST_WORKER", "")  # gw0, gw1, ...
    slices = len(window) // SLICE
    if worker[2:].isdigit() and slices > 1:
        start = window.start + (int(worker[2:]) % slices) * SLICE
        return range(start, start + SLICE)
    return window


def _free(port: int) -> bool:
    with socket.socket() as sock:
        try:
            sock.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def free_ports(count: int) -> list[int]:
    """``count`` distinct ports that are free now and outside the ephemeral range."""
    window = _window()
    if window is None:  # the whole range is ephemeral: the kernel's choice is all there is
        return _kernel_ports(count)
    ports = _slice(window)
    offset = os.getpid() % len(ports)
    chosen: list[int] = []
    for step in range(len(ports)):
        port = ports[(offset + step) % len(ports)]
        if port not in _given and _free(port):
            chosen.append(port)
            _given.add(port)
            if len(chosen) == count:
                return chosen
    raise RuntimeError(f"no {count} free ports in {ports.start}-{ports.stop - 1}")


def _kernel_ports(count: int) -> list[int]:
    sockets = [socket.socket() for _ in range(count)]
    try:
        for sock in sockets:
            sock.bind(("127.0.0.1", 0))
        return [sock.getsockname()[1] for sock in sockets]
    finally:
        for sock in sockets:
            sock.close()
