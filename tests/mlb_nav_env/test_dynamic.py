"""The dynamic, partially known warehouse: moving agents (collisions, lidar, seeding,
motion), pallets and map knowledge, the navigation stack's replanning, the registered
MLBWarehouseDynamic-v0 under the checkers, and its frames."""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from scipy.sparse.csgraph import dijkstra

import mlb_nav_env
import planners
from mlb_nav_env import _kernels as K
from mlb_nav_env._kernels import agents as AK
from mlb_nav_env.agents import Agents, rect_cells, spawn_agents
from planners import LocalCostmap

DYN = mlb_nav_env.DYNAMIC_ENV_ID


def make(**kw):
    return gym.make(DYN, **kw)


def agent_row(x, y, theta, shape, hl, hw):
    a = np.zeros(AK.N_AGENT)
    a[[AK.A_X, AK.A_Y, AK.A_THETA, AK.A_SHAPE, AK.A_HALF_LENGTH, AK.A_HALF_WIDTH]] = (
        x, y, theta, shape, hl, hw)
    return a


def inside_agent(px, py, a):
    """Plain reference: is the point inside the agent's footprint (closed)?"""
    dx, dy = px - a[AK.A_X], py - a[AK.A_Y]
    if a[AK.A_SHAPE] == AK.SHAPE_DISC:
        return dx * dx + dy * dy <= a[AK.A_HALF_LENGTH] ** 2
    c, s = math.cos(a[AK.A_THETA]), math.sin(a[AK.A_THETA])
    return (abs(c * dx + s * dy) <= a[AK.A_HALF_LENGTH]
            and abs(-s * dx + c * dy) <= a[AK.A_HALF_WIDTH])


def random_agent(rng):
    shape = AK.SHAPE_DISC if rng.random() < 0.5 else AK.SHAPE_RECT
    hl = rng.uniform(0.2, 1.0)
    hw = hl if shape == AK.SHAPE_DISC else rng.uniform(0.2, 0.6)
    return agent_row(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-math.pi, math.pi),
                     shape, hl, hw)


# -- collision and lidar against plain references ---------------------------------------
def test_disc_overlap_matches_sampling_the_robot_disc(rng):
    for _ in range(300):
        a = random_agent(rng)
        x, y, r = rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5), rng.uniform(0.1, 0.5)
        got = AK.disc_overlaps_agent(x, y, r, a)
        # Reference: the nearest footprint point, found by a fine polar sampling of the disc.
        t = np.linspace(0, 2 * math.pi, 180, endpoint=False)
        rad = np.linspace(0, r * (1 - 1e-6), 40)
        px = x + np.outer(rad, np.cos(t)).ravel()
        py = y + np.outer(rad, np.sin(t)).ravel()
        want = any(inside_agent(u, v, a) for u, v in zip(px, py, strict=True))
        if want != got:  # only a sliver at the very edge may disagree with sampling
            margin = 0.02
            assert AK.disc_overlaps_agent(x, y, r + margin, a) and not AK.disc_overlaps_agent(
                x, y, max(r - margin, 0.0), a)


def test_rays_hit_agent_outlines_as_a_ray_march_does(rng):
    for _ in range(300):
        a = random_agent(rng)
        ang = rng.uniform(-math.pi, math.pi)
        dx, dy = math.cos(ang), math.sin(ang)
        x, y = rng.uniform(-3, 3), rng.uniform(-3, 3)
        got = AK.ray_to_agent(x, y, dx, dy, a)
        ts = np.arange(0, 8, 0.001)
        hit = [t for t in ts if inside_agent(x + t * dx, y + t * dy, a)]
        if not hit:
            assert got == math.inf or got > 7.99
        else:
            assert got == pytest.approx(hit[0], abs=0.0015)
        agents = np.stack([a, random_agent(rng)])
        nearest = min(AK.ray_to_agent(x, y, dx, dy, b) for b in agents)
        assert AK.ray_to_agents(x, y, dx, dy, agents, 4.0) == pytest.approx(min(nearest, 4.0))


