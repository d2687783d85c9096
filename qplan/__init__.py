"""qplan: query-efficient planning with language models.

``qplan.solve``, ``qplan.bench`` and ``qplan.load_results`` are the Python API (qplan.api);
they are imported on first use, so ``import qplan`` stays cheap.
"""

__version__ = "0.1.0"

_API = ("solve", "solve_with_trace", "bench", "load_results")


def __getattr__(name: str):
    if name in _API:
        from qplan import api

        return getattr(api, name)
    raise AttributeError(f"module 'qplan' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_API])
