"""The recovering navigation stack of issue 16: the failures seen on held-out seeds, as
seeded episodes of the study's own loop and as saved states, are gone; lidar marks
expire; recovery behaviours run in order, are counted and drive the robot; the safe
controller keeps clear of what it senses."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import mlb_nav_env
import planners
from benchmarks.dynamic import run_task
from mlb_nav_env import _kernels as K
from mlb_nav_env.agents import Agents
from mlb_nav_env.reference import ReferencePath, polyline
from planners import LocalCostmap

DATA = Path(__file__).parent / "data" / "contact_states.npz"
OLD_STACK = {"mark_persistence": 0.0, "recovery": False}  # as the study's figures had it


def study_episode(agents, knowledge, seed, env_kw=None, policy_kw=None):
    return run_task((agents, knowledge, "mlb_astar", seed, 1,
                     {"layout": "random", "resolution": 0.1, **(env_kw or {})},
                     policy_kw or {}))


# -- the seeded failures ----------------------------------------------------------------
@pytest.fixture
def former_search(monkeypatch):
    """MLB A*'s search as it was when these seeds were found: NBA*, then the one-sided
    search. The one-sided default picks other paths among equal-cost ones, so the same
    seeds are other episodes."""
    import weakref

    from mlb_nav_env import agents as agents_module
    from planners import _core

    monkeypatch.setattr(_core, "MLB_STAGES", (("nba", 5), ("uni", None)))
    # The agents' legs are planned once per scene and kept: plan them afresh with this
    # search too (legs that earlier tests planned with today's search made other routes,
    # so the outcome depended on the tests run before), and keep them from later tests.
    monkeypatch.setattr(agents_module, "_KIND_MAPS", weakref.WeakKeyDictionary())


# The issue's seeds (777017, 777035, 777023, 777043) were episodes of the agents' routes
# as they were then (planned at every reset); the routes now come from legs planned once
# per scene, so the same seeds are other episodes. These are the held-out seeds where
# the stack as it was (marks kept for good, no recoveries, no safety check) fails the
# same ways in today's episodes; the original contact cases are replayed from saved
# states below.
# 777062 replaced 777026 when the stack learnt to wait for what moved into its way and to
# keep steady marks longer (the new stack's 777026 became another episode, one that swings
# between two routes among agents; the old stack's is unchanged).
@pytest.mark.usefixtures("former_search")
@pytest.mark.parametrize("seed", [777013, 777062])
def test_stale_marks_no_longer_keep_the_robot_from_the_goal(seed):
    old = study_episode(10, "partial", seed, OLD_STACK, {"safe": False})
    assert old.truncated == 1 and old.failed_replans > 50  # stuck behind stale marks
    new = study_episode(10, "partial", seed)
    assert new.success == 1 and new.collisions == 0


@pytest.mark.usefixtures("former_search")
@pytest.mark.parametrize("seed", [777005, 777052])
def test_no_more_contact_where_the_old_controller_touched_an_agent(seed):
    old = study_episode(10, "partial", seed, OLD_STACK, {"safe": False})
    assert old.agent_collisions == 1
    new = study_episode(10, "partial", seed)
    assert new.collisions == 0 and new.success == 1


# -- the saved states: the safe controller never touches the forklift --------------------
# Written by the code the cases were found with (seeds 777023 and 777043, a few steps
# before contact; see data/make_contact_states.py): the agents' states and routes too.
def _from_saved(name, safe, env_kw=None):
    data = np.load(DATA)
    agents, seed, hit = (int(v) for v in data[f"{name}_meta"])
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, dynamic_obstacles=agents,
                   map_knowledge=str(data[f"{name}_knowledge"]), **(env_kw or {}))
    env.reset(seed=seed)
    u = env.unwrapped
    w = u.world
    w.state[[K.S_X, K.S_Y, K.S_THETA, K.S_V, K.S_W]] = data[f"{name}_robot"]
    w.agents = Agents(np.array(data[f"{name}_agents"]), np.array(data[f"{name}_route_points"]),
                      np.array(data[f"{name}_route_pauses"]),
                      tuple(str(k) for k in data[f"{name}_kinds"]))
    pts, arc = polyline(data[f"{name}_path"])
    w.follow(ReferencePath(pts, arc, "mlb_astar", 0.0, 0.0, 0, 0.0, float(arc[-1])))
    return env, mlb_nav_env.PurePursuit.for_env(env, safe=safe), hit


@pytest.mark.parametrize("name", ["head_on", "turn_in"])
def test_from_the_saved_states_the_safe_controller_makes_no_contact(name):
    # The old controller on the old stack (without recoveries, whose wait for what moved
    # in keeps the plan that the old stack's replans turned), from the same state: contact.
    env, policy, hit = _from_saved(name, safe=False, env_kw=OLD_STACK)
    obs = env.unwrapped._observation()
    for _ in range(40):
        obs, _, terminated, _, info = env.step(policy(obs))
        if terminated:
            break
    assert info["collided_with_agent"] and env.unwrapped.world.agent_hit == hit
    env, policy, hit = _from_saved(name, safe=True)
    w = env.unwrapped.world
    obs = env.unwrapped._observation()
    closest = math.inf
    for _ in range(150):
        obs, _, terminated, truncated, info = env.step(policy(obs))
        a = w.agents.state[hit]
        closest = min(closest, math.hypot(a[0] - w.pose[0], a[1] - w.pose[1]))
        assert not info["collision"]
        if terminated or truncated:
            break
    assert closest < 2.5  # it did come close to that forklift


def test_safe_commands_keep_the_margin_to_a_wall_ahead():
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0)
    policy = mlb_nav_env.PurePursuit.for_env(env)
    cfg = env.unwrapped.config
    rays = policy._rays
    for gap in (0.35, 0.6, 1.0):  # a wall across the way, gap [m] from the robot's edge
        d = cfg.robot_radius + gap
        r = np.where(rays[:, 0] > 1e-9, d / np.maximum(rays[:, 0], 1e-9), np.inf)
        lidar = np.minimum(r / cfg.lidar_range, 1.0)
        for v_now in (0.0, 0.6, 1.2):
            v, _ = policy._safe_command(1.2, 0.0, v_now, 0.0, lidar)
            acc, dt = cfg.max_acceleration, cfg.dt
            # Braking at once from now: how far it still goes (a period at the speed
            # reached, then the ramp down).
            braking = max(v_now - acc * dt, 0.0)
            least = braking * dt + braking ** 2 / (2 * acc)
            v1 = min(v, v_now + acc * dt) if v > v_now else max(v, v_now - acc * dt)
            if least > gap - policy.safety_margin:
                assert v1 == braking, (gap, v_now, v)  # too late to keep the margin: brake
                continue
            travel = v1 * dt + v1 ** 2 / (2 * acc)
            # The stop lies short of the wall by the margin (to a ray's spacing).
            assert travel <= gap - policy.safety_margin + 0.03, (gap, v_now, v)
            assert v > 0.0 or least + 0.3 > gap - policy.safety_margin  # not over-cautious


# -- marks expire, the known map does not ------------------------------------------------
def test_marks_expire_after_their_persistence_and_known_cells_never():
    known = np.zeros((40, 80), bool)
    known[5, 60] = True
    lc = LocalCostmap(known, 0.1, (0.0, 0.0), planners.ThesisInflation(3, 0.2),
                      band="inscribed")
    lc.persistence, lc.steady_persistence = 2.0, 6.0
    pose = (1.05, 2.05, 0.0)
    # t = 0: a hit at 4.05 m on a cell never seen free: a steady mark.
    assert lc.observe(pose, [3.0], [0.0], 4.0, t=0.0) == 1 and lc.marks == 1
    # Out of sight (the ray turned away) it lasts steady_persistence.
    assert lc.observe(pose, [4.0], [math.pi / 2], 4.0, t=5.9) == 0 and lc.marks == 1
    assert lc.observe(pose, [4.0], [math.pi / 2], 4.0, t=6.1) == 1 and lc.marks == 0
    # A cell seen free, then hit: something moved in; it lasts persistence only.
    lc.observe(pose, [4.0], [0.0], 4.0, t=7.0)
    assert lc.observe(pose, [2.0], [0.0], 4.0, t=7.5) == 1 and lc.occupancy[20, 30]
    assert lc.observe(pose, [4.0], [math.pi / 2], 4.0, t=9.4) == 0
    assert lc.observe(pose, [4.0], [math.pi / 2], 4.0, t=9.6) == 1 and lc.marks == 0
    # Costs follow: back to the base's.
    np.testing.assert_array_equal(lc.costmap.costs, planners.Costmap.from_occupancy(
        known, resolution=0.1, inflation=planners.ThesisInflation(3, 0.2)).costs)
    assert lc.occupancy[5, 60]  # known: never cleared
    # Re-seen marks are kept.
    lc.observe(pose, [3.0], [0.0], 4.0, t=10.0)
    for t in np.arange(10.5, 30.0, 0.5):
        lc.observe(pose, [3.0], [0.0], 4.0, t=float(t))
    assert lc.marks == 1


def test_clear_beyond_keeps_the_marks_near_the_robot():
    lc = LocalCostmap(np.zeros((40, 80), bool), 0.1, (0.0, 0.0),
                      planners.ThesisInflation(3, 0.2), band="inscribed")
    angles = np.array([0.0, math.pi / 2, math.pi])
    lc.observe((4.05, 2.05, 0.0), [3.0, 1.0, 2.5], angles, 4.0)
    assert lc.marks == 3
    assert lc.clear_beyond((4.05, 2.05), 2.0) == 2 and lc.marks == 1
    assert lc.occupancy[30, 40]  # the one 1 m away (y = 3.05 m)


# -- recovery behaviours -----------------------------------------------------------------
def test_recoveries_run_in_order_when_the_robot_makes_no_progress():
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0, pallets=0,
                   map_knowledge="partial")
    env.reset(seed=1)
    u = env.unwrapped
    nav = u.navigator
    pose = u.world.pose
    n = u.config.n_rays
    ranges, angles = np.full(n, u.config.lidar_range), u.world.ray_angles
    starts = []
    for i in range(330):  # 33 s standing still (the pose fed is always the same)
        t = 0.1 * i
        was = nav.recovery
        nav.update(t, pose, ranges, angles, 0.0)
        if nav.recovery and nav.recovery != was:
            starts.append((round(t, 1), nav.recovery, nav.command))
    # clear at 5 s (instant), rotate at 10 s for 2.1 s, back up 5 s after it ended for
    # 1.5 s, wait 5 s after that for 3 s; then clear again.
    assert [(t, name) for t, name, _ in starts] == [(10.0, "rotate"), (17.1, "backup"),
                                                      (23.6, "wait")]
    assert [c for *_, c in starts] == [(-1.0, -1.0, 0.0), (-1.0, 0.0, 0.2), (-1.0, 0.0, 0.0)]
    assert nav.stats.recoveries == {"clear": 2, "rotate": 1, "backup": 1, "wait": 1}


def test_a_recovery_drives_the_robot_instead_of_the_action_and_info_counts_it():
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0, pallets=0,
                   map_knowledge="partial", recovery_timeout=2.0)
    env.reset(seed=1)
    w = env.unwrapped.world
    stand = np.array([-1.0, 0.0], np.float32)  # a controller that never moves
    seen = {}
    for _ in range(200):
        x, y, th = w.pose
        _, _, terminated, _, info = env.step(stand)
        name = info["recovery"]
        if name:
            nx, ny, nth = w.pose
            seen.setdefault(name, []).append((nx - x, ny - y, math.remainder(nth - th,
                                                                             2 * math.pi), th))
        assert not terminated
    assert {"rotate", "backup", "wait"} <= set(seen)
    assert any(abs(d[2]) > 0.1 for d in seen["rotate"])  # turned although told not to
    back = [d for d in seen["backup"] if math.hypot(d[0], d[1]) > 1e-3]
    assert back and all(d[0] * math.cos(d[3]) + d[1] * math.sin(d[3]) < 0 for d in back)
    assert info["recovery_clear"] >= 1 and info["recovery_rotate"] >= 1
    assert info["recovery_backup"] >= 1 and info["recovery_wait"] >= 1


def test_the_static_env_has_no_recovery_entries():
    env = gym.make(mlb_nav_env.ENV_ID, layout="open")
    _, info = env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert not any(k.startswith("recovery") for k in info)


def test_episode_clearance_with_pallets_equals_the_whole_grid_transform(rng):
    from mlb_nav_env.knowledge import episode_grids
    from mlb_nav_env.scenes import clearance_field

    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="random", dynamic_obstacles=0)
    for seed in range(4):
        env.reset(seed=seed)
        scene = env.unwrapped.scene
        free = np.argwhere(scene.occupancy == 0)
        cells = free[rng.choice(len(free), 40, replace=False)]
        occ, clr = episode_grids(scene, cells)
        np.testing.assert_array_equal(clr, clearance_field(occ.astype(bool), scene.resolution))


def test_an_episode_depends_only_on_its_seed_not_on_the_episodes_before():
    def trajectory(env, seed, policy=None):
        policy = policy or mlb_nav_env.PurePursuit.for_env(env)
        obs, _ = env.reset(seed=seed)
        out = []
        for _ in range(400):
            obs, reward, terminated, truncated, info = env.step(policy(obs))
            out.append((obs.tobytes(), reward, info["recovery"]))
            if terminated or truncated:
                break
        return out

    kw = {"layout": "random", "map_knowledge": "partial", "dynamic_obstacles": 10,
          "recovery_timeout": 2.0}
    fresh = trajectory(gym.make(mlb_nav_env.DYNAMIC_ENV_ID, **kw), 777013)
    used = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, **kw)
    policy = mlb_nav_env.PurePursuit.for_env(used)  # one controller for every episode
    for seed in (777005, 777026):
        trajectory(used, seed, policy)
    assert trajectory(used, 777013, policy) == fresh


def test_frames_draw_the_recoveries():
    from mlb_nav_env.rendering.frames import COLOURS

    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0, pallets=0,
                   map_knowledge="partial", recovery_timeout=2.0, render_mode="rgb_array")
    env.reset(seed=1)
    stand = np.array([-1.0, 0.0], np.float32)
    drawn = set()
    for _ in range(150):
        _, _, _, _, info = env.step(stand)
        if info["recovery"]:
            frame = env.render()
            colours = {tuple(c) for c in frame.reshape(-1, 3).tolist()}
            if COLOURS[f"recovery_{info['recovery']}"] in colours:
                drawn.add(info["recovery"])
    assert {"rotate", "backup", "wait"} <= drawn
    assert env.unwrapped.navigator.events[0][1] == "clear"


# -- section 3: head-on agents, backing up, the agents in a full-knowledge map ----------
def _head_on(policy, speed, gap0, stop_gap=0.8, half_width=0.45):
    """The robot driving straight at ``speed`` towards a forklift's front (a segment
    ``half_width`` each side of its heading) that drives at it at ``speed`` and stops once
    the robot's disc is within ``stop_gap`` (as agents do); the safe controller's command
    each period. Returns the least gap [m] between the robot's disc and the front."""
    cfg = policy.config
    policy._memory.clear()
    rays = policy._rays
    v_now, gap, least = cfg.max_speed, gap0, gap0
    for _ in range(100):
        d = gap + cfg.robot_radius  # from the robot's centre to the front
        with np.errstate(divide="ignore"):
            r = np.where(rays[:, 0] > 1e-9, d / rays[:, 0], np.inf)
        r = np.where(np.abs(r * rays[:, 1]) <= half_width, r, np.inf)
        lidar = np.minimum(r / cfg.lidar_range, 1.0)
        v, _ = policy._safe_command(cfg.max_speed, 0.0, v_now, 0.0, lidar,
                                    policy._approach(lidar, v_now))
        dv = cfg.max_acceleration * cfg.dt
        v_next = min(max(v, v_now - dv), v_now + dv)
        agent = speed if gap > stop_gap else 0.0
        gap -= 0.5 * (v_now + v_next) * cfg.dt + agent * cfg.dt
        v_now = v_next
        least = min(least, gap)
        if v_now == 0.0 and agent == 0.0:
            break
    return least