def test_footprint_cells_are_the_cells_whose_centres_lie_in_a_grown_footprint(rng):
    res, origin, shape = 0.1, (-1.5, -1.2), (30, 36)
    for _ in range(30):
        agents = np.stack([random_agent(rng) for _ in range(3)])
        pad = float(rng.choice([0.0, 0.05, 0.2]))
        got = AK.footprints(agents, pad, res, *origin, *shape)
        got = {tuple(c) for c in got.tolist()}
        want = set()
        for r in range(shape[0]):
            for c in range(shape[1]):
                px, py = origin[0] + (c + 0.5) * res, origin[1] + (r + 0.5) * res
                for a in agents:
                    grown = a.copy()
                    if a[AK.A_SHAPE] == AK.SHAPE_DISC:
                        grown[AK.A_HALF_LENGTH] += pad
                        if inside_agent(px, py, grown):
                            want.add((r, c))
                    else:  # distance to the rectangle <= pad
                        cs, sn = math.cos(a[AK.A_THETA]), math.sin(a[AK.A_THETA])
                        dx, dy = px - a[AK.A_X], py - a[AK.A_Y]
                        lx = max(abs(cs * dx + sn * dy) - a[AK.A_HALF_LENGTH], 0.0)
                        ly = max(abs(-sn * dx + cs * dy) - a[AK.A_HALF_WIDTH], 0.0)
                        if math.hypot(lx, ly) <= pad + 1e-12:
                            want.add((r, c))
        assert got == want


def test_driving_into_a_standing_agent_ends_the_episode_as_a_collision_with_it():
    env = make(dynamic_obstacles=0, pallets=0, replanning=False, layout="open")
    obs, info = env.reset(seed=3)
    world = env.unwrapped.world
    x, y, th = world.pose
    # A person stands 1 m straight ahead; the route is a single point: it never moves.
    ahead = (x + math.cos(th), y + math.sin(th))
    person = agent_row(*ahead, 0.0, AK.SHAPE_DISC, 0.3, 0.3)
    person[[AK.A_ROUTE_START, AK.A_ROUTE_END, AK.A_DIR]] = 0, 1, 1
    world.agents = Agents(person[None].copy(), np.array([ahead, ahead]), np.zeros(2),
                          ("person",))
    world.follow(world.path)  # the kernels read the new agents
    assert obs.shape == env.observation_space.shape
    lidar = world.ranges[0]  # the first ray looks straight ahead: hits the person
    assert lidar == pytest.approx(1.0 - 0.3, abs=1e-9)
    for _ in range(60):
        _, _, terminated, _, info = env.step(np.array([1.0, 0.0]))
        if terminated:
            break
    assert terminated and info["collision"] and info["collided_with_agent"]
    assert not info["is_success"] and info["reward_collision"] < 0
    gap = math.hypot(world.pose[0] - ahead[0], world.pose[1] - ahead[1])
    assert gap < 0.6  # the discs (0.3 + 0.3 m) overlap
    assert gap > 0.6 - 1.2 * 0.1 - 1e-9  # and the collision was caught at the first step


