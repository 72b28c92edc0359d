"""Write ``contact_states.npz``: the two contact cases of issue 16, a few steps before
contact: the robot's state, every agent's state and route, and the robot's path. The
file in the tree was written by the code the cases were found with (commit fb9e512:
``git archive fb9e512 | tar -x -C /tmp/base``, then from /tmp/base with PYTHONPATH=.
``python <this file>``); with later code the stack's old behaviour is asked for (no
safety check, marks kept for good, no recoveries), but the agents' routes differ."""

from pathlib import Path

import gymnasium as gym
import numpy as np

import mlb_nav_env
from mlb_nav_env import _kernels as K

CASES = (("head_on", 10, "full", 777023, 10), ("turn_in", 10, "partial", 777043, 5))
ROBOT = [K.S_X, K.S_Y, K.S_THETA, K.S_V, K.S_W]
OUT = Path(__file__).resolve().with_name("contact_states.npz")


def main() -> None:
    out = {}
    for name, agents, knowledge, seed, back in CASES:
        try:
            env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, dynamic_obstacles=agents,
                           map_knowledge=knowledge, mark_persistence=0, recovery=False)
            policy = mlb_nav_env.PurePursuit.for_env(env, safe=False)
        except TypeError:  # the code of fb9e512: that is how it was
            env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, dynamic_obstacles=agents,
                           map_knowledge=knowledge)
            policy = mlb_nav_env.PurePursuit.for_env(env)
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
        out[f"{name}_route_points"] = world.agents.route_points
        out[f"{name}_route_pauses"] = world.agents.route_pauses
        out[f"{name}_kinds"] = np.array(world.agents.kinds)
    np.savez_compressed(OUT, **out)


if __name__ == "__main__":
    main()
