"""The scripted fleet controller: regulated pure pursuit on every robot's current path."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _kernels as FK

__all__ = ["FleetController"]


@dataclass
class FleetController:
    """Pure pursuit of every robot on its current path in one compiled call.

    Each robot steers towards the point ``L = clip(lookahead_time * v, *lookahead)`` ahead
    along its path (the planner's path, the navigation stack's, or the waypoints the
    coordinator released), turns on the spot when that point lies more than
    ``rotate_threshold`` off its heading, slows on tight curves and near the path's end,
    and stops when told ``hold``. It stops for moving agents (people, forklifts) seen by
    its lidar within ``stop_distance`` in its way, as the dynamic env's controller does,
    and for a moving agent whose way over the next ``predict`` seconds crosses its
    braking path (an agent crossing from the side, which the lidar sees too late);
    with ``coordination="reactive"`` it stops for anything seen there (other robots too).
    Look-ahead and rotate threshold come from the coordination mode (short with
    ``"mapf"``, so the robot stays on the released polyline).

    Parameters
    ----------
    env : FleetEnv
        The (unwrapped) fleet env it drives.

    Examples
    --------
    >>> from mlb_nav_env import fleet
    >>> env = fleet.parallel_env(robots=2)
    >>> _ = env.reset(seed=0)
    >>> ctrl = FleetController(env)
    >>> sorted(ctrl.actions(env))
    ['robot_0', 'robot_1']
    """

    env: Any
    lookahead_time: float = 0.8
    rotate_gain: float = 2.5
    min_turn_radius: float = 0.9
    goal_gain: float = 1.2
    min_speed: float = 0.15
    stop_distance: float = 0.4
    predict: float = 1.5

    def __post_init__(self) -> None:
        env = getattr(self.env, "unwrapped", self.env)
        self.env = env
        spec = env.config.coordination
        cp = np.zeros(FK.N_CPARAMS)
        cp[FK.CP_MIN_LA], cp[FK.CP_MAX_LA] = spec.lookahead
        cp[FK.CP_LA_TIME] = self.lookahead_time
        cp[FK.CP_ROTATE] = spec.rotate_threshold
        cp[FK.CP_ROT_GAIN] = self.rotate_gain
        cp[FK.CP_MIN_TURN_R] = self.min_turn_radius
        cp[FK.CP_GOAL_GAIN] = self.goal_gain
        cp[FK.CP_MIN_SPEED] = self.min_speed
        cp[FK.CP_STOP] = self.stop_distance
        cp[FK.CP_SEE_ROBOTS] = 1.0 if spec.navigated else 0.0
        cp[FK.CP_ARRIVE] = spec.arrive
        cp[FK.CP_CORNER] = spec.corner
        cp[FK.CP_PREDICT] = self.predict
        self.params = cp
        self._out = np.zeros((env.config.robots, 2))

    def array(self) -> NDArray[np.float64]:
        """The actions (N, 2) of every robot, in robot order (a reused array)."""
        w = self.env.world
        FK.pursue(w.state, w.params, self.params, w.pts, w.arc, w.off, w.hold, w.ranges,
                  w.agent_ranges, w.rays, w.stop_rays, w.agents.state, self._out)
        return self._out

    def actions(self, env: Any = None) -> dict[str, NDArray[np.float32]]:
        """The actions of the live agents, keyed by agent (for ``env.step``)."""
        a = self.array().astype(np.float32)
        return {name: a[i] for i, name in enumerate(self.env.possible_agents)}
