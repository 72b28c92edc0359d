"""Episode helpers: rollout, evaluate, save_frames."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from PIL import Image

import mlb_nav_env
from mlb_nav_env.episodes import evaluate, rollout, save_frames


def test_rollout_records_frames_and_saves_them(tmp_path):
    env = gym.make(mlb_nav_env.ENV_ID, layout="open", render_mode="rgb_array")
    ep = rollout(env, mlb_nav_env.PurePursuit.for_env(env), seed=2, record=True, frame_every=5)
    env.close()
    assert ep.success and ep.steps > 0 and ep.planner == "mlb_astar"
    assert len(ep.frames) == 1 + ep.steps // 5 + (ep.steps % 5 != 0)
    gif = save_frames(ep.frames, tmp_path / "ep.gif")
    with Image.open(gif) as im:
        assert im.n_frames == len(ep.frames) and im.size == (1000, 600)
    png = save_frames(ep.frames[-1:], tmp_path / "last.png")
    assert np.array_equal(np.asarray(Image.open(png).convert("RGB")), ep.frames[-1])
    with pytest.raises(ValueError, match="gif"):
        save_frames(ep.frames, tmp_path / "many.png")
    with pytest.raises(ValueError, match="no frames"):
        save_frames([], tmp_path / "none.png")


def test_evaluate_summarises():
    env = gym.make(mlb_nav_env.ENV_ID, layout="open")
    ev = evaluate(env, lambda obs: np.array([1.0, 0.0], np.float32), seeds=range(5))
    assert len(ev.episodes) == 5
    assert ev.success_rate + ev.collision_rate <= 1.0
    assert len(ev.failures()) == sum(not e.success for e in ev.episodes)
    assert ev.mean_steps > 0
