"""Shared fixtures: where the repository and the third-party test data are."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

#: The repository root (this file is tests/conftest.py).
ROOT = Path(__file__).resolve().parents[1]

# pytest (default "prepend" import mode) puts tests/ on sys.path because of this file, and
# tests/planners, tests/warehouses, tests/mlb_nav_env and tests/benchmarks (folders without
# __init__.py, named like the packages they test, as the tests mirror the packages) would
# then shadow the real packages as empty namespace packages whenever the repository root
# is not on sys.path (e.g. `.venv/bin/pytest`, where the editable install uses an import
# hook, and `benchmarks` is not installed at all). Putting the root first also makes every
# git worktree test its own tree's code while the one shared venv's editable install points
# at another checkout. So it stays.
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
#: ../shared/data beside the repository; CI always has it there.
SHARED_DATA = ROOT.parent / "shared" / "data"


def require_shared_data() -> Path:
    """The shared data directory; fails (never skips) when it is missing."""
    if not (SHARED_DATA / "movingai").is_dir():
        pytest.fail(
            f"third-party test data not found at {SHARED_DATA} (expected ../shared/data beside "
            f"the repository {ROOT}, with a movingai/ folder); CI always provides it",
            pytrace=False,
        )
    return SHARED_DATA


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """Path to ../shared/data (resolved relative to the repository root)."""
    return require_shared_data()


@pytest.fixture(scope="session")
def movingai_dir(shared_data: Path) -> Path:
    """Path to ../shared/data/movingai."""
    return shared_data / "movingai"


@pytest.fixture
def toy_planner():
    """A user's planner registered as ``"toy"`` for one test: Dijkstra's search under its
    own name (its results say ``planner="toy"``), with no compiled search of its own, so
    every layer must reach it through the registry. Unregistered afterwards."""
    import dataclasses

    import planners

    calls: list[tuple] = []

    def toy(costmap, start, goal, **options):
        calls.append((tuple(np.asarray(start).tolist()), tuple(np.asarray(goal).tolist())))
        return dataclasses.replace(planners.dijkstra(costmap, start, goal, **options),
                                   planner="toy")

    spec = planners.register_planner(
        planners.PlannerSpec("toy", toy, colour=(1, 2, 3), label="Toy"))
    yield spec, calls
    planners.unregister_planner("toy")