@pytest.mark.parametrize("speed", [0.5, 0.84, 1.2, 1.5])
def test_the_safe_controller_stops_short_of_a_forklift_driving_at_it(speed):
    # A property, head-on and straight (the controller before the approach over the whole
    # stop passes it too); the episode that touched a forklift so is the test below.
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0)
    policy = mlb_nav_env.PurePursuit.for_env(env)
    least = _head_on(policy, speed, gap0=env.unwrapped.config.lidar_range - 0.5)
    assert least > 0.0, least


def test_no_contact_in_the_head_on_episode():
    # Seed 777021 (10 agents, full knowledge) at the start of this work: the robot at
    # 1.2 m/s, turning, braked 1.3 m from a forklift coming at 0.84 m/s and touched it
    # after it had stopped.
    cell = study_episode(10, "full", 777021)
    assert cell.collisions == 0 and cell.success == 1


def test_backing_up_needs_a_free_corridor_behind_and_stops_short():
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0, pallets=0,
                   map_knowledge="partial")
    env.reset(seed=1)
    u = env.unwrapped
    nav, cfg = u.navigator, u.config
    angles = u.world.ray_angles
    free = np.full(len(angles), cfg.lidar_range)
    assert nav._rear_gap(free, angles) == math.inf
    back = int(np.argmin(np.abs(np.abs(angles) - math.pi)))
    ranges = free.copy()
    ranges[back] = cfg.robot_radius + 0.3  # straight behind, 0.3 m from the robot's back
    assert nav._rear_gap(ranges, angles) == pytest.approx(0.3, abs=1e-9)
    # A hit behind but beside the corridor (beyond the robot's width) does not count.
    side = np.abs(0.5 * np.sin(angles)) > cfg.robot_radius + 0.05
    ranges = np.where((np.cos(angles) < 0) & side, 0.5, free)
    assert nav._rear_gap(ranges, angles) == math.inf
    # A recovery that would back up with 0.3 m free behind and no room on any side
    # waits instead; one that is backing up stops when something comes within 0.15 m.
    ranges = np.full(len(angles), cfg.robot_radius + 0.3)
    nav._level = 2  # backup is next
    nav._anchor_t = -100.0  # stuck for long
    nav.update(0.0, u.world.pose, ranges, angles, 0.0)
    assert nav.recovery == "wait" and nav.stats.recoveries["backup"] == 0
    nav.recovery, nav.command, nav._level, nav._anchor_t = "", None, 2, -100.0
    nav.update(1.0, u.world.pose, free, angles, 0.0)
    assert nav.recovery == "backup"
    ranges[back] = cfg.robot_radius + 0.1
    nav.update(1.1, u.world.pose, ranges, angles, 0.0)
    assert nav.recovery == "" and nav.command is None


