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

    Robots are linked when they are within 2 m of each other (chained) or one waits for
    the other (the coordinator's ``waiting_for``). A deadlock is a linked group in which
    no robot has moved 0.1 m for 30 s while one of them had a place to drive to; it is
    counted once, when it forms (checked every second).

    Examples
    --------
    >>> import numpy as np
    >>> s = FleetStats(3, 0.1)
    >>> pos = np.array([[0.0, 0.0], [1.0, 0.0], [9.0, 0.0]])
    >>> for k in range(1, 400):
    ...     pos[2, 0] += 0.01  # robot 2 moves, far from the others
    ...     s.update(k * 0.1, pos, np.array([True, False, True]))
    >>> s.deadlocks, s.stuck.tolist()
    (1, [True, True, False])
    """

    def __init__(self, n: int, dt: float) -> None:
        self.n = n
        self.dt = dt
        #: Wall time [ms] of planning and coordination per tick.
        self.planning_ms: list[float] = []
        self.deadlocks = 0
        #: Robots in a deadlocked group at the last check.
        self.stuck = np.zeros(n, dtype=bool)
        self._anchor = np.full((n, 2), np.nan)
        self._since = np.zeros(n)
        self._next = _CHECK

    def update(self, t: float, positions: NDArray[np.float64], busy: NDArray[np.bool_],
               waiting_for: NDArray[np.int64] | None = None) -> None:
        """Fold in the positions (N, 2) [m] at time ``t`` [s]; ``busy``: has a place to go;
        ``waiting_for``: the robot each waits for (-1: none), if known."""
        if t + 1e-9 < self._next:
            return
        self._next += _CHECK
        moved = ~(np.hypot(*(positions - self._anchor).T) < _MOVED)
        self._anchor[moved] = positions[moved]
        self._since[moved] = t
        still = t - self._since >= DEADLOCK_SECONDS - 1e-9
        stuck = np.zeros(self.n, dtype=bool)
        if (still & busy).any():
            p = positions
            link = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1]) < _GROUP
            if waiting_for is not None:
                w = np.asarray(waiting_for)
                src = np.flatnonzero(w >= 0)
                link[src, w[src]] = True
            _, labels = connected_components(link, directed=False)
            for g in np.unique(labels[still & busy]):
                members = labels == g
                if still[members].all():
                    stuck |= members
                    if not self.stuck[members].any():
                        self.deadlocks += 1
        self.stuck = stuck
    def planning_summary(self) -> tuple[float, float]:
        """(median, p95) of the planning time per tick [ms]."""
        if not self.planning_ms:
            return 0.0, 0.0
        a = np.asarray(self.planning_ms)
        return float(np.median(a)), float(np.percentile(a, 95))
