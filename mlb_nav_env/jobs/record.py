"""``mlb-nav record``: a GIF (or a single PNG) of one episode, driven by a trained SB3
policy or by the scripted pure-pursuit controller."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ._common import (
    DYNAMIC_ENV_ID,
    ENV_ID,
    headless,
    int_arg,
    load_policy,
    out_dir,
    plain_name,
    prepare_out,
)

__all__ = ["record_episode"]

MAX_FRAME_SIDE = 4096  # [px] of --size: a 4096 x 4096 RGB frame is 50 MB


def record_episode(path: str | Path, *, policy_path: str | None = None, layout: str = "thesis",
                   query: str | None = "long", seed: int = 0, frame_every: int = 2,
                   render_size: tuple[int, int] = (750, 450),
                   env_kwargs: dict[str, Any] | None = None,
                   env_id: str = ENV_ID) -> tuple[Path, Any]:
    """Run one episode with frames and write them to ``path`` (``.gif``, or ``.png`` for
    the last frame). The scripted controller drives unless ``policy_path`` names an SB3
    model. ``env_id``: ``MLBWarehouse-v0`` or ``MLBWarehouseDynamic-v0``. Returns the path
    and the :class:`mlb_nav_env.Episode`.

    Examples
    --------
    >>> path, ep = record_episode("out/episode.gif", layout="open")  # doctest: +SKIP
    """
    import gymnasium as gym

    import mlb_nav_env

    if isinstance(frame_every, bool) or not isinstance(frame_every, int) or frame_every < 1:
        raise ValueError(f"frame_every must be an integer >= 1, got {frame_every!r}")
    size = tuple(render_size)
    if len(size) != 2 or not all(isinstance(v, int) and not isinstance(v, bool)
                                 and 16 <= v <= MAX_FRAME_SIDE for v in size):
        raise ValueError(f"render_size must be 2 integers in [16, {MAX_FRAME_SIDE}] px, "
                         f"got {render_size!r}")
    if Path(path).suffix.lower() not in (".gif", ".png"):
        raise ValueError(f"the output must end in .gif or .png, got {str(path)!r}")
    headless()
    kwargs = {"layout": layout, **(env_kwargs or {})}
    env = gym.make(env_id, render_mode="rgb_array", render_size=tuple(render_size), **kwargs)
    try:
        policy = (load_policy(policy_path, kwargs) if policy_path
                  else mlb_nav_env.PurePursuit.for_env(env))
        ep = mlb_nav_env.rollout(env, policy, seed=seed,
                                 options={"query": query} if query else None, record=True,
                                 frame_every=frame_every)
    finally:
        env.close()
    path = Path(path)
    out_dir(path.parent)
    frames = ep.frames if path.suffix.lower() == ".gif" else ep.frames[-1:]
    fps = env.metadata["render_fps"] / frame_every
    return mlb_nav_env.save_frames(frames, path, fps=fps), ep


def outcome(ep: Any) -> str:
    """``goal``, ``collision`` or ``time limit``."""
    return "goal" if ep.success else ("collision" if ep.collision else "time limit")


# -- mlb-nav record ------------------------------------------------------------------------


def _add_record(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "record", help="write a GIF of one episode (a trained policy or the scripted one)",
        description=("Drive one episode of MLBWarehouse-v0 (MLBWarehouseDynamic-v0 with "
                     "--dynamic) and write it as an animated GIF."))
    who = p.add_mutually_exclusive_group(required=True)
    who.add_argument("--policy", help="an SB3 model (.zip) from mlb-nav train")
    who.add_argument("--scripted", action="store_true", help="the pure-pursuit controller")
    p.add_argument("--layout", default="thesis")
    p.add_argument("--query", default="long",
                   help="a named query of the layout (long, medium, short; 'none' samples "
                        "a trip with --seed)")
    p.add_argument("--seed", type=int_arg(0), default=0)
    p.add_argument("--dynamic", action="store_true",
                   help="MLBWarehouseDynamic-v0: moving agents, pallets, replanning")
    p.add_argument("--knowledge", default="static_only",
                   choices=("full", "static_only", "partial"),
                   help="map_knowledge with --dynamic (default static_only)")
    p.add_argument("--agents", type=int_arg(0, 1000), default=None, metavar="N",
                   help="moving agents with --dynamic (default: the env's 10)")
    p.add_argument("--frame-every", type=int_arg(1, 10_000), default=2,
                   help="keep every n-th frame")
    p.add_argument("--size", type=int_arg(16, MAX_FRAME_SIDE), nargs=2, default=[750, 450],
                   metavar=("W", "H"), help=f"frame size [px], 16..{MAX_FRAME_SIDE} each")
    p.add_argument("--out", default="out")
    p.add_argument("--name", default="episode.gif", help="file name under --out (.gif or .png)")
    p.set_defaults(func=_cmd_record)


def _cmd_record(args: argparse.Namespace) -> int:
    plain_name(args.name, suffixes=(".gif", ".png"))
    prepare_out(args.out)
    if args.policy is not None and not Path(args.policy).is_file():
        raise ValueError(f"--policy {args.policy!r}: no such file")
    query = None if args.query.lower() == "none" else args.query
    if args.agents is not None and (not args.dynamic or args.agents < 0):
        raise ValueError(f"--agents needs --dynamic and a number >= 0, got {args.agents}")
    dyn_kwargs: dict[str, Any] = {"map_knowledge": args.knowledge}
    if args.agents is not None:
        dyn_kwargs["dynamic_obstacles"] = args.agents
    dynamic = {"env_id": DYNAMIC_ENV_ID, "env_kwargs": dyn_kwargs} if args.dynamic else {}
    path, ep = record_episode(Path(args.out) / args.name, policy_path=args.policy,
                              layout=args.layout, query=query, seed=args.seed,
                              frame_every=args.frame_every, render_size=tuple(args.size),
                              **dynamic)
    who = args.policy or "scripted pure pursuit"
    print(f"{who} on {ep.layout}: {outcome(ep)} after {ep.steps} steps "
          f"({ep.steps * 0.1:.1f} s), path {ep.path_length:.1f} m, return {ep.episode_return:.2f}")
    print(f"wrote {path} ({len(ep.frames)} frames)")
    return 0
