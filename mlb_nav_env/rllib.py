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

The fleet (:func:`mlb_nav_env.fleet.parallel_env`, a PettingZoo ``ParallelEnv``) is
registered as :data:`FLEET_ID` through RLlib's ``ParallelPettingZooEnv``: a multi-agent
env, one agent per robot, ``env_config`` holding the fleet's arguments. Map every robot
to one policy with :func:`shared_policy` (parameter sharing) and log the fleet's
throughput and contacts with :class:`FleetMetrics`.

Examples
--------
>>> from ray.rllib.algorithms.ppo import PPOConfig  # doctest: +SKIP
>>> from mlb_nav_env.rllib import SuccessMetrics  # doctest: +SKIP
>>> cfg = (PPOConfig().environment("MLBWarehouse-v0", env_config={"layout": "open"})
...        .callbacks(SuccessMetrics))  # doctest: +SKIP
>>> from mlb_nav_env.rllib import FLEET_ID, SHARED_POLICY, FleetMetrics, shared_policy
>>> cfg = (PPOConfig().environment(FLEET_ID, env_config={"robots": 4})
...        .multi_agent(policies={SHARED_POLICY}, policy_mapping_fn=shared_policy)
...        .callbacks(FleetMetrics))  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

try:  # RLlib is an optional extra with its own gymnasium pin (see docs/ray.md)
    from ray.rllib.callbacks.callbacks import RLlibCallback
    from ray.tune.registry import register_env
except ImportError as e:  # the module still imports (docs, doctests); its API says why not
    _MISSING: ImportError | None = e
    RLlibCallback = object  # type: ignore[assignment,misc]
else:
    _MISSING = None

__all__ = ["ENV_IDS", "FLEET_ID", "FLEET_METRICS", "SHARED_POLICY", "FleetMetrics",
           "SuccessMetrics", "fleet_episode_metrics", "make_env", "make_fleet_env",
           "register", "shared_policy"]

ENV_IDS = ("MLBWarehouse-v0", "MLBWarehouseDynamic-v0")
#: The fleet's id with RLlib (its PettingZoo name): a multi-agent env, one agent a robot.
FLEET_ID = "mlb_fleet_v0"
#: The one policy (RLModule) every robot maps to under :func:`shared_policy`.
SHARED_POLICY = "shared"
#: What :class:`FleetMetrics` logs per finished episode, each summed over the robots:
#: tasks delivered, picks made, and contacts with a robot, a shelf or a moving agent (a
#: robot-robot contact counts once for each robot in it).
FLEET_METRICS = {"tasks": "tasks_done", "picks": "picks_done",
                 "robot_contacts": "collisions_robot", "shelf_contacts": "collisions_shelf",
                 "agent_contacts": "collisions_agent"}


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


def make_fleet_env(env_config: Any = None) -> Any:
    """The fleet, ``mlb_nav_env.fleet.parallel_env(**env_config)``, as an RLlib
    ``MultiAgentEnv`` (``ParallelPettingZooEnv``)."""
    _require_rllib()
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv

    from mlb_nav_env import fleet

    return ParallelPettingZooEnv(fleet.parallel_env(**dict(env_config or {})))


def shared_policy(agent_id: Any, episode: Any = None, **kwargs: Any) -> str:
    """RLlib's ``policy_mapping_fn`` for parameter sharing: every robot ->
    :data:`SHARED_POLICY`."""
    return SHARED_POLICY


def fleet_episode_metrics(infos: Mapping[str, Mapping[str, Any]]) -> dict[str, float]:
    """:data:`FLEET_METRICS` from the fleet's last per-robot ``infos`` of an episode (the
    counters are totals since reset), each summed over the robots."""
    if not isinstance(infos, Mapping) or not infos:
        raise ValueError("infos must be a non-empty dict of the robots' info dicts")
    out = {}
    for name, key in FLEET_METRICS.items():
        try:
            out[name] = float(sum(info[key] for info in infos.values()))
        except (KeyError, TypeError):
            raise ValueError(f"every robot's info needs {key!r} (is this the fleet env?)"
                             ) from None
    return out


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
    register_env(FLEET_ID, make_fleet_env)


class _EpisodeMetrics(RLlibCallback):
    """Log :meth:`values` of each finished episode (mean over the last 100 per runner)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        _require_rllib()
        super().__init__(*args, **kwargs)

    def values(self, last_infos: Any) -> dict[str, float]:
        raise NotImplementedError

    def on_episode_end(self, *, episode: Any, metrics_logger: Any = None,
                       **kwargs: Any) -> None:
        if metrics_logger is None:
            return
        for name, value in self.values(episode.get_infos(-1) or {}).items():
            metrics_logger.log_value(name, value, reduce="mean", window=100)


class SuccessMetrics(_EpisodeMetrics):
    """Log each finished episode's ``is_success`` and ``collision`` (from its last info)."""

    def values(self, last_infos: Any) -> dict[str, float]:
        return {key: float(bool(last_infos.get(key, False)))
                for key in ("is_success", "collision")}


class FleetMetrics(_EpisodeMetrics):
    """Log :data:`FLEET_METRICS` of each finished fleet episode (from its last infos,
    one per robot)."""

    def values(self, last_infos: Any) -> dict[str, float]:
        return fleet_episode_metrics(last_infos) if last_infos else {}


if _MISSING is None:
    register()
