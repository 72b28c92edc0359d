"""``mlb-nav eval``: seeded evaluation episodes of the scripted controller per planner, or
of a trained SB3 policy, in parallel worker processes.

Episode ``i`` of every planner uses the reset seed ``seed + i``, so every planner (and a
policy) drives the same trips, and the figures do not depend on how many workers run
them: each episode depends only on its seed. Only the planning times are wall clock.

An episode that raises (a reset or a step failing on one seed) does not end the
evaluation: it is kept as a record with ``error`` set, counted in the table's ``errors``
column, and the other episodes go on.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ._backends import add_backend_args, run_tasks
from ._common import ENV_ID, int_arg, parse_kv

__all__ = ["EpisodeRecord", "EvalReport", "evaluate_planners", "markdown_table", "save_outputs"]

#: Default first seed: away from the training workers' seeds (0..n_envs-1) and the
#: checkpoint-selection seeds of ``mlb-nav train``.
DEFAULT_SEED = 1000
#: Where ``mlb-nav eval`` writes the records as they arrive (``--resume`` reads it).
PARTIAL = "eval.partial.jsonl"


@dataclass(frozen=True)
class EpisodeRecord:
    """One episode. Times in seconds, lengths in metres. ``error`` is empty, or the
    exception (``"Type: message"``) that ended the episode; such an episode is neither a
    success, a collision nor a time-out."""

    agent: str
    planner: str
    seed: int
    layout: str
    success: bool
    collision: bool
    timeout: bool
    steps: int
    episode_time: float
    driven_length: float
    reference_length: float
    planning_time: float
    episode_return: float
    error: str = ""
    #: The navigation stack's figures (the dynamic env; 0 and () in the static env):
    #: replans after the first plan, failed replans, and each replan's time [s].
    replans: int = 0
    failed_replans: int = 0
    replan_times: tuple[float, ...] = ()


@dataclass(frozen=True)
class AgentSummary:
    """The figures of one agent (a planner with the scripted controller, or a policy)."""

    agent: str
    episodes: int
    successes: int
    collisions: int
    timeouts: int
    mean_time: float
    mean_time_success: float
    driven_length: float
    reference_length: float
    planning_median: float
    planning_p95: float
    errors: int = 0
    replans_mean: float = math.nan
    replan_median: float = math.nan
    replan_p95: float = math.nan

    @property
    def success_rate(self) -> float:
        return self.successes / self.episodes if self.episodes else math.nan


@dataclass(frozen=True)
class EvalReport:
    """Every episode, in (agent, seed) order."""

    records: tuple[EpisodeRecord, ...]
    agents: tuple[str, ...] = field(default=())

    def of(self, agent: str) -> list[EpisodeRecord]:
        return [r for r in self.records if r.agent == agent]

    def summary(self, agent: str) -> AgentSummary:
        import numpy as np

        every = self.of(agent)
        rs = [r for r in every if not r.error]
        ok = [r for r in rs if r.success]
        plan = [r.planning_time for r in rs]
        replan = [t for r in rs for t in r.replan_times]
        return AgentSummary(
            agent, len(every), len(ok), sum(r.collision for r in rs), sum(r.timeout for r in rs),
            float(np.mean([r.episode_time for r in rs])) if rs else math.nan,
            float(np.mean([r.episode_time for r in ok])) if ok else math.nan,
            float(np.mean([r.driven_length for r in ok])) if ok else math.nan,
            float(np.mean([r.reference_length for r in ok])) if ok else math.nan,
            float(np.median(plan)) if plan else math.nan,
            float(np.percentile(plan, 95)) if plan else math.nan,
            len(every) - len(rs),
            float(np.mean([r.replans for r in rs])) if rs else math.nan,
            float(np.median(replan)) if replan else math.nan,
            float(np.percentile(replan, 95)) if replan else math.nan)

    @property
    def navigated(self) -> bool:
        """Did any episode replan (the dynamic env with replanning)?"""
        return any(r.replans or r.failed_replans for r in self.records)

    def summaries(self) -> list[AgentSummary]:
        return [self.summary(a) for a in self.agents]

    @property
    def errors(self) -> list[EpisodeRecord]:
        """The episodes that raised."""
        return [r for r in self.records if r.error]

    def time_ratio(self, agent: str, reference: str) -> float:
        """Mean time to goal of ``agent`` over that of ``reference`` on the seeds both
        reached the goal in (nan when there are none)."""
        import numpy as np

        ref = {r.seed: r.episode_time for r in self.of(reference) if r.success and not r.error}
        pairs = [(r.episode_time, ref[r.seed]) for r in self.of(agent)
                 if r.success and r.seed in ref]
        if not pairs:
            return math.nan
        a, b = np.array(pairs).T
        return float(a.mean() / b.mean())


@dataclass(frozen=True)
class _Task:
    agent: str
    planner: str
    policy: str | None
    seeds: tuple[int, ...]
    env_kwargs: dict[str, Any]


def _run_task(task: _Task) -> list[EpisodeRecord]:
    """Run the task's episodes in this process (one env, one policy)."""
    import gymnasium as gym

    import mlb_nav_env

    from ._common import load_policy

    def make() -> tuple[Any, Any, Any]:
        e = gym.make(ENV_ID, planner=task.planner, **task.env_kwargs)
        pol = trained if trained is not None else mlb_nav_env.PurePursuit.for_env(e)
        return e, pol, e.unwrapped.world

    trained = None
    if task.policy is not None:
        import torch

        torch.set_num_threads(1)
        trained = load_policy(task.policy, {"planner": task.planner, **task.env_kwargs})
    env, policy, world = make()
    dt = env.unwrapped.config.dt
    out = []
    try:
        try:  # warm-up: compiles the planner, builds the scene
            env.reset(seed=task.seeds[0])
        except Exception:  # the episode itself records what went wrong
            env.close()
            env, policy, world = make()
        for seed in task.seeds:
            steps = 0
            try:
                obs, info = env.reset(seed=seed)
                x, y, _ = world.pose
                driven = total = 0.0
                terminated = truncated = False
                last = info
                while not (terminated or truncated):
                    obs, reward, terminated, truncated, last = env.step(policy(obs))
                    nx, ny, _ = world.pose
                    driven += math.hypot(nx - x, ny - y)
                    x, y = nx, ny
                    total += float(reward)
                    steps += 1
            except Exception as e:  # one bad episode must not lose the rest
                out.append(EpisodeRecord(
                    task.agent, task.planner, int(seed), "", False, False, False, steps,
                    steps * dt, math.nan, math.nan, math.nan, math.nan, _error_text(e)))
                env.close()  # its state is unknown after the error: a fresh one
                env, policy, world = make()
                continue
            out.append(EpisodeRecord(
                task.agent, task.planner, int(seed), str(info["layout"]),
                bool(last["is_success"]), bool(last["collision"]),
                bool(truncated and not terminated), steps, steps * dt, driven,
                float(info["path_length"]), float(info["planning_time"]), total,
                **_nav_figures(env.unwrapped.navigator)))
    finally:
        env.close()
    return out


