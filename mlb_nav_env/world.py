"""The world model: a unicycle disc on a scene, following a reference path.

Pure numpy and numba, no gymnasium and no pygame. Its arrays are allocated once; a step
is one call of the compiled :func:`mlb_nav_env._kernels.step`, which writes the state,
the observation, the lidar ranges and the reward terms in place.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _kernels as K
from ._kernels.agents import hits_agent
from .agents import Agents
from .config import EnvConfig
from .observation import ObservationLayout
from .reference import ReferencePath
from .scenes import Scene

__all__ = ["ARRIVED", "COLLIDED", "RUNNING", "RewardTerms", "StepTerms", "World"]

RUNNING = K.RUNNING
ARRIVED = K.ARRIVED
COLLIDED = K.COLLIDED

#: Names of the reward terms, in the order of :attr:`World.terms`.
RewardTerms = ("progress", "cross_track", "time", "goal", "collision")


class StepTerms(NamedTuple):
    """What the last step of the world gave (:attr:`World.step_terms`): the five reward
    terms, their sum, and the robot's place relative to its path and goal."""

    progress: float  # progress_reward x arc length gained
    cross_track: float  # -cross_track_penalty x capped |cross-track error|
    time: float  # -time_penalty
    goal: float  # goal_reward on arrival
    collision: float  # -collision_penalty on collision
    reward: float  # the sum of the five
    arc_gain: float  # [m] arc length gained along the path
    cross_track_error: float  # [m] signed, positive left of the path
    distance_to_goal: float  # [m] from the robot's centre

# Arc length [m] searched behind / ahead of the last projection when projecting.
_WINDOW_BACK = 1.0
_WINDOW_AHEAD = 2.0


def ray_directions(n_rays: int, fov: float) -> NDArray[np.float64]:
    """Unit ray directions in the robot frame, (N, 2); the first ray looks straight ahead
    for a full circle, the rays span [-fov/2, fov/2] otherwise (counter-clockwise)."""
    if fov >= 2.0 * math.pi - 1e-9:
        angles = np.arange(n_rays) * (2.0 * math.pi / n_rays)
    elif n_rays == 1:
        angles = np.zeros(1)
    else:
        angles = np.linspace(-fov / 2.0, fov / 2.0, n_rays)
    return np.ascontiguousarray(np.stack([np.cos(angles), np.sin(angles)], axis=1))


