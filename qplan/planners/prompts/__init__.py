"""Prompt templates (``string.Template``, ``$name`` placeholders), one file per message."""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path
from string import Template

PROMPTS = Path(__file__).parent


@cache
def template(name: str) -> Template:
    return Template((PROMPTS / f"{name}.txt").read_text())


def render(name: str, **values: object) -> str:
    return template(name).substitute({k: str(v) for k, v in values.items()}).strip()


def example(style: str, kind: str) -> str:
    """A worked example for I/O prompts (``kind`` io, cot or cotp); empty for unknown domains."""
    path = PROMPTS / "examples" / f"{style}_{kind}.txt"
    if not path.is_file():
        return ""
    return "Here is an example problem with its answer.\n\n" + path.read_text().strip()


def templates_hash() -> str:
    """SHA-256 over every template, recorded in bench manifests."""
    digest = hashlib.sha256()
    for path in sorted(PROMPTS.rglob("*.txt")):
        digest.update(path.relative_to(PROMPTS).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()