def test_a_backup_without_room_behind_first_turns_its_back_to_the_room():
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0, pallets=0,
                   map_knowledge="partial")
    env.reset(seed=1)
    u = env.unwrapped
    nav, cfg = u.navigator, u.config
    angles = u.world.ray_angles
    # Walled in 0.1 m from its edge on its right (and behind); open on its left.
    ranges = np.where((angles > 1e-9) & (angles < math.pi - 1e-9), cfg.lidar_range,
                      cfg.robot_radius + 0.1)
    assert nav._rear_gap(ranges, angles) < 0.5
    way = nav._roomiest(ranges, angles)
    assert 0.0 < way < math.pi and nav._rear_gap(ranges, angles, way) >= 0.5
    k = int(np.argmin(np.abs(angles - way)))
    back = int(np.argmin(np.abs(np.abs(angles) - math.pi)))
    x, y, th = u.world.pose
    nav._level, nav._anchor_t = 2, -100.0  # backup next, stuck for long
    nav.update(0.0, (x, y, th), ranges, angles, 0.0)
    assert nav.recovery == "backup" and nav.stats.recoveries["backup"] == 1
    assert nav.command[0] == -1.0 and nav.command[2] == 0.0  # turns first, on the spot
    assert nav.command[1] < 0.0  # the short way round (clockwise: the room is left)
    # Turned (its back now to the room; the scan turns with it), it backs up.
    face = th + angles[k] - math.pi
    nav.update(0.1, (x, y, face), np.roll(ranges, back - k), angles, 0.0)
    assert nav.recovery == "backup" and nav.command == (-1.0, 0.0, 0.2)
    # Nowhere to go: None.
    assert nav._roomiest(np.full(len(angles), cfg.robot_radius + 0.1), angles) is None


