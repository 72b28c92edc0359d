"""Speed of ``MLBWarehouse-v0``: steps/s against CartPole-v1, reset, rendering, memory.

Run ``python -m benchmarks.env`` (``--quick`` for a short smoke run). Prints a markdown
table. Every figure is a median over rounds, and the step throughput is compared with
``CartPole-v1`` measured the same way in the same run, round by round, so a busy machine
slows both alike.

Step throughput: both environments are made with ``gymnasium.make`` (so with its
PassiveEnvChecker, OrderEnforcing and TimeLimit wrappers), the actions are drawn in
advance, and the time of the resets that end episodes is measured and subtracted.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from dataclasses import dataclass

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import gymnasium as gym
import numpy as np
from gymnasium.utils.performance import benchmark_step
from tqdm import tqdm

import mlb_nav_env
from mlb_nav_env.scenes import clear_cache

ENV_ID = mlb_nav_env.ENV_ID


@dataclass
class Row:
    what: str
    value: str
    target: str = ""
    note: str = ""


def rss_mb() -> float:
    """Resident set size of this process [MB] (Linux /proc)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def steps_per_second(env: gym.Env, actions: np.ndarray, seed: int,
                     clock=time.perf_counter) -> float:
    """Steps per second over ``actions`` with the resets' time left out."""
    env.reset(seed=seed)
    step = env.step
    reset = env.reset
    reset_time = 0.0
    t0 = clock()
    for a in actions:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            r0 = clock()
            reset()
            reset_time += clock() - r0
    total = clock() - t0
    return len(actions) / (total - reset_time)


def throughput(n_steps: int, rounds: int, variants: list[tuple[str, dict]],
               clock=time.perf_counter) -> tuple[list[Row], list[float]]:
    """Steps/s of CartPole-v1 and of each MLBWarehouse-v0 variant, round by round."""
    cart = gym.make("CartPole-v1")
    cart.action_space.seed(0)
    cart_actions = np.array([cart.action_space.sample() for _ in range(n_steps)])
    steps_per_second(cart, cart_actions[:1000], 0)  # warm up
    navs = []
    for _, kwargs in variants:
        nav = gym.make(ENV_ID, **kwargs)
        nav.unwrapped.preload()
        nav.action_space.seed(0)
        actions = np.stack([nav.action_space.sample() for _ in range(n_steps)])
        steps_per_second(nav, actions[:1000], 0)
        navs.append((nav, actions))
    cart_sps: list[float] = []
    nav_sps: list[list[float]] = [[] for _ in variants]
    ratios: list[list[float]] = [[] for _ in variants]
    for r in tqdm(range(rounds), desc="step throughput", unit="round", leave=False):
        c = steps_per_second(cart, cart_actions, r, clock)
        cart_sps.append(c)
        for i, (nav, actions) in enumerate(navs):
            n = steps_per_second(nav, actions, r, clock)
            nav_sps[i].append(n)
            ratios[i].append(n / c)
    rows = [Row("CartPole-v1 steps/s (gymnasium.make)", f"{statistics.median(cart_sps):,.0f}")]
    medians = []
    for (label, _), sps, rat in zip(variants, nav_sps, ratios, strict=True):
        med = statistics.median(rat)
        medians.append(med)
        rows.append(Row(f"{ENV_ID} steps/s, {label} (gymnasium.make)",
                        f"{statistics.median(sps):,.0f}"))
        rows.append(Row(f"{ENV_ID} / CartPole-v1, {label} (median of {rounds} rounds)",
                        f"{med:.2f}x", ">= 0.5x", f"min {min(rat):.2f}x, max {max(rat):.2f}x"))
    cart.close()
    for nav, _ in navs:
        nav.close()
    return rows, medians


