"""Helpers shared by the jobs: output folders, env construction, policies, tables."""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: The environment id with its module, importable by subprocess workers.
ENV_ID = "mlb_nav_env:MLBWarehouse-v0"
DYNAMIC_ENV_ID = "mlb_nav_env:MLBWarehouseDynamic-v0"

Policy = Callable[[Any], Any]


def headless() -> None:
    """Let pygame (used by ``env.render()``) run without a display."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")


def out_dir(path: str | os.PathLike[str]) -> Path:
    """The output folder, created if missing."""
    p = Path(path)
    p.mkdir(parents=True, exist_ok=True)
    return p


def markdown(header: list[str], rows: list[list[str]]) -> str:
    """A markdown table (the benchmark scripts use this one too)."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def parse_kv(items: list[str]) -> dict[str, Any]:
    """``["a=1", "b=text"]`` -> ``{"a": 1, "b": "text"}`` (values parsed as JSON when they
    can be)."""
    import json

    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise ValueError(f"expected NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        try:
            out[k] = json.loads(v)
        except json.JSONDecodeError:
            out[k] = v
    return out


def write_csv(path: Path, header: list[str], rows: list[list[Any]]) -> Path:
    """Write rows as CSV."""
    import csv

    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    return path


@dataclass(frozen=True)
class LoadedPolicy:
    """An SB3 model with its optional observation normalisation, as ``obs -> action``."""

    model: Any
    normalizer: Any = None

    def __call__(self, obs: Any) -> Any:
        import numpy as np

        o = np.asarray(obs, dtype=np.float32)
        if self.normalizer is not None:
            o = self.normalizer.normalize_obs(o)
        return self.model.predict(o, deterministic=True)[0]


def card_loader(model_path: Path) -> Callable[[Path, dict[str, Any]], Any] | None:
    """The loader a policy's card ``<stem>.json`` names (``"loader": "module:function"``,
    a module of ``mlb_nav_env``), called as ``function(path, env_kwargs)`` and returning
    ``obs -> action`` with a ``model`` attribute; None when the card names none."""
    import importlib
    import json

    card = Path(model_path).with_suffix(".json")
    if not card.is_file():
        return None
    try:
        name = json.loads(card.read_text()).get("loader")
    except (ValueError, OSError, AttributeError):
        return None
    if not name:
        return None
    module, _, func = str(name).partition(":")
    if not (module == "mlb_nav_env" or module.startswith("mlb_nav_env.")) or not func:
        raise ValueError(f"{card.name}: loader must be 'mlb_nav_env.<module>:<function>', "
                         f"got {name!r}")
    try:
        return getattr(importlib.import_module(module), func)
    except (ImportError, AttributeError) as e:
        raise ValueError(f"{card.name}: loader {name!r} not found ({e})") from None


def stats_path(model_path: Path) -> Path:
    """Where the VecNormalize statistics of a model live: ``<stem>.vecnormalize.pkl``."""
    return model_path.with_name(model_path.stem + ".vecnormalize.pkl")


def load_policy(path: str | os.PathLike[str], env_kwargs: dict[str, Any] | None = None
                ) -> LoadedPolicy:
    """Load an SB3 model (PPO or SAC, by trying both) and its normalisation statistics.

    Raises
    ------
    ValueError
        When the file does not exist or is not an SB3 model.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"no policy file {str(p)!r}")
    loader = card_loader(p)
    if loader is not None:  # the card names how to run it (e.g. behind a safety check)
        return loader(p, dict(env_kwargs or {}))
    from stable_baselines3 import PPO, SAC

    model = None
    errors = []
    for cls in (PPO, SAC):
        try:
            model = cls.load(p, device="cpu")
            break
        except Exception as e:  # try the next algorithm
            errors.append(f"{cls.__name__}: {e}")
    if model is None:
        raise ValueError(f"{str(p)!r} is not a PPO or SAC model ({'; '.join(errors)})")
    normalizer = None
    sp = stats_path(p)
    if sp.is_file():
        import gymnasium as gym
        from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

        kwargs = dict(env_kwargs or {})
        venv = DummyVecEnv([lambda: gym.make(ENV_ID, **kwargs)])
        normalizer = VecNormalize.load(str(sp), venv)
        normalizer.training = False
    return LoadedPolicy(model, normalizer)


# -- checking the user's arguments up front ------------------------------------------------


def int_arg(low: int, high: int | None = None) -> Callable[[str], int]:
    """An argparse ``type``: an int in ``[low, high]``; the message says which bound."""
    import argparse

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {_short(text)}"
                                             ) from None
        if v < low or (high is not None and v > high):
            bound = f">= {low}" if high is None else f"in [{low}, {high:,}]"
            raise argparse.ArgumentTypeError(f"must be {bound}, got {v}")
        return v

    parse.__name__ = "int"
    return parse


def float_arg(low: float, *, strict: bool = False) -> Callable[[str], float]:
    """An argparse ``type``: a finite float ``>= low`` (``> low`` when ``strict``)."""
    import argparse
    import math

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {_short(text)}") from None
        if not math.isfinite(v) or (v <= low if strict else v < low):
            raise argparse.ArgumentTypeError(
                f"must be finite and {'>' if strict else '>='} {low:g}, got {_short(text)}")
        return v

    parse.__name__ = "float"
    return parse


def _short(value: Any, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def plain_name(name: str, what: str = "--name", suffixes: tuple[str, ...] = ()) -> str:
    """``name`` when it is a plain file name (no directory part, not ``.``/``..``) with one
    of ``suffixes`` (any when empty); else ``ValueError``: nothing may escape ``--out``."""
    seps = [s for s in (os.sep, os.altsep, "/") if s]
    if (not name or name in (".", "..") or any(s in name for s in seps) or "\0" in name):
        raise ValueError(f"{what} must be a plain file name inside --out, got {_short(name)}")
    if suffixes and Path(name).suffix.lower() not in suffixes:
        raise ValueError(f"{what} must end in {' or '.join(suffixes)}, got {_short(name)}")
    return name


def prepare_out(path: str | os.PathLike[str]) -> Path:
    """The output folder, checked before any work: created if missing, refused when it is
    a file or cannot be written."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"--out {str(p)!r} exists and is not a directory")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"--out {str(p)!r}: cannot create the folder ({e.strerror or e})"
                         ) from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise ValueError(f"--out {str(p)!r}: the folder is not writable")
    return p