def test_a_later_backup_moves_away_from_what_is_close():
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0, pallets=0,
                   map_knowledge="partial")
    env.reset(seed=1)
    u = env.unwrapped
    nav, cfg = u.navigator, u.config
    angles = u.world.ray_angles
    # A flat face 0.08 m from its edge on its left (a forklift's end), a wall 0.1 m
    # behind it, open ahead and on its right: the way out is to the right.
    with np.errstate(divide="ignore"):
        left = np.where(np.sin(angles) > 1e-9, (cfg.robot_radius + 0.08) / np.sin(angles),
                        np.inf)
        back = np.where(np.cos(angles) < -1e-9, -(cfg.robot_radius + 0.1) / np.cos(angles),
                        np.inf)
    ranges = np.minimum(np.minimum(left, back), cfg.lidar_range)
    assert nav._rear_gap(ranges, angles) < 0.5
    way = nav._away(ranges, angles)
    assert way is not None and math.sin(way) < -0.5  # to its right, off the face
    assert nav._rear_gap(ranges, angles, way) >= 0.35
    # The first round backs up as before; from the second on, that way and up to 0.8 m.
    x, y, th = u.world.pose
    nav._level, nav._rounds, nav._anchor_t = 2, 2, -100.0
    nav.update(0.0, (x, y, th), ranges, angles, 0.0)
    assert nav.recovery == "backup" and nav._backup_s == pytest.approx(4.0)
    assert nav._face == pytest.approx(math.remainder(th + way - math.pi, 2 * math.pi))
    # Nothing within 0.3 m of its edge: None (the backup picks its way as before).
    assert nav._away(np.full(len(angles), cfg.robot_radius + 0.5), angles) is None


