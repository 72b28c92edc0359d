"""Starts and goals where the robot's disc fits: by a map's edge, beside unknown space.

Issue 13: on a map whose free space runs to the image's edge (Nav2's warehouse.yaml) or
meets unknown space, a cost-0 cell could put the robot's disc off the grid or on an
unknown cell, and ``reset`` raised "the start ... overlaps an obstacle".
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import mlb_nav_env  # noqa: F401  (registers the env)
import planners
import warehouses
from warehouses.sampling import disc_fits


def _disc_hits_reference(blocked: np.ndarray, r: int, c: int, radius_cells: float) -> bool:
    """Brute force: does the disc at cell (r, c)'s centre overlap a blocked cell's square,
    or a square outside the grid? Cells of side 1, centre (i + 1/2, j + 1/2). Touching
    counts (the world's float test could round a tie either way)."""
    h, w = blocked.shape
    k = math.ceil(radius_cells) + 1
    cy, cx = r + 0.5, c + 0.5
    for i in range(r - k, r + k + 1):
        for j in range(c - k, c + k + 1):
            outside = not (0 <= i < h and 0 <= j < w)
            if not outside and not blocked[i, j]:
                continue
            dy = max(i - cy, 0.0, cy - (i + 1))
            dx = max(j - cx, 0.0, cx - (j + 1))
            if dx * dx + dy * dy <= radius_cells * radius_cells:
                return True
    return False


@pytest.mark.parametrize("seed", range(6))
def test_disc_fits_matches_brute_force(seed: int) -> None:
    rng = np.random.default_rng(seed)
    blocked = rng.random((17, 23)) < 0.08
    for radius in (0.0, 0.4, 0.5, 1.0, 1.5, 2.3, 3.0):
        got = disc_fits(blocked, radius)
        want = np.array([[not _disc_hits_reference(blocked, r, c, radius) if radius else
                          not blocked[r, c] for c in range(23)] for r in range(17)])
        assert np.array_equal(got, want), radius


def _edge_map() -> warehouses.RosMap:
    """Free space up to the image's edges, a block, an unknown corner (as Nav2's
    warehouse map: the image is cropped to the floor, no wall at the border)."""
    occ = np.zeros((200, 300), bool)
    occ[80:120, 100:110] = True
    unk = np.zeros_like(occ)
    unk[150:, 200:] = True
    return warehouses.RosMap(occ, unk, 0.05, (-5.0, -25.0, 0.0))


def _disc_clear(cm: planners.Costmap, xy: np.ndarray, radius: float) -> bool:
    r, c = cm.world_to_cell(xy)
    return not _disc_hits_reference(cm.costs >= planners.LETHAL, int(r), int(c),
                                    radius / cm.resolution)


def test_samples_keep_the_disc_inside_the_map_and_off_unknown() -> None:
    cm = _edge_map().to_costmap(inflation_cells=5, inscribed_radius=0.2)
    radius = 0.3
    # Without the clearance the edge cells are drawn: the reproduction.
    rng = np.random.default_rng(0)
    unclear = sum(not _disc_clear(cm, p, radius)
                  for _ in range(300) for p in warehouses.sample_start_goal(cm, rng, 3.0))
    assert unclear > 0
    for seed in range(300):
        s, g = warehouses.sample_start_goal(cm, np.random.default_rng(seed), 3.0,
                                            clearance=radius)
        assert _disc_clear(cm, s, radius) and _disc_clear(cm, g, radius), seed
        assert np.hypot(*(g - s)) >= 3.0


def test_env_resets_on_an_edge_map_over_many_seeds(tmp_path) -> None:
    warehouses.save_map(_edge_map(), tmp_path / "edge.yaml")
    env = gym.make("MLBWarehouse-v0", layout=str(tmp_path / "edge.yaml"), min_goal_distance=3.0)
    world = env.unwrapped.world
    for seed in range(250):  # seeds 24 and 27 raised before the fix
        _, info = env.reset(seed=seed)
        for p in (info["start"], info["goal"]):
            assert not world.collides_at(*p), (seed, p)
    env.close()


def test_clearance_is_validated() -> None:
    cm = _edge_map().to_costmap()
    rng = np.random.default_rng(0)
    for bad in (-0.1, math.nan, "0.3", True):
        with pytest.raises(ValueError, match="clearance"):
            warehouses.sample_start_goal(cm, rng, 1.0, clearance=bad)
    with pytest.raises(ValueError, match="disc fits"):
        warehouses.sample_start_goal(cm, rng, 1.0, clearance=100.0)
