"""The ``mlb-nav`` command line.

Each subcommand is a pair of functions: ``_add_<name>(subparsers)`` declares its parser and
sets ``func``; ``_cmd_<name>(args) -> int`` runs it. To add a subcommand (demo, bench,
eval, train, view, record, mapf, fleet), write that pair and list the ``_add_`` function in
``_SUBCOMMANDS``. Heavy imports happen inside the ``_cmd_`` functions, so ``--help`` is fast.

Examples
--------
>>> main(["map", "export", "--help"])  # doctest: +SKIP
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from .jobs import bench, demo, evaluate, fleet, mapf, record, train
from .jobs._common import float_arg, int_arg
from .viewer import command as view

__all__ = ["build_parser", "main"]


# -- mlb-nav map ... -----------------------------------------------------------------------


def _add_map(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("map", help="warehouse maps: export layouts as ROS map_server maps")
    msub = p.add_subparsers(dest="map_command", metavar="{export}", required=True)
    e = msub.add_parser(
        "export",
        help="write a layout as <name>.yaml + <name>.pgm (Nav2 map_server) and a PNG preview",
        description=(
            "Write a warehouse layout as a ROS map_server map (YAML + PGM) and a PNG "
            "preview of its costmap with shelves coloured by kind and places marked."
        ),
    )
    e.add_argument("--layout", default="thesis",
                   help="thesis, open, corridors or random (default: thesis)")
    e.add_argument("--seed", type=int_arg(0), default=None, help="seed of a random layout")
    e.add_argument("--resolution", type=float_arg(0, strict=True), default=0.05,
                   help="[m/cell] (default: 0.05)")
    e.add_argument("--inflation-radius", type=int_arg(0, 1000), default=5,
                   help="inflation radius in the preview [cells] (default: 5)")
    e.add_argument("--inscribed-radius", type=float_arg(0), default=0.0,
                   help="inscribed radius in the preview [m] (default: 0)")
    e.add_argument("--name", default=None, help="file stem (default: the layout name)")
    e.add_argument("--out", required=True, help="output directory (created if missing)")
    e.set_defaults(func=_cmd_map_export)


def _cmd_map_export(args: argparse.Namespace) -> int:
    import warehouses

    layout = warehouses.generate(args.layout, seed=args.seed)
    out = warehouses.export_layout(
        layout,
        args.out,
        resolution=args.resolution,
        inflation_cells=args.inflation_radius,
        inscribed_radius=args.inscribed_radius,
        name=args.name,
    )
    rows, cols = layout.grid_shape(args.resolution)
    print(f"{layout.name}: {layout.width:g} m x {layout.height:g} m, "
          f"{rows} x {cols} cells at {args.resolution:g} m/cell")
    for path in (out.yaml, out.image, out.preview):
        print(f"wrote {path}")
    return 0


# -- the parser ----------------------------------------------------------------------------

_SUBCOMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    _add_map,
    demo._add_demo,
    bench._add_bench,
    evaluate._add_eval,
    train._add_train,
    record._add_record,
    view._add_view,
    mapf._add_mapf,
    fleet._add_fleet,
]


class _Parser(argparse.ArgumentParser):
    """Usage errors on one line, ``mlb-nav: error: ...``, exit code 2 (subparsers too)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sub = self.prog.partition(" ")[2]
        where = f"{sub}: " if sub else ""
        self.exit(2, f"mlb-nav: error: {where}{_one_line(message)} "
                     f"(see {self.prog} --help)\n")


def _one_line(message: object, limit: int = 1000) -> str:
    """The message on one line, cut to ``limit`` characters."""
    text = " ".join(str(message).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def build_parser() -> argparse.ArgumentParser:
    """The ``mlb-nav`` parser with every registered subcommand."""
    parser = _Parser(
        prog="mlb-nav",
        description="Warehouse robot navigation around MLB A* (Multi-Landmark Bidirectional A*).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for add in _SUBCOMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``mlb-nav`` with ``argv`` (default: the process's arguments); return the exit code.

    Errors in the user's input (an unknown layout, a bad resolution, a bad map file) are
    reported on stderr as ``mlb-nav: error: ...`` on one line with exit code 2; so are a
    memory budget exceeded (``MemoryError``) and a bad argument type (``TypeError``).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, OSError, TypeError, MemoryError) as e:
        sys.stdout.flush()
        msg = str(e) or type(e).__name__
        if isinstance(e, MemoryError) and not str(e):
            msg = "out of memory"
        parser.exit(2, f"{parser.prog}: error: {_one_line(msg)}\n")
    return 2  # pragma: no cover - parser.exit raises


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
