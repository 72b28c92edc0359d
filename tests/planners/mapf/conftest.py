"""Every MAPF test runs on compiled kernels: ``solve``'s time limit counts from the call,
and a cold numba compile (a fresh clone, tens of seconds under load) would eat it."""

from __future__ import annotations

import pytest

from planners import mapf


@pytest.fixture(scope="session", autouse=True)
def _compiled() -> None:
    mapf.warm_up()
