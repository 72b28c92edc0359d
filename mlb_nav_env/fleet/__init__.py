"""The fleet: N robots sharing a warehouse, lifelong pick-and-deliver tasks (PettingZoo).

>>> from mlb_nav_env import fleet
>>> env = fleet.parallel_env(robots=3, layout="thesis")
>>> obs, infos = env.reset(seed=0)
>>> sorted(obs), infos["robot_0"]["phase"]
(['robot_0', 'robot_1', 'robot_2'], 'to_pick')
"""

from __future__ import annotations

from typing import Any

from .config import COORDINATIONS, CoordinationSpec, FleetConfig, register_coordination
from .controller import FleetController
from .env import FleetEnv
from .tasks import Task, TaskSpots, TaskStream, assign, task_spots
from .world import PHASES

__all__ = [
    "COORDINATIONS",
    "PHASES",
    "CoordinationSpec",
    "FleetConfig",
    "FleetController",
    "FleetEnv",
    "Task",
    "TaskSpots",
    "TaskStream",
    "assign",
    "env",
    "parallel_env",
    "register_coordination",
    "task_spots",
]


def parallel_env(render_mode: str | None = None, **kwargs: Any) -> FleetEnv:
    """The fleet as a PettingZoo ``ParallelEnv``; ``kwargs``: the fields of
    :class:`FleetConfig` (``robots``, ``coordination``, ``seed`` is given to ``reset``) and
    any argument of ``MLBWarehouse-v0`` (``layout`` defaults to ``"thesis"``)."""
    return FleetEnv(render_mode=render_mode, **kwargs)


def env(render_mode: str | None = None, **kwargs: Any) -> Any:
    """The fleet as a PettingZoo ``AECEnv`` (robots act in turn; the world steps once all
    have acted), with PettingZoo's order-enforcing and bounds-checking wrappers."""
    from .aec import aec_env

    return aec_env(render_mode=render_mode, **kwargs)
