"""Write ``contact_states.npz``: the two contact cases of issue 16, a few steps before
contact, with the controller and the stack as they were (no safety check, marks kept for
good, no recoveries). Run from the tree root (PYTHONPATH=.):
``python tests/mlb_nav_env/data/make_contact_states.py``."""

from pathlib import Path

import gymnasium as gym
import numpy as np

import mlb_nav_env
from mlb_nav_env import _kernels as K

CASES = (("head_on", 10, "full", 777023, 10), ("turn_in", 10, "partial", 777043, 5))
ROBOT = [K.S_X, K.S_Y, K.S_THETA, K.S_V, K.S_W]


def main() -> None:
    out = {}
    for name, agents, knowledge, seed, back in CASES:
        env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, dynamic_obstacles=agents,
                       map_knowledge=knowledge, mark_persistence=0, recovery=False)
        policy = mlb_nav_env.PurePursuit.for_env(env, safe=False)
        world = env.unwrapped.world
        obs, info = env.reset(seed=seed)
        history = []
        while True:
            history.append((world.state[ROBOT].copy(), world.agents.state.copy(),
                            np.array(world.path.points)))
            obs, _, terminated, truncated, info = env.step(policy(obs))
            if terminated or truncated:
                break
        if not info["collided_with_agent"]:
            raise RuntimeError(f"{name}: seed {seed} no longer ends in contact")
        robot, agent_state, path = history[-back]
        out[f"{name}_meta"] = np.array([agents, seed, world.agent_hit])
        out[f"{name}_knowledge"] = np.array(knowledge)
        out[f"{name}_robot"] = robot
        out[f"{name}_agents"] = agent_state
        out[f"{name}_path"] = path
    np.savez_compressed(Path(__file__).with_name("contact_states.npz"), **out)


if __name__ == "__main__":
    main()
