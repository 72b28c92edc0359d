"""``mlb-nav mapf``: solve a Moving AI MAPF instance and write its paths, a picture and a GIF.

``mlb-nav mapf MAP.map SCEN.scen --agents N --solver S --time-limit T --seed K --out DIR``
takes the first N agents of the scen file, solves with :func:`planners.mapf.solve`,
checks the solution with :func:`planners.mapf.validate`, prints a table and writes

- ``DIR/paths.json``: the fields of :class:`planners.mapf.MAPFResult`, the instance, and
  the paths as lists of ``[x, y]`` per time step in the scen file's convention (x the
  column, y the row, (0, 0) top left);
- ``DIR/paths.png``: the map with every agent's path (start: filled square, goal: ring);
- ``DIR/agents.gif``: the agents moving (one frame per time step, at most ``--max-frames``).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._common import markdown, out_dir

__all__ = ["MAPFJob", "agent_colours", "draw_agents", "draw_paths", "run_mapf"]

_FREE = (255, 255, 255)
_BLOCKED = (70, 70, 70)


@dataclass(frozen=True)
class MAPFJob:
    """What :func:`run_mapf` produced: the result, its table and the files written."""

    result: Any
    table: str
    paths_json: Path
    paths_png: Path
    agents_gif: Path | None


def agent_colours(n: int) -> NDArray[np.uint8]:
    """``n`` distinct saturated RGB colours (golden-ratio hues)."""
    h = (np.arange(n) * 0.618033988749895) % 1.0
    k = (np.array([5.0, 3.0, 1.0])[None, :] + h[:, None] * 6.0) % 6.0
    rgb = 1.0 - 0.85 * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)
    return (rgb * 230).astype(np.uint8)


def _scale(grid: NDArray[np.bool_], max_px: int = 960) -> int:
    return int(max(2, min(12, max_px // max(grid.shape))))


def _base(grid: NDArray[np.bool_], s: int) -> NDArray[np.uint8]:
    img = np.where(grid[..., None], np.array(_BLOCKED, np.uint8), np.array(_FREE, np.uint8))
    return np.repeat(np.repeat(img, s, axis=0), s, axis=1).copy()


def _square(img, r: int, c: int, s: int, colour, inset: int = 0, ring: bool = False) -> None:
    y0, x0, y1, x1 = r * s + inset, c * s + inset, (r + 1) * s - inset, (c + 1) * s - inset
    if y1 <= y0 or x1 <= x0:
        y1, x1 = y0 + 1, x0 + 1
    if ring and y1 - y0 > 2:
        img[y0:y1, x0] = img[y0:y1, x1 - 1] = colour
        img[y0, x0:x1] = img[y1 - 1, x0:x1] = colour
    else:
        img[y0:y1, x0:x1] = colour


def draw_paths(grid: NDArray[np.bool_], paths: NDArray[np.int64], goals: NDArray[np.int64],
               scale: int | None = None) -> NDArray[np.uint8]:
    """An RGB image of the map with every path ``(N, T, 2)`` drawn in its agent's colour."""
    s = scale or _scale(grid)
    img = _base(grid, s)
    colours = agent_colours(len(goals))
    inset = s // 3
    for i in range(len(goals)):
        for r, c in paths[i]:
            _square(img, int(r), int(c), s, colours[i], inset)
    for i in range(len(goals)):
        if paths.shape[1]:
            _square(img, int(paths[i, 0, 0]), int(paths[i, 0, 1]), s, colours[i], 0)
        _square(img, int(goals[i, 0]), int(goals[i, 1]), s, colours[i], 0, ring=True)
    return img


def draw_agents(grid: NDArray[np.bool_], cells: NDArray[np.int64], goals: NDArray[np.int64],
                scale: int | None = None, base: NDArray[np.uint8] | None = None
                ) -> NDArray[np.uint8]:
    """An RGB frame: every agent (a filled square) on ``cells`` ``(N, 2)``, goals as rings."""
    s = scale or _scale(grid)
    img = (base if base is not None else _base(grid, s)).copy()
    colours = agent_colours(len(goals))
    for i in range(len(goals)):
        _square(img, int(goals[i, 0]), int(goals[i, 1]), s, colours[i], 0, ring=True)
    for i in range(len(cells)):
        _square(img, int(cells[i, 0]), int(cells[i, 1]), s, colours[i], 0)
    return img


def _save_gif(frames: list[NDArray[np.uint8]], path: Path, fps: float) -> Path:
    from PIL import Image

    images = [Image.fromarray(f).convert("P", palette=Image.Palette.ADAPTIVE, colors=255)
              for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:],
                   duration=round(1000 / fps), loop=0, optimize=False)
    return path


