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


class OneLineErrors(typer.core.TyperGroup):
    """The qplan command group: a wrong option, value or argument is one line on stderr and exit
    code 2 (click would print the usage, a hint and the error on four)."""

    def main(self, *args, standalone_mode: bool = True, **kwargs):
        from typer import _click

        if not standalone_mode:
            return super().main(*args, standalone_mode=False, **kwargs)
        try:
            code = super().main(*args, standalone_mode=False, **kwargs)
        except _click.exceptions.NoArgsIsHelpError as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except _click.exceptions.UsageError as exc:
            names, ctx = [], exc.ctx
            while ctx is not None and ctx.parent is not None:  # the subcommands, not how qplan was started
                names.append(ctx.info_name)
                ctx = ctx.parent
            where = " ".join(["qplan", *reversed(names)])
            fail(f"{exc.format_message()} (see '{where} --help')")
            sys.exit(2)
        except _click.exceptions.ClickException as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except _click.exceptions.Abort:
            print("Aborted!", file=sys.stderr)
            sys.exit(1)
        sys.exit(code if isinstance(code, int) else 0)
