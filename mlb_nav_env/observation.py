"""The observation vector: its layout, its spaces, and the Dict view of it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from .config import EnvConfig, ObservationMode

__all__ = ["ObservationLayout"]


@dataclass(frozen=True)
class ObservationLayout:
    """Where each part of the flat observation lives (float32, every element in [-1, 1]).

    ==========  ==========================  ======================================
    part        slice                       content
    ==========  ==========================  ======================================
    waypoints   ``[0, 2K)``                 K look-ahead points (x, y), robot frame
    lidar       ``[2K, 2K+N)``              N ranges / lidar range, in [0, 1]
    velocity    ``[2K+N, 2K+N+2)``          speed / max, turn rate / max
    goal        ``[2K+N+2, 2K+N+4)``        goal (x, y), robot frame
    cross_track ``[2K+N+4]``                signed cross-track error
    ==========  ==========================  ======================================

    Examples
    --------
    >>> lay = ObservationLayout(n_waypoints=8, n_rays=16)
    >>> lay.size, lay.lidar
    (37, slice(16, 32, None))
    """

    n_waypoints: int
    n_rays: int

    @classmethod
    def of(cls, config: EnvConfig) -> ObservationLayout:
        """The layout of a configuration."""
        return cls(n_waypoints=config.n_waypoints, n_rays=config.n_rays)

    @property
    def size(self) -> int:
        """Length of the flat vector: 2K + N + 5."""
        return 2 * self.n_waypoints + self.n_rays + 5

    @property
    def waypoints(self) -> slice:
        return slice(0, 2 * self.n_waypoints)

    @property
    def lidar(self) -> slice:
        k2 = 2 * self.n_waypoints
        return slice(k2, k2 + self.n_rays)

    @property
    def velocity(self) -> slice:
        b = self.lidar.stop
        return slice(b, b + 2)

    @property
    def goal(self) -> slice:
        b = self.velocity.stop
        return slice(b, b + 2)

    @property
    def cross_track(self) -> slice:
        b = self.goal.stop
        return slice(b, b + 1)

    def _bounds(self) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        low = -np.ones(self.size, dtype=np.float32)
        high = np.ones(self.size, dtype=np.float32)
        low[self.lidar] = 0.0
        low[self.velocity.start] = 0.0  # forward speed is never negative
        return low, high

    def flat_space(self) -> spaces.Box:
        """``Box`` of shape (2K + N + 5,), float32."""
        low, high = self._bounds()
        return spaces.Box(low, high, dtype=np.float32)

    def dict_space(self) -> spaces.Dict:
        """``Dict`` with the parts above, each a 1-D ``Box`` (``waypoints`` is x0, y0, x1, ...,
        shape (2K,), which Stable-Baselines3's ``MultiInputPolicy`` takes as it is).

        The keys keep the flat layout's order (waypoints, lidar, velocity, goal,
        cross_track), not the alphabetical one a plain ``dict`` would get: so
        ``gymnasium.wrappers.FlattenObservation`` gives exactly the flat observation, and
        a policy trained on ``observation="flat"`` takes it."""
        low, high = self._bounds()
        parts = []  # a sequence of pairs keeps its order in every gymnasium 1.x
        for name in ("waypoints", "lidar", "velocity", "goal", "cross_track"):
            sl = getattr(self, name)
            parts.append((name, spaces.Box(low[sl], high[sl], dtype=np.float32)))
        return spaces.Dict(parts)

    def space(self, mode: ObservationMode) -> spaces.Space:
        """The observation space of ``mode``."""
        return self.dict_space() if mode is ObservationMode.DICT else self.flat_space()

    def to_dict(self, flat: NDArray[np.float32]) -> dict[str, NDArray[np.float32]]:
        """The Dict observation of a flat one (new arrays)."""
        return {
            "waypoints": flat[self.waypoints].copy(),
            "lidar": flat[self.lidar].copy(),
            "velocity": flat[self.velocity].copy(),
            "goal": flat[self.goal].copy(),
            "cross_track": flat[self.cross_track].copy(),
        }
