"""RLlib glue: the env ids under their plain names and an ``is_success`` metric.

Importing this module (Ray with RLlib installed) registers ``MLBWarehouse-v0`` and
``MLBWarehouseDynamic-v0`` with :func:`ray.tune.registry.register_env`, so that
``PPOConfig().environment("MLBWarehouse-v0")`` works on every env runner: a runner
process has not imported :mod:`mlb_nav_env`, so ``gymnasium.make`` there would not know
the id (RLlib then fails on the driver with an ``IndexError`` that hides the runner's
``NameNotFound``). The ``env_config`` dict is passed to ``gymnasium.make`` as keyword
arguments.

:class:`SuccessMetrics` logs ``is_success`` and ``collision`` (the share of the episodes
that reached the goal or collided, over the last 100 episodes of each runner) into
``result["env_runners"]``.

Examples
--------
>>> from ray.rllib.algorithms.ppo import PPOConfig  # doctest: +SKIP
>>> from mlb_nav_env.rllib import SuccessMetrics  # doctest: +SKIP
>>> cfg = (PPOConfig().environment("MLBWarehouse-v0", env_config={"layout": "open"})
...        .callbacks(SuccessMetrics))  # doctest: +SKIP
"""

from __future__ import annotations

from typing import Any

try:  # RLlib is an optional extra with its own gymnasium pin (see docs/ray.md)
    from ray.rllib.callbacks.callbacks import RLlibCallback
    from ray.tune.registry import register_env
except ImportError as e:  # the module still imports (docs, doctests); its API says why not
    _MISSING: ImportError | None = e
    RLlibCallback = object  # type: ignore[assignment,misc]
else:
    _MISSING = None

__all__ = ["ENV_IDS", "SuccessMetrics", "make_env", "register"]

ENV_IDS = ("MLBWarehouse-v0", "MLBWarehouseDynamic-v0")


def make_env(env_id: str, env_config: Any = None) -> Any:
    """``gymnasium.make(env_id, **env_config)`` after importing :mod:`mlb_nav_env` (which
    registers the ids with gymnasium in this process)."""
    import gymnasium as gym

    import mlb_nav_env  # noqa: F401  (registers the ids)

    return gym.make(env_id, **dict(env_config or {}))


class _Creator:
    """A picklable env creator for one id (Ray ships it to the runners)."""

    def __init__(self, env_id: str) -> None:
        self.env_id = env_id

    def __call__(self, env_config: Any) -> Any:
        return make_env(self.env_id, env_config)


def _require_rllib() -> None:
    if _MISSING is not None:
        raise ImportError(f"mlb_nav_env.rllib needs Ray with RLlib ({_MISSING}): pip install "
                          "'mlb-nav-env[rllib]' in a venv of its own (make install-rllib)")


def register() -> None:
    """Register :data:`ENV_IDS` with Ray Tune's env registry (done on import when RLlib is
    installed)."""
    _require_rllib()
    for env_id in ENV_IDS:
        register_env(env_id, _Creator(env_id))


class SuccessMetrics(RLlibCallback):
    """Log each finished episode's ``is_success`` and ``collision`` (from its last info)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        _require_rllib()
        super().__init__(*args, **kwargs)

    def on_episode_end(self, *, episode: Any, metrics_logger: Any = None,
                       **kwargs: Any) -> None:
        if metrics_logger is None:
            return
        info = episode.get_infos(-1) or {}
        for key in ("is_success", "collision"):
            metrics_logger.log_value(key, float(bool(info.get(key, False))), reduce="mean",
                                     window=100)


if _MISSING is None:
    register()
