"""A learned fleet policy by imitation: behaviour cloning of the scripted controller, then
DAgger, into one Stable-Baselines3 PPO ``MlpPolicy`` shared by every robot.

The scripted :class:`~mlb_nav_env.fleet.controller.FleetController` is the expert: at every
step it gives each robot's action from the world state. Behaviour cloning fits the policy's
action mean to the expert's actions on the expert's own episodes (mean squared error);
each DAgger round (Ross et al., 2011) then lets the policy drive (each robot takes the
expert's action with probability ``beta``), labels every visited observation with the
expert's action there, adds them to the data and fits again. The result is an ordinary SB3
``PPO`` model: ``PPO.load`` reads it, ``model.predict`` acts, and PPO can fine-tune it.

>>> from mlb_nav_env import fleet
>>> from mlb_nav_env.fleet.imitation import collect
>>> env = fleet.parallel_env(robots=2, coordination="mapf", time_limit=3.0)
>>> roll = collect(env, seed=0)
>>> roll.obs.shape, roll.actions.shape
((60, 65), (60, 2))
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _kernels as FK
from .controller import FleetController

__all__ = [
    "SHIPPED",
    "Comparison",
    "DaggerConfig",
    "DaggerRound",
    "FleetPolicy",
    "Rollout",
    "collect",
    "compare",
    "comparison_table",
    "dagger",
    "fit",
    "new_model",
]

#: The shipped fleet policy: ``policies/fleet_dagger_mapf.zip`` of the repository.
SHIPPED = Path(__file__).resolve().parents[2] / "policies" / "fleet_dagger_mapf.zip"


class FleetPolicy:
    """A trained SB3 model as a fleet controller: every robot's action from its own row
    of the fleet's observation, by the one shared network (deterministic: the action
    distribution's mean, clipped to [-1, 1]).

    With ``shield`` two shields stand between the network and the robots, so that the
    ``"mapf"`` coordinator's safety argument (every robot stays in the cells released to
    it, within the tracking tolerance of its polyline) covers the learned fleet too:

    - **speed:** each robot's speed command is capped so that it can still stop, at its
      deceleration, before the end of its current path (the polyline the coordinator
      released to it). The network alone overshoots those ends (thesis warehouse, 10
      robots, seeds 6100-6111, 10 minutes: 86 robot-robot contacts in 12 episodes, since
      the coordinator releases at most 4 cells ahead);
    - **tracking** (with ``track``, where the coordinator has a tolerance): an action that
      would take a robot, over the next period and a stop after it, farther from its
      polyline than the tolerance (less ``track_margin``) is slowed to half or a quarter
      of its speed command with the same turn; where neither keeps it, the robot takes
      the scripted controller's action for the next second (a stop with the least
      drifting turn where even that would not). A robot already farther off (a new path,
      a contact) may take any action that gets it no farther. The network alone is
      beyond the 0.1 m tolerance in about 2 % of its robot-steps (max 0.24 m).

    :attr:`track_codes` holds, per robot, what the tracking shield did at the last call: 0
    kept, 1 slowed, 2 the scripted action, 3 stopped.

    Parameters
    ----------
    model : stable_baselines3.PPO
        Any SB3 on-policy model whose observation is one robot's fleet observation.
    shield : bool
        Put the shields between the network and the robots (default False here, as in
        training; :meth:`load` turns them on).
    track : bool
        With ``shield``: the tracking shield too (default True).
    track_margin : float
        [m] kept inside the coordinator's tolerance by the tracking shield (default 0:
        its prediction is the env's own motion model, step for step).

    Examples
    --------
    >>> pol = FleetPolicy.load("policies/fleet_bc_mapf.zip")  # doctest: +SKIP
    >>> run_fleet_episode(env, 1000, controller=pol)  # doctest: +SKIP
    """

    def __init__(self, model: Any, shield: bool = False, track: bool = True,
                 track_margin: float = 0.0) -> None:
        import torch

        self.model = model
        self.shield = bool(shield)
        self.track = bool(track)
        self.track_margin = float(track_margin)
        if not self.track_margin >= 0.0:
            raise ValueError(f"track_margin must be >= 0 [m], got {track_margin!r}")
        self._expert: FleetController | None = None
        self._recover = np.zeros(0, np.int64)  # per robot: steps left on the fallback
        self.track_codes = np.zeros(0, np.int64)  # per robot: what the shield did last
        self._last_time = -1.0
        self._torch = torch
        model.policy.set_training_mode(False)

    @classmethod
    def load(cls, path: str | Path | None = None, shield: bool = True) -> FleetPolicy:
        """Load a PPO zip (CPU); by default the shipped one, :data:`SHIPPED`, behind the
        shields (see the class).

        Raises
        ------
        ValueError
            When the file is missing or is not a PPO model.
        """
        p = SHIPPED if path is None else Path(path)
        if not p.is_file():
            where = (" (the shipped policy lives in the repository's policies/, which an "
                     "installed wheel lacks: pass its path)" if path is None else "")
            raise ValueError(f"no fleet policy file {str(p)!r}{where}")
        from stable_baselines3 import PPO

        try:
            model = PPO.load(p, device="cpu")
        except Exception as e:
            raise ValueError(f"{str(p)!r} is not a PPO model: {e}") from None
        return cls(model, shield=shield)

    def predict(self, obs: NDArray[np.float32]) -> NDArray[np.float64]:
        """Actions (M, 2) of the observation rows ``obs`` (M, obs_size)."""
        torch = self._torch
        with torch.no_grad():
            mean = self.model.policy._predict(torch.as_tensor(obs), deterministic=True)
        return np.clip(mean.numpy().astype(np.float64), -1.0, 1.0)

    def array(self, env: Any) -> NDArray[np.float64]:
        """The actions (N, 2) of every robot of ``env``, in robot order."""
        env = getattr(env, "unwrapped", env)
        expect = env.observation_spaces[env.possible_agents[0]].shape
        got = self.model.observation_space.shape
        if got != expect:
            raise ValueError(f"the policy takes observations of shape {got}, this fleet "
                             f"gives {expect} (another neighbours or n_rays setting?)")
        w = env.world
        actions = self.predict(w.obs)
        if self.shield:
            np.minimum(actions[:, 0], _stopping_cap(w), out=actions[:, 0])
            limit = getattr(env.coordinator, "tolerance", None) if self.track else None
            if limit is not None:
                self._track(env, actions, float(limit) - self.track_margin)
        return actions

    def _track(self, env: Any, actions: NDArray[np.float64], limit: float) -> None:
        """The tracking shield (see the class), in place on ``actions``."""
        n = len(actions)
        if (self._expert is None or self._expert.env is not env
                or env.time <= self._last_time or len(self._recover) != n):
            self._expert = FleetController(env)  # a new env, or a new episode of it
            self._recover = np.zeros(n, np.int64)
            self.track_codes = np.zeros(n, np.int64)
        self._last_time = env.time
        expert = self._expert.array()
        on = self._recover > 0
        actions[on] = expert[on]
        w = env.world
        d = env.directives  # one released point: the path runs from the robot to it
        to_end = (np.zeros(n, np.bool_) if d is None else
                  np.array([len(p) == 1 for p in d.waypoints], np.bool_))
        FK.track_shield(w.state, w.params, w.pts, w.arc, w.off, to_end, actions, expert,
                        limit, self.track_codes)
        self._recover[on] -= 1
        self._recover[self.track_codes >= 2] = _RECOVER_STEPS

    def __call__(self, env: Any) -> dict[str, NDArray[np.float32]]:
        """The actions keyed by agent (a ``controller`` of :func:`run_fleet_episode`)."""
        a = self.array(env).astype(np.float32)
        return {name: a[i] for i, name in enumerate(env.possible_agents)}


#: Control periods a robot stays on the scripted fallback once the tracking shield has
#: handed it over (mixing the two every period lets them undo each other's turn: seed
#: 6108, 10 robots, a robot at rest on the tolerance dithered for 30 s).
_RECOVER_STEPS = 10


def _stopping_cap(w: Any, margin: float = 0.02) -> NDArray[np.float64]:
    """Per robot of the fleet world ``w``: the highest speed action (in [-1, 1]) from
    which the robot still stops ``margin`` before the end of its current path, one
    period of delay allowed for."""
    K = FK.K
    pr, st = w.params, w.state
    ends = w.arc[w.off[:, 1] - 1]
    left = np.maximum(ends - st[:, K.S_ARC] - margin, 0.0)
    v = np.maximum(np.sqrt(2.0 * pr[K.P_ACC] * left) - pr[K.P_ACC] * pr[K.P_DT], 0.0)
    return np.clip(2.0 * v / pr[K.P_VMAX] - 1.0, -1.0, 1.0)


@dataclass(frozen=True)
class Rollout:
    """What one episode gave: every robot's observations with the expert's actions there,
    and the episode's figures."""

    obs: NDArray[np.float32]
    actions: NDArray[np.float32]
    robots: int
    seconds: float
    tasks: int
    robot_pairs: int
    collisions_shelf: int

    @property
    def tasks_per_robot_hour(self) -> float:
        return self.tasks / (self.robots * self.seconds / 3600.0) if self.seconds else 0.0