# -- agents: seeding, motion, footprints ------------------------------------------------
def test_the_same_seed_gives_the_same_agent_routes_and_motion():
    runs = []
    for _ in range(2):
        env = make(layout="open")
        env.reset(seed=11)
        world = env.unwrapped.world
        routes = [world.agents.route(i).copy() for i in range(len(world.agents))]
        for _ in range(100):
            env.step(np.array([-1.0, 0.0]))  # the robot stands
        runs.append((routes, world.agents.state.copy(), world.agents.kinds))
    (r0, s0, k0), (r1, s1, k1) = runs
    assert len(r0) == 10 and k0 == k1
    for a, b in zip(r0, r1, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(s0, s1)
    env = make(layout="open")
    env.reset(seed=12)
    other = [env.unwrapped.world.agents.route(i) for i in range(10)]
    assert any(len(a) != len(b) or not np.array_equal(a, b)
               for a, b in zip(r0, other, strict=True))


def test_agents_keep_off_shelves_drive_at_their_speeds_and_pause_and_turn():
    env = make(layout="thesis", dynamic_obstacles=12, pallets=2)
    env.reset(seed=5)
    world = env.unwrapped.world
    scene = world.scene
    agents = world.agents
    speeds = agents.state[:, AK.A_SPEED]
    assert ((speeds >= 0.3) & (speeds <= 1.5)).all()
    assert set(agents.kinds) == {"person", "forklift"}
    res, origin = scene.resolution, scene.origin
    start = agents.state[:, [AK.A_X, AK.A_Y]].copy()
    headings = [agents.state[:, AK.A_THETA].copy()]
    stood = np.zeros(len(agents), bool)
    for _ in range(600):  # 60 s: routes between fixed anchors have long straight legs
        env.step(np.array([-1.0, 0.0]))  # the robot stands still at its start
        headings.append(agents.state[:, AK.A_THETA].copy())
        stood |= agents.state[:, AK.A_V] == 0.0
        cells = agents.footprint_cells(res, origin, world.occupancy.shape)
        assert not world.occupancy[cells[:, 0], cells[:, 1]].any()  # off shelves, pallets
        v = agents.state[:, AK.A_V]
        assert ((v == 0.0) | np.isclose(v, agents.state[:, AK.A_SPEED])).all()
    moved = np.hypot(*(agents.state[:, [AK.A_X, AK.A_Y]] - start).T)
    assert (moved > 1.0).sum() >= 10  # they travel...
    assert stood.all()  # ...stop (pauses, turns)...
    turned = np.abs(np.diff(np.unwrap(np.array(headings), axis=0), axis=0)).sum(axis=0)
    assert (turned > 1.0).sum() >= 10  # ...and turn


def test_an_agent_stops_for_the_robot_in_its_way_then_turns_back():
    # A corridor along x; the robot stands at x = 5, a person walks at it from x = 1.
    route = np.array([[1.0, 1.0], [9.0, 1.0], [1.0, 1.0]])
    a = agent_row(1.0, 1.0, 0.0, AK.SHAPE_DISC, 0.3, 0.3)
    a[[AK.A_SPEED, AK.A_ROUTE_START, AK.A_ROUTE_END, AK.A_DIR]] = 1.0, 0, 2, 1
    agents = a[None].copy()
    xs = []
    for _ in range(80):
        AK.move_agents(agents, route, np.zeros(3), 5.0, 1.0, 0.3, 0.1)
        xs.append(agents[0, AK.A_X])
    xs = np.array(xs)
    front = 5.0 - (0.3 + AK.STOP_GAP + 0.3)  # where its centre must stop
    assert xs.max() <= front + 1.0 * 0.1 + 1e-9
    assert xs.max() >= front - 1e-9
    assert agents[0, AK.A_DIR] == -1 and xs[-1] < xs.max() - 1.0  # gave way: went back


# -- pallets and map knowledge --------------------------------------------------------
@pytest.mark.parametrize("knowledge", ["full", "static_only", "partial"])
def test_map_knowledge_decides_what_the_robot_knows_at_reset(knowledge):
    env = make(layout="thesis", map_knowledge=knowledge, dynamic_obstacles=3, pallets=4)
    env.reset(seed=2)
    u = env.unwrapped
    world, lc = u.world, u.navigator.local
    scene = world.scene
    pallet = np.concatenate([rect_cells(p, scene.resolution, scene.origin,
                                        scene.occupancy.shape) for p in world.pallets])
    assert len(world.pallets) >= 1 and world.occupancy[pallet[:, 0], pallet[:, 1]].all()
    # The object areas' cells that no other shelf covers.
    others = replace(scene.layout, shelves=tuple(
        s for s in scene.shelves if s.kind.name != "OBJECT_AREA")).to_occupancy(scene.resolution)
    area = np.argwhere(scene.occupancy.astype(bool) & ~others)
    assert len(area) > 100
    known_pallets = lc.known[pallet[:, 0], pallet[:, 1]]
    known_area = lc.known[area[:, 0], area[:, 1]]
    if knowledge == "partial":
        assert not known_pallets.any() and not known_area.any()
    else:
        assert known_pallets.all() and known_area.all()
    assert (lc.known <= world.occupancy.astype(bool)).all()  # nothing imagined


def test_the_lidar_discovers_an_unknown_pallet_and_the_robot_goes_round_it():
    env = make(layout="thesis", map_knowledge="partial", dynamic_obstacles=0, pallets=4)
    policy = mlb_nav_env.PurePursuit.for_env(env)
    for seed in range(6):
        obs, info = env.reset(seed=seed)
        u = env.unwrapped
        first = u.reference_path.points
        while True:
            obs, _, terminated, truncated, info = env.step(policy(obs))
            if terminated or truncated:
                break
        lc = u.navigator.local
        found = lc.occupancy & ~lc.known & u.world.occupancy.astype(bool)
        if found.any() and u.navigator.stats.blocked:
            assert info["is_success"], seed
            assert not np.array_equal(first, u.reference_path.points)
            return
    pytest.fail("no episode met a pallet on its path")


# -- the local costmap's added obstacles ------------------------------------------------
def test_inscribed_band_adds_only_impassable_cells_over_the_base(rng):
    infl = planners.ThesisInflation(radius=5, inscribed_radius=0.25)
    occ = np.zeros((40, 60), bool)
    occ[10:14, 10:40] = True
    base = planners.Costmap.from_occupancy(occ, resolution=0.1, inflation=infl)
    lc = LocalCostmap(occ, 0.1, (0.0, 0.0), infl, base=base, band="inscribed", margin=0.1)
    added = planners.ThesisInflation(radius=0, inscribed_radius=0.35)
    for _ in range(10):
        cells = rng.integers([0, 0], [40, 60], size=(int(rng.integers(1, 8)), 2))
        lc.track(cells)
        extra = np.zeros_like(occ)
        extra[cells[:, 0], cells[:, 1]] = True
        extra &= ~occ  # the added obstacles alone get the added band, over the base
        want = np.maximum(base.costs, planners.Costmap.from_occupancy(
            extra, resolution=0.1, inflation=added).costs)
        np.testing.assert_array_equal(lc.costmap.costs, want)
        changed = lc.costmap.costs != base.costs
        assert (lc.costmap.costs[changed] >= planners.INSCRIBED).all()
    lc.track(np.zeros((0, 2), np.int64))  # all gone: back to the base
    np.testing.assert_array_equal(lc.costmap.costs, base.costs)
    assert not lc.replanner.tables_stale


# -- the navigation stack --------------------------------------------------------------
@pytest.mark.parametrize("planner", ["mlb_astar", "dijkstra", "dstar_lite"])
def test_replans_are_optimal_on_the_robot_map_and_keep_the_tables(planner):
    env = make(layout="open", planner=planner, dynamic_obstacles=8, map_knowledge="static_only")
    nav = env.unwrapped.navigator
    checked = []
    search = nav._search

    def checked_search(start):
        result = search(start)
        if len(checked) % 4 == 0:  # the oracle: scipy's Dijkstra on the robot's map now
            cm = nav.local.costmap
            (s0, s1), (g0, g1) = result.path[0], result.path[-1]
            w = cm.shape[1]
            dist = dijkstra(planners.to_csgraph(cm), indices=s0 * w + s1)
            checked.append((result.cost, float(dist[g0 * w + g1])))
        else:
            checked.append((result.cost, None))
        return result

    nav._search = checked_search
    policy = mlb_nav_env.PurePursuit.for_env(env)
    total = 0
    for seed in range(4, 14):  # episodes until enough plans were checked
        checked.clear()
        obs, _ = env.reset(seed=seed)
        for _ in range(200):
            obs, _, terminated, truncated, info = env.step(policy(obs))
            if terminated or truncated:
                break
        assert nav.stats.replans == len(checked) - 1
        for got, want in checked:
            if want is not None:
                assert got == pytest.approx(want, rel=1e-9)
        assert nav.local.replanner.rebuilds == 0 and not nav.local.replanner.tables_stale
        assert info["replans"] == nav.stats.replans
        total += len(checked)
        if total >= 12:
            break
    assert total >= 12


def test_without_replanning_the_first_plan_is_kept():
    env = make(layout="open", replanning=False)
    policy = mlb_nav_env.PurePursuit.for_env(env)
    obs, _ = env.reset(seed=1)
    first = env.unwrapped.reference_path
    for _ in range(100):
        obs, _, terminated, truncated, info = env.step(policy(obs))
        if terminated or truncated:
            break
    assert env.unwrapped.reference_path is first and info["replans"] == 0


def test_scripted_replanning_succeeds_with_ten_agents():
    env = make()  # MLBWarehouseDynamic-v0 as registered: 10 agents, static_only
    policy = mlb_nav_env.PurePursuit.for_env(env)
    ev = mlb_nav_env.evaluate(env, policy, range(10))
    assert ev.success_rate >= 0.8, [(e.seed, e.collision) for e in ev.failures()]


# -- the env under the checkers, bad arguments, frames ---------------------------------
def test_gymnasium_check_env_on_the_dynamic_env():
    env = make(layout="open")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)


