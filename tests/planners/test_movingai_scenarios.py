"""Moving AI benchmark scenarios: every planner reproduces the published optimal lengths.

Column 9 of a ``.scen`` line is the optimal octile length (straight 1, diagonal sqrt(2), no
corner cutting), computed by the benchmark's authors: an answer nobody here wrote. Every
line of the four warehouse maps (both ``-random-1`` and ``-even-1``) and a seeded sample of
each other map run with every planner under ``CostModel.uniform()`` on
``Costmap.from_occupancy(read_movingai_map(...), inflation=ThesisInflation(radius=0))``.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

import planners
from planners import Costmap, CostModel, ThesisInflation
from warehouses import Scenario, read_movingai_map, read_scenarios

TOL = 1e-4  # the files give 8 decimals (5 for arena.map.scen)
SAMPLE = 250  # lines per non-warehouse scen file (all lines when the file has fewer)
SAMPLE_SEED = 20240917
UNIFORM = CostModel.uniform()

WAREHOUSES = [
    "warehouse-10-20-10-2-1",
    "warehouse-10-20-10-2-2",
    "warehouse-20-40-10-2-1",
    "warehouse-20-40-10-2-2",
]
#: (map file stem, scen file name, every line?)
SCEN_FILES = [
    *[(m, f"{m}-{kind}-1.scen", True) for m in WAREHOUSES for kind in ("random", "even")],
    ("arena", "arena.map.scen", False),
    ("room-32-32-4", "room-32-32-4-random-1.scen", False),
    ("maze-32-32-2", "maze-32-32-2-random-1.scen", False),
    ("random-32-32-20", "random-32-32-20-random-1.scen", False),
    ("den520d", "den520d-random-1.scen", False),
    ("brc202d", "brc202d-random-1.scen", False),
    ("Berlin_1_256", "Berlin_1_256-random-1.scen", False),
]
#: Lines per scen file in ../shared/data/README.md.
EXPECTED_LINES = {
    "warehouse-10-20-10-2-1-random-1.scen": 1000, "warehouse-10-20-10-2-1-even-1.scen": 450,
    "warehouse-10-20-10-2-2-random-1.scen": 1000, "warehouse-10-20-10-2-2-even-1.scen": 490,
    "warehouse-20-40-10-2-1-random-1.scen": 1000, "warehouse-20-40-10-2-1-even-1.scen": 920,
    "warehouse-20-40-10-2-2-random-1.scen": 1000, "warehouse-20-40-10-2-2-even-1.scen": 1000,
    "arena.map.scen": 160, "room-32-32-4-random-1.scen": 341, "maze-32-32-2-random-1.scen": 333,
    "random-32-32-20-random-1.scen": 409, "den520d-random-1.scen": 1000,
    "brc202d-random-1.scen": 1000, "Berlin_1_256-random-1.scen": 1000,
}


@functools.cache
def _map(directory: Path, stem: str) -> tuple[np.ndarray, Costmap]:
    occ = read_movingai_map(directory / f"{stem}.map")
    return occ, Costmap.from_occupancy(occ, inflation=ThesisInflation(radius=0))


@pytest.fixture(scope="session")
def movingai_map(movingai_dir: Path):
    """``get(stem) -> (occupancy, Costmap)``, built once per map and process, so the default
    landmark tables that ``mlb_astar`` caches on the costmap are reused by every query."""
    return functools.partial(_map, movingai_dir)


def _lines(movingai_dir: Path, scen: str, every: bool) -> list[tuple[int, Scenario]]:
    """(line number, scenario): all of them, or a seeded sample of SAMPLE."""
    scens = read_scenarios(movingai_dir / scen)
    numbered = list(enumerate(scens, start=2))  # line 1 is 'version 1'
    if every or len(numbered) <= SAMPLE:
        return numbered
    pick = np.random.default_rng(SAMPLE_SEED).choice(len(numbered), size=SAMPLE, replace=False)
    return [numbered[i] for i in sorted(pick.tolist())]


def path_problems(free: np.ndarray, path: np.ndarray, start, goal) -> str | None:
    """Vectorised check (numpy only) of an 8-connected, no-corner-cutting path on ``free``."""
    if path.ndim != 2 or path.shape[1] != 2 or len(path) == 0:
        return f"path has shape {path.shape}"
    if tuple(path[0]) != tuple(start) or tuple(path[-1]) != tuple(goal):
        return f"path runs {tuple(path[0])} -> {tuple(path[-1])}"
    h, w = free.shape
    r, c = path[:, 0], path[:, 1]
    if (r < 0).any() or (r >= h).any() or (c < 0).any() or (c >= w).any():
        return "path leaves the grid"
    if not free[r, c].all():
        return f"path crosses blocked cell {tuple(path[np.argmin(free[r, c])])}"
    d = np.diff(path, axis=0)
    if (np.abs(d).max(axis=1, initial=1) != 1).any():
        return "path has a step that is not one 8-connected move"
    diag = (d[:, 0] != 0) & (d[:, 1] != 0)
    a = path[:-1][diag]
    dd = d[diag]
    if not (free[a[:, 0] + dd[:, 0], a[:, 1]] & free[a[:, 0], a[:, 1] + dd[:, 1]]).all():
        return "path cuts a corner"
    return None


@pytest.mark.parametrize("scen", [s for _, s, _ in SCEN_FILES])
def test_scen_files_match_their_maps(movingai_dir: Path, movingai_map, scen: str):
    stem = next(m for m, s, _ in SCEN_FILES if s == scen)
    occ, _ = movingai_map(stem)
    scens = read_scenarios(movingai_dir / scen)
    assert len(scens) == EXPECTED_LINES[scen]
    h, w = occ.shape
    for s in scens:
        assert (s.width, s.height) == (w, h), f"{scen}: {s}"
        assert Path(s.map_name).name == f"{stem}.map"
        for cell in (s.start, s.goal):
            assert not occ[cell], f"{scen}: {cell} is blocked in {stem}.map"


@pytest.mark.parametrize("planner", list(planners.PLANNERS))
@pytest.mark.parametrize(
    "stem,scen,every", SCEN_FILES, ids=[s.removesuffix(".scen") for _, s, _ in SCEN_FILES]
)
def test_movingai_optimal_lengths(movingai_dir: Path, movingai_map, stem, scen, every, planner):
    occ, cm = movingai_map(stem)
    free = ~occ
    fn = planners.PLANNERS[planner]
    lines = _lines(movingai_dir, scen, every)
    assert len(lines) >= min(200, EXPECTED_LINES[scen])
    failures = []
    for n, s in lines:
        try:
            r = fn(cm, s.start, s.goal, cost_model=UNIFORM)
        except planners.PlanningError as e:
            failures.append(f"{scen}:{n} {s.start}->{s.goal}: {type(e).__name__}: {e}")
            continue
        problem = path_problems(free, r.path, s.start, s.goal)
        if problem:
            failures.append(f"{scen}:{n} {s.start}->{s.goal}: {problem}")
        elif abs(r.cost - s.optimal_length) > TOL:
            failures.append(f"{scen}:{n} {s.start}->{s.goal}: cost {r.cost:.8f}, "
                            f"optimal {s.optimal_length:.8f}")
        elif abs(r.length / cm.resolution - s.optimal_length) > TOL:
            failures.append(f"{scen}:{n}: length {r.length} m != {s.optimal_length} cells")
    assert not failures, (
        f"{planner} on {stem}: {len(failures)} of {len(lines)} lines wrong:\n  "
        + "\n  ".join(failures[:15])
    )