def _nav_figures(nav: Any) -> dict[str, Any]:
    """The navigation stack's replans of the episode just run (nothing without one)."""
    if nav is None:
        return {}
    return {"replans": nav.stats.replans, "failed_replans": nav.stats.failed,
            "replan_times": tuple(nav.stats.times)}


def _error_text(e: BaseException, limit: int = 200) -> str:
    """``"Type: message"`` on one line, at most ``limit`` characters."""
    text = " ".join(f"{type(e).__name__}: {e}".split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def evaluate_planners(planners: Sequence[str] = ("mlb_astar",), *, episodes: int = 20,
                      seed: int = DEFAULT_SEED, workers: int = 1,
                      policy: str | None = None, scripted: bool = True,
                      env_kwargs: dict[str, Any] | None = None,
                      progress: bool = False, backend: str = "local",
                      address: str | None = None, partial: str | Path | None = None,
                      resume: bool = False) -> EvalReport:
    """Run ``episodes`` seeded episodes (seeds ``seed .. seed + episodes - 1``) per agent.

    Agents: the scripted controller with each of ``planners`` (when ``scripted``), and the
    SB3 ``policy`` (on the first planner's reference paths) when given. With
    ``workers > 1`` the episodes run in ``spawn`` worker processes, which re-import the
    main module: call it from a file under ``if __name__ == "__main__":`` (not from
    ``python -`` or an interactive session). ``backend="ray"`` runs the same batches as
    Ray tasks (on the cluster at ``address``, or a local Ray with ``workers`` CPUs); the
    records are the same, seed by seed (only the planning times are wall clock).

    With ``partial``, every record is appended to that JSON-lines file as its batch
    arrives (after a header line with the agents and env arguments); with ``resume``
    too, the episodes already in it (same header) are taken from it and not run again.

    Examples
    --------
    >>> rep = evaluate_planners(["mlb_astar", "astar"], episodes=2,
    ...                         env_kwargs={"layout": "open"})
    >>> [s.successes for s in rep.summaries()]
    [2, 2]
    """
    from planners import planner_spec

    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    for p in planners:
        planner_spec(p)  # raises for an unknown planner
    if not planners:
        raise ValueError("give at least one planner")
    kwargs = dict(env_kwargs or {})
    kwargs.pop("planner", None)
    agents: list[tuple[str, str, str | None]] = []
    if scripted:
        agents += [(p, p, None) for p in planners]
    if policy is not None:
        agents.append((f"policy {Path(policy).name}", planners[0], str(policy)))
    if not agents:
        raise ValueError("nothing to evaluate: scripted is off and no policy is given")
    seeds = list(range(seed, seed + episodes))
    header = {"agents": [list(a) for a in agents], "env_kwargs": kwargs}
    done = _read_partial(Path(partial), header) if partial is not None and resume else {}
    done = {k: r for k, r in done.items() if k[1] in set(seeds)}
    chunk = max(1, math.ceil(episodes / (2 * workers)))
    tasks = []
    for a, p, pol in agents:
        todo = [s for s in seeds if (a, s) not in done]
        tasks += [_Task(a, p, pol, tuple(todo[i:i + chunk]), kwargs)
                  for i in range(0, len(todo), chunk)]
    from tqdm import tqdm

    bar = tqdm(total=len(agents) * episodes, initial=len(done), desc="episodes", unit="ep",
               disable=not progress, leave=False)
    results: list[EpisodeRecord] = list(done.values())
    log = _open_partial(Path(partial), header, list(done.values())) if partial else None
    try:
        for part in run_tasks(_run_task, tasks, backend=backend, workers=workers,
                              address=address):
            results += part
            bar.update(len(part))
            if log is not None:
                _write_records(log, part)
    finally:
        bar.close()
        if log is not None:
            log.close()
    order = {a: i for i, (a, _, _) in enumerate(agents)}
    results.sort(key=lambda r: (order[r.agent], r.seed))
    return EvalReport(tuple(results), tuple(a for a, _, _ in agents))


def _write_records(f: Any, records: list[EpisodeRecord]) -> None:
    from ._partial import write_lines

    write_lines(f, [asdict(r) for r in records])


def _read_partial(path: Path, header: dict[str, Any]) -> dict[tuple[str, int], EpisodeRecord]:
    """The records of a partial results file written for ``header`` (else ValueError); a
    cut last line (the run was killed while writing it) is dropped."""
    from ._partial import read_partial

    out = {}
    for d in read_partial(path, header, "other agents or env arguments"):
        d["replan_times"] = tuple(d.get("replan_times", ()))
        r = EpisodeRecord(**d)
        out[(r.agent, r.seed)] = r
    return out


def _open_partial(path: Path, header: dict[str, Any], kept: list[EpisodeRecord]) -> Any:
    """The partial results file, started afresh with the header and the records kept."""
    from ._partial import open_partial

    return open_partial(path, header, [asdict(r) for r in kept])


def markdown_table(report: EvalReport) -> str:
    """One row per agent."""
    from ._common import markdown

    rows = []
    scripted = report.agents[0]
    for s in report.summaries():
        ratio = report.time_ratio(s.agent, scripted)
        rows.append([s.agent, f"{s.successes}/{s.episodes} ({s.success_rate:.0%})",
                     str(s.collisions), str(s.timeouts), f"{s.mean_time:.1f}",
                     f"{s.mean_time_success:.1f}",
                     "" if math.isnan(ratio) or s.agent == scripted else f"{ratio:.1%}",
                     f"{s.driven_length:.1f} / {s.reference_length:.1f}",
                     f"{s.planning_median * 1e3:.2f}", f"{s.planning_p95 * 1e3:.2f}",
                     str(s.errors)])
        if report.navigated:
            rows[-1] += [f"{s.replans_mean:.1f}", _ms(s.replan_median), _ms(s.replan_p95)]
    header = ["agent", "success", "collisions", "time-outs", "mean episode s",
              "mean time to goal s", f"time to goal vs {scripted} (paired)",
              "driven / reference m", "planning median ms", "planning p95 ms", "errors"]
    if report.navigated:
        header += ["replans / ep", "replan median ms", "replan p95 ms"]
    table = markdown(header, rows)
    errors = report.errors
    if errors:
        lines = [f"- {r.agent}, seed {r.seed}: {r.error}" for r in errors[:10]]
        if len(errors) > 10:
            lines.append(f"- ... and {len(errors) - 10} more (eval.csv has them all)")
        table += (f"\n\n{len(errors)} episode(s) raised an error (kept as errors, not "
                  "counted in the means):\n" + "\n".join(lines))
    return table


def _ms(seconds: float) -> str:
    return "-" if math.isnan(seconds) else f"{seconds * 1e3:.2f}"


def save_outputs(report: EvalReport, out: str | Path) -> list[Path]:
    """``eval.csv`` (every episode), ``eval.md`` (the table) and ``eval.png`` (success
    rate and median planning time per agent)."""
    from planners.pictures import PLANNER_COLOURS, save_png

    from ._common import out_dir, write_csv
    from ._plot import bar_charts

    folder = out_dir(out)
    header = list(asdict(report.records[0]))
    rows = [[";".join(f"{t:.6f}" for t in v) if isinstance(v, tuple) else v
             for v in asdict(r).values()] for r in report.records]
    csv = write_csv(folder / "eval.csv", header, rows)
    md = folder / "eval.md"
    md.write_text(markdown_table(report) + "\n")
    sums = report.summaries()
    colours = [PLANNER_COLOURS.get(s.agent, (90, 90, 90)) for s in sums]
    labels = [s.agent if len(s.agent) < 20 else s.agent[:18] + ".." for s in sums]
    png = save_png(bar_charts(labels, [
        ("success rate", "share of episodes", [s.success_rate for s in sums]),
        ("planning time (median)", "ms", [s.planning_median * 1e3 for s in sums])],
        colours), folder / "eval.png")
    return [csv, md, png]


# -- mlb-nav eval --------------------------------------------------------------------------


def _add_eval(sub: argparse._SubParsersAction) -> None:
    import os

    p = sub.add_parser(
        "eval", help="seeded evaluation episodes: scripted controller per planner, or a policy",
        description=("Run --episodes seeded episodes (seeds S..S+N-1) of MLBWarehouse-v0 per "
                     "planner with the scripted pure-pursuit controller, or with a trained SB3 "
                     "policy (--policy), over worker processes. Writes eval.csv, eval.md and "
                     "eval.png under --out."))
    p.add_argument("--planners", nargs="+", default=["mlb_astar", "bidirectional_astar",
                                                      "astar", "dijkstra"])
    p.add_argument("--episodes", type=int_arg(1), default=50)
    p.add_argument("--seed", type=int_arg(0), default=DEFAULT_SEED,
                   help=f"seed of the first episode (default {DEFAULT_SEED})")
    p.add_argument("--layout", default=None,
                   help="the env's layout (default: random, or the --policy's own)")
    p.add_argument("--policy", default=None,
                   help=("an SB3 model (.zip) to evaluate instead, on the first planner's "
                         "paths, in the env it was trained in (read from its card or "
                         "_train.json; --layout and --env-arg override)"))
    p.add_argument("--with-scripted", action="store_true",
                   help="with --policy, also run the scripted controller on the same episodes")
    p.add_argument("--env-arg", action="append", default=[], metavar="NAME=VALUE",
                   help=("extra gym.make argument (JSON value), e.g. layout_seed=1; the "
                         "dynamic env: dynamic_obstacles=10 pallets=4 replanning=true "
                         "map_knowledge=partial (planners may then include dstar_lite)"))
    p.add_argument("--workers", type=int_arg(1, 1024), default=os.cpu_count() or 1)
    add_backend_args(p)
    p.add_argument("--resume", action="store_true",
                   help=f"take the episodes already in <out>/{PARTIAL} (written as the "
                        "episodes arrive; an interrupted run leaves it) instead of running "
                        "them again")
    p.add_argument("--out", default="out")
    p.set_defaults(func=_cmd_eval)


def _cmd_eval(args: argparse.Namespace) -> int:
    from ._common import check_env_kwargs, prepare_out, resolve_policy_env

    env_kwargs = {**({"layout": args.layout} if args.layout else {}),
                  **parse_kv(args.env_arg)}
    prepare_out(args.out)  # before any episode runs
    if args.policy is not None and not Path(args.policy).is_file():
        raise ValueError(f"--policy {args.policy!r}: no such file")
    check_env_kwargs({"layout": "random", **env_kwargs})
    if args.policy is not None:
        env_kwargs = resolve_policy_env(args.policy, env_kwargs, "random")
    env_kwargs.setdefault("layout", "random")
    report = evaluate_planners(args.planners, episodes=args.episodes, seed=args.seed,
                               workers=args.workers, policy=args.policy,
                               scripted=args.policy is None or args.with_scripted,
                               env_kwargs=env_kwargs, progress=True,
                               backend=args.backend, address=args.address,
                               partial=Path(args.out) / PARTIAL, resume=args.resume)
    print(markdown_table(report))
    last = args.seed + args.episodes - 1
    print(f"\n{args.episodes} episodes per agent on {env_kwargs['layout']!r}, "
          f"seeds {args.seed}..{last}")
    for path in save_outputs(report, args.out):
        print(f"wrote {path}")
    (Path(args.out) / PARTIAL).unlink(missing_ok=True)  # all in eval.csv now
    return 0

