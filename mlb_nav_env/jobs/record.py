"""``mlb-nav record``: a GIF, an MP4 (or a single PNG) of one episode, driven by a trained
SB3 policy or by the scripted pure-pursuit controller."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ._common import (
    ENV_ID,
    check_policy_env,
    headless,
    int_arg,
    load_policy,
    out_dir,
    plain_name,
    policy_env_kwargs,
    prepare_out,
    require,
    resolve_policy_env,
)

__all__ = ["record_episode"]

FORMATS = (".gif", ".mp4", ".png")
MAX_FRAME_SIDE = 4096  # [px] of --size: a 4096 x 4096 RGB frame is 50 MB


def record_episode(path: str | Path, *, policy_path: str | None = None, layout: str = "thesis",
                   query: str | None = "long", seed: int = 0, frame_every: int = 2,
                   render_size: tuple[int, int] = (750, 450),
                   env_kwargs: dict[str, Any] | None = None,
                   env_id: str = ENV_ID) -> tuple[Path, Any]:
    """Run one episode with frames and write them to ``path`` (``.gif``, ``.mp4`` (H.264,
    through imageio-ffmpeg) or ``.png`` for the last frame). The scripted controller drives
    unless ``policy_path`` names an SB3 model (checked against the env's observation
    shape). ``env_id``: ``MLBWarehouse-v0`` or ``MLBWarehouseDynamic-v0``. Returns the path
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
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise ValueError(f"the output must end in {', '.join(FORMATS)}, got {str(path)!r}")
    if suffix == ".mp4":
        require("imageio_ffmpeg", "an .mp4 recording")
    headless()
    kwargs = {"layout": layout, **(env_kwargs or {})}
    env = gym.make(env_id, render_mode="rgb_array", render_size=tuple(render_size), **kwargs)
    try:
        if policy_path:
            policy = load_policy(policy_path, kwargs)
            check_policy_env(policy.model, env, policy_path, kwargs,
                             policy_env_kwargs(policy_path)[1])
        else:
            policy = mlb_nav_env.PurePursuit.for_env(env)
        ep = mlb_nav_env.rollout(env, policy, seed=seed,
                                 options={"query": query} if query else None, record=True,
                                 frame_every=frame_every)
    finally:
        env.close()
    path = Path(path)
    out_dir(path.parent)
    fps = env.metadata["render_fps"] / frame_every
    if suffix == ".mp4":
        return _save_mp4(ep.frames, path, fps), ep
    frames = ep.frames if suffix == ".gif" else ep.frames[-1:]
    return mlb_nav_env.save_frames(frames, path, fps=fps), ep


def _save_mp4(frames: list[Any], path: Path, fps: float) -> Path:
    """Write RGB frames as an H.264 MP4 (sides rounded up to even pixels, which the
    codec needs)."""
    import imageio_ffmpeg
    import numpy as np

    if not frames:
        raise ValueError("no frames to write")
    h, w = frames[0].shape[:2]
    eh, ew = h + h % 2, w + w % 2
    writer = imageio_ffmpeg.write_frames(str(path), (ew, eh), fps=fps, codec="libx264",
                                         pix_fmt_out="yuv420p", macro_block_size=1,
                                         ffmpeg_log_level="error")
    writer.send(None)  # start the encoder
    try:
        for f in frames:
            f = np.ascontiguousarray(f[..., :3], dtype=np.uint8)
            if (eh, ew) != (h, w):
                f = np.pad(f, ((0, eh - h), (0, ew - w), (0, 0)), mode="edge")
            writer.send(f)
    finally:
        writer.close()
    return path


def outcome(ep: Any) -> str:
    """``goal``, ``collision`` or ``time limit``."""
    return "goal" if ep.success else ("collision" if ep.collision else "time limit")


# -- mlb-nav record ------------------------------------------------------------------------


def _add_record(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "record", help="write a GIF or MP4 of one episode (a trained policy or the scripted one)",
        description=("Drive one episode of MLBWarehouse-v0 (MLBWarehouseDynamic-v0 with "
                     "--dynamic) and write it as an animated GIF or an MP4. A --policy runs "
                     "in the env it was trained in (its card or _train.json)."))
    who = p.add_mutually_exclusive_group(required=True)
    who.add_argument("--policy", help="an SB3 model (.zip) from mlb-nav train")
    who.add_argument("--scripted", action="store_true", help="the pure-pursuit controller")
    p.add_argument("--layout", default=None,
                   help="the env's layout (default: thesis, or the --policy's own)")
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
    p.add_argument("--format", choices=("gif", "mp4"), default=None,
                   help="the video format (default: from --name, else gif)")
    p.add_argument("--name", default=None,
                   help="file name under --out (.gif, .mp4 or .png; default episode.<format>)")
    p.set_defaults(func=_cmd_record)


def _cmd_record(args: argparse.Namespace) -> int:
    from .. import DYNAMIC_DEFAULTS

    name = args.name or f"episode.{args.format or 'gif'}"
    plain_name(name, suffixes=FORMATS)
    if args.format and args.name and Path(name).suffix.lower() != f".{args.format}":
        raise ValueError(f"--format {args.format} but --name {name!r} ends in "
                         f"{Path(name).suffix!r}")
    prepare_out(args.out)
    if args.policy is not None and not Path(args.policy).is_file():
        raise ValueError(f"--policy {args.policy!r}: no such file")
    query = None if args.query.lower() == "none" else args.query
    if args.agents is not None and (not args.dynamic or args.agents < 0):
        raise ValueError(f"--agents needs --dynamic and a number >= 0, got {args.agents}")
    given: dict[str, Any] = {"layout": args.layout} if args.layout else {}
    if args.dynamic:
        given.update({**DYNAMIC_DEFAULTS, "map_knowledge": args.knowledge})
        if args.agents is not None:
            given["dynamic_obstacles"] = args.agents
    kwargs = (resolve_policy_env(args.policy, given, "thesis") if args.policy
              else {"layout": "thesis", **given})
    layout = kwargs.pop("layout")
    path, ep = record_episode(Path(args.out) / name, policy_path=args.policy,
                              layout=layout, query=query, seed=args.seed,
                              frame_every=args.frame_every, render_size=tuple(args.size),
                              env_kwargs=kwargs)
    who = args.policy or "scripted pure pursuit"
    print(f"{who} on {ep.layout}: {outcome(ep)} after {ep.steps} steps "
          f"({ep.steps * 0.1:.1f} s), path {ep.path_length:.1f} m, return {ep.episode_return:.2f}")
    print(f"wrote {path} ({len(ep.frames)} frames)")
    return 0
