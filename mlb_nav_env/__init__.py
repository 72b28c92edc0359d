"""The Gymnasium environment ``MLBWarehouse-v0``: a warehouse robot follows MLB A* waypoints.

>>> import gymnasium as gym, mlb_nav_env
>>> env = gym.make("MLBWarehouse-v0", layout="open")
>>> obs, info = env.reset(seed=0)
>>> obs.shape, info["planner"]
((37,), 'mlb_astar')
"""

from gymnasium.envs.registration import register, registry

from .agents import Agents
from .config import EnvConfig, MapKnowledge, ObservationMode
from .controllers import PurePursuit
from .env import MLBWarehouseEnv
from .episodes import Episode, Evaluation, evaluate, rollout, save_frames
from .navigation import Navigator

__all__ = [
    "DYNAMIC_DEFAULTS",
    "DYNAMIC_ENV_ID",
    "ENV_ID",
    "MAX_EPISODE_STEPS",
    "Agents",
    "EnvConfig",
    "Episode",
    "Evaluation",
    "MLBWarehouseEnv",
    "MapKnowledge",
    "Navigator",
    "ObservationMode",
    "PurePursuit",
    "dynamic_imitation",
    "evaluate",
    "fleet",
    "jobs",
    "navigation",
    "rllib",
    "rollout",
    "save_frames",
    "scenes",
    "viewer",
]

ENV_ID = "MLBWarehouse-v0"
#: The dynamic, partially known warehouse: moving agents, pallets, replanning.
DYNAMIC_ENV_ID = "MLBWarehouseDynamic-v0"
#: Default time limit [steps]: 200 s at dt = 0.1 s, twice what the scripted controller
#: needs on the longest trips of the 50 m x 30 m layouts.
MAX_EPISODE_STEPS = 2000
#: What ``MLBWarehouseDynamic-v0`` sets (any can be overridden by name).
DYNAMIC_DEFAULTS = {
    "dynamic_obstacles": 10,
    "pallets": 4,
    "map_knowledge": "static_only",
    "replanning": True,
    "n_rays": 32,
}

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="mlb_nav_env.env:MLBWarehouseEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )
if DYNAMIC_ENV_ID not in registry:
    register(
        id=DYNAMIC_ENV_ID,
        entry_point="mlb_nav_env.env:MLBWarehouseEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
        kwargs=DYNAMIC_DEFAULTS,
    )
