"""The fleet as a PettingZoo ``AECEnv``: PettingZoo's parallel-to-AEC conversion of
:class:`~mlb_nav_env.fleet.env.FleetEnv`, with its standard wrappers."""

from __future__ import annotations

from typing import Any

from pettingzoo.utils import wrappers
from pettingzoo.utils.conversions import parallel_to_aec

from .env import FleetEnv

__all__ = ["aec_env"]


def aec_env(render_mode: str | None = None, **kwargs: Any) -> Any:
    """An ``AECEnv`` over ``FleetEnv(render_mode, **kwargs)``: each robot's action is
    collected in turn and the world steps once every robot has acted."""
    env = parallel_to_aec(FleetEnv(render_mode=render_mode, **kwargs))
    env = wrappers.AssertOutOfBoundsWrapper(env)
    return wrappers.OrderEnforcingWrapper(env)
