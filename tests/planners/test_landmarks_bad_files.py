"""Landmark tables under hostile input (issue 13): a memory budget checked before
building, no partial file after a failed save, and no edited table accepted on load
(a scaled table silently broke MLB A*'s exactness)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest

import planners
from planners import Costmap, LandmarkError, Landmarks
from planners.landmarks import TableBudgetError


def _two_rooms() -> Costmap:
    """Two rooms joined by a door, an isolated cell pocket (unreachable cells: inf)."""
    occ = np.zeros((40, 60), bool)
    occ[:, 30] = True
    occ[18:22, 30] = False
    occ[5:8, 5:8] = True
    occ[6, 6] = False  # a free cell walled in
    occ[10, 10:50] = True
    return Costmap.from_occupancy(occ)


def test_budget_is_checked_before_building() -> None:
    """The issue's 5000 x 5000 map needs 3.2 GB of tables; here a 1500 x 1500 one against
    a smaller budget, the same check. The estimate: 8 B per cell for each landmark's table
    column, and for 2 + 6 per thread working arrays (2 threads here: 14)."""
    cm = Costmap.from_occupancy(np.zeros((1500, 1500), bool))
    t0 = time.perf_counter()
    with pytest.raises(TableBudgetError) as e:
        Landmarks.build(cm, count=16, budget_bytes=384 * 2**20, threads=2)
    assert time.perf_counter() - t0 < 1.0  # refused, not built
    msg = str(e.value)
    # 8 x 2.25e6 x (16 + 14) bytes = 0.503 GiB: 0.27 GiB of tables, 0.23 GiB working
    assert "16 landmarks on a 1500 x 1500 grid need about 0.50 GiB" in msg
    assert "0.27 GiB of tables and 0.23 GiB of working arrays on 2 thread(s)" in msg
    assert "budget of 0.38 GiB" in msg and "fewer landmarks" in msg and "'astar'" in msg
    assert "8 fit" in msg  # 384 MiB / 18 MB = 22 units, less 14 working
    small = Costmap.from_occupancy(np.zeros((50, 80), bool))
    need = 8 * 50 * 80 * (5 + 14)
    assert Landmarks.build(small, count=5, budget_bytes=need, threads=2).count == 5
    with pytest.raises(TableBudgetError, match="4 fit"):
        Landmarks.build(small, count=5, budget_bytes=need - 1, threads=2)


def test_the_default_planner_names_the_budget(monkeypatch: pytest.MonkeyPatch) -> None:
    cm = Costmap.from_occupancy(np.zeros((600, 600), bool))
    monkeypatch.setattr(Landmarks, "budget_bytes", 2**20)  # settable on the class
    with pytest.raises(TableBudgetError, match=r"raise planners\.Landmarks\.budget_bytes"):
        planners.plan(cm, (10, 10), (590, 590))
    assert planners.plan(cm, (10, 10), (590, 590), "astar").cost > 0  # the way out
    with pytest.raises(LandmarkError, match="budget_bytes"):
        Landmarks.build(cm, budget_bytes=0)


def test_a_failed_save_leaves_no_partial_file(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    lm = Landmarks.build(_two_rooms(), count=4)
    real = np.savez

    def disk_full(file, **arrays):
        real(file, **arrays)  # written (partly, as on a full disk), then the error
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez", disk_full)
    with pytest.raises(OSError, match="No space left"):
        lm.save(tmp_path / "lm.npz")
    assert os.listdir(tmp_path) == []


def _resave(src: Path, dst: Path, **changes: object) -> Path:
    with np.load(src) as z:
        arrays = {k: z[k] for k in z.files}
    arrays.update(changes)
    np.savez(dst, **arrays)
    return dst


@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> tuple[Costmap, Landmarks, Path]:
    cm = _two_rooms()
    lm = Landmarks.build(cm, count=6)
    p = lm.save(tmp_path_factory.mktemp("lm") / "lm.npz")
    return cm, lm, p


def test_a_saved_table_loads_back(saved: tuple[Costmap, Landmarks, Path]) -> None:
    cm, lm, p = saved
    back = Landmarks.load(p, cm)
    assert np.array_equal(back.table, lm.table) and np.array_equal(back.cells, lm.cells)
    assert np.isinf(back.table).any()  # the walled-in cell and the walls


@pytest.mark.parametrize("edit, match", [
    (lambda t: t * 1000, "checksum"),
    (lambda t: np.full_like(t, np.nan), "checksum"),
    (lambda t: -t, "checksum"),
])
def test_edited_tables_are_refused(saved: tuple[Costmap, Landmarks, Path], tmp_path: Path,
                                   edit, match: str) -> None:
    cm, lm, p = saved
    bad = _resave(p, tmp_path / "bad.npz", table=edit(np.array(lm.table)))
    with pytest.raises(LandmarkError, match=match):
        Landmarks.load(bad, cm)


@pytest.mark.parametrize("edit, match", [
    (lambda t: t * 1000, "a search finds"),  # consistent (0 at own cells, inf kept)
    (lambda t: np.where(np.isfinite(t), t + 1.0, t), "own cell"),
    (lambda t: np.full_like(t, np.nan), "NaN or negative"),
    (lambda t: -t, "NaN or negative"),
    (lambda t: np.where(np.isinf(t), 5.0, t), "infinite on other cells"),
])
def test_edited_tables_without_a_checksum_are_refused_by_their_values(
    saved: tuple[Costmap, Landmarks, Path], tmp_path: Path, edit, match: str,
) -> None:
    """A version-1 file (no checksum), or one whose checksum was recomputed."""
    cm, lm, p = saved
    with np.load(p) as z:
        arrays = {k: z[k] for k in z.files if k != "checksum"}
    arrays.update(version=1, table=edit(np.array(lm.table)))
    np.savez(tmp_path / "v1.npz", **arrays)
    with pytest.raises(LandmarkError, match=match):
        Landmarks.load(tmp_path / "v1.npz", cm)


def test_an_unedited_version_1_file_still_loads(saved: tuple[Costmap, Landmarks, Path],
                                                tmp_path: Path) -> None:
    cm, lm, p = saved
    with np.load(p) as z:
        arrays = {k: z[k] for k in z.files if k != "checksum"}
    np.savez(tmp_path / "v1.npz", **(arrays | {"version": 1}))
    assert np.array_equal(Landmarks.load(tmp_path / "v1.npz", cm).table, lm.table)
    # ... and MLB A* stays exact with it
    r = planners.mlb_astar(cm, (2, 2), (38, 58), landmarks=Landmarks.load(tmp_path / "v1.npz", cm))
    assert r.cost == pytest.approx(planners.plan(cm, (2, 2), (38, 58), "dijkstra").cost)
