"""Counted nouns in messages: "1 run", "3 runs"."""


def count_of(n: int, noun: str, plural: str | None = None) -> str:
    return f"{n} {noun if n == 1 else (plural or noun + 's')}"
