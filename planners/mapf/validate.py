"""Check a set of paths against the MAPF rules."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ConflictError
from .problem import check_instance

__all__ = ["as_paths", "validate"]


def as_paths(paths: ArrayLike | Sequence[ArrayLike], n_agents: int) -> NDArray[np.int64]:
    """``(N, T, 2)`` int64 paths from an array or a list of per-agent ``(T_i, 2)`` paths
    (shorter ones padded with their last cell)."""
    if isinstance(paths, np.ndarray) and paths.ndim == 3:
        p = paths
    else:
        items = [np.asarray(q) for q in paths]  # type: ignore[union-attr]
        for i, q in enumerate(items):
            if q.ndim != 2 or q.shape[1] != 2 or q.shape[0] < 1:
                raise ConflictError(f"path of agent {i} must have shape (T, 2), got {q.shape}",
                                    kind="shape", agents=(i,))
        t = max((q.shape[0] for q in items), default=0)
        p = np.stack([np.concatenate([q, np.repeat(q[-1:], t - len(q), axis=0)])
                      for q in items]) if items else np.zeros((0, 0, 2), np.int64)
    if p.ndim != 3 or p.shape[2] != 2 or p.shape[0] != n_agents or p.shape[1] < 1:
        raise ConflictError(
            f"paths must have shape ({n_agents}, T >= 1, 2), got {p.shape}", kind="shape"
        )
    if not np.issubdtype(p.dtype, np.integer):
        raise ConflictError(f"paths must hold integer cells, got dtype {p.dtype}", kind="shape")
    return p.astype(np.int64)


def _cell(a: NDArray[np.int64]) -> tuple[int, int]:
    return (int(a[0]), int(a[1]))


def validate(
    grid: ArrayLike,
    starts: ArrayLike,
    goals: ArrayLike,
    paths: ArrayLike | Sequence[ArrayLike],
) -> None:
    """Raise :class:`ConflictError` with the first violation of the MAPF rules.

    The rules (the Moving AI MAPF benchmark's): each step an agent moves to a 4-neighbour
    or waits; no two agents on one cell at one time (vertex conflict); no two agents
    swapping cells over one step (edge conflict); no agent on a blocked cell or off the
    grid; every path starts on its start and ends on its goal. Violations are checked in
    time order: at each time the cells, then the vertex conflicts, then the step to the
    next time (jumps, then swaps).

    Parameters
    ----------
    grid : array of bool, shape (H, W)
        True = blocked.
    starts, goals : array of int, shape (N, 2)
        ``(row, col)`` cells.
    paths : array of int, shape (N, T, 2), or a list of N arrays of shape (T_i, 2)
        Shorter paths in a list are padded with their last cell.

    Raises
    ------
    ConflictError
        The first violation: its ``kind``, ``agents``, ``time`` and ``cell``.
    MAPFInputError
        Malformed grid, starts or goals.

    Examples
    --------
    >>> import numpy as np
    >>> grid = np.zeros((1, 3), bool)
    >>> validate(grid, [(0, 0), (0, 2)], [(0, 2), (0, 0)],
    ...          [[(0, 0), (0, 1), (0, 2)], [(0, 2), (0, 1), (0, 0)]])
    Traceback (most recent call last):
    ...
    planners.mapf.errors.ConflictError: vertex conflict: agents 0 and 1 both at (0, 1) at t=1
    """
    g, s, t = check_instance(grid, starts, goals)
    p = as_paths(paths, s.shape[0])
    horizon = p.shape[1]
    h, w = g.shape
    bad = np.nonzero((p[:, 0] != s).any(axis=1))[0]
    if bad.size:
        i = int(bad[0])
        raise ConflictError(
            f"agent {i} starts at {_cell(p[i, 0])}, not on its start {_cell(s[i])}",
            kind="start", agents=(i,), time=0, cell=_cell(p[i, 0]),
        )
    for k in range(horizon):
        at = p[:, k]
        out = (at[:, 0] < 0) | (at[:, 0] >= h) | (at[:, 1] < 0) | (at[:, 1] >= w)
        if out.any():
            i = int(np.argmax(out))
            raise ConflictError(f"agent {i} is off the grid at {_cell(at[i])} at t={k}",
                                kind="blocked", agents=(i,), time=k, cell=_cell(at[i]))
        blocked = g[at[:, 0], at[:, 1]]
        if blocked.any():
            i = int(np.argmax(blocked))
            raise ConflictError(f"agent {i} is on the blocked cell {_cell(at[i])} at t={k}",
                                kind="blocked", agents=(i,), time=k, cell=_cell(at[i]))
        flat = at[:, 0] * w + at[:, 1]
        order = np.argsort(flat, kind="stable")
        same = np.nonzero(flat[order][1:] == flat[order][:-1])[0]
        if same.size:
            a, b = sorted((int(order[same[0]]), int(order[same[0] + 1])))
            raise ConflictError(
                f"vertex conflict: agents {a} and {b} both at {_cell(at[a])} at t={k}",
                kind="vertex", agents=(a, b), time=k, cell=_cell(at[a]),
            )
        if k + 1 == horizon:
            break
        nxt = p[:, k + 1]
        step = np.abs(nxt - at).sum(axis=1)
        if (step > 1).any():
            i = int(np.argmax(step > 1))
            raise ConflictError(
                f"agent {i} jumps from {_cell(at[i])} to {_cell(nxt[i])} between t={k} "
                f"and t={k + 1} (not a 4-neighbour)",
                kind="jump", agents=(i,), time=k, cell=_cell(nxt[i]),
            )
        moving = np.nonzero(step == 1)[0]
        if moving.size > 1:
            # a swap: agent a goes u -> v while agent b goes v -> u
            cells = h * w
            nflat = nxt[moving, 0] * w + nxt[moving, 1]
            fwd = flat[moving] * cells + nflat
            back = nflat * cells + flat[moving]
            hit = np.isin(fwd, back)
            if hit.any():
                m = int(np.argmax(hit))
                i = int(moving[m])
                j = int(moving[int(np.argmax(fwd == back[m]))])
                a, b = sorted((i, j))
                raise ConflictError(
                    f"edge conflict: agents {a} and {b} swap {_cell(at[a])} and "
                    f"{_cell(at[b])} between t={k} and t={k + 1}",
                    kind="edge", agents=(a, b), time=k, cell=_cell(nxt[a]),
                )
    bad = np.nonzero((p[:, -1] != t).any(axis=1))[0]
    if bad.size:
        i = int(bad[0])
        raise ConflictError(
            f"agent {i} ends at {_cell(p[i, -1])} at t={horizon - 1}, not on its goal "
            f"{_cell(t[i])}",
            kind="goal", agents=(i,), time=horizon - 1, cell=_cell(p[i, -1]),
        )
