"""Spreading independent jobs over threads (private): the compiled kernels release the GIL."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor


def on_threads(count: int, threads: int, work: Callable[[Iterator[int], int], None]) -> None:
    """Run ``work(jobs, k)`` on ``threads`` threads (k = 0 .. threads - 1; inline for one).

    ``jobs`` is one iterator over ``range(count)`` shared by all of them, so each job goes
    to exactly one thread, whichever is free; ``work`` sets up what its thread reuses from
    job to job. An exception in any thread is raised here, after all have finished.
    """
    jobs = iter(range(count))  # next() on a range iterator is atomic under the GIL
    if threads <= 1:
        work(jobs, 0)
        return
    with ThreadPoolExecutor(max_workers=threads) as pool:
        for f in [pool.submit(work, jobs, k) for k in range(threads)]:
            f.result()
