"""The Python API: ``qplan.solve``, ``qplan.solve_with_trace``, ``qplan.bench``, ``qplan.load_results``.

They live in qplan.bench.api (the layer that runs planners); this module only names them.
"""

from qplan.bench.api import bench, load_results, solve, solve_with_trace

__all__ = ["bench", "load_results", "solve", "solve_with_trace"]
