"""Independent runs on worker processes (the cutting cases, the scratch
study): one place for the pool, so every study runs its jobs the same way."""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Hashable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed

__all__ = ["run_jobs"]


def run_jobs(fn: Callable, jobs: dict[Hashable, tuple], workers: int = 1,
             executor: Executor | None = None) -> Iterator[tuple[Hashable, object]]:
    """Yields ``(key, fn(*args))`` for every ``key: args`` of ``jobs`` as each
    finishes: in this process when ``workers`` is 1 (or there is a single
    job) and no ``executor`` is given, else on ``executor`` or on a pool of
    ``workers`` spawned processes (``fn`` must be importable). Results do not
    depend on where a job ran."""
    if executor is None and (workers <= 1 or len(jobs) <= 1):
        for key, args in jobs.items():
            yield key, fn(*args)
        return
    pool = executor or ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
    try:
        futures = {pool.submit(fn, *args): key for key, args in jobs.items()}
        for f in as_completed(futures):
            yield futures[f], f.result()
    finally:
        if executor is None:
            pool.shutdown(wait=True)
