"""``mlb-nav view``: the parser and the command (``mlb_nav_env.cli`` registers them).

``mlb-nav view [MAP.yaml | --layout NAME] [--script FILE] [--screenshot PATH]``. With
``--script`` the events of the file (see :mod:`.events`) run off-screen, without opening a
window, and the session ends after the last one; ``--screenshot`` saves the final frame as
a PNG. Only the standard library is imported until the command runs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__: list[str] = []


# -- mlb-nav view --------------------------------------------------------------------------
def _add_view(sub: argparse._SubParsersAction) -> None:
    """Declare ``mlb-nav view``."""
    keys = "mlb_astar, astar, dijkstra, bidirectional_astar, mlb_astar[thesis]"
    p = sub.add_parser(
        "view",
        help="the planner viewer: click a start and a goal, compare the planners",
        description=(
            "The thesis's GUI on pygame: the map or its costmap, the inflation slider, "
            "planner tick boxes, clicks for start and goal, paths in the thesis's colours "
            "and a results table. Keys: P plan, C clear, V view, [ ] inflation, 1-5 "
            "planners, S screenshot, L load map, Q quit. With --script the session runs "
            "headless (see docs/viewer.md for the script format)."
        ),
    )
    p.add_argument("map", nargs="?", help="a ROS map_server YAML (default: --layout)")
    p.add_argument("--layout", default=None,
                   help="a generated layout: thesis, open, corridors or random (default thesis)")
    p.add_argument("--seed", type=int, default=0, help="seed of a random layout (default 0)")
    p.add_argument("--resolution", type=float, default=0.05,
                   help="[m/cell] of a generated layout (default 0.05)")
    p.add_argument("--radius", type=int, default=5,
                   help="inflation radius [cells], 0..20 (default 5)")
    p.add_argument("--planners", default=None,
                   help=f"comma-separated planners to tick (default all: {keys})")
    p.add_argument("--script", default=None,
                   help="JSON-lines events to run headless (see mlb_nav_env.viewer.events)")
    p.add_argument("--screenshot", default=None, help="save the final frame to this PNG")
    p.set_defaults(func=_cmd_view)


def _cmd_view(args: argparse.Namespace) -> int:
    """Run ``mlb-nav view``."""
    from planners.pictures import save_png

    from . import events as ev
    from .app import ViewerApp
    from .sources import MapSource
    from .state import Viewer

    if args.map is not None and args.layout is not None:
        raise ValueError("give a map YAML or --layout, not both")
    events = ev.load_script(args.script) if args.script else None
    if args.map is not None:
        source = MapSource.from_yaml(args.map)
    else:
        source = MapSource.from_layout(args.layout or "thesis", resolution=args.resolution,
                                       seed=args.seed)
    chosen = None if args.planners is None else [
        k.strip() for k in args.planners.split(",") if k.strip()]
    viewer = Viewer(source, radius=args.radius, chosen=chosen)
    try:
        app = ViewerApp(viewer, visible=events is None, console=print)
    except RuntimeError as e:  # pygame.error: no display
        raise OSError(f"cannot open a window ({e}); run with --script, or set "
                      "SDL_VIDEODRIVER=dummy") from e
    try:
        if events is None:
            app.loop()
        else:
            app.run(events)
        if args.screenshot:
            path = save_png(app.frame(), args.screenshot)
            print(f"wrote {Path(path)}")
    finally:
        app.close()
    sys.stdout.flush()
    return 0