def check_env_kwargs(kwargs: dict[str, Any], env_id: str = ENV_ID) -> None:
    """Make the env and its first scene (the map, costmap and grids, cached for the
    episodes that follow), so that a bad ``--env-arg`` or layout fails before any work,
    with the env's own message."""
    import gymnasium as gym

    try:
        env = gym.make(env_id, **kwargs)
    except TypeError as e:  # an unknown argument name
        raise ValueError(f"--env-arg: {e}") from None
    try:
        env.unwrapped.scenes.scene(0)  # a too fine resolution, a bad map file
    finally:
        env.close()


def check_seed(seed: int, what: str = "--seed") -> int:
    """Seeds are non-negative (numpy's SeedSequence refuses the others)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"{what} must be an integer >= 0, got {_short(seed)}")
    return seed


# -- optional packages and a policy's env ---------------------------------------------------


def require(module: str, what: str, extra: str = "rl") -> None:
    """Fail at once (not after the set-up) when ``what`` needs a package that is missing."""
    import importlib.util

    if importlib.util.find_spec(module) is None:
        raise ValueError(f"{what} needs the {module!r} package: pip install "
                         f"'mlb-nav-env[{extra}]' (or pip install {module})")


def policy_side_file(path: Path) -> Path | None:
    """The file that says which env a model was trained on, or None: its card
    ``<stem>.json`` (with an ``env`` entry, as in ``policies/``) or the
    ``<name>_train.json`` of the ``mlb-nav train`` run that wrote it (``<name>.zip``,
    ``<name>_last.zip`` or ``<name>_checkpoints/<name>_<steps>_steps.zip``)."""
    import json
    import re

    path = Path(path)
    card = path.with_suffix(".json")
    if card.is_file():
        try:
            if "env" in json.loads(card.read_text()):
                return card
        except (ValueError, OSError):
            pass
    stem = path.stem
    candidates = [path.parent / f"{stem}_train.json"]
    if stem.endswith("_last"):
        candidates.append(path.parent / f"{stem[:-5]}_train.json")
    m = re.fullmatch(r"(.+)_checkpoints", path.parent.name)
    if m:
        candidates.append(path.parent.parent / f"{m.group(1)}_train.json")
    return next((c for c in candidates if c.is_file()), None)


def policy_env_kwargs(path: str | os.PathLike[str]) -> tuple[dict[str, Any], Path | None]:
    """The ``gym.make(ENV_ID, ...)`` arguments a model was trained with (the dynamic env's
    defaults spelled out when it was ``MLBWarehouseDynamic-v0``) and the file they come
    from; ``({}, None)`` when there is no side file."""
    import json

    side = policy_side_file(Path(path))
    if side is None:
        return {}, None
    env = json.loads(side.read_text()).get("env", {})
    kwargs = dict(env.get("kwargs", {}))
    if "Dynamic" in str(env.get("id", "")):
        from .. import DYNAMIC_DEFAULTS

        kwargs = {**DYNAMIC_DEFAULTS, **kwargs}
    return kwargs, side


def check_policy_env(model: Any, env: Any, path: str | os.PathLike[str],
                     env_kwargs: dict[str, Any], side: Path | None) -> None:
    """One-line ``ValueError`` when ``model`` (an SB3 model) cannot take ``env``'s
    observations, naming both shapes, the env arguments and the trained ones."""
    want = tuple(model.observation_space.shape or ())
    got = tuple(env.observation_space.shape or ())
    if want == got:
        return
    shown = ", ".join(f"{k}={v!r}" for k, v in sorted(env_kwargs.items())) or "defaults"
    origin = (f"it was trained with {_policy_kwargs_text(side)} ({side.name})" if side
              else "no side file says what it was trained with")
    raise ValueError(f"policy {Path(path).name} takes observations of shape {want} but "
                     f"the env ({shown}) gives {got}; {origin}")


def _policy_kwargs_text(side: Path) -> str:
    import json

    env = json.loads(side.read_text()).get("env", {})
    kw = ", ".join(f"{k}={v!r}" for k, v in sorted(env.get("kwargs", {}).items()))
    return f"{env.get('id', '?')}({kw})"


def resolve_policy_env(path: str | os.PathLike[str], given: dict[str, Any],
                       default_layout: str) -> dict[str, Any]:
    """The env arguments to run the policy at ``path`` with: those it was trained with
    (from its card or ``_train.json``), overridden by ``given``; checked against the
    policy's observation shape (a one-line ``ValueError`` on a mismatch)."""
    import gymnasium as gym

    trained, side = policy_env_kwargs(path)
    kwargs = {**trained, **given}
    kwargs.setdefault("layout", default_layout)
    policy = load_policy(path, kwargs)
    env = gym.make(ENV_ID, **kwargs)
    try:
        check_policy_env(policy.model, env, path, kwargs, side)
    finally:
        env.close()
    return kwargs