def collect(env: Any, seed: int, *, policy: FleetPolicy | None = None, beta: float = 1.0,
            noise: float = 0.0, rng: np.random.Generator | None = None) -> Rollout:
    """Run ``env`` from ``reset(seed)`` to its time limit and record, at every step, each
    robot's observation and the scripted controller's action for it.

    Without ``policy`` the expert drives (behaviour cloning data). With one, each robot
    takes the expert's action with probability ``beta`` and the policy's otherwise
    (DAgger); ``rng`` draws that choice. ``noise`` > 0 adds Gaussian noise of that
    standard deviation to the actions driven (clipped to [-1, 1]; the labels stay the
    expert's clean actions: DART, Laskey et al. 2017), so the data show how to recover.
    """
    if not 0.0 <= beta <= 1.0:
        raise ValueError(f"beta must be in [0, 1], got {beta!r}")
    if not noise >= 0.0:
        raise ValueError(f"noise must be >= 0, got {noise!r}")
    env = getattr(env, "unwrapped", env)
    rng = np.random.default_rng(rng)
    env.reset(seed=seed)
    expert = FleetController(env)
    n = env.config.robots
    obs: list[NDArray[np.float32]] = []
    acts: list[NDArray[np.float32]] = []
    while env.agents:
        a = expert.array().copy()
        obs.append(env.world.obs.copy())
        acts.append(a.astype(np.float32))
        if policy is not None:
            mine = policy.array(env)
            if beta > 0.0:
                take = rng.random(n) < beta
                mine[take] = a[take]
            a = mine
        if noise > 0.0:
            a = np.clip(a + rng.normal(0.0, noise, a.shape), -1.0, 1.0)
        env.step_array(a)
    c = env.counts
    return Rollout(np.concatenate(obs), np.concatenate(acts), n, float(env.time),
                   int(c["tasks_done"].sum()), int(env.robot_pairs),
                   int(c["collisions_shelf"].sum()))