@pytest.mark.parametrize("agents, knowledge, seed", [
    (10, "full", 999136), (10, "static_only", 999085), (10, "partial", 999003),
    (10, "partial", 999046), (20, "partial", 999183)])
def test_the_held_out_deadlocks_at_the_goal_reach_it(agents, knowledge, seed):
    # Held-out seeds (the s7 measurement's failure lists): the robot stood 0.7-1.1 m from
    # the goal for the rest of the 200 s, every recovery run 13-22 times, its backups
    # going nowhere (no room behind) beside what it stood too close to.
    cell = study_episode(agents, knowledge, seed)
    assert cell.success == 1 and cell.collisions == 0


@pytest.mark.xfail(strict=True, reason="not fixed: the forklift's route doubles back on "
                   "itself, so it waits for the robot to leave ahead of it either way")
def test_the_forklift_that_waits_to_turn_lets_the_robot_through():
    # Seed 999138 (10 agents, full): the robot stood 1.28 m from a forklift that needs
    # 1.33 m before it turns, boxed in; its goal lies behind the forklift. Moving away
    # now gets it out of reach of the corners, but the forklift's route (31.95 -> 31.45
    # -> 31.95, 15.35) leads east into the robot both ways, so it stays where it is.
    cell = study_episode(10, "full", 999138)
    assert cell.success == 1 and cell.collisions == 0


