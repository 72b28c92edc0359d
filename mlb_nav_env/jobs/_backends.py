"""Where the episodes of ``mlb-nav eval``, ``mlb-nav bench`` and ``benchmarks.dynamic``
run: this process, a pool of ``spawn`` worker processes, or Ray tasks.

Every task is a pure function of its arguments (episodes depend only on their seeds), so
the backends give the same results; they differ in where the work runs. With Ray, each
task is a remote function call (one CPU each) retried up to ``RAY_RETRIES`` times if its
worker process dies; results arrive in completion order, as from the local pool.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

__all__ = ["BACKENDS", "RAY_RETRIES", "add_backend_args", "init_ray", "run_tasks"]

BACKENDS = ("local", "ray")
#: How many times Ray re-runs a task whose worker died (a killed process, a lost node).
RAY_RETRIES = 3

T = TypeVar("T")
R = TypeVar("R")


def add_backend_args(p: argparse.ArgumentParser) -> None:
    """``--backend local|ray`` and ``--address``."""
    p.add_argument("--backend", choices=BACKENDS, default="local",
                   help="local: --workers spawn processes on this machine; ray: one Ray task "
                        "per batch of episodes (default: local)")
    p.add_argument("--address", default=None,
                   help="with --backend ray: the cluster to join (e.g. auto, or "
                        "ray://head:10001); default: RAY_ADDRESS, else a local Ray with "
                        "--workers CPUs")


def init_ray(address: str | None = None, num_cpus: int | None = None) -> Any:
    """Connect to the Ray cluster at ``address`` (or ``RAY_ADDRESS``), or start a local
    one with ``num_cpus`` CPUs; nothing when Ray is already initialised. Returns ``ray``.

    Raises
    ------
    ValueError
        When Ray is not installed.
    """
    from ._common import require

    require("ray", "--backend ray", extra="ray")
    address = address or os.environ.get("RAY_ADDRESS") or None
    if address is None:  # a private local cluster: no token to share
        os.environ.setdefault("RAY_AUTH_MODE", "disabled")
    import ray

    if not ray.is_initialized():
        ray.init(address=address, num_cpus=None if address else num_cpus,
                 include_dashboard=False, logging_level="ERROR", log_to_driver=False,
                 configure_logging=True)
    return ray


def run_tasks(fn: Callable[[T], R], tasks: Sequence[T], *, backend: str = "local",
              workers: int = 1, address: str | None = None) -> Iterator[R]:
    """``fn(task)`` for every task, yielded as each finishes (in any order).

    ``backend="local"``: in this process when ``workers == 1``, else in a pool of
    ``min(workers, len(tasks))`` ``spawn`` processes. ``backend="ray"``: as Ray tasks on
    the cluster of :func:`init_ray` (``workers`` CPUs when it starts a local one). ``fn``
    must be importable by name (a module-level function) for both pools.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if not tasks:
        return
    if backend == "local":
        if workers == 1:
            for t in tasks:
                yield fn(t)
            return
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(min(workers, len(tasks))) as pool:
            yield from pool.imap_unordered(fn, tasks)
        return
    ray = init_ray(address, workers)
    remote = ray.remote(num_cpus=1, max_retries=RAY_RETRIES)(fn)
    pending = [remote.remote(t) for t in tasks]
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                yield ray.get(ref)
    finally:
        for ref in pending:  # stopped early (an error, a closed generator)
            ray.cancel(ref, force=True)
