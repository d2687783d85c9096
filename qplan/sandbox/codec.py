"""Plain data across the sandbox boundary: JSON that keeps Python's container types apart.

Model-written code builds states out of dicts, lists, tuples and sets, and AutoToS's feedback
prints them with ``repr``: a tuple sent back as a list would change the text the model reads.
So tuples, sets, frozensets and dicts with non-string keys travel as tagged JSON objects.
Anything else (a class instance, a function, a generator) is not data and is refused.

This module imports only the standard library: the sandbox worker loads it too.
"""

from __future__ import annotations

import json

MAX_DEPTH = 64
MAX_ITEMS = 2_000_000  # containers and scalars in one value; past it the value is refused

_TAG = "\u0000t"  # a key no JSON object written by a model's data can hold by accident


class NotData(ValueError):
    """The value holds something that is not plain data, or too much of it."""


def encode(value: object) -> object:
    """``value`` as JSON-ready data; raises NotData."""
    count = [0]

    def walk(item: object, depth: int) -> object:
        count[0] += 1
        if count[0] > MAX_ITEMS:
            raise NotData(f"more than {MAX_ITEMS} items")
        if depth > MAX_DEPTH:
            raise NotData(f"nested deeper than {MAX_DEPTH} levels")
        kind = type(item)
        if item is None or kind in (bool, int, str):
            return item
        if kind is float:
            if item != item or item in (float("inf"), float("-inf")):
                return {_TAG: "float", "v": repr(item)}
            return item
        if kind is list:
            return [walk(x, depth + 1) for x in item]
        if kind is tuple:
            return {_TAG: "tuple", "v": [walk(x, depth + 1) for x in item]}
        if kind is set or kind is frozenset:
            return {_TAG: kind.__name__, "v": [walk(x, depth + 1) for x in item]}
        if kind is dict:
            if all(type(k) is str for k in item):
                return {k: walk(v, depth + 1) for k, v in item.items()}
            return {_TAG: "dict", "v": [[walk(k, depth + 1), walk(v, depth + 1)] for k, v in item.items()]}
        raise NotData(f"a value of type {kind.__name__} is not plain data")

    return walk(value, 0)


def decode(data: object) -> object:
    """The Python value ``encode`` was given (sets rebuilt in the order they were sent)."""

    def walk(item: object, depth: int) -> object:
        if depth > MAX_DEPTH + 1:
            raise NotData("nested too deeply")
        if isinstance(item, list):
            return [walk(x, depth + 1) for x in item]
        if isinstance(item, dict):
            tag = item.get(_TAG)
            if tag is None:
                return {k: walk(v, depth + 1) for k, v in item.items()}
            values = item["v"]
            if tag == "float":
                return float(values)
            if tag == "tuple":
                return tuple(walk(x, depth + 1) for x in values)
            if tag == "dict":
                return {_hashable(walk(k, depth + 1)): walk(v, depth + 1) for k, v in values}
            if tag in ("set", "frozenset"):
                members = [_hashable(walk(x, depth + 1)) for x in values]
                return set(members) if tag == "set" else frozenset(members)
            raise NotData(f"unknown tag {tag!r}")
        return item

    return walk(data, 0)


def _hashable(value: object) -> object:
    try:
        hash(value)
    except TypeError:
        raise NotData("an unhashable value inside a set or as a dict key") from None
    return value


def dumps(message: object) -> str:
    return json.dumps(message, ensure_ascii=True, separators=(",", ":"))


def loads(line: str) -> object:
    return json.loads(line)
