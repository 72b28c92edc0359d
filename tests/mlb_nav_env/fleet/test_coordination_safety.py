"""The property test of the ``"mapf"`` coordination: randomly delayed robots (30 % of
their moves dropped, random speeds, stalls of 1-5 s, lateral error below the tolerance)
never overlap, never touch a shelf, never deadlock, and keep completing tasks."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from kinematic_sim import KinematicSim

import warehouses
from mlb_nav_env.fleet.coordination import FleetMap, make_coordinator
from warehouses.raster import rasterize

EPISODES = 100


@cache
def small_map(seed: int) -> FleetMap:
    lay = warehouses.generate("random", seed=seed, width=20.0, height=15.0)
    return FleetMap(rasterize(lay, 0.05), 0.05, (0.0, 0.0), 0.3)


def run_episode(seed: int, seconds: float = 90.0):
    fm = small_map(seed % 10)
    n = 4 + seed % 13  # 4 .. 16 robots on 200-320 coarse cells
    c = make_coordinator("mapf")
    sim = KinematicSim(c, fm, n, seed, drop=0.3)
    return sim, sim.run(seconds)


@pytest.mark.parametrize("block", range(10))
def test_delayed_robots_never_collide_nor_deadlock(block):
    for seed in range(block * EPISODES // 10, (block + 1) * EPISODES // 10):
        sim, rep = run_episode(seed)
        where = f"seed {seed}, {sim.n} robots"
        assert rep.overlaps == 0, f"{where}: discs overlapped first at {rep.first_overlap}"
        assert rep.min_gap >= 2 * sim.fm.robot_radius, where
        assert rep.obstacle_hits == 0, f"{where}: a disc touched a shelf"
        assert rep.off_track_ticks == 0, f"{where}: a robot left its released polyline"
        assert rep.deadlocks == 0, f"{where}: a robot waited {rep.longest_stall_s:.1f} s"
        # lifelong: tasks keep completing (a task is 10-35 cells of about 1.4 s each
        # at these speeds, a robot completes 1-3 in 90 s)
        assert rep.completions.sum() >= sim.n // 2, f"{where}: {rep.completions}"


def test_long_episode_keeps_completing_tasks():
    """Over 4 minutes every minute sees tasks completed (no slow drift into a jam), and
    every robot completes some (PIBT's priorities let no robot starve)."""
    fm = small_map(3)
    c = make_coordinator("mapf")
    sim = KinematicSim(c, fm, 16, 123, drop=0.3)
    counts = []
    per_robot = np.zeros(16, int)
    for _ in range(4):
        rep = sim.run(60.0)
        assert rep.overlaps == 0 and rep.obstacle_hits == 0 and rep.deadlocks == 0
        counts.append(int(rep.completions.sum()))
        per_robot += rep.completions
    assert min(counts) >= 8, counts
    assert (per_robot >= 1).all(), per_robot


class NoDependencyGraph:
    """The ``"mapf"`` plan driven without the dependency graph: every robot may drive
    its whole planned path at once. The harness must catch what that does."""

    def __init__(self) -> None:
        self.inner = make_coordinator("mapf")

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def update(self, positions, t):
        d = self.inner.update(positions, t)
        paths = [self.inner.planned_path(i) for i in range(len(positions))]
        return type(d)(paths, np.zeros(len(positions), bool), d.waiting_for, d.planning_ms)


def test_the_harness_catches_robots_that_ignore_the_dependency_graph():
    caught = 0
    for seed in range(5):
        fm = small_map(seed)
        sim = KinematicSim(NoDependencyGraph(), fm, 16, seed, drop=0.3)
        rep = sim.run(30.0)
        caught += rep.overlaps > 0
    assert caught >= 4