def driving_steps_per_second(n_steps: int, kwargs: dict, cart_sps: float) -> list[Row]:
    """env.step timed alone while the scripted controller drives whole trips (so the lidar
    works in aisles, not only around the start as with random actions)."""
    env = gym.make(ENV_ID, **kwargs)
    env.unwrapped.preload()
    policy = mlb_nav_env.PurePursuit.for_env(env)
    obs, _ = env.reset(seed=0)
    step = env.step
    clock = time.perf_counter
    spent = 0.0
    for _ in tqdm(range(n_steps), desc="driving", unit="step", leave=False):
        action = policy(obs)
        t = clock()
        obs, _, terminated, truncated, _ = step(action)
        spent += clock() - t
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()
    sps = n_steps / spent
    return [Row(f"{ENV_ID} steps/s while pure pursuit drives (env.step alone)", f"{sps:,.0f}",
                "", f"{sps / cart_sps:.2f}x the CartPole-v1 median above (timer per step)")]


def scripted_episodes(env: gym.Env, n_steps: int) -> tuple[list[tuple[int, list]], int]:
    """Whole episodes of the scripted controller on seeds 0, 1, ... until ``n_steps``
    steps: [(seed, its actions)] and the number of steps (the scenes preloaded first)."""
    env.unwrapped.preload()
    policy = mlb_nav_env.PurePursuit.for_env(env)
    episodes: list[tuple[int, list]] = []
    total, seed = 0, 0
    while total < n_steps:
        obs, _ = env.reset(seed=seed)
        actions = []
        while True:
            a = policy(obs)
            actions.append(a)
            obs, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                break
        episodes.append((seed, actions))
        total += len(actions)
        seed += 1
    return episodes, total


def replayed_seconds(env: gym.Env, episodes: list[tuple[int, list]], clock) -> float:
    """Time of ``env.step`` alone over the recorded ``episodes``, each from its seed."""
    spent = 0.0
    for seed, actions in episodes:
        env.reset(seed=seed)
        step = env.step
        t0 = clock()
        for a in actions:
            step(a)
        spent += clock() - t0
    return spent


def dynamic_throughput(n_steps: int, rounds: int, knowledge: str, agents: int = 10,
                       cart_sps: float | None = None, clock=time.perf_counter) -> Row:
    """Steps/s of ``MLBWarehouseDynamic-v0`` through ``gymnasium.make``: the scripted
    controller's actions are recorded first, episode by episode, then replayed on the same
    seeds (the env is deterministic, so the same trips) with only ``env.step`` timed.
    ``cart_sps``: CartPole-v1's steps/s of the same run, for the ratio in the note;
    ``clock``: ``time.process_time`` counts this process's CPU time only (a busy machine
    slows it less than wall clock)."""
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, dynamic_obstacles=agents,
                   map_knowledge=knowledge)
    episodes, total = scripted_episodes(env, n_steps)
    sps = []
    for _ in tqdm(range(rounds), desc=f"dynamic {knowledge}", unit="round", leave=False):
        sps.append(total / replayed_seconds(env, episodes, clock))
    env.close()
    target = ({"static_only": ">= 10,000", "full": ">= 5,000"}.get(knowledge, "")
              if agents == 10 else "")
    return Row(f"{mlb_nav_env.DYNAMIC_ENV_ID} steps/s, {agents} agents, {knowledge} "
               "(scripted actions replayed, gymnasium.make)", f"{statistics.median(sps):,.0f}",
               target, f"median of {rounds} rounds over {len(episodes)} episodes "
               f"({total:,} steps); min {min(sps):,.0f}, max {max(sps):,.0f}"
               + (f"; {statistics.median(sps) / cart_sps:.3f}x CartPole-v1" if cart_sps else ""))


#: The parts of a dynamic step timed by :func:`dynamic_sections`: (label, owner, method).
SECTIONS = (
    ("world step (robot, agents, lidar, observation)", "mlb_nav_env.world:World", "step"),
    ("navigation update, all of it", "mlb_nav_env.navigation:Navigator", "update"),
    ("  lidar marking, clearing, expiry, band (observe)", "planners.local_costmap:LocalCostmap",
     "observe"),
    ("  agents' footprints into the costmap (track, full)",
     "planners.local_costmap:LocalCostmap", "track"),
    ("  recovery bookkeeping", "mlb_nav_env.navigation:Navigator", "_recover"),
    ("  blocked-ahead check", "mlb_nav_env.navigation:Navigator", "_blocked_ahead"),
    ("  replan: edits handed to the replanner (flush)", "planners.local_costmap:LocalCostmap",
     "flush"),
    ("  replan: the search (Replanner.plan)", "planners.replanning:Replanner", "plan"),
    ("  replan: the new reference path and its tables", "mlb_nav_env.navigation:Navigator",
     "_adopt"),
    ("new path followed (World.follow)", "mlb_nav_env.world:World", "follow"),
)


