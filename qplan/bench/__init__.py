"""Benchmarking: the runner (parallel, resumable JSONL), metrics, report tables and plots."""

import sys as _sys
import types as _types


class _CallablePackage(_types.ModuleType):
    """``qplan.bench(...)`` is the Python API's bench (qplan.bench.api.bench), while
    ``qplan.bench`` stays this package: the name is both, as the API promises."""

    def __call__(self, *args, **kwargs):
        from qplan.bench.api import bench

        return bench(*args, **kwargs)


_sys.modules[__name__].__class__ = _CallablePackage
