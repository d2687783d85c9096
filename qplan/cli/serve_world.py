"""qplan serve-world: one problem's world model over HTTP, for planners in other processes."""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from qplan.cli import options as opt
from qplan.cli.errors import clean_exit
from qplan.core.errors import UsageError


@clean_exit
def serve_world(
    problem: Annotated[str, typer.Argument(help="Problem file, or a world plugin's problem (see 'qplan worlds').")],
    port: Annotated[int, typer.Option("--port", min=0, max=65535, help="Port to listen on (0: any free port; the "
                                      "first line printed says which).")] = 8765,
    host: Annotated[str, typer.Option("--host", help="Address to listen on.")] = "127.0.0.1",
    domain: opt.DomainFile = None,
    world: opt.World = "auto",
    delay: Annotated[float, typer.Option("--delay", min=0, help="Seconds added to every step: stands in for a "
                                         "simulator whose transitions take time.")] = 0.0,
) -> None:
    """Serve a problem's world model over HTTP; plan against it with 'qplan solve http://HOST:PORT'.

    Needs $QPLAN_WORLD_TOKEN: every request must carry the same token.
    """
    from qplan.domains.backends import WORLDS
    from qplan.domains.load import load_problem
    from qplan.domains.serve import build_app
    from qplan.domains.served import TOKEN_VAR, token_from_env

    token = token_from_env("qplan serve-world")
    opt.choice(world, WORLDS, "world model")
    loaded = load_problem(problem, domain, world)
    app = build_app(loaded, token, delay_s=delay)
    try:
        import uvicorn
    except ImportError:
        from qplan.core.errors import MissingDependencyError

        raise MissingDependencyError("qplan serve-world needs uvicorn: pip install 'qplan[serve]'") from None

    try:
        sock = _listen(host, port)
    except OSError as exc:
        raise UsageError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    where = f"http://{host}:{sock.getsockname()[1]}"
    print(f"serving {loaded.key} ({loaded.domain_name}, {loaded.backend}) at {where}; token from ${TOKEN_VAR}",
          flush=True)
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off")
    server = uvicorn.Server(config)
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
    sys.stdout.flush()


def _listen(host: str, port: int):
    """A listening socket whose connections send small replies at once.

    asyncio turns Nagle's algorithm off only on sockets made with proto=IPPROTO_TCP; with the
    default proto 0 every reply written in two parts waited for the client's delayed ACK
    (about 40 ms a request on Linux).
    """
    import socket

    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))
        sock.listen(128)
    except OSError:
        sock.close()
        raise
    return sock