def dynamic_sections(n_steps: int, knowledge: str, agents: int = 10) -> list[Row]:
    """Where a dynamic step's CPU time goes: the scripted episodes of
    :func:`dynamic_throughput` replayed once with a CPU timer around each part of
    :data:`SECTIONS` (nested parts are inside their parents; "the rest" is the env's own
    Python, the wrappers', the info dicts)."""
    import importlib

    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, dynamic_obstacles=agents,
                   map_knowledge=knowledge)
    episodes, total = scripted_episodes(env, n_steps)
    spent = dict.fromkeys([label for label, _, _ in SECTIONS], 0.0)
    clock = time.process_time
    originals = []
    for label, owner, name in SECTIONS:
        module, cls = owner.split(":")
        klass = getattr(importlib.import_module(module), cls)
        original = getattr(klass, name)
        originals.append((klass, name, original))

        def timed(*a, _f=original, _label=label, **k):
            t = clock()
            try:
                return _f(*a, **k)
            finally:
                spent[_label] += clock() - t

        setattr(klass, name, timed)
    try:
        whole = replayed_seconds(env, episodes, clock)
    finally:
        for klass, name, original in originals:
            setattr(klass, name, original)
        env.close()
    rows = [Row(f"{knowledge}, {agents} agents: one step, timers on", f"{whole / total * 1e6:.1f}",
                "", f"us/step over {total:,} steps; CPU time")]
    for label, _, _ in SECTIONS:
        rows.append(Row(f"{knowledge}, {agents} agents: {label}",
                        f"{spent[label] / total * 1e6:.1f}", "",
                        f"{100 * spent[label] / whole:.0f} %"))
    top = spent[SECTIONS[0][0]] + spent[SECTIONS[1][0]] + spent[SECTIONS[-1][0]]
    rows.append(Row(f"{knowledge}, {agents} agents: the rest (env, wrappers, infos)",
                    f"{(whole - top) / total * 1e6:.1f}", "",
                    f"{100 * (whole - top) / whole:.0f} %"))
    return rows


def dynamic_reset_times(n: int, knowledge: str, agents: int = 10,
                        clock=time.perf_counter) -> Row:
    """Reset time of ``MLBWarehouseDynamic-v0`` with every scene built first (``clock``:
    ``time.process_time`` for this process's CPU time)."""
    env = gym.make(mlb_nav_env.DYNAMIC_ENV_ID, dynamic_obstacles=agents,
                   map_knowledge=knowledge)
    env.unwrapped.preload()
    for i in range(len(env.unwrapped.scenes) * 2):
        env.reset(seed=20_000 + i)
    times = []
    for i in tqdm(range(n), desc=f"dynamic reset {knowledge}", unit="reset", leave=False):
        t = clock()
        env.reset(seed=i)
        times.append(clock() - t)
    env.close()
    med = statistics.median(times) * 1e3
    p95 = float(np.percentile(times, 95)) * 1e3
    kind = "CPU time" if clock is time.process_time else "wall clock"
    return Row(f"{mlb_nav_env.DYNAMIC_ENV_ID} reset, {agents} agents, {knowledge}: median / "
               "p95 [ms]", f"{med:.1f} / {p95:.1f}", "<= 50 ms",
               f"{n} resets, scenes built; {kind}")