class World:
    """One robot on one scene, following one reference path.

    Parameters
    ----------
    config : EnvConfig
        Kinematics, sensor, observation and reward settings.

    Examples
    --------
    >>> import numpy as np, planners
    >>> from mlb_nav_env import EnvConfig
    >>> from mlb_nav_env.reference import plan_reference
    >>> from mlb_nav_env.scenes import scene_from_costmap
    >>> occ = np.zeros((40, 80), bool); occ[[0, -1], :] = True; occ[:, [0, -1]] = True
    >>> scene = scene_from_costmap(planners.Costmap.from_occupancy(occ, resolution=0.1), "box")
    >>> ref = plan_reference(scene, np.array([1.05, 2.05]), np.array([7.05, 2.05]))
    >>> world = World(EnvConfig())
    >>> world.begin(scene, ref, heading=0.0)
    0
    >>> status = world.step(np.array([1.0, 0.0]))
    >>> round(world.speed, 2), round(world.pose[0], 3)
    (0.1, 1.06)
    """

    def __init__(self, config: EnvConfig) -> None:
        self.config = config
        self.observation_layout = ObservationLayout.of(config)
        p = np.zeros(K.N_PARAMS)
        p[K.P_DT] = config.dt
        p[K.P_VMAX] = config.max_speed
        p[K.P_WMAX] = config.max_turn_rate
        p[K.P_ACC] = config.max_acceleration
        p[K.P_ANG_ACC] = config.max_angular_acceleration
        p[K.P_RADIUS] = config.robot_radius
        p[K.P_LIDAR_RANGE] = config.lidar_range
        p[K.P_GOAL_TOL] = config.goal_tolerance
        p[K.P_W_PROGRESS] = config.progress_reward
        p[K.P_W_CROSS] = config.cross_track_penalty
        p[K.P_W_TIME] = config.time_penalty
        p[K.P_GOAL_REWARD] = config.goal_reward
        p[K.P_COLLISION_PENALTY] = config.collision_penalty
        p[K.P_SPACING] = config.waypoint_spacing
        p[K.P_WP_SCALE] = self.waypoint_scale
        p[K.P_GOAL_SCALE] = config.goal_range
        p[K.P_CROSS_SCALE] = config.cross_track_range
        p[K.P_K] = config.n_waypoints
        p[K.P_WINDOW_BACK] = _WINDOW_BACK
        p[K.P_WINDOW_AHEAD] = max(_WINDOW_AHEAD, 4.0 * config.max_speed * config.dt)
        self.params = p
        self.rays = ray_directions(config.n_rays, config.lidar_fov)
        #: Ray angles [rad] relative to the heading.
        self.ray_angles = np.arctan2(self.rays[:, 1], self.rays[:, 0])
        self.state = np.zeros(K.N_STATE)
        #: The command of the step: the action, and a reverse speed [m/s] (0 but while
        #: the navigation stack backs the robot up).
        self.action = np.zeros(3)
        #: (speed action, turn action, reverse speed [m/s]) to apply instead of the
        #: actions given to :meth:`step` (the navigation stack's recovery), or None.
        self.override: tuple[float, float, float] | None = None
        self.obs = np.zeros(self.observation_layout.size, dtype=np.float32)
        #: Lidar ranges [m] of the last observation.
        self.ranges = np.zeros(config.n_rays)
        #: Reward terms of the last step (see the ``T_*`` slots of the kernels).
        self.terms = np.zeros(K.N_TERMS)
        self.scene: Scene | None = None
        self.path: ReferencePath | None = None
        #: The moving agents of the episode (none in the static environment).
        self.agents = Agents.none()
        #: Occupancy (uint8) and clearance [m] grids of the episode: the scene's, plus
        #: any pallets placed at reset.
        self.occupancy: NDArray[np.uint8] | None = None
        self.clearance: NDArray[np.float64] | None = None
        self.pallets: tuple = ()
        self._args: tuple | None = None

    @property
    def waypoint_scale(self) -> float:
        """Normaliser [m] of the look-ahead points: K * spacing + cross_track_range."""
        cfg = self.config
        return cfg.n_waypoints * cfg.waypoint_spacing + cfg.cross_track_range

    def begin(self, scene: Scene, path: ReferencePath, heading: float,
              position: ArrayLike | None = None, *,
              grids: tuple[NDArray[np.uint8], NDArray[np.float64]] | None = None,
              agents: Agents | None = None, pallets: tuple = ()) -> int:
        """Put the robot at rest at ``position`` (default: the path's start), facing
        ``heading`` [rad]; returns COLLIDED if that pose overlaps an obstacle, else RUNNING.

        ``grids``: (occupancy, clearance) of the episode instead of the scene's (a scene
        with pallets on it); ``agents``: the moving agents (updated in place by steps);
        ``pallets``: the (x, y, w, h) [m] rectangles of the pallets in ``grids``, to draw.
        """
        self.scene = scene
        self.path = path
        occ, clr = (scene.occupancy, scene.clearance) if grids is None else grids
        if occ.shape != scene.occupancy.shape or clr.shape != occ.shape:
            raise ValueError(f"grids must have the scene's shape {scene.occupancy.shape}")
        self.occupancy, self.clearance = occ, clr
        self.agents = Agents.none() if agents is None else agents
        self.pallets = tuple(pallets)
        p = self.params
        p[K.P_RES] = scene.resolution
        p[K.P_OX], p[K.P_OY] = scene.origin
        st = self.state
        st[:] = 0.0
        xy = path.points[0] if position is None else np.asarray(position, dtype=np.float64)
        st[K.S_X], st[K.S_Y] = float(xy[0]), float(xy[1])
        st[K.S_THETA] = math.remainder(float(heading), 2.0 * math.pi)
        status = self._project(path)
        self.terms[:] = 0.0
        self.terms[K.T_CROSS_ERROR] = st[K.S_CROSS]
        self.terms[K.T_GOAL_DIST] = st[K.S_GOAL_DIST]
        return status

    def _project(self, path: ReferencePath) -> int:
        a = self.agents
        self._args = (self.state, self.action, self.params, self.occupancy, self.clearance,
                      path.points, path.arc, self.rays, self.obs, self.ranges, self.terms,
                      a.state, a.route_points, a.route_pauses)
        return int(K.start(self.state, self.params, self.occupancy, self.clearance,
                           path.points, path.arc, self.rays, self.obs, self.ranges, a.state))

    def follow(self, path: ReferencePath) -> None:
        """Follow ``path`` from now on (a new plan): the robot is projected on it and the
        observation's look-ahead points come from it. The pose and speed are kept, and
        the next step's progress counts along the new path from the projection."""
        if self._args is None:
            raise RuntimeError("World.follow before World.begin")
        self.path = path
        self._project(path)
        self.terms[K.T_CROSS_ERROR] = self.state[K.S_CROSS]
        self.terms[K.T_GOAL_DIST] = self.state[K.S_GOAL_DIST]

    @property
    def step_terms(self) -> StepTerms:
        """The reward terms and path figures of the last step (or of the start)."""
        return tuple.__new__(StepTerms, self.terms.tolist())  # StepTerms._make, minus a call

    @property
    def reward(self) -> float:
        """The reward of the last step."""
        return float(self.terms[K.T_TOTAL])

    @property
    def agent_hit(self) -> int:
        """Index of the agent the robot collided with, or -1."""
        return int(self.state[K.S_AGENT_HIT]) - 1

    def step(self, action: ArrayLike) -> int:
        """Apply ``action`` (2 numbers in [-1, 1], clipped) for one period ``dt``.

        Returns RUNNING, ARRIVED or COLLIDED.

        Raises
        ------
        ValueError
            The action has the wrong shape or is not finite.
        RuntimeError
            No episode has begun.
        """
        args = self._args
        if args is None:
            raise RuntimeError("World.step before World.begin")
        if type(action) is np.ndarray and action.shape == (2,):
            self.action[:2] = action
        else:
            a = np.asarray(action, dtype=np.float64)
            if a.shape != (2,):
                raise ValueError(f"action must have shape (2,), got shape {a.shape}")
            self.action[:2] = a
        override = self.override
        if override is not None:
            if not np.isfinite(self.action[:2]).all():
                raise ValueError(f"action must be finite, got {self.action[:2].tolist()}")
            self.action[:] = override
        status = K.step(*args)
        if override is not None:
            self.action[2] = 0.0
        if status == K.BAD_ACTION:
            raise ValueError(f"action must be finite, got {self.action[:2].tolist()}")
        return status

    @property
    def pose(self) -> tuple[float, float, float]:
        """(x [m], y [m], heading [rad])."""
        st = self.state
        return float(st[K.S_X]), float(st[K.S_Y]), float(st[K.S_THETA])

    @property
    def speed(self) -> float:
        """Forward speed [m/s]."""
        return float(self.state[K.S_V])

    @property
    def turn_rate(self) -> float:
        """Turn rate [rad/s], counter-clockwise positive."""
        return float(self.state[K.S_W])

    @property
    def arc_length(self) -> float:
        """Arc length [m] of the robot's projection on the reference path."""
        return float(self.state[K.S_ARC])

    @property
    def cross_track_error(self) -> float:
        """Signed distance [m] to the reference path, positive to its left."""
        return float(self.state[K.S_CROSS])

    @property
    def goal_distance(self) -> float:
        """Distance [m] from the robot's centre to the goal."""
        return float(self.state[K.S_GOAL_DIST])

    def collides_at(self, x: float, y: float) -> bool:
        """Would the robot's disc at (x, y) [m] overlap an obstacle of the scene?"""
        if self.scene is None:
            raise RuntimeError("no scene yet")
        s = self.scene
        r = self.config.robot_radius
        return bool(K.collides(float(x), float(y), r, self.occupancy, self.clearance,
                               s.resolution, s.origin[0], s.origin[1])
                    or hits_agent(float(x), float(y), r, self.agents.state) >= 0)
