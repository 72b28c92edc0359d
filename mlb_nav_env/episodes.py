"""Running whole episodes: scripted evaluation and recording, for examples and the CLI."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["Episode", "Evaluation", "evaluate", "rollout", "save_frames"]

Policy = Callable[[Any], Any]


@dataclass(frozen=True)
class Episode:
    """What happened in one episode.

    Attributes
    ----------
    seed : int or None
        The reset seed.
    steps : int
        Steps taken.
    episode_return : float
        Sum of the rewards.
    success : bool
        Reached the goal.
    collision : bool
        Ended by a collision.
    truncated : bool
        Ended by the time limit.
    path_length : float
        Length of the reference path [m].
    planner : str
        Planner name.
    planning_time : float
        The planner's search time [s].
    layout : str
        Name of the scene.
    frames : tuple of ndarray
        RGB frames, when recorded (first frame after the reset).
    """

    seed: int | None
    steps: int
    episode_return: float
    success: bool
    collision: bool
    truncated: bool
    path_length: float
    planner: str
    planning_time: float
    layout: str
    frames: tuple[NDArray[np.uint8], ...] = ()


@dataclass(frozen=True)
class Evaluation:
    """Summary of several episodes."""

    episodes: tuple[Episode, ...]

    @property
    def success_rate(self) -> float:
        """Share of episodes that reached the goal."""
        return float(np.mean([e.success for e in self.episodes])) if self.episodes else math.nan

    @property
    def collision_rate(self) -> float:
        """Share of episodes ended by a collision."""
        return float(np.mean([e.collision for e in self.episodes])) if self.episodes else math.nan

    @property
    def mean_return(self) -> float:
        return float(np.mean([e.episode_return for e in self.episodes]))

    @property
    def mean_steps(self) -> float:
        return float(np.mean([e.steps for e in self.episodes]))

    def failures(self) -> list[Episode]:
        """The episodes that did not reach the goal."""
        return [e for e in self.episodes if not e.success]


def rollout(env: Any, policy: Policy, *, seed: int | None = None,
            options: dict[str, Any] | None = None, record: bool = False,
            frame_every: int = 1) -> Episode:
    """Run one episode of ``env`` with ``policy`` (a callable ``obs -> action``).

    Parameters
    ----------
    env : gymnasium.Env
        Made with ``render_mode="rgb_array"`` when ``record`` is True.
    policy : callable
        E.g. :class:`mlb_nav_env.PurePursuit`, or ``lambda o: model.predict(o)[0]``.
    seed : int, optional
        Seed of the reset.
    options : dict, optional
        Reset options (``start``, ``goal``, ``query``...).
    record : bool
        Keep RGB frames (every ``frame_every``-th step, and the last one).

    Examples
    --------
    >>> import gymnasium as gym, mlb_nav_env
    >>> env = gym.make("MLBWarehouse-v0", layout="open")
    >>> ep = rollout(env, mlb_nav_env.PurePursuit.for_env(env), seed=3)
    >>> ep.success, ep.planner
    (True, 'mlb_astar')
    """
    obs, info = env.reset(seed=seed, options=options)
    frames: list[NDArray[np.uint8]] = []
    if record:
        frames.append(env.render())
    total = 0.0
    steps = 0
    terminated = truncated = False
    last = info
    while not (terminated or truncated):
        obs, reward, terminated, truncated, last = env.step(policy(obs))
        total += float(reward)
        steps += 1
        if record and (steps % frame_every == 0 or terminated or truncated):
            frames.append(env.render())
    return Episode(
        seed=seed, steps=steps, episode_return=total, success=bool(last["is_success"]),
        collision=bool(last["collision"]), truncated=bool(truncated and not terminated),
        path_length=float(info["path_length"]), planner=str(info["planner"]),
        planning_time=float(info["planning_time"]), layout=str(info["layout"]),
        frames=tuple(frames),
    )


def evaluate(env: Any, policy: Policy, seeds: Iterable[int],
             progress: bool = False) -> Evaluation:
    """Run one episode per seed and summarise them.

    Examples
    --------
    >>> import gymnasium as gym, mlb_nav_env
    >>> env = gym.make("MLBWarehouse-v0", layout="open")
    >>> evaluate(env, mlb_nav_env.PurePursuit.for_env(env), range(3)).success_rate
    1.0
    """
    seeds = list(seeds)
    it: Iterable[int] = seeds
    if progress:
        from tqdm import tqdm

        it = tqdm(seeds, desc="episodes", unit="ep")
    return Evaluation(tuple(rollout(env, policy, seed=s) for s in it))


def save_frames(frames: Sequence[NDArray[np.uint8]], path: str | Path,
                fps: float = 10.0) -> Path:
    """Write one frame as a PNG, or several as an animated GIF (by ``path``'s suffix)."""
    from PIL import Image

    path = Path(path)
    if not frames:
        raise ValueError("no frames to save")
    path.parent.mkdir(parents=True, exist_ok=True)
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    if path.suffix.lower() == ".gif":
        images[0].save(path, save_all=True, append_images=images[1:],
                       duration=max(1, round(1000.0 / fps)), loop=0, optimize=True)
    elif len(images) == 1:
        images[0].save(path)
    else:
        raise ValueError(f"several frames need a .gif path, got {path.name!r}")
    return path