def test_the_first_clear_of_a_stuck_spell_keeps_the_steady_marks():
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0, pallets=0,
                   map_knowledge="partial")
    env.reset(seed=1)
    u = env.unwrapped
    nav, cfg = u.navigator, u.config
    lc = nav.local
    x, y, th = u.world.pose
    far = cfg.lidar_range
    # A steady mark 3 m ahead (not seen free for 20 s); a mark of something that moved
    # in 3 m to the left (seen free at 20 s, hit at 21 s).
    lc.observe((x, y, th), [3.0, far], [0.0, math.pi / 2], far, t=20.0)
    lc.observe((x, y, th), [3.0, 3.0], [0.0, math.pi / 2], far, t=21.0)
    assert lc.marks == 2
    behind = (np.array([far]), np.array([math.pi]))  # a scan that sees neither
    # Stuck for long (and stuck again after each behaviour): clear, rotate, backup, wait.
    nav._anchor_t = -100.0
    nav.update(21.1, (x, y, th), *behind, 0.0)
    assert nav.stats.recoveries["clear"] == 1 and lc.marks == 1
    ahead = planners.world_to_cell([x + 3.0 * math.cos(th), y + 3.0 * math.sin(th)],
                                   lc.resolution, lc.origin)
    assert lc.occupancy[tuple(ahead)]  # the steady one is kept
    for t in np.arange(21.2, 60.0, 0.1):
        nav.update(float(t), (x, y, th), *behind, 0.0)
        if nav.stats.recoveries["clear"] == 2:
            break
    # A round of the recoveries later, the second clear drops the steady one too.
    assert nav.stats.recoveries["clear"] == 2 and lc.marks == 0


