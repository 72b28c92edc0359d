"""Robot-robot contacts against a brute-force reference on sampled discs."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from mlb_nav_env.fleet import _kernels as FK


def _reference_overlap(a, b, r, samples=2001):
    """Two discs overlap when some point lies inside both: points sampled on the segment
    between the centres (where the lens lies)."""
    d = np.hypot(*(b - a))
    t = np.linspace(0.0, 1.0, samples)
    seg = a[None, :] + t[:, None] * (b - a)[None, :]
    inside = (np.hypot(*(seg - a).T) < r) & (np.hypot(*(seg - b).T) < r)
    return bool(inside.any()) or d == 0.0


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000))
def test_overlapping_pairs_match_sampled_discs(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 12))
    r = 0.3
    xy = rng.uniform(0.0, 3.0, (n, 2))
    out = np.zeros((n * (n - 1) // 2, 2), dtype=np.int64)
    m = FK.overlapping_pairs(xy, r, out)
    got = {tuple(p) for p in out[:m].tolist()}
    want = set()
    for i in range(n):
        for j in range(i + 1, n):
            d = np.hypot(*(xy[i] - xy[j]))
            if abs(d - 2 * r) < 1e-3:  # the sampled reference cannot decide a graze
                got.discard((i, j))
                continue
            if _reference_overlap(xy[i], xy[j], r):
                want.add((i, j))
    assert got == want


def test_step_never_leaves_robots_overlapping(make_fleet):
    """Robots driven straight at each other: every contact is reported and undone."""
    from mlb_nav_env import fleet

    env = make_fleet(robots=6, coordination="none", time_limit=60.0)
    env.reset(seed=3)
    w = env.world
    r = env.config.env.robot_radius
    contacts = 0
    rng = np.random.default_rng(0)
    for _ in range(400):
        acts = {a: np.array([1.0, rng.uniform(-0.3, 0.3)]) for a in env.possible_agents}
        env.step(acts)
        p = w.positions
        d = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])
        np.fill_diagonal(d, np.inf)
        assert d.min() >= 2 * r - 1e-9
        contacts += int((w.contact == FK.ROBOT).sum())
        for i in np.flatnonzero(w.contact == FK.SHELF):
            assert w.free_disc(p[i])
    assert isinstance(fleet.FleetEnv, type)
    assert contacts == sum(env.counts["collisions_robot"])


def test_head_on_pair_is_a_contact(make_fleet):
    env = make_fleet(robots=2)
    env.reset(seed=0)
    w = env.world
    r = env.config.env.robot_radius
    x0, y0 = w.positions[0].copy()
    w.state[1, 0:3] = [x0 + 2 * r + 0.05, y0, np.pi]
    w.state[0, 2] = 0.0
    w.state[:, 3] = 1.0  # both driving at 1 m/s towards each other
    before = w.positions.copy()
    w.step(np.array([[1.0, 0.0], [1.0, 0.0]]))
    assert (w.contact == FK.ROBOT).all()
    assert np.array_equal(w.positions, before)  # neither move was made
    assert (w.state[:, FK.FS_PAUSE] > 0).all()
