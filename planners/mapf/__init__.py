"""Multi-agent path finding on 4-connected grids (the Moving AI MAPF benchmark's rules).

Solvers (a registry of frozen :class:`SolverSpec`): ``pibt``, ``lacam``, ``lacam_star``,
``prioritized`` and ``cbs``; numba kernels in :mod:`planners.mapf._kernels`.

>>> import numpy as np
>>> from planners import mapf
>>> grid = np.zeros((4, 4), bool)
>>> r = mapf.solve(grid, [(0, 0), (3, 3)], [(3, 3), (0, 0)], "lacam", seed=1)
>>> r.solved, r.paths.shape[0]
(True, 2)
>>> mapf.validate(grid, [(0, 0), (3, 3)], [(3, 3), (0, 0)], r.paths)
"""

from . import cbs as _cbs
from . import lacam as _lacam
from . import pibt as _pibt
from . import prioritized as _prioritized
from .errors import ConflictError, MAPFError, MAPFInputError
from .problem import Problem, clear_cache, make_problem
from .result import MAPFResult, arrival_times
from .solve import solve
from .solvers import SOLVERS, Outcome, SolverSpec, get_solver, register_solver
from .validate import validate
from .warmup import warm_up

del _cbs, _lacam, _pibt, _prioritized

__all__ = [
    "SOLVERS",
    "ConflictError",
    "MAPFError",
    "MAPFInputError",
    "MAPFResult",
    "Outcome",
    "Problem",
    "SolverSpec",
    "arrival_times",
    "clear_cache",
    "get_solver",
    "make_problem",
    "register_solver",
    "solve",
    "validate",
    "warm_up",
]