def gym_benchmark_step(duration: float, kwargs: dict) -> list[Row]:
    rows = []
    for name in ("CartPole-v1", ENV_ID):
        env = gym.make(name, **(kwargs if name == ENV_ID else {}))
        if name == ENV_ID:
            env.unwrapped.preload()
        env.reset(seed=0)
        sps = benchmark_step(env, target_duration=duration, seed=0)
        # benchmark_step samples an action and counts resets in its time; say how often.
        env.action_space.seed(0)
        env.reset(seed=0)
        episodes = 0
        for _ in range(5000):
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                episodes += 1
                env.reset()
        rows.append(Row(f"{name} steps/s (gymnasium benchmark_step)", f"{sps:,.0f}", "",
                        "samples the action space every step and times the resets too; "
                        f"random actions end an episode every {5000 / max(episodes, 1):.0f} "
                        "steps"))
        env.close()
    return rows


def reset_times(label: str, n: int, kwargs: dict) -> list[Row]:
    clear_cache()  # time the first build honestly
    env = gym.make(ENV_ID, **kwargs)
    t0 = time.perf_counter()
    env.unwrapped.preload()
    build = time.perf_counter() - t0
    for i in range(len(env.unwrapped.scenes) * 3):  # warm: every scene seen
        env.reset(seed=10_000 + i)
    times, plan = [], []
    for i in tqdm(range(n), desc=f"reset {label}", unit="reset", leave=False):
        t = time.perf_counter()
        _, info = env.reset(seed=i)
        times.append(time.perf_counter() - t)
        plan.append(info["planning_time"])
    env.close()
    med = statistics.median(times) * 1e3
    p95 = float(np.percentile(times, 95)) * 1e3
    return [Row(f"reset, {label}: median / p95 [ms]", f"{med:.2f} / {p95:.2f}", "<= 5 ms median",
                f"planning median {statistics.median(plan) * 1e3:.2f} ms; "
                f"building its {len(env.unwrapped.scenes)} scene(s) first: {build:.2f} s")]


def render_fps(n: int, kwargs: dict) -> list[Row]:
    env = gym.make(ENV_ID, render_mode="rgb_array", **kwargs)
    env.unwrapped.preload()
    policy = mlb_nav_env.PurePursuit.for_env(env)
    obs, _ = env.reset(seed=0)
    frame = env.render()
    times = []
    for _ in tqdm(range(n), desc="rgb_array", unit="frame", leave=False):
        obs, _, term, trunc, _ = env.step(policy(obs))
        if term or trunc:
            obs, _ = env.reset()
        t = time.perf_counter()
        frame = env.render()
        times.append(time.perf_counter() - t)
    env.close()
    fps = 1.0 / statistics.median(times)
    h, w, _ = frame.shape
    return [Row(f"rgb_array frames/s at {w} x {h} px (median)", f"{fps:,.0f}", ">= 300")]


