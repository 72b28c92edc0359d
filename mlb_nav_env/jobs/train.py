"""``mlb-nav train``: Stable-Baselines3 (PPO, or SAC) on ``MLBWarehouse-v0``.

Training runs on ``SubprocVecEnv`` workers; an ``EvalCallback`` evaluates the policy on
held-out seeded episodes (the same ones at every evaluation), logs ``is_success`` and
keeps the best checkpoint, which is the model this job returns. ``VecNormalize`` is an
option; its statistics are saved beside the model as ``<stem>.vecnormalize.pkl``.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ._common import (
    DYNAMIC_ENV_ID,
    ENV_ID,
    check_env_kwargs,
    int_arg,
    out_dir,
    parse_kv,
    plain_name,
    policy_side_file,
    require,
    stats_path,
)

__all__ = ["TrainConfig", "TrainResult", "train"]

#: First seed of the episodes the EvalCallback picks the best checkpoint on; far from the
#: seeds ``mlb-nav eval`` uses by default (0..) and from the training workers' seeds.
CHECKPOINT_SEED = 900_000


@dataclass(frozen=True)
class TrainConfig:
    """What to train.

    Attributes
    ----------
    algo : str
        ``"ppo"`` or ``"sac"``.
    timesteps : int
        Environment steps in total (over all workers).
    n_envs : int
        Training environments (``SubprocVecEnv`` when more than one).
    seed : int
        Seed of the model and of the training workers.
    normalize : bool
        Wrap the training env in ``VecNormalize`` (observations only).
    eval_freq : int
        Evaluate every this many total steps.
    eval_episodes : int
        Held-out episodes per evaluation (seeds ``CHECKPOINT_SEED + i``).
    env_kwargs : dict
        Keyword arguments of ``gymnasium.make`` (the env's public arguments).
    net_arch : tuple of int
        Hidden layers of the policy and value networks.
    hyper : dict
        Extra keyword arguments of the SB3 algorithm (e.g. ``n_steps``, ``gamma``).
    env_id : str
        ``MLBWarehouse-v0`` or ``MLBWarehouseDynamic-v0`` (with or without the
        ``mlb_nav_env:`` prefix).
    """

    algo: str = "ppo"
    timesteps: int = 1_000_000
    n_envs: int = 4
    seed: int = 0
    normalize: bool = False
    eval_freq: int = 50_000
    eval_episodes: int = 50
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    net_arch: tuple[int, ...] = (128, 128)
    hyper: dict[str, Any] = field(default_factory=dict)
    env_id: str = ENV_ID

    def __post_init__(self) -> None:
        ids = {ENV_ID: ENV_ID, DYNAMIC_ENV_ID: DYNAMIC_ENV_ID}
        ids.update({i.partition(":")[2]: i for i in (ENV_ID, DYNAMIC_ENV_ID)})
        if self.env_id not in ids:
            raise ValueError(f"env_id must be one of {sorted(ids)}, got {self.env_id!r}")
        object.__setattr__(self, "env_id", ids[self.env_id])
        if self.algo not in ("ppo", "sac"):
            raise ValueError(f"algo must be 'ppo' or 'sac', got {self.algo!r}")
        for name in ("timesteps", "n_envs", "eval_freq", "eval_episodes"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {v!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {self.seed!r}")
        if not self.net_arch or any(isinstance(n, bool) or not isinstance(n, int) or n < 1
                                    for n in self.net_arch):
            raise ValueError(f"net_arch must be layer sizes >= 1, got {self.net_arch!r}")
        if not isinstance(self.hyper, dict) or not isinstance(self.env_kwargs, dict):
            raise ValueError("hyper and env_kwargs must be dicts")


@dataclass(frozen=True)
class TrainResult:
    """Where the outputs went and how long it took."""

    model: Path
    normalization: Path | None
    curve: Path
    log: Path
    seconds: float
    timesteps: list[int]
    success_rate: list[float]
    mean_return: list[float]
    #: The model at the end of the run, the periodic checkpoints' folder, SB3's
    #: evaluation log (None when no evaluation ran) and the Monitor CSVs' folder.
    last: Path | None = None
    checkpoints: Path | None = None
    evaluations: Path | None = None
    monitor: Path | None = None

    @property
    def best_success_rate(self) -> float:
        return max(self.success_rate, default=float("nan"))


def _ppo_defaults(cfg: TrainConfig) -> dict[str, Any]:
    return {"n_steps": 512, "batch_size": 256, "n_epochs": 10, "learning_rate": 3e-4,
            "gamma": 0.99, "gae_lambda": 0.95, "ent_coef": 0.0, "clip_range": 0.2}


def _sac_defaults(cfg: TrainConfig) -> dict[str, Any]:
    return {"learning_starts": min(5_000, cfg.timesteps // 4), "batch_size": 256,
            "gamma": 0.99, "train_freq": 1, "gradient_steps": 1}


class _SeedCycle:
    """Reset seeds ``first, first + 1, ...`` cycling over ``count``: every evaluation of
    the EvalCallback sees the same held-out episodes."""

    def __init__(self, first: int, count: int) -> None:
        self.first, self.count, self.i = first, count, 0

    def __call__(self) -> int:
        s = self.first + self.i % self.count
        self.i += 1
        return s


def _eval_env(cfg: TrainConfig, monitor: Path | None = None, override: bool = True):
    import gymnasium as gym

    class SeededResets(gym.Wrapper):
        def __init__(self, env: gym.Env, seeds: _SeedCycle) -> None:
            super().__init__(env)
            self._seeds = seeds

        def reset(self, *, seed: int | None = None, options: dict | None = None):
            return self.env.reset(seed=self._seeds(), options=options)

    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    def make() -> gym.Env:
        env = gym.make(cfg.env_id, **cfg.env_kwargs)
        return Monitor(SeededResets(env, _SeedCycle(CHECKPOINT_SEED, cfg.eval_episodes)),
                       filename=None if monitor is None else str(monitor),
                       override_existing=override)

    return DummyVecEnv([make])


#: Arguments of the SB3 algorithms this job sets itself (or that JSON cannot give).
_FIXED = frozenset({"self", "policy", "env", "tensorboard_log", "policy_kwargs", "verbose",
                    "seed", "device", "_init_setup_model", "rollout_buffer_class",
                    "replay_buffer_class", "action_noise"})
_UNIT = frozenset({"gamma", "gae_lambda", "tau"})  # in [0, 1]
_POSITIVE = frozenset({"learning_rate", "clip_range", "clip_range_vf", "target_kl"})
_COUNTS_FROM_0 = frozenset({"learning_starts"})


def check_hyper(algo_cls: Any, hyper: dict[str, Any]) -> None:
    """Refuse ``--hyper`` names the algorithm does not take and values of the wrong type or
    range, before any worker starts (SB3 would fail later, or train on nonsense)."""
    import inspect
    import math

    params = inspect.signature(algo_cls.__init__).parameters
    names = sorted(set(params) - _FIXED)
    for key, v in hyper.items():
        if key not in names:
            raise ValueError(f"--hyper {key}: not an argument of {algo_cls.__name__}; "
                             f"valid: {', '.join(names)}")
        default = params[key].default
        shown = repr(v) if len(repr(v)) <= 40 else repr(v)[:37] + "..."
        number = isinstance(v, (int, float)) and not isinstance(v, bool)
        if isinstance(default, bool):
            if not isinstance(v, bool):
                raise ValueError(f"--hyper {key} must be true or false, got {shown}")
        elif key == "train_freq":
            if not ((isinstance(v, int) and not isinstance(v, bool) and v >= 1)
                    or (isinstance(v, list) and len(v) == 2)):
                raise ValueError(f"--hyper train_freq must be an integer >= 1, got {shown}")
        elif isinstance(default, int) or key in _COUNTS_FROM_0:
            low = 0 if key in _COUNTS_FROM_0 else (-1 if key == "sde_sample_freq" else 1)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ValueError(f"--hyper {key} must be an integer >= {low}, got {shown}")
        elif isinstance(default, float) or key in _POSITIVE:
            if v is None and default is None:
                continue
            if not number or not math.isfinite(v):
                raise ValueError(f"--hyper {key} must be a finite number, got {shown}")
            if key in _UNIT and not 0 <= v <= 1:
                raise ValueError(f"--hyper {key} must lie in [0, 1], got {shown}")
            if key in _POSITIVE and v <= 0:
                raise ValueError(f"--hyper {key} must be > 0, got {shown}")
            if v < 0:
                raise ValueError(f"--hyper {key} must be >= 0, got {shown}")
        elif isinstance(default, str):  # ent_coef, target_entropy: "auto", "auto_0.1" or a number
            if not ((number and math.isfinite(v)) or (isinstance(v, str) and
                                                       v.startswith("auto"))):
                raise ValueError(f"--hyper {key} must be a number or 'auto', got {shown}")
        elif key.endswith("_kwargs") and v is not None and not isinstance(v, dict):
            raise ValueError(f"--hyper {key} must be a JSON object, got {shown}")


def _progress_callback(total: int):
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm import tqdm

    class Progress(BaseCallback):
        def _on_training_start(self) -> None:
            self.bar = tqdm(total=total, desc="training", unit="step", unit_scale=True)

        def _on_step(self) -> bool:
            self.bar.n = min(self.num_timesteps, total)
            if self.n_calls % 64 == 0:
                self.bar.refresh()
            return True

        def _on_training_end(self) -> None:
            self.bar.n = min(self.num_timesteps, total)
            self.bar.close()

    return Progress()


def train(cfg: TrainConfig, out: str | Path, *, name: str | None = None,
          progress: bool = False, tensorboard: bool = False, threads: int = 1,
          resume: str | Path | None = None, checkpoint_freq: int | None = None
          ) -> TrainResult:
    """Train ``cfg.algo`` and keep the best checkpoint as ``<out>/<name>.zip``.

    Also writes ``<name>_last.zip`` (the model at the end of the run), periodic
    checkpoints ``<name>_checkpoints/<name>_<steps>_steps.zip`` (every
    ``checkpoint_freq`` total steps, default ``cfg.eval_freq``), ``<name>.vecnormalize.pkl``
    beside each model (with ``normalize``), ``<name>_curve.png`` (success rate and return
    against steps), ``evaluations.npz`` (SB3's log), ``monitor/<rank>.monitor.csv`` (one
    per training env, and ``monitor/eval.monitor.csv``) and ``<name>_train.json`` (the
    configuration, env, wall time and curve: ``mlb-nav eval --policy`` reads the env
    arguments from it).

    ``threads`` is torch's thread count in this process (default 1: with small MLPs one
    thread is several times faster than two on a few cores, where the env workers need
    the others). ``resume`` names a model of an earlier run (its best, last or a
    checkpoint): training continues from its timestep count up to ``cfg.timesteps`` in
    total, with its ``VecNormalize`` statistics, and the learning curve goes on from the
    earlier run's (read from its ``_train.json`` and ``evaluations.npz``).

    Examples
    --------
    >>> r = train(TrainConfig(timesteps=2048, n_envs=1, eval_freq=1024, eval_episodes=2,
    ...                       env_kwargs={"layout": "open"}), "out/tiny")  # doctest: +SKIP
    """
    import dataclasses

    import numpy as np
    import torch
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.callbacks import CallbackList, EvalCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    from planners.pictures import save_png

    from ._plot import line_charts

    name = plain_name(name or cfg.algo)
    algo_cls = PPO if cfg.algo == "ppo" else SAC
    check_hyper(algo_cls, cfg.hyper)
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
    if checkpoint_freq is None:
        checkpoint_freq = cfg.eval_freq
    if (isinstance(checkpoint_freq, bool) or not isinstance(checkpoint_freq, int)
            or checkpoint_freq < 1):
        raise ValueError(f"checkpoint_freq must be an integer >= 1, got {checkpoint_freq!r}")
    if tensorboard:
        require("tensorboard", "--tensorboard")
    if resume is not None and cfg.hyper:
        raise ValueError("--hyper does not apply with --resume: the resumed model keeps its "
                         "hyperparameters")
    prior = _Prior.read(resume, cfg) if resume is not None else None
    if prior is not None and prior.normalization is not None and not cfg.normalize:
        cfg = dataclasses.replace(cfg, normalize=True)  # the resumed model's statistics
    check_env_kwargs(dict(cfg.env_kwargs), cfg.env_id)  # here, not in every worker
    out = out_dir(out)
    best_dir = out / f"{name}_best"
    # This run's log and checkpoint only: an earlier run's must not be read as ours.
    (out / "evaluations.npz").unlink(missing_ok=True)
    (best_dir / "best_model.zip").unlink(missing_ok=True)
    t0 = time.perf_counter()
    torch.set_num_threads(threads)
    start = prior.timesteps if prior is not None else 0
    vec_cls = SubprocVecEnv if cfg.n_envs > 1 else DummyVecEnv
    monitor = out / "monitor"
    venv = make_vec_env(cfg.env_id, n_envs=cfg.n_envs, seed=cfg.seed + start,
                        vec_env_cls=vec_cls, env_kwargs=dict(cfg.env_kwargs),
                        monitor_dir=str(monitor),
                        monitor_kwargs={"override_existing": prior is None})
    eval_env = _eval_env(cfg, monitor / "eval", override=prior is None)
    if cfg.normalize:
        if prior is not None and prior.normalization is not None:
            venv = VecNormalize.load(str(prior.normalization), venv)
            venv.training = True
        else:
            venv = VecNormalize(venv, norm_obs=True, norm_reward=False)
        eval_env = VecNormalize(eval_env, norm_obs=True, norm_reward=False, training=False)
    tb = str(out / "tb") if tensorboard else None
    if prior is not None:
        model = prior.load(algo_cls, venv, tb)
        hyper = prior.hyper
    else:
        policy_kwargs = {"net_arch": list(cfg.net_arch)}
        defaults = _ppo_defaults(cfg) if algo_cls is PPO else _sac_defaults(cfg)
        hyper = {**defaults, **cfg.hyper}
        model = algo_cls("MlpPolicy", venv, seed=cfg.seed, device="cpu", verbose=0,
                         policy_kwargs=policy_kwargs, tensorboard_log=tb, **hyper)
    evaluator = EvalCallback(eval_env, n_eval_episodes=cfg.eval_episodes,
                             eval_freq=max(1, cfg.eval_freq // cfg.n_envs),
                             best_model_save_path=str(best_dir), log_path=str(out),
                             deterministic=True, verbose=0)
    if prior is not None:
        prior.seed_evaluator(evaluator)
    callbacks = [evaluator, _checkpoint_callback(out / f"{name}_checkpoints", name,
                                                 max(1, checkpoint_freq // cfg.n_envs))]
    if progress:
        callbacks.append(_progress_callback(cfg.timesteps))
    with warnings.catch_warnings():  # the eval env is a DummyVecEnv on purpose; SB3 warns
        # when the callback is initialised, inside learn()
        warnings.filterwarnings("ignore", "Training and eval env are not of the same type")
        model.learn(total_timesteps=cfg.timesteps - start, callback=CallbackList(callbacks),
                    tb_log_name=name, reset_num_timesteps=prior is None)
    model_path = out / f"{name}.zip"
    last_path = out / f"{name}_last.zip"
    model.save(last_path)
    best = best_dir / "best_model.zip"
    if best.is_file():
        best.replace(model_path)
    elif not (prior is not None and prior.best_here(model_path)):
        # no (better) evaluation happened: the last model is the best we have
        model.save(model_path)
    if best_dir.is_dir() and not any(best_dir.iterdir()):
        best_dir.rmdir()
    norm_path = None
    if cfg.normalize:
        norm_path = stats_path(model_path)
        venv.save(str(norm_path))
        venv.save(str(stats_path(last_path)))
    venv.close()
    eval_env.close()
    seconds = time.perf_counter() - t0

    log_file = out / "evaluations.npz"
    steps, successes, returns = (list(prior.curve[0]), list(prior.curve[1]),
                                 list(prior.curve[2])) if prior is not None else ([], [], [])
    if log_file.is_file():
        with np.load(log_file) as log:
            new = [i for i, v in enumerate(log["timesteps"]) if int(v) > start]
            steps += [int(log["timesteps"][i]) for i in new]
            returns += [float(log["results"][i].mean()) for i in new]
            successes += ([float(log["successes"][i].mean()) for i in new]
                          if "successes" in log else [float("nan")] * len(new))
    curve = save_png(line_charts(
        [("evaluation success rate", "success", [(name, steps, successes, (220, 30, 30))]),
         ("evaluation mean return", "return", [(name, steps, returns, (30, 70, 220))])],
        xlabel="environment steps"), out / f"{name}_curve.png")
    record = {"config": {**asdict(cfg), "hyper": hyper}, "wall_seconds": seconds,
              "timesteps": steps, "success_rate": successes, "mean_return": returns,
              "checkpoint_seeds": [CHECKPOINT_SEED, CHECKPOINT_SEED + cfg.eval_episodes - 1],
              "env": {"id": cfg.env_id.partition(":")[2] or cfg.env_id,
                      "kwargs": dict(cfg.env_kwargs)},
              "torch_threads": threads,
              "resumed_from": None if prior is None else str(prior.path),
              "start_timesteps": start}
    log_path = out / f"{name}_train.json"
    log_path.write_text(json.dumps(record, indent=2))
    return TrainResult(model_path, norm_path, curve, log_path, seconds, steps, successes,
                       returns, last=last_path, checkpoints=out / f"{name}_checkpoints",
                       evaluations=log_file if log_file.is_file() else None,
                       monitor=monitor)


def _checkpoint_callback(folder: Path, name: str, every: int):
    """Save ``<name>_<steps>_steps.zip`` (and its ``VecNormalize`` statistics) every
    ``every`` calls (calls are steps of the vector env)."""
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecNormalize

    class Checkpoints(BaseCallback):
        def _on_step(self) -> bool:
            if self.n_calls % every == 0:
                folder.mkdir(parents=True, exist_ok=True)
                path = folder / f"{name}_{self.num_timesteps}_steps.zip"
                self.model.save(path)
                venv = self.model.get_env()
                if isinstance(venv, VecNormalize):
                    venv.save(str(stats_path(path)))
            return True

    return Checkpoints()


@dataclass(frozen=True)
class _Prior:
    """The run a ``--resume`` continues: its model, statistics, hyperparameters and the
    learning curve up to its timestep count."""

    path: Path
    timesteps: int
    normalization: Path | None
    hyper: dict[str, Any]
    curve: tuple[tuple[int, ...], tuple[float, ...], tuple[float, ...]]
    evaluations: dict[str, Any]

    @classmethod
    def read(cls, path: str | Path, cfg: TrainConfig) -> _Prior:
        import zipfile

        import numpy as np

        p = Path(path)
        if not p.is_file():
            raise ValueError(f"--resume {str(p)!r}: no such file")
        try:
            with zipfile.ZipFile(p) as z:
                data = json.loads(z.read("data"))
            steps = int(data["num_timesteps"])
        except (zipfile.BadZipFile, KeyError, ValueError) as e:
            raise ValueError(f"--resume {str(p)!r} is not a Stable-Baselines3 model ({e})"
                             ) from None
        if steps >= cfg.timesteps:
            raise ValueError(f"--timesteps {cfg.timesteps:,} is not above the "
                             f"{steps:,} steps of --resume {str(p)!r}: nothing to train")
        side = policy_side_file(p)
        log = json.loads(side.read_text()) if side is not None else {}
        keep = [i for i, t in enumerate(log.get("timesteps", [])) if t <= steps]
        curve = tuple(tuple(log[k][i] for i in keep)
                      for k in ("timesteps", "success_rate", "mean_return"))
        hyper = log.get("config", {}).get("hyper", dict(cfg.hyper))
        evaluations: dict[str, Any] = {}
        npz = (side.parent if side is not None else p.parent) / "evaluations.npz"
        if npz.is_file():
            with np.load(npz) as f:
                rows = [i for i, t in enumerate(f["timesteps"]) if t <= steps]
                evaluations = {k: f[k][rows] for k in f.files}
        sp = stats_path(p)
        return cls(p, steps, sp if sp.is_file() else None, hyper, curve, evaluations)  # type: ignore[arg-type]

    def load(self, algo_cls: Any, venv: Any, tensorboard_log: str | None) -> Any:
        try:
            return algo_cls.load(self.path, env=venv, device="cpu",
                                 tensorboard_log=tensorboard_log)
        except ValueError as e:  # SB3: the spaces do not match
            raise ValueError(f"--resume {str(self.path)!r} does not fit this env: "
                             f"{' '.join(str(e).split())}") from None
        except Exception as e:
            raise ValueError(f"--resume {str(self.path)!r} is not a "
                             f"{algo_cls.__name__} model ({type(e).__name__}: {e})") from None

    def seed_evaluator(self, evaluator: Any) -> None:
        """The earlier evaluations go first in ``evaluations.npz`` (when they have this
        run's episodes per evaluation), and only a better return replaces the best."""
        ev = self.evaluations
        if ev and ev["results"].shape[1:] == (evaluator.n_eval_episodes,):
            evaluator.evaluations_timesteps = [int(t) for t in ev["timesteps"]]
            evaluator.evaluations_results = [list(r) for r in ev["results"]]
            evaluator.evaluations_length = [list(r) for r in ev["ep_lengths"]]
            if "successes" in ev:
                evaluator.evaluations_successes = [list(r) for r in ev["successes"]]
        if self.curve[2]:
            evaluator.best_mean_reward = max(self.curve[2])

    def best_here(self, model_path: Path) -> bool:
        """Is ``model_path`` the earlier run's best (resumed into the same folder)?"""
        return bool(self.curve[2]) and model_path.is_file()


# -- mlb-nav train -------------------------------------------------------------------------


def _add_train(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "train", help="train a Stable-Baselines3 agent (PPO or SAC) on MLBWarehouse-v0",
        description=("Train PPO (default) or SAC on SubprocVecEnv workers; an EvalCallback "
                     "logs is_success on held-out seeded episodes and keeps the best "
                     "checkpoint. Writes the model, optional VecNormalize statistics and a "
                     "learning-curve PNG under --out."))
    p.add_argument("--algo", choices=["ppo", "sac"], default="ppo")
    p.add_argument("--timesteps", type=int_arg(1), default=1_000_000)
    p.add_argument("--n-envs", type=int_arg(1, 256), default=4)
    p.add_argument("--seed", type=int_arg(0), default=0)
    p.add_argument("--layout", default=None,
                   help="the env's layout (default: random, or the resumed run's)")
    p.add_argument("--dynamic", action="store_true",
                   help="MLBWarehouseDynamic-v0 (its defaults: 10 moving agents, 4 pallets, "
                        "static_only map knowledge, replanning, 32 lidar rays)")
    p.add_argument("--normalize", action="store_true", help="VecNormalize the observations")
    p.add_argument("--eval-freq", type=int_arg(1), default=50_000, help="[total steps]")
    p.add_argument("--eval-episodes", type=int_arg(1), default=50)
    p.add_argument("--net", type=int_arg(1, 65_536), nargs="+", default=[128, 128],
                   help="hidden layers")
    p.add_argument("--env-arg", action="append", default=[], metavar="NAME=VALUE",
                   help="extra gym.make argument (JSON value), e.g. time_penalty=0.02")
    p.add_argument("--hyper", action="append", default=[], metavar="NAME=VALUE",
                   help="extra SB3 argument (JSON value), e.g. n_steps=1024")
    p.add_argument("--name", default=None, help="file stem of the model (default: the algo)")
    p.add_argument("--tensorboard", action="store_true", help="TensorBoard logs in <out>/tb")
    p.add_argument("--threads", type=int_arg(1, 256), default=1,
                   help="torch threads in the training process (default 1: fastest for "
                        "small MLPs on a few cores)")
    p.add_argument("--checkpoint-freq", type=int_arg(1), default=None,
                   help="save <out>/<name>_checkpoints/<name>_<steps>_steps.zip every this "
                        "many total steps (default: --eval-freq)")
    p.add_argument("--resume", default=None, metavar="PATH",
                   help="continue an earlier run's model (best, _last or a checkpoint) up to "
                        "--timesteps in total; its env arguments unless given here")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--out", default="out")
    p.set_defaults(func=_cmd_train)


def _cmd_train(args: argparse.Namespace) -> int:
    from ._common import prepare_out

    if args.name is not None:
        plain_name(args.name)
    prepare_out(args.out)
    env_id, env_kwargs = (DYNAMIC_ENV_ID if args.dynamic else ENV_ID), {}
    if args.resume is not None:  # the resumed run's env, unless this command names one
        side = policy_side_file(Path(args.resume))
        env = json.loads(side.read_text()).get("env", {}) if side is not None else {}
        if env and not args.dynamic and not args.layout and not args.env_arg:
            env_id = DYNAMIC_ENV_ID if "Dynamic" in env.get("id", "") else ENV_ID
            env_kwargs = dict(env.get("kwargs", {}))
    env_kwargs = {**env_kwargs, **({"layout": args.layout} if args.layout else {}),
                  **parse_kv(args.env_arg)}
    env_kwargs.setdefault("layout", "random")
    cfg = TrainConfig(algo=args.algo, timesteps=args.timesteps, n_envs=args.n_envs,
                      seed=args.seed, normalize=args.normalize, eval_freq=args.eval_freq,
                      eval_episodes=args.eval_episodes, env_kwargs=env_kwargs,
                      net_arch=tuple(args.net), hyper=parse_kv(args.hyper), env_id=env_id)
    r = train(cfg, args.out, name=args.name, progress=not args.no_progress,
              tensorboard=args.tensorboard, threads=args.threads, resume=args.resume,
              checkpoint_freq=args.checkpoint_freq)
    from ._common import markdown

    rows = [[f"{s:,}", f"{sr:.1%}", f"{ret:.2f}"]
            for s, sr, ret in zip(r.timesteps, r.success_rate, r.mean_return, strict=True)]
    print(markdown(["steps", "eval success", "eval mean return"], rows))
    if r.timesteps:
        print(f"\nbest evaluation success {r.best_success_rate:.1%}; "
              f"wall time {r.seconds:.0f} s")
    else:
        print(f"\nno evaluation ran (--timesteps below --eval-freq): the model is the last "
              f"one; wall time {r.seconds:.0f} s")
    for path in (r.model, r.last, r.normalization, r.curve, r.log, r.evaluations):
        if path is not None:
            print(f"wrote {path}")
    for folder, what in ((r.checkpoints, "checkpoints"), (r.monitor, "Monitor CSVs")):
        if folder is not None and folder.is_dir():
            print(f"wrote {folder}/ ({len(list(folder.iterdir()))} {what})")
    return 0
