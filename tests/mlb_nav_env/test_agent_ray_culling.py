"""The lidar's agent culling: rays tested only against the agents within reach give
exactly the ranges of rays tested against every agent (and every culled agent lies
wholly beyond the reach)."""

from __future__ import annotations

import math

import numpy as np
from test_dynamic import random_agent

from mlb_nav_env._kernels import agents as AK


def test_culled_rays_equal_rays_against_every_agent(rng):
    for _ in range(200):
        agents = np.stack([random_agent(rng) for _ in range(int(rng.integers(1, 12)))])
        agents[:, AK.A_X] = rng.uniform(-8, 8, len(agents))
        agents[:, AK.A_Y] = rng.uniform(-8, 8, len(agents))
        x, y = rng.uniform(-3, 3, 2)
        reach = float(rng.uniform(0.5, 6.0))
        bounds = AK.agent_bounds(agents)
        near = np.empty(len(agents), np.int64)
        n = AK.agents_within(agents, bounds, x, y, reach, near)
        far = sorted(set(range(len(agents))) - set(near[:n].tolist()))
        for i in far:  # every culled agent lies wholly beyond the reach
            assert math.hypot(agents[i, AK.A_X] - x, agents[i, AK.A_Y] - y) > reach + bounds[i]
        for ang in rng.uniform(-math.pi, math.pi, 16):
            dx, dy = math.cos(ang), math.sin(ang)
            limit = float(rng.uniform(0.1, reach))
            want = min([limit] + [AK.ray_to_agent(x, y, dx, dy, a) for a in agents])
            assert AK.ray_to_agents_among(x, y, dx, dy, agents, bounds, near, n, limit) == want
            assert AK.ray_to_agents(x, y, dx, dy, agents, limit) == want
