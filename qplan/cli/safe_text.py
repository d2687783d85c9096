"""Text from files shown on a terminal with its control characters made visible.

A plan or problem file can hold escape sequences; echoed raw they would recolour, move or
clear the user's terminal. They are shown as ``\\x1b``-style escapes instead.
"""

from __future__ import annotations

import re

_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")


def printable(text: str, keep_newlines: bool = False) -> str:
    """``text`` with C0/C1 control characters (tabs kept; newlines kept only if asked) escaped."""
    if not keep_newlines:
        text = text.replace("\r", "\\r").replace("\n", "\\n")
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", text)
