"""Hypothesis strategies: random costmaps, cost models and start/goal pairs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st
from reference import Reference

from planners import Costmap, CostModel, Nav2Inflation, ThesisInflation


@dataclass
class Problem:
    costmap: Costmap
    model: CostModel
    ref: Reference
    pairs: list[tuple[tuple[int, int], tuple[int, int]]]
    note: str

    def __repr__(self) -> str:  # what hypothesis prints for a falsifying example
        return f"Problem({self.note}, model={self.model}, pairs={self.pairs})"


def _walls(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    """A few straight walls with a gap or none, so maps split into regions and corridors."""
    occ = np.zeros((h, w), dtype=bool)
    for _ in range(int(rng.integers(1, 4))):
        if rng.random() < 0.5:
            r = int(rng.integers(0, h))
            occ[r, :] = True
            if rng.random() < 0.7:
                g = int(rng.integers(0, w))
                occ[r, g : g + int(rng.integers(1, 3))] = False
        else:
            c = int(rng.integers(0, w))
            occ[:, c] = True
            if rng.random() < 0.7:
                g = int(rng.integers(0, h))
                occ[g : g + int(rng.integers(1, 3)), c] = False
    return occ


@st.composite
def costmaps(draw, max_side: int = 64, unknown: bool = True) -> tuple[Costmap, str]:
    """A random costmap (and a description): obstacles 0-40 %, thesis inflation radius 0-6
    (or Nav2's inflation), optional walls and unknown cells, or raw random uint8 costs."""
    # hypothesis favours small integers; mix in ranges that reach the big maps often
    side = st.one_of(st.integers(1, 12), st.integers(1, max_side),
                     st.integers(max(1, 3 * max_side // 4), max_side))
    h = draw(side)
    w = draw(side)
    seed = draw(st.integers(0, 2**32 - 1))
    kind = draw(st.sampled_from(["inflated", "walls", "raw", "nav2"]))
    rng = np.random.default_rng(seed)
    if kind == "raw":
        costs = rng.integers(0, 253, size=(h, w)).astype(np.uint8)
        costs[rng.random((h, w)) < 0.3] = 0
        special = rng.random((h, w))
        costs[special < 0.05] = 253
        costs[(special >= 0.05) & (special < 0.15)] = 254
        if unknown:
            costs[(special >= 0.15) & (special < 0.2)] = 255
        return Costmap(costs), f"raw {h}x{w} seed={seed}"
    density = draw(st.floats(0.0, 0.4))
    radius = draw(st.integers(0, 6))
    occ = rng.random((h, w)) < density
    if kind == "walls":
        occ |= _walls(rng, h, w)
    inflation = ThesisInflation(radius=radius)
    if kind == "nav2":  # inscribed (253) cells and Nav2's gradient, at 0.05 m/cell
        inscribed = draw(st.sampled_from([0.0, 0.05, 0.1]))
        inflation = Nav2Inflation(inscribed_radius=inscribed,
                                  inflation_radius=inscribed + 0.05 * radius,
                                  cost_scaling_factor=draw(st.sampled_from([2.0, 10.0])))
    unk = None
    unknown_density = draw(st.sampled_from([0.0, 0.0, 0.05, 0.15])) if unknown else 0
    if unknown_density:
        unk = rng.random((h, w)) < unknown_density
    cm = Costmap.from_occupancy(occ, inflation=inflation, unknown=unk)
    note = (f"{kind} {h}x{w} seed={seed} density={density:.3f} {inflation} "
            f"unknown={unknown_density}")
    return cm, note


@st.composite
def cost_models(draw) -> CostModel:
    preset = draw(st.sampled_from(["thesis", "uniform"]))
    corner_cutting, allow_unknown = draw(
        st.sampled_from([(False, False), (True, False), (False, True), (True, True)]))
    unknown_cost = draw(st.sampled_from([0, 0, 17, 252]))
    return CostModel.preset(preset, corner_cutting=corner_cutting, allow_unknown=allow_unknown,
                            unknown_cost=unknown_cost)


@st.composite
def problems(draw, max_side: int = 64, max_pairs: int = 4, unknown: bool = True) -> Problem:
    """A costmap, a cost model and 1..max_pairs (start, goal) pairs of passable cells."""
    cm, note = draw(costmaps(max_side=max_side, unknown=unknown))
    model = draw(cost_models())
    ref = Reference(cm, model)
    cells = ref.passable_cells()
    assume(cells)
    n = draw(st.integers(1, max_pairs))
    # pairs uniformly over the passable cells (hypothesis's integers favour small values),
    # start == goal about one time in ten
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    pairs = []
    for _ in range(n):
        s, g = (cells[int(i)] for i in rng.integers(0, len(cells), size=2))
        if rng.random() < 0.1:
            g = s
        pairs.append((s, g))
    return Problem(cm, model, ref, pairs, note)