def test_sb3_check_env_on_the_dynamic_env():
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = make(layout="open")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env, warn=True)


@pytest.mark.parametrize("kwargs,message", [
    ({"map_knowledge": "some"}, "map_knowledge"),
    ({"dynamic_obstacles": -1}, "dynamic_obstacles"),
    ({"dynamic_obstacles": 2.5}, "dynamic_obstacles"),
    ({"pallets": -2}, "pallets"),
    ({"replanning": "yes"}, "replanning"),
    ({"replan_period": -1.0}, "replan_period"),
    ({"obstacle_margin": float("nan")}, "obstacle_margin"),
    ({"planner": "dstar"}, "unknown planner"),
])
def test_bad_dynamic_arguments_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        make(**kwargs)


def test_spawn_refuses_a_negative_count(rng):
    env = make(layout="open")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="int >= 0"):
        spawn_agents(env.unwrapped.scene, -1, rng)


def test_static_env_is_unchanged_by_the_options():
    env = gym.make(mlb_nav_env.ENV_ID, layout="open")
    assert env.unwrapped.navigator is None
    _, info = env.reset(seed=0)
    assert "replans" not in info and len(env.unwrapped.world.agents) == 0


def test_frames_show_agents_pallets_and_discoveries():
    from mlb_nav_env.rendering.frames import COLOURS

    env = make(layout="thesis", render_mode="rgb_array", map_knowledge="partial")
    policy = mlb_nav_env.PurePursuit.for_env(env)
    obs, _ = env.reset(seed=3)
    for _ in range(60):
        obs, *_ = env.step(policy(obs))
    frame = env.render()
    colours = {tuple(c) for c in frame.reshape(-1, 3)[::7].tolist()}
    for name in ("person", "forklift", "pallet"):
        assert COLOURS[name] in colours, name
    # A discovery where nothing is drawn over it (a real one may lie under the agent the
    # lidar saw): a free cell far from the robot and every agent, marked as an obstacle.
    lc = env.unwrapped.navigator.local
    world = env.unwrapped.world
    free = np.argwhere(~lc.occupancy & ~lc.known)
    xy = planners.cell_to_world(free, lc.resolution, lc.origin)
    others = np.vstack([np.array(world.pose[:2])[None, :], world.agents.xy])
    far = np.min(np.linalg.norm(xy[:, None, :] - others[None, :, :], axis=2), axis=1)
    cell = free[np.argmax(far)]
    assert far.max() > 3.0
    lc.occupancy[cell[0], cell[1]] = True
    frame = env.render()
    (px, py), = env.unwrapped._renderer.to_px(xy[np.argmax(far)][None, :])
    assert tuple(frame[round(py), round(px)]) == COLOURS["discovered"]
    assert K.N_STATE > K.S_AGENT_HIT
