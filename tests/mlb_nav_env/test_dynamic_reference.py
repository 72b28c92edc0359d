"""Speed work never changes a dynamic episode: seeded episodes of ``MLBWarehouseDynamic-v0``
in every knowledge mode (0, 10 and 20 agents, MLB A* and D* Lite), driven by the scripted
controller's recorded actions, give step for step the observations, rewards, flags,
infos and robot states of the reference recorded with the code before the compiled
navigation step (``data/dynamic_reference.npz``, written by ``dynamic_runs.py``)."""

from __future__ import annotations

import numpy as np
import pytest
from dynamic_runs import CASES, REFERENCE, make_env, replay

REF = np.load(REFERENCE)


@pytest.mark.parametrize(("name", "kwargs", "seed"),
                         [(n, k, s) for n, k, seeds in CASES for s in seeds],
                         ids=[f"{n}-{s}" for n, _, seeds in CASES for s in seeds])
def test_episode_matches_reference(name: str, kwargs: dict, seed: int) -> None:
    actions = REF[f"{name}/{seed}/actions"]
    want = REF[f"{name}/{seed}/digests"].tolist()
    got = replay(kwargs, seed, actions)
    assert len(got) == len(want), f"the episode lasted {len(got) - 1} steps, not {len(want) - 1}"
    first = next((i for i, (a, b) in enumerate(zip(got, want, strict=True)) if a != b), None)
    assert first is None, f"the episode departs from the reference at step {first}"


def test_reference_covers_replans_and_recoveries() -> None:
    """The reference is no trivial run: its episodes replan, and one runs recoveries."""
    env = make_env({"map_knowledge": "partial"})
    env.reset(seed=777017)
    info: dict = {}
    for a in REF["partial_10/777017/actions"]:
        _, _, terminated, truncated, info = env.step(a)
        if terminated or truncated:
            break
    env.close()
    assert info["replans"] > 5
    assert sum(info[f"recovery_{k}"] for k in ("clear", "rotate", "backup", "wait")) > 0
