"""Where the moving agents' compiled kernels lived; they are :mod:`mlb_nav_env._kernels.agents`
now. This private alias keeps ``from mlb_nav_env import _agent_kernels`` working."""

from ._kernels.agents import (
    A_BACKWARDS,
    A_BLOCKED,
    A_DIR,
    A_HALF_LENGTH,
    A_HALF_WIDTH,
    A_ROUTE_END,
    A_ROUTE_START,
    A_S,
    A_SEG,
    A_SHAPE,
    A_SPEED,
    A_THETA,
    A_V,
    A_WAIT,
    A_X,
    A_Y,
    GIVE_WAY,
    N_AGENT,
    SHAPE_DISC,
    SHAPE_RECT,
    STOP_GAP,
    TURN_RATE,
    disc_overlaps_agent,
    footprints,
    hits_agent,
    move_agents,
    ray_to_agent,
    ray_to_agents,
)

__all__ = [
    "A_BACKWARDS", "A_BLOCKED", "A_DIR", "A_HALF_LENGTH", "A_HALF_WIDTH", "A_ROUTE_END",
    "A_ROUTE_START", "A_S", "A_SEG", "A_SHAPE", "A_SPEED", "A_THETA", "A_V", "A_WAIT", "A_X",
    "A_Y", "GIVE_WAY", "N_AGENT", "SHAPE_DISC", "SHAPE_RECT", "STOP_GAP", "TURN_RATE",
    "disc_overlaps_agent", "footprints", "hits_agent", "move_agents", "ray_to_agent",
    "ray_to_agents",
]
