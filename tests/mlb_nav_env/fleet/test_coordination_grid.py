"""The coarse grid against a brute-force disc check, its graph, coverage and errors."""

from __future__ import annotations

import numpy as np
import pytest

import warehouses
from mlb_nav_env.fleet.coordination import (
    CoordinationError,
    FleetMap,
    build_coarse_grid,
    coverage,
)
from mlb_nav_env.fleet.coordination._kernels import coarse_free
from warehouses.raster import rasterize


def random_map(seed: int, shape=(70, 90), res=0.1) -> FleetMap:
    rng = np.random.default_rng(seed)
    b = np.zeros(shape, bool)
    b[[0, -1], :] = True
    b[:, [0, -1]] = True
    for _ in range(12):
        r, c = rng.integers(0, shape[0]), rng.integers(0, shape[1])
        h, w = rng.integers(1, 8, size=2)
        b[r:r + h, c:c + w] = True
    b |= rng.random(shape) < 0.004  # single specks
    return FleetMap(b, res, (float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3))), 0.3)


def disc_clear(fm: FleetMap, pts: np.ndarray) -> np.ndarray:
    """Brute force: the smallest distance [m] from each point to a blocked fine cell's
    square or to the outside of the grid."""
    rows, cols = np.nonzero(fm.blocked)
    x0 = fm.origin[0] + cols * fm.resolution
    y0 = fm.origin[1] + rows * fm.resolution
    # only the squares near the points matter (1 m beyond their box)
    near = (x0 > pts[:, 0].min() - 1.0 - fm.resolution) & (x0 < pts[:, 0].max() + 1.0) & \
        (y0 > pts[:, 1].min() - 1.0 - fm.resolution) & (y0 < pts[:, 1].max() + 1.0)
    x0, y0 = x0[near], y0[near]
    if x0.size == 0:
        x0 = y0 = np.array([np.inf])
    px, py = pts[:, 0:1], pts[:, 1:2]
    dx = np.maximum(0, np.maximum(x0 - px, px - (x0 + fm.resolution)))
    dy = np.maximum(0, np.maximum(y0 - py, py - (y0 + fm.resolution)))
    d = np.sqrt(dx * dx + dy * dy).min(axis=1)
    h, w = fm.blocked.shape
    edge = np.minimum.reduce([pts[:, 0] - fm.origin[0], pts[:, 1] - fm.origin[1],
                              fm.origin[0] + w * fm.resolution - pts[:, 0],
                              fm.origin[1] + h * fm.resolution - pts[:, 1]])
    return np.minimum(d, edge)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("size", [0.75, 0.9])
def test_free_cells_match_a_sampled_disc_check(seed, size):
    fm = random_map(seed)
    r = fm.robot_radius
    org = (fm.origin[0] + 0.13, fm.origin[1] + 0.29)
    shape = (int(fm.blocked.shape[0] * fm.resolution / size) - 1,
             int(fm.blocked.shape[1] * fm.resolution / size) - 1)
    free = np.zeros(shape, bool)
    coarse_free(fm.blocked, fm.resolution, fm.origin[0], fm.origin[1], org[0], org[1],
                size, r, free)
    k = 31  # samples per side, corners and edges included
    step = size / (k - 1)
    u = np.linspace(0, size, k)
    gx, gy = np.meshgrid(u, u)
    offs = np.stack([gx.ravel(), gy.ravel()], axis=1)
    n_free = 0
    for i in range(shape[0]):
        for j in range(shape[1]):
            pts = offs + np.array([org[0] + j * size, org[1] + i * size])
            d = disc_clear(fm, pts)
            if free[i, j]:
                n_free += 1
                assert (d > r).all(), (i, j, d.min())  # safe: never a touch
            else:
                # complete up to the sampling: some sample within r + its spacing
                assert d.min() <= r + step, (i, j, d.min())
    assert 0 < n_free < free.size


def test_graph_edges_and_centres_are_clear_on_the_thesis_warehouse():
    lay = warehouses.generate("thesis")
    fm = FleetMap(rasterize(lay, 0.05), 0.05, (0.0, 0.0), 0.3)
    g = build_coarse_grid(fm, 0.8)
    nbr, deg = g.graph.nbr, g.graph.deg
    t = np.linspace(0, 1, 9)[:, None]
    for v in range(0, g.n_cells, 7):
        for k in range(deg[v]):
            w = nbr[v, k]
            seg = g.centres[v] + t * (g.centres[w] - g.centres[v])
            assert (disc_clear(fm, seg) > fm.robot_radius).all()
            assert np.isclose(np.hypot(*(g.centres[w] - g.centres[v])), g.size)
    # one connected graph: a BFS from vertex 0 reaches every vertex
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    rows = np.repeat(np.arange(g.n_cells), 4)
    cols = nbr.ravel()
    ok = cols >= 0
    m = csr_matrix((np.ones(ok.sum()), (rows[ok], cols[ok])), shape=(g.n_cells,) * 2)
    assert connected_components(m, directed=False)[0] == 1
    c = coverage(fm, g)
    assert 0.5 < c.of_free < 1 and c.of_free < c.of_disc < 1
    assert g.tolerance == pytest.approx(0.1)


def test_cell_of_snap_and_alignment():
    fm = random_map(3)
    g = build_coarse_grid(fm, 0.8)
    aligned = g.n_cells
    for off in [(0.0, 0.0), (0.4, 0.2)]:
        assert build_coarse_grid(fm, 0.8, offset=off).n_cells <= aligned
    for v in range(g.n_cells):
        c = g.centres[v]
        assert g.cell_of(c) == tuple(g.graph.cells[v])
        assert g.vertex_of(c + 0.39) == v
        assert np.array_equal(g.snap(c + np.array([0.1, -0.2])), c)
    assert g.cell_of((fm.origin[0] - 5, 0.0)) is None
    far = g.snap((1e4, 1e4))
    assert g.vertex_of(far) >= 0


@pytest.mark.parametrize("kwargs, match", [
    ({"cell_size": 0.6}, "no tracking tolerance"),
    ({"cell_size": -1.0}, "cell_size"),
    ({"cell_size": 0.8, "margin": -0.1}, "margin"),
    ({"cell_size": 0.8, "offset": (0.9, 0.0)}, "offset"),
    ({"cell_size": 0.8, "align_steps": 0}, "align_steps"),
    ({"cell_size": 30.0}, "no coarse cell"),
])
def test_bad_grid_options(kwargs, match):
    with pytest.raises(CoordinationError, match=match):
        build_coarse_grid(random_map(0), **kwargs)


def test_bad_fleet_maps():
    with pytest.raises(CoordinationError, match="bool"):
        FleetMap(np.zeros((4, 4), int), 0.05, (0, 0), 0.3)
    with pytest.raises(CoordinationError, match="resolution"):
        FleetMap(np.zeros((4, 4), bool), 0.0, (0, 0), 0.3)
    with pytest.raises(CoordinationError, match="origin"):
        FleetMap(np.zeros((4, 4), bool), 0.05, (0, np.nan), 0.3)
    with pytest.raises(CoordinationError, match="FleetMap"):
        build_coarse_grid(np.zeros((4, 4), bool))
    with pytest.raises(CoordinationError, match="position"):
        build_coarse_grid(random_map(0)).cell_of((1.0, 2.0, 3.0))
