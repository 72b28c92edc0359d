"""The user's jobs behind ``mlb-nav``: demo, bench, eval, train and record.

Each job is a module with library functions (which never print) and the pair
``_add_<name>(subparsers)`` / ``_cmd_<name>(args)`` that ``mlb_nav_env.cli`` registers.
Modules import only the standard library at import time, so ``mlb-nav --help`` stays
fast. Nothing here imports pygame: frames come from ``env.render()``, pictures from
``planners.pictures``. Stable-Baselines3 and torch are imported only by ``train`` and
by ``eval`` / ``record`` with ``--policy``.
"""

from . import bench, demo, evaluate, record, train
from ._common import markdown
from ._plot import line_charts

__all__ = ["bench", "demo", "evaluate", "line_charts", "markdown", "record", "train"]
