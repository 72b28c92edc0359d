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
from ..scenes import Scene
from ..world import World, ray_directions
from . import _kernels as FK
from .config import FleetConfig

__all__ = ["PHASES", "FleetWorld"]

#: Task phases of a robot, in the order of the observation's one-hot.
#: Rays of the scan that sees the moving agents for the controller's stop.
STOP_RAYS = 73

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
        #: Rays [-90, 90] deg every 2.5 deg that see only people and forklifts, for the
        #: controller's stop (the observation's lidar has ``n_rays``, 16 by default:
        #: 22.5 deg apart, a forklift's corner slipped between them and was hit)
        self.stop_rays = ray_directions(STOP_RAYS, math.pi)
        self.agent_ranges = np.full((n, STOP_RAYS), cfg.lidar_range)
        self.terms = np.zeros((n, K.N_TERMS))
        self.contact = np.zeros(n, dtype=np.int64)
        self.phase = np.zeros(n, dtype=np.int64)
        self.hold = np.zeros(n, dtype=np.bool_)
        self._old = np.zeros((n, 3))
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
        self._cap = np.full(self.n, 16, dtype=np.int64)
        self.off = np.zeros((self.n, 2), dtype=np.int64)
        self.off[:, 0] = np.arange(self.n) * 16
        self.off[:, 1] = self.off[:, 0]
        self.pts = np.zeros((16 * self.n, 2))
        self.arc = np.zeros(16 * self.n)
        for i in range(self.n):
            self.set_path(i, positions[i])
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
        """Robot ``i`` follows the polyline ``points`` (M, 2) [m] from now on (one point:
        stay there); it is projected on it at once."""
        p = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        if max(len(p), 2) > self._cap[i]:  # a new layout with room for it
            self._pack(grow=(i, max(len(p), 2)))
        FK.write_path(self.state, self.params, self.pts, self.arc, self.off, i, p)

    def path(self, i: int) -> NDArray[np.float64]:
        """Robot ``i``'s current path points (M, 2) (a view)."""
        return self.pts[self.off[i, 0]:self.off[i, 1]]

    def _pack(self, grow: tuple[int, int] | None = None) -> None:
        """Lay the path slots out anew (robot ``grow[0]`` needs ``grow[1]`` rows)."""
        lens = self.off[:, 1] - self.off[:, 0]
        need = lens.copy()
        if grow is not None:
            need[grow[0]] = grow[1]
        cap = np.maximum(2 * need, 16)
        starts = np.zeros(self.n, dtype=np.int64)
        np.cumsum(cap[:-1], out=starts[1:])
        pts = np.zeros((int(cap.sum()), 2))
        arc = np.zeros(int(cap.sum()))
        for i in range(self.n):
            a, b = self.off[i]
            pts[starts[i]:starts[i] + b - a] = self.pts[a:b]
            arc[starts[i]:starts[i] + b - a] = self.arc[a:b]
        self.pts, self.arc, self._cap = pts, arc, cap
        self.off = np.ascontiguousarray(np.column_stack([starts, starts + lens]))

    def step(self, actions: NDArray[np.float64]) -> int:
        """Move every robot by its action row (speed, turn in [-1, 1]; an optional third
        column: a reverse speed [m/s]); returns the number of new robot-robot contacts.

        Raises ValueError for a non-finite action."""
        act = self.action
        act[:, 2] = 0.0
        act[:, : actions.shape[1]] = actions
        ag = self.agents
        pairs = FK.fleet_step(self.state, self.action, self.params, self.fparams,
                              self.occupancy, self.clearance, self.pts, self.arc, self.off,
                              self.terms, ag.state, ag.route_points, ag.route_pauses,
                              self.contact, self._old)
        if pairs < 0:
            i = -1 - pairs
            raise ValueError(f"the action of robot {i} must be finite, got "
                             f"{self.action[i, :2].tolist()}")
        return int(pairs)

    def observe(self) -> None:
        """Fill :attr:`obs` and the lidar :attr:`ranges` (after paths changed)."""
        a = self.agents
        FK.fleet_observe(self.state, self.params, self.fparams, self.occupancy, self.clearance,
                         self.pts, self.arc, self.off, self.rays, self.obs, self.ranges,
                         a.state, self.phase, self.hold)
        if len(a):
            FK.agent_scan(self.state, self.params, self.stop_rays, a.state, self.agent_ranges)

    def free_disc(self, xy: NDArray[np.float64], margin: float = 0.0) -> bool:
        """True when a robot's disc grown by ``margin`` [m] at ``xy`` touches no shelf."""
        s = self.scene
        return not K.collides(float(xy[0]), float(xy[1]), self.config.env.robot_radius + margin,
                              self.occupancy, self.clearance, s.resolution, s.origin[0],
                              s.origin[1])