def run_mapf(map_path: str | Path, scen_path: str | Path, out: str | Path, *,
             agents: int = 50, solver: str = "lacam", time_limit: float = 10.0,
             seed: int = 0, gif: bool = True, max_frames: int = 300,
             fps: float = 10.0) -> MAPFJob:
    """Solve the first ``agents`` agents of ``scen_path`` on ``map_path`` and write the
    files under ``out`` (see the module docstring).

    Examples
    --------
    >>> job = run_mapf("warehouse-10-20-10-2-1.map",
    ...                "warehouse-10-20-10-2-1-random-1.scen", "out/mapf")  # doctest: +SKIP
    """
    from PIL import Image

    from planners import mapf
    from warehouses import read_movingai_map, read_scenarios

    if isinstance(agents, bool) or not isinstance(agents, int) or agents < 1:
        raise ValueError(f"--agents must be a positive integer, got {agents!r}")
    grid = read_movingai_map(map_path)
    scen = read_scenarios(scen_path)
    if len(scen) < agents:
        raise ValueError(f"{scen_path} holds {len(scen)} agents, fewer than --agents {agents}")
    scen = scen[:agents]
    if any((s.height, s.width) != grid.shape for s in scen):
        raise ValueError(f"{scen_path} is for a {scen[0].width} x {scen[0].height} map, "
                         f"{map_path} is {grid.shape[1]} x {grid.shape[0]} (width x height)")
    starts = np.array([s.start for s in scen])
    goals = np.array([s.goal for s in scen])
    mapf.warm_up()
    r = mapf.solve(grid, starts, goals, solver, time_limit=time_limit, seed=seed)
    valid = "-"
    if r.solved:
        mapf.validate(grid, starts, goals, r.paths)
        valid = "yes"
    d = out_dir(out)
    doc = {
        "map": str(map_path), "scen": str(scen_path), "agents": agents,
        "solver": r.solver, "seed": r.seed, "time_limit": time_limit, "solved": r.solved,
        "sum_of_costs": r.sum_of_costs, "makespan": r.makespan, "lower_bound": r.lower_bound,
        "seconds": r.seconds, "history": [list(h) for h in r.history],
        "info": {k: v for k, v in r.info.items() if isinstance(v, (int, float, str, bool))},
        "coordinates": "[x, y] = [column, row], (0, 0) top left (the scen file's)",
        "paths": r.paths[:, :, ::-1].tolist(),
    }
    paths_json = d / "paths.json"
    paths_json.write_text(json.dumps(doc))
    paths_png = d / "paths.png"
    Image.fromarray(draw_paths(grid, r.paths, goals)).save(paths_png)
    gif_path = None
    if gif and r.solved:
        s = _scale(grid)
        base = _base(grid, s)
        steps = np.unique(np.linspace(0, r.paths.shape[1] - 1,
                                      min(max_frames, r.paths.shape[1])).round().astype(int))
        frames = [draw_agents(grid, r.paths[:, t], goals, s, base) for t in steps]
        gif_path = _save_gif(frames, d / "agents.gif", fps)
    ratio = f"{r.suboptimality_bound:.3f}" if r.solved else "-"
    table = markdown(
        ["map", "agents", "solver", "solved", "valid", "seconds", "sum of costs",
         "lower bound", "SoC / LB", "makespan", "stop"],
        [[Path(map_path).stem, str(agents), r.solver, str(r.solved), valid,
          f"{r.seconds:.3f}", str(r.sum_of_costs), str(r.lower_bound), ratio,
          str(r.makespan), str(r.info.get("stop", ""))]])
    return MAPFJob(r, table, paths_json, paths_png, gif_path)


def _add_mapf(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "mapf", help="multi-agent path finding on a Moving AI map and scen file",
        description=("Solve the first N agents of a Moving AI .scen file on its .map with "
                     "a MAPF solver, validate the solution, print a table and write "
                     "paths.json, paths.png and agents.gif under --out."))
    p.add_argument("map", help="Moving AI .map file")
    p.add_argument("scen", help="Moving AI .scen file (its first --agents lines)")
    p.add_argument("--agents", type=int, default=50, help="number of agents (default 50)")
    p.add_argument("--solver", default="lacam",
                   help="pibt, lacam, lacam_star, prioritized or cbs (default lacam)")
    p.add_argument("--time-limit", type=float, default=10.0, help="[s] (default 10)")
    p.add_argument("--seed", type=int, default=0, help="tie-breaking seed (default 0)")
    p.add_argument("--max-frames", type=int, default=300, help="GIF frames at most")
    p.add_argument("--no-gif", action="store_true", help="skip the GIF")
    p.add_argument("--out", default="out/mapf", help="output directory (default out/mapf)")
    p.set_defaults(func=_cmd_mapf)


def _cmd_mapf(args: argparse.Namespace) -> int:
    job = run_mapf(args.map, args.scen, args.out, agents=args.agents, solver=args.solver,
                   time_limit=args.time_limit, seed=args.seed, gif=not args.no_gif,
                   max_frames=args.max_frames)
    print(job.table)
    for path in (job.paths_json, job.paths_png, job.agents_gif):
        if path is not None:
            print(f"wrote {path}")
    return 0 if job.result.solved else 1