def test_the_development_seeds_failures_reach_the_goal():
    # 888057 (10 agents, partial): forgot, clearing, the pallet it had turned at 30 m back
    # and drove to it and back until the time was up. 888023 (10 agents, full): stood
    # 1.3 m from the goal for 140 s beside a forklift that waited for it to go before
    # turning (no room behind it to back up).
    for agents, knowledge, seed in ((10, "partial", 888057), (10, "full", 888023)):
        cell = study_episode(agents, knowledge, seed)
        assert cell.success == 1 and cell.collisions == 0, (agents, knowledge, seed)


def test_a_periodic_replan_keeps_a_route_as_good_as_the_new_one():
    # Found on seed 777026 (10 agents, partial; with the controller before its approach
    # rates were taken in the rays' directions now): following every periodic replan's
    # plan, however little it saved, the robot swung between two routes among agents until
    # the time was up (179 replans); keeping its route it arrived. With today's controller
    # that episode arrives either way, so the rule is checked on constructed plans.
    from types import SimpleNamespace

    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0, pallets=0,
                   map_knowledge="partial")
    env.reset(seed=1)
    nav = env.unwrapped.navigator
    pose = env.unwrapped.world.pose
    cells = nav._cells
    rest = float(nav._togo[0])
    assert len(cells) > 60 and rest > 100.0
    other = cells + np.array([30, 0])  # 3 m aside all the way: another route
    gain = max(20.0, 0.1 * rest)  # what another route must save
    assert nav._keeps_route(pose, 0.0, SimpleNamespace(path=other, cost=rest - gain + 0.5))
    assert not nav._keeps_route(pose, 0.0, SimpleNamespace(path=other, cost=rest - gain))
    assert not nav._keeps_route(pose, 0.0, SimpleNamespace(path=cells, cost=rest - 30.0))
    near = cells + np.array([14, 0])  # within 1.5 m: the same route, taken
    assert not nav._keeps_route(pose, 0.0, SimpleNamespace(path=near, cost=rest - 1.0))


def test_a_wall_seen_while_turning_does_not_come_closer():
    # Turning on the spot 0.6 m from a wall: the rays sweep along it and their ranges
    # change, but nothing comes closer. Compared ray by ray (no turn rate given), the
    # wall seemed to approach at up to 1.6 m/s, and the safe check turned the robot the
    # other way, into a shelf corner (seed 888050, 10 agents, static_only).
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0)
    cfg = env.unwrapped.config
    angles = env.unwrapped.world.ray_angles

    def scan(heading):  # a wall 0.6 m ahead of the robot's start heading, across it
        c = np.cos(angles + heading)
        r = np.where(c > 1e-6, 0.6 / np.maximum(c, 1e-6), np.inf)
        return np.minimum(r, cfg.lidar_range) / cfg.lidar_range

    facing = np.abs(angles) < np.radians(50.0)  # the rays that see the wall head-on
    for w in (0.5, 1.0, 1.5):  # [rad/s]
        rates = []
        for given in (w, 0.0):
            policy = mlb_nav_env.PurePursuit.for_env(env)
            policy._approach(scan(0.0), 0.0, given)
            rates.append(policy._approach(scan(w * cfg.dt), 0.0, given))
        assert rates[0][facing].max() == 0.0
        assert rates[1][facing].max() > 0.3  # ray by ray: the wall comes closer
        # Left as it is: a phantom approach on the grazing rays at 56-68 degrees each side,
        # where a range interpolated between two rays overshoots.