def new_model(env_kwargs: dict[str, Any], *, net: Sequence[int] = (128, 128),
              seed: int = 0, **ppo_kwargs: Any) -> Any:
    """A fresh SB3 ``PPO`` ``MlpPolicy`` (``net`` hidden layers for the policy and the
    value function, as the single-robot policy) for one robot of the fleet made from
    ``env_kwargs``; CPU."""
    import gymnasium
    from stable_baselines3 import PPO

    from . import parallel_env

    fenv = parallel_env(**env_kwargs)
    a0 = fenv.possible_agents[0]

    class _One(gymnasium.Env):  # only the spaces: PPO never steps it before set_env
        observation_space = fenv.observation_space(a0)
        action_space = fenv.action_space(a0)

    return PPO("MlpPolicy", _One(), policy_kwargs={"net_arch": list(net)}, seed=seed,
               device="cpu", verbose=0, **ppo_kwargs)


def fit(model: Any, obs: NDArray[np.float32], actions: NDArray[np.float32], *,
        epochs: int = 5, batch_size: int = 1024, learning_rate: float = 1e-3,
        lr_decay: bool = False, seed: int = 0, progress: bool = False) -> list[float]:
    """Fit the policy's action mean to ``actions`` on ``obs`` (mean squared error, Adam;
    with ``lr_decay`` the learning rate falls linearly to 0 over the epochs); the value
    network is left alone. Returns the mean loss of each epoch."""
    import torch

    if len(obs) != len(actions) or len(obs) == 0:
        raise ValueError(f"obs and actions must be non-empty and of one length, got "
                         f"{len(obs)} and {len(actions)}")
    pol = model.policy
    params = [*pol.mlp_extractor.policy_net.parameters(), *pol.action_net.parameters()]
    opt = torch.optim.Adam(params, lr=learning_rate)
    x = torch.as_tensor(np.asarray(obs, dtype=np.float32))
    y = torch.as_tensor(np.clip(np.asarray(actions, dtype=np.float32), -1.0, 1.0))
    gen = torch.Generator().manual_seed(seed)
    pol.set_training_mode(True)
    losses = []
    per_epoch = (len(x) + batch_size - 1) // batch_size
    sched = torch.optim.lr_scheduler.LambdaLR(
        opt, (lambda k: 1.0 - k / (epochs * per_epoch)) if lr_decay else (lambda k: 1.0))
    bar = _bar(epochs * per_epoch, "fit", progress)
    for _ in range(epochs):
        order = torch.randperm(len(x), generator=gen)
        total = 0.0
        for b in range(0, len(x), batch_size):
            idx = order[b:b + batch_size]
            feats = pol.extract_features(x[idx], pol.pi_features_extractor)
            mean = pol.action_net(pol.mlp_extractor.forward_actor(feats))
            loss = torch.mean((mean - y[idx]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss.detach()) * len(idx)
            bar.update(1)
        losses.append(total / len(x))
    bar.close()
    pol.set_training_mode(False)
    return losses


@dataclass(frozen=True)
class DaggerConfig:
    """A behaviour-cloning-then-DAgger run (the defaults: the shipped policy's recipe, but
    ``env_kwargs``' ``time_limit``, 300 s there).

    Attributes
    ----------
    env_kwargs : dict
        The fleet's arguments (``coordination``, ``layout``, ``time_limit`` ...) but
        ``robots``.
    robots : tuple of int
        Fleet sizes; episode k of a round has ``robots[k % len(robots)]`` robots.
    bc_episodes, rounds, episodes_per_round : int
        Expert episodes first, then DAgger rounds of that many policy episodes.
    noise : float
        Standard deviation of the noise on the driven actions of the behaviour-cloning
        episodes (see :func:`collect`); the DAgger rounds drive without noise.
    beta : float
        First round's probability of the expert's action; halved every round (0: the
        policy alone drives).
    epochs, batch_size, learning_rate, lr_decay :
        Of each :func:`fit` (on all the data gathered so far).
    seed : int
        Training episodes use seeds ``seed * 10_000 + k``; keep them away from the
        evaluation seeds.
    """

    env_kwargs: dict[str, Any] = field(default_factory=lambda: {"coordination": "mapf"})
    robots: tuple[int, ...] = (6, 10, 14)
    bc_episodes: int = 6
    rounds: int = 5
    episodes_per_round: int = 3
    noise: float = 0.3
    beta: float = 0.25
    epochs: int = 10
    batch_size: int = 1024
    learning_rate: float = 1e-3
    lr_decay: bool = False
    seed: int = 0

    def __post_init__(self) -> None:
        if not self.robots or any(int(r) < 1 for r in self.robots):
            raise ValueError(f"robots must be fleet sizes >= 1, got {self.robots!r}")
        for name in ("bc_episodes", "epochs", "batch_size", "episodes_per_round"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)!r}")
        if int(self.rounds) < 0:
            raise ValueError(f"rounds must be >= 0, got {self.rounds!r}")
        if not 0.0 <= self.beta <= 1.0:
            raise ValueError(f"beta must be in [0, 1], got {self.beta!r}")
        if not self.noise >= 0.0:
            raise ValueError(f"noise must be >= 0, got {self.noise!r}")
        if "robots" in self.env_kwargs:
            raise ValueError("give the fleet sizes as robots=, not in env_kwargs")


