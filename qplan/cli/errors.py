"""Turning errors into one line on stderr and an exit code. Only the CLI does this."""

from __future__ import annotations

import contextvars
import functools
import os
import sys
from collections.abc import Callable
from typing import TypeVar

import typer

from qplan.core.errors import QplanError

F = TypeVar("F", bound=Callable[..., object])


def fail(message: str, code: int = 1) -> typer.Exit:
    from qplan.cli.safe_text import printable

    print(f"qplan: {printable(message)}", file=sys.stderr)
    return typer.Exit(code)


def clean_exit(fn: F) -> F:
    """Known errors become ``qplan: <message>`` and their exit code; Ctrl-C exits 130."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            # Each command in a context of its own: settings it makes for its duration (the
            # load limits of --deadline) end with it, also when commands run in one process.
            return contextvars.copy_context().run(fn, *args, **kwargs)
        except QplanError as exc:
            raise fail(str(exc), exc.exit_code) from None
        except KeyboardInterrupt:
            signals = sys.modules.get("qplan.bench.signals")  # SIGTERM during a bench: 128 + 15
            signum = signals.last_signal() if signals else None
            raise fail("terminated" if signum else "interrupted", 128 + signum if signum else 130) from None
        except (typer.Exit, typer.Abort, SystemExit):
            raise
        except Exception as exc:  # a bug: still one line unless the user asks for more
            if os.environ.get("QPLAN_DEBUG"):
                raise
            raise fail(f"internal error: {type(exc).__name__}: {exc} (set QPLAN_DEBUG=1 for the traceback)", 1) from None

    return wrapper  # type: ignore[return-value]