def test_the_shelf_corner_episode_ends_at_the_goal():
    cell = study_episode(10, "static_only", 888050)
    assert cell.success == 1 and cell.collisions == 0


def test_a_full_knowledge_map_holds_the_agents_within_the_replan_horizon():
    from mlb_nav_env._kernels import agents as AK

    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, dynamic_obstacles=10, map_knowledge="full")
    env.reset(seed=777085)
    u = env.unwrapped
    nav, agents = u.navigator, u.world.agents
    pose = u.world.pose
    lc = nav.local
    got = {tuple(c) for c in nav._near_agents_cells(pose, agents).tolist()}
    near, far = set(), set()
    for i in range(len(agents)):  # brute force: each agent's own footprint cells
        a = agents.state[i]
        own = {tuple(c) for c in AK.footprints(agents.state[i:i + 1].copy(),
                                               0.5 * lc.resolution, lc.resolution,
                                               lc.origin[0], lc.origin[1],
                                               *lc.occupancy.shape).tolist()}
        bound = math.hypot(a[AK.A_HALF_LENGTH], a[AK.A_HALF_WIDTH])
        if math.hypot(a[AK.A_X] - pose[0], a[AK.A_Y] - pose[1]) - bound <= 5.0:
            near |= own
        else:
            far |= own
    assert near and far - near  # both kinds in this scene
    assert got == near
    # And the costmap holds exactly those after an update.
    nav.update(0.1, pose, u.world.ranges, u.world.ray_angles, 0.0, agents)
    marked = {tuple(c) for c in np.argwhere(lc.occupancy & ~lc.known).tolist()}
    assert marked == near - {tuple(c) for c in np.argwhere(lc.known).tolist()}


@pytest.mark.parametrize("knowledge, mover", [("static_only", True), ("partial", False)])
def test_with_static_only_knowledge_a_steady_mark_ahead_is_a_mover(knowledge, mover):
    # Every pallet is known with static_only knowledge: a mark off the known map is an
    # agent, even one first seen standing, and the robot may wait for it to go. With
    # partial knowledge it may be a pallet.
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, layout="open", dynamic_obstacles=0, pallets=0,
                   map_knowledge=knowledge)
    env.reset(seed=1)
    u = env.unwrapped
    nav, cfg = u.navigator, u.config
    lc = nav.local
    x, y, th = u.world.pose
    i = int(np.searchsorted(nav._arc_cells, 2.0))  # a cell of the plan 2 m along it
    px, py = lc.origin + (nav._cells[i, ::-1] + 0.5) * lc.resolution
    dist, bearing = math.hypot(px - x, py - y), math.atan2(py - y, px - x) - th
    lc.observe((x, y, th), [dist], [bearing], cfg.lidar_range, t=20.0)  # not seen free
    assert lc.marks == 1 and lc.costs[tuple(nav._cells[i])] >= planners.INSCRIBED
    assert nav._moved_in_ahead(0.0) is mover


@pytest.mark.parametrize("seed", [999149, 999042])
def test_with_static_only_knowledge_the_robot_waits_for_a_standing_agent(seed):
    # Held-out seeds (10 agents, static_only): a person standing in the one aisle to the
    # goal (999149), a forklift at an aisle's end (999042), both first seen standing,
    # sent the robot round the warehouse and back until the time was up.
    cell = study_episode(10, "static_only", seed)
    assert cell.success == 1 and cell.collisions == 0