@dataclass(frozen=True)
class DaggerRound:
    """One point of the learning curve: after round ``round`` (0: behaviour cloning)."""

    round: int
    samples: int  # robot-steps of data so far
    loss: float  # last epoch's mean squared error
    beta: float  # of the episodes this round gathered (1: expert)
    rollout_tasks_per_robot_hour: float  # of those episodes
    rollout_collisions: int  # robot-robot pairs + robot-shelf in those episodes
    eval: dict[str, float]  # of the policy alone, from ``evaluate`` (empty without)
    seconds: float  # wall time so far


def dagger(config: DaggerConfig, *, model: Any = None,
           evaluate: Callable[[FleetPolicy], dict[str, float]] | None = None,
           progress: bool = True) -> tuple[Any, list[DaggerRound]]:
    """Behaviour cloning on expert episodes, then ``config.rounds`` DAgger rounds; after
    each fit ``evaluate(policy)`` (if given) measures the policy alone. Returns the model
    and the learning curve."""
    from . import parallel_env

    t0 = time.perf_counter()
    cfg = config
    model = model if model is not None else new_model(
        {**cfg.env_kwargs, "robots": int(cfg.robots[0])}, seed=cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    envs = {int(r): parallel_env(robots=int(r), **cfg.env_kwargs) for r in cfg.robots}
    data_x: list[NDArray[np.float32]] = []
    data_y: list[NDArray[np.float32]] = []
    curve: list[DaggerRound] = []
    episode = 0
    policy: FleetPolicy | None = None
    beta = 1.0
    for rnd in range(cfg.rounds + 1):
        count = cfg.bc_episodes if rnd == 0 else cfg.episodes_per_round
        rolls = []
        for _ in _bar(range(count), f"round {rnd} episodes", progress):
            env = envs[int(cfg.robots[episode % len(cfg.robots)])]
            roll = collect(env, cfg.seed * 10_000 + episode, policy=policy, beta=beta,
                           noise=cfg.noise if rnd == 0 else 0.0, rng=rng)
            episode += 1
            rolls.append(roll)
            data_x.append(roll.obs)
            data_y.append(roll.actions)
        x = np.concatenate(data_x)
        y = np.concatenate(data_y)
        losses = fit(model, x, y, epochs=cfg.epochs, batch_size=cfg.batch_size,
                     learning_rate=cfg.learning_rate, lr_decay=cfg.lr_decay,
                     seed=cfg.seed + rnd, progress=progress)
        policy = FleetPolicy(model)
        hours = sum(r.robots * r.seconds for r in rolls) / 3600.0
        curve.append(DaggerRound(
            round=rnd, samples=len(x), loss=losses[-1], beta=beta,
            rollout_tasks_per_robot_hour=sum(r.tasks for r in rolls) / hours,
            rollout_collisions=sum(r.robot_pairs + r.collisions_shelf for r in rolls),
            eval=dict(evaluate(policy)) if evaluate is not None else {},
            seconds=time.perf_counter() - t0))
        beta = cfg.beta if rnd == 0 else beta / 2.0
    return model, curve


def _bar(it: Any, desc: str, on: bool) -> Any:
    from tqdm import tqdm

    if isinstance(it, int):
        return tqdm(total=it, desc=desc, disable=not on, leave=False)
    return tqdm(it, desc=desc, disable=not on, leave=False)


@dataclass(frozen=True)
class Comparison:
    """One controller's totals over a set of seeded episodes (:func:`compare`)."""

    controller: str
    episodes: int
    robot_hours: float
    tasks: int
    robot_pairs: int  # robot-robot contacts, once per pair
    collisions_shelf: int
    deadlocks: int
    beyond_tolerance: float = float("nan")  # share of robot-steps off the released
    # polyline by more than the coordinator's tracking tolerance (nan without one)
    max_cross_track: float = float("nan")  # [m], over every robot-step

    @property
    def tasks_per_robot_hour(self) -> float:
        return self.tasks / self.robot_hours if self.robot_hours else 0.0

    @property
    def collisions_per_10_robot_hours(self) -> float:
        """Robot-robot pairs plus robot-shelf contacts per 10 robot-hours."""
        c = self.robot_pairs + self.collisions_shelf
        return 10.0 * c / self.robot_hours if self.robot_hours else 0.0


def compare(policy: FleetPolicy, seeds: Sequence[int], *, robots: int = 10,
            minutes: float = 10.0, progress: bool = True, **env_kwargs: Any
            ) -> tuple[Comparison, Comparison]:
    """The scripted controller and ``policy`` on the same seeded episodes (``robots``
    robots, ``minutes`` simulated minutes each, ``env_kwargs`` as
    :func:`~mlb_nav_env.fleet.parallel_env`, ``coordination`` defaults to ``"mapf"``);
    their totals, scripted first."""
    from . import parallel_env
    from .episodes import run_fleet_episode

    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("give at least one seed")
    env_kwargs.setdefault("coordination", "mapf")
    out = []
    for name, ctrl in (("scripted", None), ("policy", policy)):
        eps = []
        track = _Tracking()
        for s in _bar(seeds, f"{name} episodes", progress):
            track.env = parallel_env(robots=robots, time_limit=minutes * 60.0, **env_kwargs)
            eps.append(run_fleet_episode(track.env, s, controller=ctrl, on_step=track))
        out.append(Comparison(
            name, len(eps), sum(e.robots * e.seconds for e in eps) / 3600.0,
            sum(e.tasks for e in eps), sum(e.robot_pairs for e in eps),
            sum(e.collisions_shelf for e in eps), sum(e.deadlocks for e in eps),
            track.beyond / track.steps if track.tolerance and track.steps else float("nan"),
            track.max))
    return out[0], out[1]


class _Tracking:
    """Counts |cross-track| of every robot-step against the coordinator's tracking
    tolerance (an ``on_step`` of :func:`run_fleet_episode`; set :attr:`env` first)."""

    def __init__(self) -> None:
        self.env: Any = None
        self.steps = 0
        self.beyond = 0
        self.max = 0.0
        self.tolerance = False

    def __call__(self, _step: int) -> None:
        from .._kernels.robot import S_CROSS

        cross = np.abs(self.env.world.state[:, S_CROSS])
        self.steps += len(cross)
        tol = getattr(self.env.coordinator, "tolerance", None)  # made at reset
        if tol is not None:
            self.tolerance = True
            self.beyond += int((cross > tol).sum())
        self.max = max(self.max, float(cross.max()))


def comparison_table(rows: Sequence[Comparison]) -> str:
    """A markdown table of :func:`compare`'s rows; the throughput also as a share of the
    first row's."""
    base = rows[0].tasks_per_robot_hour if rows else 0.0
    lines = ["| controller | episodes | robot-hours | tasks | tasks / robot-h | of scripted "
             "| robot-robot | robot-shelf | collisions / 10 robot-h | deadlocks "
             "| robot-steps beyond tolerance | max cross-track m |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        share = f"{100 * r.tasks_per_robot_hour / base:.1f} %" if base else "-"
        lines.append(f"| {r.controller} | {r.episodes} | {r.robot_hours:.2f} | {r.tasks} | "
                     f"{r.tasks_per_robot_hour:.1f} | {share} | {r.robot_pairs} | "
                     f"{r.collisions_shelf} | {r.collisions_per_10_robot_hours:.2f} | "
                     f"{r.deadlocks} | {100 * r.beyond_tolerance:.2f} % | "
                     f"{r.max_cross_track:.3f} |")
    return "\n".join(lines)
