"""Episode statistics of the fleet: planning time per tick and deadlocks."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.sparse.csgraph import connected_components

__all__ = ["DEADLOCK_SECONDS", "FleetStats"]

#: A robot with a task that has not moved this long is stuck [s].
DEADLOCK_SECONDS = 30.0
_MOVED = 0.1  # [m] from where it was that counts as having moved
_GROUP = 2.0  # [m] stuck robots closer than this (chained) form one group
_CHECK = 1.0  # [s] between checks


class FleetStats:
    """Planning times and deadlocks of one episode.

    A deadlock is a group of stuck robots (each had a task to drive to and has not moved
    0.1 m for 30 s; robots within 2 m of each other, chained, form a group) that has
    formed anew: none of its robots was stuck at the previous check (every second).

    Examples
    --------
    >>> import numpy as np
    >>> s = FleetStats(2, 0.1)
    >>> for k in range(1, 400):
    ...     s.update(k * 0.1, np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([True, False]))
    >>> s.deadlocks, s.stuck.tolist()
    (1, [True, False])
    """

    def __init__(self, n: int, dt: float) -> None:
        self.n = n
        self.dt = dt
        #: Wall time [ms] of planning and coordination per tick.
        self.planning_ms: list[float] = []
        self.deadlocks = 0
        self.stuck = np.zeros(n, dtype=bool)
        self._anchor = np.full((n, 2), np.nan)
        self._since = np.zeros(n)
        self._next = _CHECK

    def update(self, t: float, positions: NDArray[np.float64], busy: NDArray[np.bool_]) -> None:
        """Fold in the positions (N, 2) [m] at time ``t`` [s]; ``busy``: has a place to go."""
        if t + 1e-9 < self._next:
            return
        self._next += _CHECK
        moved = ~busy | ~(np.hypot(*(positions - self._anchor).T) < _MOVED)
        self._anchor[moved] = positions[moved]
        self._since[moved] = t
        stuck = busy & (t - self._since >= DEADLOCK_SECONDS - 1e-9)
        if stuck.any():
            idx = np.flatnonzero(stuck)
            p = positions[idx]
            near = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1]) < _GROUP
            _, labels = connected_components(near, directed=False)
            for g in np.unique(labels):
                members = idx[labels == g]
                if not self.stuck[members].any():
                    self.deadlocks += 1
        self.stuck = stuck

    def planning_summary(self) -> tuple[float, float]:
        """(median, p95) of the planning time per tick [ms]."""
        if not self.planning_ms:
            return 0.0, 0.0
        a = np.asarray(self.planning_ms)
        return float(np.median(a)), float(np.percentile(a, 95))
