"""A learned policy for ``MLBWarehouseDynamic-v0``: behaviour cloning of the scripted
controller, then DAgger, into a Stable-Baselines3 PPO ``MlpPolicy``, driven through the
scripted controller's safety check (a shield).

The policy reads the env's own flat observation (the navigation stack's look-ahead
points, the lidar, the speed, the goal and the cross-track error) and gives the action;
the navigation stack replans under it as it does under the scripted controller. The env
applies no safety layer to actions (it only lets a running recovery behaviour drive
instead of the action), so :class:`ShieldedPolicy` passes each of the network's actions
through the check that :class:`~mlb_nav_env.PurePursuit` (``safe=True``) runs on its own:
the motion the command starts, braking while still turning, must keep the robot 5 cm
clear of every lidar hit, grown by what comes closer; else a safer command replaces it.

The expert is ``PurePursuit.for_env(env)``. :func:`collect` runs one episode and records,
at every step, the observation and the expert's action there; the driven action is the
expert's (with optional noise on it) or, with a policy, the shielded policy's, taking the
expert's instead with probability ``beta`` (DAgger, Ross et al. 2011). :func:`dagger`
alternates collecting and fitting (:func:`mlb_nav_env.fleet.imitation.fit`, mean squared
error on the action mean) and scores the policy alone after each fit.

>>> import gymnasium as gym
>>> from mlb_nav_env.dynamic_imitation import collect
>>> env = gym.make("MLBWarehouseDynamic-v0", layout="open", dynamic_obstacles=2,
...                max_episode_steps=30)
>>> roll = collect(env, seed=0)
>>> roll.obs.shape, roll.actions.shape
((30, 53), (30, 2))
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .controllers import PurePursuit

__all__ = [
    "SHIPPED",
    "DaggerConfig",
    "DaggerRound",
    "EpisodeFigures",
    "Rollout",
    "Shield",
    "ShieldedPolicy",
    "collect",
    "dagger",
    "new_model",
    "score",
]

#: The shipped dynamic-env policy: ``policies/dagger_dynamic_partial.zip`` of the repository.
SHIPPED = Path(__file__).resolve().parents[1] / "policies" / "dagger_dynamic_partial.zip"


class Shield:
    """The scripted controller's safety check as a filter on any action:
    ``shield(obs, action) -> action`` (float32 (2,)).

    It is :class:`~mlb_nav_env.PurePursuit`'s own check (``safe=True``): the motion the
    command starts, one period at the command and then braking at full deceleration while
    still turning, must keep the robot's disc ``safety_margin`` clear of every lidar hit
    (each grown by half the gap between rays and, for up to a second, by how fast it came
    closer since the last scan); else slower, straighter or opposite turns, then stopping.
    It remembers the last scan; it starts afresh when the robot is at rest (a reset).

    Parameters
    ----------
    config : EnvConfig
        The env's configuration (``env.unwrapped.config``).
    safety_margin : float
        [m] clearance kept (the scripted controller's 0.05 m by default).
    """

    def __init__(self, config: Any, *, safety_margin: float = 0.05) -> None:
        self.config = config
        self._guard = PurePursuit(config, stop_distance=0.4, safe=True,
                                  safety_margin=float(safety_margin))
        lay = _layout(config)
        self._lidar = lay.lidar
        self._vel = lay.velocity.start

    def __call__(self, obs: NDArray[np.float32], action: NDArray[Any]) -> NDArray[np.float32]:
        cfg = self.config
        o = np.asarray(obs, dtype=np.float64)
        lidar = o[self._lidar]
        speed, turn = float(o[self._vel]), float(o[self._vel + 1])
        g = self._guard
        if speed == 0.0 and turn == 0.0:  # at rest (a reset): forget the last scan
            g._memory.clear()
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        v = 0.5 * (a[0] + 1.0) * cfg.max_speed
        w = a[1] * cfg.max_turn_rate
        v_now = speed * cfg.max_speed
        v, w = g._safe_command(v, w, v_now, turn * cfg.max_turn_rate, lidar,
                               g._approach(lidar, v_now, turn * cfg.max_turn_rate))
        out = np.array([2.0 * v / cfg.max_speed - 1.0, w / cfg.max_turn_rate], np.float32)
        return np.clip(out, -1.0, 1.0)


class ShieldedPolicy:
    """An SB3 model as a controller of the dynamic env (``obs -> action``, float32 (2,)):
    the action distribution's mean, clipped to [-1, 1], then (with ``shield``) the
    scripted controller's safety check on it.

    The check keeps a memory of the last scan (to see what comes closer); it starts
    afresh when the robot is at rest, as at every reset, so that one object can drive
    episode after episode. One object per env.

    Parameters
    ----------
    model : stable_baselines3.PPO
        A model whose observation is the env's flat observation.
    config : EnvConfig
        The env's configuration (``env.unwrapped.config``).
    shield : bool
        Pass the actions through the safety check (default True).
    safety_margin : float
        [m] clearance the check keeps (:class:`Shield`; the scripted controller's 0.05 m
        by default).

    Examples
    --------
    >>> pol = ShieldedPolicy.load(env=env)  # doctest: +SKIP
    >>> obs, _ = env.reset(seed=0); env.step(pol(obs))  # doctest: +SKIP
    """

    def __init__(self, model: Any, config: Any, *, shield: bool = True,
                 safety_margin: float = 0.05) -> None:
        import torch

        self.model = model
        self.config = config
        self.shield = bool(shield)
        self.safety_margin = float(safety_margin)
        self._torch = torch
        self._shield = Shield(config, safety_margin=safety_margin)
        model.policy.set_training_mode(False)

    @classmethod
    def load(cls, path: str | Path | None = None, *, env: Any = None, config: Any = None,
             shield: bool | None = None, safety_margin: float | None = None
             ) -> ShieldedPolicy:
        """Load a PPO zip (CPU), by default the shipped one (:data:`SHIPPED`), for ``env``
        (or its ``config``; by default the env of its card ``<stem>.json``). ``shield``
        and ``safety_margin`` default to the card's (``"shield"``, ``"shield_margin"``),
        else True and 0.05 m.

        Raises
        ------
        ValueError
            When the file is missing, is not a PPO model, or does not take the env's
            observations.
        """
        p = SHIPPED if path is None else Path(path)
        if not p.is_file():
            where = (" (the shipped policy lives in the repository's policies/, which an "
                     "installed wheel lacks: pass its path)" if path is None else "")
            raise ValueError(f"no policy file {str(p)!r}{where}")
        from stable_baselines3 import PPO

        try:
            model = PPO.load(p, device="cpu")
        except Exception as e:
            raise ValueError(f"{str(p)!r} is not a PPO model: {e}") from None
        if env is not None:
            config = env.unwrapped.config
        if config is None:
            config = card_config(p)
        want = tuple(model.observation_space.shape or ())
        got = (_layout(config).size,)
        if want != got:
            raise ValueError(f"policy {p.name} takes observations of shape {want}, the env "
                             f"gives {got} (another n_rays or n_waypoints?)")
        card = _card(p)
        if shield is None:
            shield = bool(card.get("shield", True))
        if safety_margin is None:
            safety_margin = float(card.get("shield_margin", 0.05))
        return cls(model, config, shield=shield, safety_margin=safety_margin)

    def raw(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
        """The network's action (its mean, clipped), without the shield."""
        torch = self._torch
        o = torch.as_tensor(np.asarray(obs, dtype=np.float32).reshape(1, -1))
        with torch.no_grad():
            mean = self.model.policy._predict(o, deterministic=True)
        return np.clip(mean.numpy()[0], -1.0, 1.0).astype(np.float32)

    def __call__(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
        """The action for one flat observation."""
        action = self.raw(obs)
        return self.filter(obs, action) if self.shield else action

    def filter(self, obs: NDArray[np.float32], action: NDArray[Any]) -> NDArray[np.float32]:
        """``action`` through the safety check at ``obs`` (:class:`Shield`)."""
        return self._shield(obs, action)

    def predict(self, obs: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[NDArray[np.float32], None]:
        """Stable-Baselines3's policy interface for one flat observation."""
        return self(obs), None


def _layout(config: Any) -> Any:
    from .observation import ObservationLayout

    return ObservationLayout.of(config)


def _card(path: Path) -> dict[str, Any]:
    """The card ``<stem>.json`` beside a model (empty when there is none)."""
    card = Path(path).with_suffix(".json")
    return json.loads(card.read_text()) if card.is_file() else {}


def card_config(path: str | Path) -> Any:
    """The ``EnvConfig`` of the env named in the card ``<stem>.json`` beside ``path``."""
    from .config import EnvConfig

    card = _card(Path(path))
    if "env" not in card:
        raise ValueError(f"no card with an env beside {str(path)!r}: pass env= or config=")
    return EnvConfig.from_kwargs(None, **env_kwargs_of(card))


def env_kwargs_of(card: dict[str, Any]) -> dict[str, Any]:
    """A card's env arguments for ``MLBWarehouse-v0`` (the dynamic id's defaults spelled
    out)."""
    from . import DYNAMIC_DEFAULTS

    env = card.get("env", {})
    kwargs = dict(env.get("kwargs", {}))
    if "Dynamic" in str(env.get("id", "")):
        kwargs = {**DYNAMIC_DEFAULTS, **kwargs}
    return kwargs


def load_for_eval(path: str | Path, env_kwargs: dict[str, Any]) -> ShieldedPolicy:
    """The loader named in the card (``"loader"``) for ``mlb-nav eval --policy``."""
    from .config import EnvConfig

    kwargs = {k: v for k, v in env_kwargs.items() if k != "render_mode"}
    return ShieldedPolicy.load(path, config=EnvConfig.from_kwargs(None, **kwargs))


@dataclass(frozen=True)
class Rollout:
    """One episode: the observations with the expert's actions there, and its outcome."""

    obs: NDArray[np.float32]
    actions: NDArray[np.float32]
    success: bool
    collision: bool
    steps: int


def collect(env: Any, seed: int, *, policy: ShieldedPolicy | None = None,
            beta: float = 1.0, noise: float = 0.0, shield: bool = True,
            rng: int | np.random.Generator | None = None) -> Rollout:
    """Run ``env`` (a ``gym.make`` env with its time limit) from ``reset(seed)`` to the
    end and record the observation and the scripted controller's action at every step.

    The driven action is the expert's, or with ``policy`` the network's (its raw action),
    the expert's being taken instead with probability ``beta`` each step (DAgger).
    ``noise`` > 0 adds Gaussian noise of that standard deviation to it (the labels stay
    the expert's clean actions: DART, Laskey et al. 2017), and with ``shield`` the
    safety check (:class:`Shield`) filters it last, as when the policy is deployed.
    """
    if not 0.0 <= beta <= 1.0:
        raise ValueError(f"beta must be in [0, 1], got {beta!r}")
    if not noise >= 0.0:
        raise ValueError(f"noise must be >= 0, got {noise!r}")
    rng = np.random.default_rng(rng)
    expert = PurePursuit.for_env(env)
    guard = Shield(env.unwrapped.config) if shield else None
    obs, _ = env.reset(seed=int(seed))
    xs: list[NDArray[np.float32]] = []
    ys: list[NDArray[np.float32]] = []
    done = False
    info: dict[str, Any] = {}
    while not done:
        label = expert(obs)
        xs.append(np.asarray(obs, dtype=np.float32).copy())
        ys.append(label)
        a = label
        if policy is not None and (beta < 1.0 and rng.random() >= beta):
            a = policy.raw(obs)
        if noise > 0.0:
            a = np.clip(a + rng.normal(0.0, noise, 2), -1.0, 1.0).astype(np.float32)
        if guard is not None:
            a = guard(obs, a)
        obs, _, terminated, truncated, info = env.step(a)
        done = terminated or truncated
    return Rollout(np.stack(xs), np.stack(ys), bool(info["is_success"]),
                   bool(info["collision"]), len(xs))


def new_model(env: Any, *, net: Sequence[int] = (128, 128), seed: int = 0,
              **ppo_kwargs: Any) -> Any:
    """A fresh SB3 ``PPO`` ``MlpPolicy`` (``net`` hidden layers for the policy and the
    value function) for ``env``'s spaces; CPU."""
    from stable_baselines3 import PPO

    return PPO("MlpPolicy", env, policy_kwargs={"net_arch": list(net)}, seed=seed,
               device="cpu", verbose=0, **ppo_kwargs)


@dataclass(frozen=True)
class EpisodeFigures:
    """Totals of a controller over seeded episodes (:func:`score`)."""

    episodes: int
    successes: int
    collisions: int
    timeouts: int
    mean_time_to_goal: float  # [s], over the successful episodes
    times: dict[int, float] = field(default_factory=dict, repr=False)  # seed -> [s]

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d.pop("times")
        return d


def score(env: Any, controller: Callable[[Any], Any], seeds: Sequence[int], *,
          progress: bool = False, desc: str = "score") -> EpisodeFigures:
    """``controller`` (``obs -> action``) alone on the seeded episodes of ``env``."""
    from tqdm import tqdm

    dt = env.unwrapped.config.dt
    ok = col = out = 0
    times: dict[int, float] = {}
    for s in tqdm(list(seeds), desc=desc, disable=not progress, leave=False):
        obs, _ = env.reset(seed=int(s))
        done = False
        steps = 0
        while not done:
            obs, _, terminated, truncated, info = env.step(controller(obs))
            steps += 1
            done = terminated or truncated
        if info["is_success"]:
            ok += 1
            times[int(s)] = steps * dt
        col += bool(info["collision"])
        out += bool(truncated and not terminated)
    mean = float(np.mean(list(times.values()))) if times else math.nan
    return EpisodeFigures(len(seeds), ok, col, out, mean, times)


@dataclass(frozen=True)
class DaggerConfig:
    """A behaviour-cloning-then-DAgger run.

    Attributes
    ----------
    env_kwargs : dict
        Arguments of ``gym.make("MLBWarehouseDynamic-v0", ...)``.
    bc_episodes, rounds, episodes_per_round : int
        Expert episodes first, then DAgger rounds of that many episodes.
    noise : float
        Standard deviation of the noise on the expert's driven actions (first episodes).
    beta : float
        First DAgger round's probability of the expert's action; halved every round.
    epochs, batch_size, learning_rate :
        Of each fit, on all the data gathered so far.
    shield : bool
        Drive the policy through the safety check (in the rounds and in validation).
    validation_seeds : tuple of int
        Seeds the policy alone is scored on after each fit.
    seed : int
        Training episodes use the reset seeds ``5_000_000 + seed * 100_000 + k``.
    """

    env_kwargs: dict[str, Any] = field(default_factory=lambda: {"map_knowledge": "partial"})
    bc_episodes: int = 60
    rounds: int = 4
    episodes_per_round: int = 30
    noise: float = 0.3
    beta: float = 0.25
    epochs: int = 10
    batch_size: int = 1024
    learning_rate: float = 1e-3
    shield: bool = True
    validation_seeds: tuple[int, ...] = tuple(range(900_000, 900_030))
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("bc_episodes", "epochs", "batch_size", "episodes_per_round"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)!r}")
        if int(self.rounds) < 0:
            raise ValueError(f"rounds must be >= 0, got {self.rounds!r}")
        if not 0.0 <= self.beta <= 1.0:
            raise ValueError(f"beta must be in [0, 1], got {self.beta!r}")
        if not self.noise >= 0.0:
            raise ValueError(f"noise must be >= 0, got {self.noise!r}")

    def train_seed(self, k: int) -> int:
        return 5_000_000 + self.seed * 100_000 + k


@dataclass(frozen=True)
class DaggerRound:
    """One point of the learning curve: after round ``round`` (0: behaviour cloning)."""

    round: int
    samples: int  # steps of data so far
    episodes: int  # training episodes so far
    loss: float  # last epoch's mean squared error
    beta: float  # of the episodes this round gathered (1: expert)
    rollout_success: float  # share of this round's training episodes that arrived
    rollout_collisions: int
    validation: dict[str, Any]  # the policy alone (empty without validation seeds)
    wall_seconds: float  # so far
    cpu_seconds: float  # so far (this process)


def dagger(config: DaggerConfig, *, model: Any = None, progress: bool = True,
           on_round: Callable[[DaggerRound, Any], None] | None = None
           ) -> tuple[Any, list[DaggerRound]]:
    """Behaviour cloning on expert episodes, then ``config.rounds`` DAgger rounds; after
    each fit the policy alone drives the validation seeds. ``on_round(round, model)`` is
    called after each (to keep checkpoints). Returns the model and the learning curve."""
    import gymnasium as gym
    from tqdm import tqdm

    from .fleet.imitation import fit

    t0, c0 = time.perf_counter(), time.process_time()
    cfg = config
    env: Any = gym.make("MLBWarehouseDynamic-v0", **cfg.env_kwargs)
    model = model if model is not None else new_model(env, seed=cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    data_x: list[NDArray[np.float32]] = []
    data_y: list[NDArray[np.float32]] = []
    curve: list[DaggerRound] = []
    episode = 0
    policy: ShieldedPolicy | None = None
    beta = 1.0
    try:
        for rnd in range(cfg.rounds + 1):
            count = cfg.bc_episodes if rnd == 0 else cfg.episodes_per_round
            rolls = []
            for _ in tqdm(range(count), desc=f"round {rnd} episodes", disable=not progress,
                          leave=False):
                roll = collect(env, cfg.train_seed(episode), policy=policy, beta=beta,
                               noise=cfg.noise if rnd == 0 else 0.0, shield=cfg.shield,
                               rng=rng)
                episode += 1
                rolls.append(roll)
                data_x.append(roll.obs)
                data_y.append(roll.actions)
            x = np.concatenate(data_x)
            y = np.concatenate(data_y)
            losses = fit(model, x, y, epochs=cfg.epochs, batch_size=cfg.batch_size,
                         learning_rate=cfg.learning_rate, seed=cfg.seed + rnd,
                         progress=progress)
            policy = ShieldedPolicy(model, env.unwrapped.config, shield=cfg.shield)
            val = (score(env, policy, cfg.validation_seeds, progress=progress,
                         desc=f"round {rnd} validation").as_dict()
                   if cfg.validation_seeds else {})
            point = DaggerRound(
                round=rnd, samples=len(x), episodes=episode, loss=losses[-1], beta=beta,
                rollout_success=float(np.mean([r.success for r in rolls])),
                rollout_collisions=sum(r.collision for r in rolls), validation=val,
                wall_seconds=time.perf_counter() - t0, cpu_seconds=time.process_time() - c0)
            curve.append(point)
            if on_round is not None:
                on_round(point, model)
            beta = cfg.beta if rnd == 0 else beta / 2.0
    finally:
        env.close()
    return model, curve
