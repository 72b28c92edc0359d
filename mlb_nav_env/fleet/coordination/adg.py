"""The action dependency graph (Hönig et al., 2019) of a growing coarse plan.

Every move of a robot into a coarse cell is a *visit*. A cell keeps its visits in
planned order (a queue, appended as the plan grows), a robot its own visits in order (a
chain). Robot ``i`` has *reached* visit ``cur[i]``; it may drive through the centres of
visits ``cur[i] .. rel[i]`` (its released polyline). Its next visit is released when it
is the head of its cell's queue, i.e. when every visit planned through that cell before
it is done; a visit is done when its robot has reached a later one (its centre is then
within the tolerance of the polyline after it). Visits live in a pool of slots that are
recycled once done.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ._kernels import (
    append_steps,
    collect_chains,
    drop_unreleased,
    recall_released,
    track_and_release,
)

__all__ = ["DependencyGraph"]


class DependencyGraph:
    """The visits of N robots on a graph of cells with centres ``centres`` (V, 2) [m].

    Parameters
    ----------
    centres : ndarray of float64, shape (V, 2)
        World position [m] of each cell's centre.
    start : ndarray of int, shape (N,)
        Distinct start cells (each robot's first visit, at time 0, reached).
    tolerance : float
        [m] a robot's distance to its polyline that counts as on it.
    capacity : int
        Initial number of visit slots (grown on demand).
    ahead : int
        Most visits released to a robot beyond the one it has reached (a robot far
        away does not hold the cells of a long released path meanwhile).
    """

    def __init__(self, centres: NDArray[np.float64], start: NDArray[np.integer],
                 tolerance: float, capacity: int = 0, ahead: int = 2**30) -> None:
        n = int(start.shape[0])
        n_v = int(centres.shape[0])
        self.centres = centres
        self.tolerance = float(tolerance)
        self.ahead = int(ahead)
        self.n = n
        self._alloc(max(capacity, 4 * n + 16))
        self.q_head = np.full(n_v, -1, np.int32)
        self.q_tail = np.full(n_v, -1, np.int32)
        slots = self._free_stack[self._n_free - n:self._n_free][::-1].copy()
        self._n_free -= n
        self.v_cell[slots] = start
        self.v_robot[slots] = np.arange(n)
        self.v_time[slots] = 0
        self.q_head[start] = slots
        self.q_tail[start] = slots
        self.cur = slots.astype(np.int32)
        self.rel = self.cur.copy()
        self.last = self.cur.copy()
        self.t_end = 0
        self.off_track = np.zeros(n, dtype=np.bool_)
        self.waiting_for = np.full(n, -1, np.int64)

    def _alloc(self, cap: int) -> None:
        self._cap = cap
        self.v_cell = np.full(cap, -1, np.int32)
        self.v_robot = np.full(cap, -1, np.int32)
        self.v_time = np.zeros(cap, np.int64)
        self.v_next_robot = np.full(cap, -1, np.int32)
        self.v_next_cell = np.full(cap, -1, np.int32)
        self._free_stack = np.arange(cap - 1, -1, -1, dtype=np.int32)
        self._n_free = cap
        self._chain = np.empty(cap, np.int32)

    def _grow(self) -> None:
        old, new = self._cap, 2 * self._cap
        for name in ("v_cell", "v_robot", "v_next_robot", "v_next_cell"):
            a = getattr(self, name)
            b = np.full(new, -1, a.dtype)
            b[:old] = a
            setattr(self, name, b)
        t = np.zeros(new, np.int64)
        t[:old] = self.v_time
        self.v_time = t
        stack = np.empty(new, np.int32)
        stack[:self._n_free] = self._free_stack[:self._n_free]
        stack[self._n_free:self._n_free + (new - old)] = np.arange(new - 1, old - 1, -1)
        self._free_stack = stack
        self._n_free += new - old
        self._cap = new
        self._chain = np.empty(new, np.int32)

    @property
    def end_cells(self) -> NDArray[np.int32]:
        """Each robot's cell at the end of the plan."""
        return self.v_cell[self.last]

    @property
    def slots_in_use(self) -> int:
        return self._cap - self._n_free

    def append(self, configs: NDArray[np.int32]) -> None:
        """Append planned configurations (T, N) of cells, the steps after the plan's end
        (consecutive configurations must be valid MAPF steps without rotations)."""
        configs = np.ascontiguousarray(configs, dtype=np.int32)
        while True:
            n_free = append_steps(configs, self.t_end, self.v_cell, self.v_robot,
                                  self.v_time, self.v_next_robot, self.v_next_cell,
                                  self.q_head, self.q_tail, self.last, self._free_stack,
                                  self._n_free)
            if n_free >= 0:
                break
            self._grow()
        self._n_free = n_free
        self.t_end += int(configs.shape[0])

    def drop_unreleased(self) -> None:
        """Forget the visits not released yet: every robot's chain ends at its last
        released visit again (the plan is then made anew from there)."""
        self._n_free = drop_unreleased(self.cur, self.rel, self.last, self.v_cell,
                                       self.v_next_robot, self.v_next_cell, self.q_head,
                                       self.q_tail, self._free_stack, self._n_free)

    def recall(self, positions: NDArray[np.float64], robots: NDArray[np.bool_],
               closed: NDArray[np.bool_], may_swap: NDArray[np.bool_],
               blocked: NDArray[np.bool_] | None = None) -> int:
        """Take back the released visits that the robots flagged in ``robots`` (which
        must be at rest at ``positions``) have not entered, where one of them is in a
        ``closed`` cell; a robot between two cells whose next one is closed drives back
        to the current one instead, if ``may_swap`` (then cleared) or the next one is
        ``blocked``, unless the current one is. Call right after
        :meth:`drop_unreleased`. Returns how many robots it changed."""
        if blocked is None:
            blocked = np.zeros_like(closed)
        self._n_free, changed = recall_released(
            positions, self.tolerance, self.centres, robots, closed, blocked, may_swap,
            self.cur, self.rel,
            self.last, self.v_cell, self.v_next_robot, self.q_head, self.q_tail,
            self._free_stack, self._n_free)
        return int(changed)

    def track(self, positions: NDArray[np.float64]) -> None:
        """Mark what the robots at ``positions`` (N, 2) [m] completed, then release."""
        self._n_free = track_and_release(
            positions, self.tolerance, self.centres, self.v_cell, self.v_robot,
            self.v_next_robot, self.v_next_cell, self.q_head, self.q_tail, self.cur,
            self.rel, self._free_stack, self._n_free, self._chain, self.off_track,
            self.waiting_for, self.ahead)

    def released(self) -> tuple[NDArray[np.int32], NDArray[np.int64]]:
        """``(cells, ends)``: robot ``i``'s released cells are ``cells[ends[i-1]:ends[i]]``
        (its current cell first)."""
        return collect_chains(self.cur, self.rel, self.v_next_robot, self.v_cell,
                              self._chain)

    def chain(self, robot: int, released_only: bool = False) -> list[int]:
        """The cells of ``robot``'s visits from its current one (to its last released
        one, or to the end of the plan)."""
        out = []
        v = int(self.cur[robot])
        stop = int(self.rel[robot]) if released_only else -2
        while v >= 0:
            out.append(int(self.v_cell[v]))
            if v == stop:
                break
            v = int(self.v_next_robot[v])
        return out

    def pending(self, upto: int = 2) -> tuple[NDArray[np.bool_], NDArray[np.int64],
                                             NDArray[np.int64]]:
        """``(any, count, next_time)``: robots with a planned visit after their current
        one, how many there are (counted up to ``upto``), and the planned time of the
        next one (0 where none)."""
        nxt = self.v_next_robot[self.cur]
        one = nxt >= 0
        safe = np.maximum(nxt, 0)
        count = one.astype(np.int64)
        v = np.where(one, nxt, -1)
        for _ in range(upto - 1):
            v = np.where(v >= 0, self.v_next_robot[np.maximum(v, 0)], -1)
            count += v >= 0
        return one, count, np.where(one, self.v_time[safe], 0)
