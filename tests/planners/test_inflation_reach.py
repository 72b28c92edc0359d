"""The costmap's inflation (distances computed only near obstacles) against scipy's full
Euclidean distance transform and the written formulas, with inscribed radii and unknown cells."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from planners import INSCRIBED, LETHAL, UNKNOWN, Costmap, Nav2Inflation, ThesisInflation


def reference_costs(occ, unknown, res, inflation) -> np.ndarray:
    free = ~occ
    d = ndimage.distance_transform_edt(free) if occ.any() else np.full(occ.shape, np.inf)
    want = np.zeros(occ.shape, np.uint8)
    if isinstance(inflation, ThesisInflation):
        r = inflation.radius
        if r > 0:
            band = free & (d <= r)
            want[band] = np.clip(253 * np.exp(-d[band] / (r / 3)), 1, 253).astype(np.uint8)
    else:
        band = free & (d * res <= inflation.inflation_radius)
        x = 252 * np.exp(
            -inflation.cost_scaling_factor * (d[band] * res - inflation.inscribed_radius)
        )
        want[band] = np.clip(x, 0, 252).astype(np.uint8)
    if inflation.inscribed_radius > 0:
        want[free & (d * res <= inflation.inscribed_radius)] = INSCRIBED
    want[occ] = LETHAL
    if unknown is not None:
        want[unknown & ~occ] = UNKNOWN
    return want


@settings(max_examples=200, deadline=None)
@given(
    shape=st.tuples(st.integers(1, 48), st.integers(1, 48)),
    seed=st.integers(0, 2**32 - 1),
    density=st.floats(0.0, 0.6),
    radius=st.integers(0, 24),
    inscribed=st.floats(0.0, 1.5),
    res=st.sampled_from([0.05, 0.1, 0.03, 0.2]),
    nav2=st.booleans(),
)
def test_inflation_equals_full_distance_transform(
    shape, seed, density, radius, inscribed, res, nav2
) -> None:
    rng = np.random.default_rng(seed)
    occ = rng.random(shape) < density
    unknown = rng.random(shape) < 0.1 if seed % 2 else None
    if nav2:
        inflation = Nav2Inflation(inscribed, inscribed + radius * res, float(rng.uniform(0, 15)))
    else:
        inflation = ThesisInflation(radius, inscribed)
    cm = Costmap.from_occupancy(occ, resolution=res, inflation=inflation, unknown=unknown)
    assert np.array_equal(cm.costs, reference_costs(occ, unknown, res, inflation))
