"""Connectivity: the free cells outside the inflated band form one region holding every
named place and every query point, for the fixed layouts and 1000 random seeds."""

from __future__ import annotations

import pytest
from scipy import ndimage

import planners
from warehouses import Layout, generate


def _problems(lay: Layout, res: float, inscribed: float = 0.0, radius: int = 5) -> list[str]:
    cm = lay.to_costmap(res, radius, inscribed)
    labels, n = ndimage.label(cm.costs == planners.FREE)  # 4-connected: the strict reading
    out = [] if n == 1 else [f"{n} free regions"]
    points = [(p.name, p.xy) for p in lay.places]
    points += [(f"{q}.{end}", xy) for q, pair in lay.queries.items()
               for end, xy in zip(("start", "goal"), pair, strict=True)]
    for name, xy in points:
        r, c = cm.world_to_cell(xy)
        if labels[r, c] != 1:
            out.append(f"{name} at {xy} is not in the free region (cost {cm.costs[r, c]})")
    return out


@pytest.mark.parametrize("name", ["thesis", "open", "corridors"])
@pytest.mark.parametrize("inscribed", [0.0, 0.3])
@pytest.mark.parametrize("res", [0.05, 0.1])
def test_fixed_layouts_are_connected(name: str, inscribed: float, res: float) -> None:
    assert _problems(generate(name), res, inscribed) == []


def test_thesis_is_connected_at_finer_grids_and_wider_bands() -> None:
    lay = generate("thesis")
    assert _problems(lay, 0.02) == []
    assert _problems(lay, 0.05, radius=10) == []


@pytest.mark.slow
@pytest.mark.parametrize("chunk", range(10))
def test_random_layouts_are_connected_over_1000_seeds(chunk: int) -> None:
    """1000 seeds at 0.1 m (radius 5 cells = a 0.5 m band), in chunks for pytest-xdist."""
    for seed in range(100 * chunk, 100 * chunk + 100):
        bad = _problems(generate("random", seed=seed), 0.1)
        assert not bad, (seed, bad)


@pytest.mark.parametrize("seed", range(0, 1000, 40))
def test_random_layouts_are_connected_at_0_05_with_the_robot_radius(seed: int) -> None:
    lay = generate("random", seed=seed)
    assert _problems(lay, 0.05) == []
    assert _problems(lay, 0.05, inscribed=0.3) == []


@pytest.mark.parametrize("name", ["thesis", "corridors"])
def test_the_planners_solve_the_three_queries(name: str) -> None:
    lay = generate(name)
    cm = lay.to_costmap(0.05, 5, 0.3)
    lengths = {}
    for q, (start, goal) in lay.queries.items():
        res = planners.plan(cm, cm.world_to_cell(start), cm.world_to_cell(goal))
        lengths[q] = res.length
    assert lengths["long"] > lengths["medium"] > lengths["short"]
