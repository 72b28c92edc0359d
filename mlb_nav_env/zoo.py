"""RL Zoo routes that know the env: ``python -m mlb_nav_env.zoo {train,enjoy,record_video}``.

Each runs the ``rl_zoo3`` script of that name after importing :mod:`mlb_nav_env` (which
registers ``MLBWarehouse-v0`` and ``MLBWarehouseDynamic-v0``): ``rl_zoo3.record_video``
has no ``--gym-packages``, so on its own it cannot find the ids. ``train`` also gets our
hyperparameters (``--conf-file``, :data:`HYPERPARAMS`) and ``--num-threads 1`` unless
given. ``--env-kwargs`` values that are not Python literals are taken as strings
(``layout:thesis`` for ``layout:"'thesis'"``, which rl_zoo3 needs on its own).

Examples
--------
::

    python -m mlb_nav_env.zoo train --algo ppo --env MLBWarehouse-v0 -f logs --vec-env subproc
    python -m mlb_nav_env.zoo enjoy --algo ppo --env MLBWarehouse-v0 -f logs --no-render
    python -m mlb_nav_env.zoo record_video --algo ppo --env MLBWarehouse-v0 -f logs -n 500
"""

from __future__ import annotations

import ast
import runpy
import sys
from pathlib import Path

__all__ = ["HYPERPARAMS", "SCRIPTS", "main", "prepare_argv"]

#: The RL Zoo hyperparameter files shipped with the package, by algorithm.
HYPERPARAMS = {algo: Path(__file__).with_name("hyperparams") / f"{algo}.yml"
               for algo in ("ppo", "sac")}
SCRIPTS = ("train", "enjoy", "record_video")


def _literal(value: str) -> str:
    """``value`` when it is a Python literal, else its repr (a string)."""
    try:
        ast.literal_eval(value)
        return value
    except (ValueError, SyntaxError):
        if value.startswith(("dict(", "[", "{", "(")):  # rl_zoo3 evaluates these itself
            return value
        return repr(value)


def prepare_argv(script: str, args: list[str]) -> list[str]:
    """The arguments for ``rl_zoo3.<script>``: bare ``--env-kwargs`` strings quoted; for
    ``train``, our ``--conf-file`` for ``--algo`` (ppo or sac) and ``--num-threads 1``
    when not given; ``--gym-packages mlb_nav_env`` for ``train`` and ``enjoy``."""
    out: list[str] = []
    in_dict = False
    for a in args:
        if a.startswith("-") and not a.lstrip("-")[:1].isdigit():
            in_dict = a == "--env-kwargs"
            out.append(a)
        elif in_dict and ":" in a:
            key, _, value = a.partition(":")
            out.append(f"{key}:{_literal(value)}")
        else:
            out.append(a)
    if script in ("train", "enjoy") and "--gym-packages" not in out:
        out += ["--gym-packages", "mlb_nav_env"]
    if script == "train":
        algo = out[out.index("--algo") + 1] if "--algo" in out else "ppo"
        if "--conf-file" not in out and "-conf" not in out and algo in HYPERPARAMS:
            out += ["--conf-file", str(HYPERPARAMS[algo])]
        if "--num-threads" not in out and "-nt" not in out:
            out += ["--num-threads", "1"]
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m mlb_nav_env.zoo SCRIPT ARGS...``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in SCRIPTS:
        print(f"usage: python -m mlb_nav_env.zoo {{{','.join(SCRIPTS)}}} [rl_zoo3 arguments]"
              f"\n(hyperparameters: {HYPERPARAMS['ppo'].parent})", file=sys.stderr)
        return 2
    from .jobs._common import require

    try:
        require("rl_zoo3", "python -m mlb_nav_env.zoo", extra="zoo")
    except ValueError as e:
        print(f"mlb_nav_env.zoo: error: {e}", file=sys.stderr)
        return 2
    import mlb_nav_env  # noqa: F401  (registers the ids in this process)

    script, rest = argv[0], prepare_argv(argv[0], argv[1:])
    saved = sys.argv
    sys.argv = [f"rl_zoo3.{script}", *rest]
    try:
        runpy.run_module(f"rl_zoo3.{script}", run_name="__main__", alter_sys=True)
    except SystemExit as e:
        return int(e.code or 0) if not isinstance(e.code, str) else 1
    finally:
        sys.argv = saved
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
