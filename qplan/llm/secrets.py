"""Keeping API keys out of messages, logs and cache rows."""

from __future__ import annotations

import os
import re

_KEY_NAMES = re.compile(r"(API_KEY|_TOKEN|_SECRET|_KEY)$")
_KEY_SHAPES = re.compile(r"\b(sk-[A-Za-z0-9_\-]{6,}|sk-ant-[A-Za-z0-9_\-]{6,}|gsk_[A-Za-z0-9]{6,}|hf_[A-Za-z0-9]{6,}|AIza[0-9A-Za-z_\-]{10,})")


_remembered: set[str] = set()


def remember(secret: str) -> None:
    """A key given on the command line: redacted like one from the environment."""
    if secret and len(secret) >= 4:
        _remembered.add(secret)


def redact(text: str) -> str:
    """Replace the values of key-like environment variables and key-shaped strings."""
    for value in _remembered:
        text = text.replace(value, "[redacted]")
    for name, value in os.environ.items():
        if value and len(value) >= 6 and _KEY_NAMES.search(name.upper()):
            text = text.replace(value, "[redacted]")
    return _KEY_SHAPES.sub("[redacted]", text)
