"""The planner registry: built-in specs, a user's planner by name in every planners call,
and clear errors for bad specs and unknown names."""

from __future__ import annotations

import numpy as np
import pytest

import planners
from planners import Heuristic, PlannerSpec, Search


def _grid() -> planners.Costmap:
    occ = np.zeros((30, 40), bool)
    occ[5:25, 20] = True
    return planners.Costmap.from_occupancy(occ, resolution=0.1)


def test_builtin_specs():
    specs = {s.name: s for s in planners.planner_specs()}
    assert list(planners.PLANNERS) == ["mlb_astar", "astar", "bidirectional_astar", "dijkstra"]
    assert "dstar_lite" in specs and "dstar_lite" not in planners.PLANNERS
    assert specs["dstar_lite"].incremental is planners.DStarLite
    assert [n for n, s in specs.items() if s.needs_landmarks] == ["mlb_astar"]
    assert specs["mlb_astar"].search is Search.BIDIRECTIONAL
    assert specs["mlb_astar"].heuristic is Heuristic.LANDMARKS
    assert specs["dijkstra"].heuristic is Heuristic.NONE and not specs["dijkstra"].weighted
    assert planners.PLANNERS["astar"] is planners.astar
    from planners.pictures import PLANNER_COLOURS

    assert PLANNER_COLOURS["mlb_astar"] == (220, 30, 30)
    assert PLANNER_COLOURS["mlb_astar[thesis]"] == (245, 140, 0)


def test_user_planner_everywhere_in_planners(toy_planner):
    spec, calls = toy_planner
    cm = _grid()
    want = planners.dijkstra(cm, (15, 2), (15, 37)).cost
    assert "toy" in planners.PLANNERS and planners.planner_spec("toy") is spec
    r = planners.plan(cm, (15, 2), (15, 37), "toy")
    assert r.planner == "toy" and r.cost == want
    out = planners.plan_many(cm, [(15, 2), (10, 20)], [(15, 37), (15, 37)], "toy", threads=1)
    assert out[0].cost == want and isinstance(out[1], planners.InvalidCellError)
    # A Replanner runs it on the map as it is now (after edits).
    rp = planners.Replanner(cm)
    wall = [(r, 30) for r in range(0, 30)]
    rp.update_cells(wall[:-3], 254)
    got = rp.plan((15, 2), (15, 37), "toy")
    assert got.planner == "toy"
    assert got.cost == pytest.approx(rp.plan((15, 2), (15, 37), "dijkstra").cost, rel=1e-12)
    assert got.cost > want
    assert len(calls) >= 4
    from planners.pictures import PLANNER_COLOURS

    assert PLANNER_COLOURS["toy"] == (1, 2, 3)


def test_unregistered_after_the_test():
    assert "toy" not in planners.PLANNERS
    with pytest.raises(ValueError, match="unknown planner 'toy'; choose one of"):
        planners.plan(_grid(), (15, 2), (15, 37), "toy")


def test_bad_specs_and_names():
    with pytest.raises(ValueError, match="identifier"):
        PlannerSpec("no name", planners.astar)
    with pytest.raises(TypeError, match="callable"):
        PlannerSpec("x", 3)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="colour"):
        PlannerSpec("x", planners.astar, colour=(0, 0, 300))
    with pytest.raises(ValueError, match="registered already"):
        planners.register_planner(PlannerSpec("astar", planners.astar))
    with pytest.raises(TypeError, match="PlannerSpec"):
        planners.register_planner("astar")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="not registered"):
        planners.unregister_planner("nope")
    with pytest.raises(ValueError, match="unknown planner 'dstar_lite'"):
        planners.plan(_grid(), (15, 2), (15, 37), "dstar_lite")  # incremental: not one-shot


def test_str_enums_keep_the_strings():
    cm = _grid()
    assert planners.Replanner(cm, tables="rise_proof").tables is planners.Tables.RISE_PROOF
    assert planners.Tables.EXACT == "exact"
    with pytest.raises(ValueError, match="unknown tables 'nope'"):
        planners.Replanner(cm, tables="nope")