def memory(n_steps: int, kwargs: dict) -> list[Row]:
    env = gym.make(ENV_ID, **kwargs)
    env.unwrapped.preload()
    env.action_space.seed(1)
    chunk = 10_000
    actions = np.stack([env.action_space.sample() for _ in range(chunk)])
    env.reset(seed=0)

    def run(steps: int, bar: tqdm | None = None) -> None:
        done = 0
        while done < steps:
            for a in actions[: min(chunk, steps - done)]:
                _, _, terminated, truncated, _ = env.step(a)
                if terminated or truncated:
                    env.reset()
            done += min(chunk, steps - done)
            if bar is not None:
                bar.update(min(chunk, steps))

    run(50_000)  # warm up: every scene, caches, allocator
    before = rss_mb()
    with tqdm(total=n_steps, desc="memory", unit="step", leave=False) as bar:
        run(n_steps, bar)
    after = rss_mb()
    env.close()
    return [Row(f"RSS growth over {n_steps:,} steps [MB]", f"{after - before:+.1f}", "< 20 MB",
                f"{before:.0f} MB -> {after:.0f} MB")]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="a short smoke run")
    p.add_argument("--steps", type=int, default=50_000, help="steps per throughput round")
    p.add_argument("--rounds", type=int, default=7, help="throughput rounds")
    p.add_argument("--resets", type=int, default=300)
    p.add_argument("--frames", type=int, default=300)
    p.add_argument("--memory-steps", type=int, default=1_000_000)
    p.add_argument("--skip-fine", action="store_true",
                   help="skip the 0.05 m thesis grid (600 x 1000 cells)")
    p.add_argument("--skip-dynamic", action="store_true",
                   help="skip the rows of MLBWarehouseDynamic-v0")
    p.add_argument("--only-dynamic", action="store_true",
                   help="only CartPole and the rows of MLBWarehouseDynamic-v0")
    p.add_argument("--dynamic-steps", type=int, default=20_000,
                   help="scripted steps replayed per dynamic throughput round")
    p.add_argument("--agents", default="10",
                   help="comma-separated numbers of moving agents of the dynamic rows "
                        "(e.g. 0,10,20); the reset rows use the first")
    p.add_argument("--knowledge", default="static_only,full,partial",
                   help="comma-separated map knowledge modes of the dynamic rows")
    p.add_argument("--sections", action="store_true",
                   help="only where a dynamic step's CPU time goes (timers around its "
                        "parts), per knowledge mode and number of agents")
    p.add_argument("--cpu-time", action="store_true",
                   help="time the steps (and the dynamic resets) in this process's CPU "
                        "time (a shared machine), CartPole-v1 too")
    args = p.parse_args(argv)
    if args.quick:
        args.steps, args.rounds, args.resets, args.frames = 5_000, 3, 30, 30
        args.memory_steps, args.dynamic_steps = 20_000, 2_000
    kwargs: dict = {}
    rows: list[Row] = []
    variants = [("defaults", kwargs)]
    if not (args.skip_fine or args.only_dynamic):
        variants.append(("thesis at 0.05 m", {"layout": "thesis", "resolution": 0.05}))
    clock = time.process_time if args.cpu_time else time.perf_counter
    if args.sections:
        for agents in _int_list(args.agents, "--agents"):
            for knowledge in [k for k in args.knowledge.split(",") if k]:
                rows += dynamic_sections(args.dynamic_steps, knowledge, agents)
        _print(rows)
        return 0
    thr, _ = throughput(args.steps, args.rounds, variants, clock)
    rows += thr
    cart_sps = float(thr[0].value.replace(",", ""))
    if not args.skip_dynamic:
        agent_counts = _int_list(args.agents, "--agents")
        modes = [k for k in args.knowledge.split(",") if k]
        for agents in agent_counts:
            for knowledge in modes:
                rows.append(dynamic_throughput(args.dynamic_steps, args.rounds, knowledge,
                                               agents, cart_sps=cart_sps, clock=clock))
        for knowledge in modes:
            rows.append(dynamic_reset_times(max(args.resets // 3, 10), knowledge,
                                            agent_counts[0], clock))
    if args.only_dynamic:
        _print(rows)
        return 0
    rows += driving_steps_per_second(args.steps, kwargs, cart_sps)
    rows += gym_benchmark_step(0.5 if args.quick else 5.0, kwargs)
    rows += reset_times("random pool (8 layouts, 0.1 m)", args.resets, kwargs)
    rows += reset_times("thesis (0.1 m)", args.resets, {"layout": "thesis"})
    if not args.skip_fine:
        rows += reset_times("thesis (0.05 m, 600 x 1000)", args.resets,
                            {"layout": "thesis", "resolution": 0.05})
    rows += render_fps(args.frames, kwargs)
    rows += memory(args.memory_steps, kwargs)
    _print(rows)
    return 0


def _int_list(text: str, option: str) -> list[int]:
    """``"0,10,20"`` as [0, 10, 20]; a clear error for anything else."""
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise SystemExit(f"{option} must be comma-separated integers, got {text!r}") from None
    if not values or min(values) < 0:
        raise SystemExit(f"{option} must list integers >= 0, got {text!r}")
    return values


def _print(rows: list[Row]) -> None:
    """The table, with the load of the machine (it shares its cores)."""
    cpu = os.cpu_count()
    print(f"\n{ENV_ID} benchmark (python {sys.version.split()[0]}, gymnasium "
          f"{gym.__version__}, {cpu} cores, load average {os.getloadavg()[0]:.1f}; default "
          "arguments unless stated)\n")
    print("| measure | value | target | note |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r.what} | {r.value} | {r.target} | {r.note} |")


if __name__ == "__main__":
    raise SystemExit(main())
