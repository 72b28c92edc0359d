"""The fleet's world model: N unicycle discs on one scene, each following its own path.

Pure numpy and numba (no gymnasium, pettingzoo or pygame). The arrays are allocated once
per reset; a step is one call of the compiled :func:`._kernels.fleet_step` (motion and
contacts for all robots), an observation one call of :func:`._kernels.fleet_observe`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from mlb_nav_env import _kernels as K

from ..agents import Agents
from ..observation import ObservationLayout
from ..reference import polyline
from ..scenes import Scene
from ..world import World, ray_directions
from . import _kernels as FK
from .config import FleetConfig

__all__ = ["PHASES", "FleetWorld"]

#: Task phases of a robot, in the order of the observation's one-hot.
PHASES = ("idle", "to_pick", "picking", "to_drop", "dropping", "to_charger", "charging")


class FleetWorld:
    """The robots of one episode.

    Parameters
    ----------
    config : FleetConfig

    Examples
    --------
    >>> import numpy as np
    >>> from mlb_nav_env.fleet.config import FleetConfig
    >>> from mlb_nav_env.scenes import SceneSource
    >>> cfg = FleetConfig(robots=2)
    >>> scene = SceneSource(cfg.env).scene(0)
    >>> w = FleetWorld(cfg)
    >>> w.begin(scene, np.array([[5.0, 3.6], [9.0, 3.6]]), np.zeros(2))
    >>> w.step(np.array([[1.0, 0.0], [1.0, 0.0]]))
    0
    >>> round(float(w.positions[0, 0]), 2)
    5.01
    """

    def __init__(self, config: FleetConfig) -> None:
        self.config = config
        cfg = config.env
        n = config.robots
        self.n = n
        self.single = World(cfg)  # the single robot's parameters and observation layout
        self.params = self.single.params.copy()
        fp = np.zeros(FK.N_FPARAMS)
        fp[FK.FP_PAUSE] = config.collision_pause
        fp[FK.FP_NEIGHBOURS] = config.neighbours
        fp[FK.FP_NEIGH_RANGE] = config.neighbour_range
        fp[FK.FP_PHASES] = len(PHASES)
        self.fparams = fp
        self.rays = ray_directions(cfg.n_rays, cfg.lidar_fov)
        self.ray_angles = np.arctan2(self.rays[:, 1], self.rays[:, 0])
        self.base_layout = ObservationLayout.of(cfg)
        #: Length of a robot's observation: the single robot's, the k nearest robots
        #: (5 each), the phase one-hot and the hold flag.
        self.obs_size = (self.base_layout.size + FK.NEIGHBOUR_WIDTH * config.neighbours
                         + len(PHASES) + 1)
        self.state = np.zeros((n, FK.N_FSTATE))
        self.action = np.zeros((n, 3))
        self.obs = np.zeros((n, self.obs_size), dtype=np.float32)
        self.ranges = np.zeros((n, cfg.n_rays))
        self.agent_ranges = np.full((n, cfg.n_rays), cfg.lidar_range)
        self.terms = np.zeros((n, K.N_TERMS))
        self.contact = np.zeros(n, dtype=np.int64)
        self.phase = np.zeros(n, dtype=np.int64)
        self.hold = np.zeros(n, dtype=np.bool_)
        self._old = np.zeros((n, 3))
        self._changed = np.zeros(n, dtype=np.bool_)
        self._one = np.zeros(n, dtype=np.bool_)
        self.paths: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
        #: Every robot's path in one buffer: robot i's points are pts[off[i, 0]:off[i, 1]]
        #: (a slot of ``_cap[i]`` rows, reallocated when a longer path comes).
        self.pts = np.zeros((2 * n, 2))
        self.arc = np.zeros(2 * n)
        self.off = np.zeros((n, 2), dtype=np.int64)
        self._cap = np.zeros(n, dtype=np.int64)
        self.scene: Scene | None = None
        self.agents = Agents.none()
        self.occupancy: NDArray[np.uint8] | None = None
        self.clearance: NDArray[np.float64] | None = None

    def begin(self, scene: Scene, positions: NDArray[np.float64], headings: NDArray[np.float64],
              agents: Agents | None = None) -> None:
        """Put the robots at rest at ``positions`` (N, 2) [m] facing ``headings`` [rad],
        each with a path that stays where it is."""
        self.scene = scene
        self.occupancy, self.clearance = scene.occupancy, scene.clearance
        self.agents = Agents.none() if agents is None else agents
        p = self.params
        p[K.P_RES] = scene.resolution
        p[K.P_OX], p[K.P_OY] = scene.origin
        st = self.state
        st[:] = 0.0
        st[:, K.S_X] = positions[:, 0]
        st[:, K.S_Y] = positions[:, 1]
        st[:, K.S_THETA] = np.remainder(np.asarray(headings) + math.pi, 2 * math.pi) - math.pi
        self.phase[:] = 0
        self.hold[:] = False
        self.paths = [polyline(positions[i]) for i in range(self.n)]
        self._changed[:] = True
        self._pack()
        self.observe()

    @property
    def positions(self) -> NDArray[np.float64]:
        """(N, 2) robot centres [m] (a view)."""
        return self.state[:, K.S_X:K.S_Y + 1]

    @property
    def headings(self) -> NDArray[np.float64]:
        return self.state[:, K.S_THETA]

    @property
    def speeds(self) -> NDArray[np.float64]:
        return self.state[:, K.S_V]

    def set_path(self, i: int, points: NDArray[np.float64]) -> None:
        """Robot ``i`` follows the polyline ``points`` (M, 2) [m] from now on."""
        p, a = polyline(points)
        self.paths[i] = (p, a)
        m = len(p)
        if m <= self._cap[i]:  # in place, projected now
            s0 = self.off[i, 0]
            self.pts[s0:s0 + m] = p
            self.arc[s0:s0 + m] = a
            self.off[i, 1] = s0 + m
            self._one[:] = False
            self._one[i] = True
            FK.project_all(self.state, self.params, self.pts, self.arc, self.off, self._one)
        else:
            self._changed[i] = True

    def path(self, i: int) -> NDArray[np.float64]:
        """Robot ``i``'s current path points (M, 2)."""
        return self.paths[i][0]

    def _pack(self) -> None:
        lens = np.array([len(p) for p, _ in self.paths], dtype=np.int64)
        self._cap = np.maximum(2 * lens, 16)
        starts = np.zeros(self.n, dtype=np.int64)
        np.cumsum(self._cap[:-1], out=starts[1:])
        self.off = np.ascontiguousarray(np.column_stack([starts, starts + lens]))
        self.pts = np.zeros((int(self._cap.sum()), 2))
        self.arc = np.zeros(int(self._cap.sum()))
        for i, (p, a) in enumerate(self.paths):
            self.pts[starts[i]:starts[i] + len(p)] = p
            self.arc[starts[i]:starts[i] + len(p)] = a
        FK.project_all(self.state, self.params, self.pts, self.arc, self.off, self._changed)
        self._changed[:] = False

    def step(self, actions: NDArray[np.float64]) -> int:
        """Move every robot by its action row (speed, turn in [-1, 1]; an optional third
        column: a reverse speed [m/s]); returns the number of new robot-robot contacts.

        Raises ValueError for a non-finite action."""
        if self._changed.any():
            self._pack()
        a = self.action
        a[:, 2] = 0.0
        a[:, : actions.shape[1]] = actions
        a = self.agents
        pairs = FK.fleet_step(self.state, self.action, self.params, self.fparams,
                              self.occupancy, self.clearance, self.pts, self.arc, self.off,
                              self.terms, a.state, a.route_points, a.route_pauses,
                              self.contact, self._old)
        if pairs < 0:
            i = -1 - pairs
            raise ValueError(f"the action of robot {i} must be finite, got "
                             f"{self.action[i, :2].tolist()}")
        return int(pairs)

    def observe(self) -> None:
        """Fill :attr:`obs` and the lidar :attr:`ranges` (after paths changed)."""
        if self._changed.any():
            self._pack()
        a = self.agents
        FK.fleet_observe(self.state, self.params, self.fparams, self.occupancy, self.clearance,
                         self.pts, self.arc, self.off, self.rays, self.obs, self.ranges,
                         a.state, self.phase, self.hold)
        if len(a):
            FK.agent_scan(self.state, self.params, self.rays, a.state, self.agent_ranges)

    def free_disc(self, xy: NDArray[np.float64], margin: float = 0.0) -> bool:
        """True when a robot's disc grown by ``margin`` [m] at ``xy`` touches no shelf."""
        s = self.scene
        return not K.collides(float(xy[0]), float(xy[1]), self.config.env.robot_radius + margin,
                              self.occupancy, self.clearance, s.resolution, s.origin[0],
                              s.origin[1])
