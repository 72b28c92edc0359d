"""One cost model shared by every planner: 8-connected moves, graded by the cells' costs.

Edge weight of a move from cell u to a neighbour v::

    w(u, v) = step * (1 + alpha * (C[u] + C[v]) / 2 + beta * |C[u] - C[v]|)

with ``step`` 1 for a straight move and sqrt(2) for a diagonal one [cells]. The weight is
symmetric, so one landmark table per landmark gives an exact lower bound both ways.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from .costmap import INSCRIBED, UNKNOWN, Costmap
from .errors import CostmapError

__all__ = ["CostModel"]


@dataclass(frozen=True)
class CostModel:
    """How costs turn into edge weights and which cells can be entered.

    Parameters
    ----------
    alpha : float
        Weight of the mean cost of the two cells, >= 0. The thesis: 1/25.
    beta : float
        Weight of the cost difference of the two cells, >= 0. The thesis: 5.
    corner_cutting : bool
        False (default): a diagonal move needs both orthogonal cells it passes to be
        passable (the Moving AI rule). True: any diagonal move between passable cells.
    allow_unknown : bool
        Treat unknown cells (255) as passable, with cost ``unknown_cost`` in the formula.
    unknown_cost : int
        Cost value [0..252] used for unknown cells when ``allow_unknown`` is True.

    Examples
    --------
    >>> CostModel.thesis().alpha, CostModel.uniform().beta
    (0.04, 0.0)
    """

    alpha: float = 1.0 / 25.0
    beta: float = 5.0
    corner_cutting: bool = False
    allow_unknown: bool = False
    unknown_cost: int = 0

    def __post_init__(self) -> None:
        for name in ("alpha", "beta"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
                raise CostmapError(f"{name} must be a number, got {v!r}")
            if not math.isfinite(v) or v < 0:
                raise CostmapError(f"{name} must be finite and >= 0, got {v!r}")
            object.__setattr__(self, name, float(v))
        if not 0 <= int(self.unknown_cost) <= 252:
            raise CostmapError(f"unknown_cost must be in 0..252, got {self.unknown_cost!r}")

    @classmethod
    def thesis(cls, **kw: object) -> CostModel:
        """The thesis's method section: alpha = 1/25, beta = 5 (the default)."""
        return cls(alpha=1.0 / 25.0, beta=5.0, **kw)  # type: ignore[arg-type]

    @classmethod
    def uniform(cls, **kw: object) -> CostModel:
        """alpha = beta = 0: octile distance, the Moving AI convention."""
        return cls(alpha=0.0, beta=0.0, **kw)  # type: ignore[arg-type]

    @classmethod
    def preset(cls, name: str, **kw: object) -> CostModel:
        """A preset by name: ``"thesis"`` or ``"uniform"``."""
        if name == "thesis":
            return cls.thesis(**kw)
        if name == "uniform":
            return cls.uniform(**kw)
        raise CostmapError(f"unknown cost model preset {name!r}; choose 'thesis' or 'uniform'")

    def lower_bound(self) -> CostModel:
        """The same model with ``beta' = min(beta, alpha / 2)``: a floor for cost rises.

        Its weights on a map ``F`` (the floor) are lower bounds of this model's weights on
        any map ``C`` whose every cell costs at least the floor's (``C >= F`` cell by cell,
        same passable cells or fewer), so its landmark tables built on ``F`` stay an
        admissible and consistent heuristic for this model on ``C``.

        Proof. Write ``b = min(beta, alpha / 2)`` and
        ``g(x, y) = alpha (x + y) / 2 + b |x - y|``. Its slope in ``x`` is ``alpha / 2 + b``
        or ``alpha / 2 - b``, both >= 0, so ``g`` is nondecreasing in each argument, and
        for ``cu >= fu``, ``cv >= fv``::

            alpha (cu + cv) / 2 + beta |cu - cv|  >=  g(cu, cv)   (beta >= b)
                                                  >=  g(fu, fv)   (g monotone)

        Every move of ``C`` is a move of ``F`` (its cells, and the corner cells a diagonal
        passes, are passable in ``F`` too), so ``w(u, v) on C >= w'(u, v) on F`` for each
        move. Path costs, hence distances ``d'`` on ``F`` under this model, are then lower
        bounds of the distances ``d`` on ``C``; the landmark bound
        ``|d'(L, v) - d'(L, t)| <= d'(v, t) <= d(v, t)`` is admissible, and consistent:
        ``|d'(L, u) - d'(L, t)| - |d'(L, v) - d'(L, t)| <= d'(u, v) <= w(u, v)``.

        Examples
        --------
        >>> CostModel.thesis().lower_bound().beta        # min(5, 0.04 / 2)
        0.02
        >>> CostModel.uniform().lower_bound() == CostModel.uniform()
        True
        """
        return replace(self, beta=min(self.beta, self.alpha / 2.0))

    def passable(self, costmap: Costmap) -> NDArray[np.bool_]:
        """Bool grid: True where a cell can be entered."""
        c = costmap.costs
        ok = c < INSCRIBED
        if self.allow_unknown:
            ok |= c == UNKNOWN
        return ok

    def cell_values(self, costmap: Costmap) -> NDArray[np.float64]:
        """float64 grid of the cost value each cell contributes to the edge formula."""
        v = costmap.costs.astype(np.float64)
        if self.allow_unknown:
            v[costmap.costs == UNKNOWN] = float(self.unknown_cost)
        return v

    def weight(self, cu: float, cv: float, diagonal: bool) -> float:
        """Edge weight between two cells of cost values ``cu`` and ``cv``."""
        step = math.sqrt(2.0) if diagonal else 1.0
        return step * (1.0 + self.alpha * (cu + cv) / 2.0 + self.beta * abs(cu - cv))
