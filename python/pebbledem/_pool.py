"""Independent runs on worker processes (the cutting cases, the scratch
study, the gravel study, sweeps and the optimiser on local processes): one
place for the pool, so every study runs and stops its jobs the same way.

Stopping a pool: SIGINT or SIGTERM to the parent (alone, or with its whole
process group, as Ctrl-C sends it) is passed on to every worker, so that the
runs in progress write their checkpoints and stop; no job that had not
started starts any more (jobs already handed to a worker see a shared stop
flag and return at once), and the parent raises the first run's
:class:`~pebbledem.checkpoint.Interrupted` once every worker has stopped.
A SIGTERM to the parent alone stops its workers too.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
from collections.abc import Callable, Hashable, Iterator
from concurrent.futures import FIRST_COMPLETED, CancelledError, Executor, ProcessPoolExecutor, as_completed, wait
from concurrent.futures.process import BrokenProcessPool

from ._core import InputError
from .checkpoint import Interrupted

__all__ = ["run_jobs", "check_workers"]

#: Seconds between looks at the stop flag while waiting for results.
_POLL = 0.2
_SIGNALS = (signal.SIGINT, signal.SIGTERM)

# In a worker process: the pool's stop flag (a multiprocessing Event).
_STOP = None


def check_workers(name: str, value) -> None:
    """Refuses (InputError, naming ``name``) a worker count that is not an
    integer in [1, 64]."""
    if not (isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= 64):
        raise InputError(f"invalid input `{name}` = {value!r}: an integer in [1, 64]")


class _NotStarted(Exception):
    """A job a worker skipped because the pool was being stopped."""


def _worker_init(stop) -> None:
    """Worker start: keep the stop flag; a signal between runs sets it (a run
    with checkpoints installs its own handlers while it runs)."""
    global _STOP
    _STOP = stop
    for s in _SIGNALS:
        signal.signal(s, lambda signum, frame: stop.set())


def _guarded(fn: Callable, args: tuple):
    if _STOP is not None and _STOP.is_set():
        raise _NotStarted()
    try:
        return fn(*args)
    except Interrupted:
        if _STOP is not None:
            _STOP.set()
        raise


def run_jobs(fn: Callable, jobs: dict[Hashable, tuple], workers: int = 1, executor: Executor | None = None,
             on_error: Callable[[Hashable, Exception], None] | None = None,
             heartbeat: tuple[float, Callable[[], None]] | None = None) -> Iterator[tuple[Hashable, object]]:
    """Yields ``(key, fn(*args))`` for every ``key: args`` of ``jobs`` as each
    finishes: in this process when ``workers`` is 1 (or there is a single
    job) and no ``executor`` is given, else on ``executor`` or on a pool of
    ``workers`` spawned processes (``fn`` must be importable). Results do not
    depend on where a job ran. On a pool of its own, SIGINT and SIGTERM stop
    every worker (module docstring) and raise :class:`Interrupted`.

    A job that raises: with ``on_error``, ``on_error(key, exception)`` is
    called and the others go on (an :class:`Interrupted` is never an error:
    it stops the run); without, the exception propagates, on a pool after
    the other jobs have run (a cut writes its own results, which a rerun
    reuses).

    ``heartbeat = (seconds, fn)``: on a pool of its own, ``fn()`` is called
    that often while jobs run (a progress report of the runs in progress)."""
    if executor is None and (workers <= 1 or len(jobs) <= 1):
        for key, args in jobs.items():
            r = _call(fn, args, key, on_error)
            if r is not _FAILED:
                yield key, r
        return
    if executor is not None:
        futures = {executor.submit(fn, *args): key for key, args in jobs.items()}
        for f in as_completed(futures):
            r = _call(f.result, (), futures[f], on_error)
            if r is not _FAILED:
                yield futures[f], r
        return
    yield from _own_pool(fn, jobs, workers, on_error, heartbeat)


_FAILED = object()


def _call(fn: Callable, args: tuple, key: Hashable, on_error):
    """``fn(*args)``, or :data:`_FAILED` after ``on_error`` took its exception."""
    try:
        return fn(*args)
    except (Interrupted, _NotStarted, CancelledError, BrokenProcessPool):
        raise
    except Exception as e:
        if on_error is None:
            raise
        on_error(key, e)
        return _FAILED


def _own_pool(fn: Callable, jobs: dict[Hashable, tuple], workers: int, on_error,
              heartbeat) -> Iterator[tuple[Hashable, object]]:
    ctx = multiprocessing.get_context("spawn")
    stop = ctx.Event()
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init, initargs=(stop,))
    caught: list[int] = []

    def on_signal(signum, frame):  # noqa: ARG001
        caught.append(signum)
        stop.set()
        # Passed on: a worker that got it from the process group too just
        # sets its flag twice.
        for p in list((getattr(pool, "_processes", None) or {}).values()):
            try:
                os.kill(p.pid, signum)
            except (ProcessLookupError, AttributeError):
                pass

    old = {}
    for s in _SIGNALS:
        try:
            old[s] = signal.signal(s, on_signal)
        except ValueError:  # not the main thread: signals stay as they are
            pass
    interrupted: list[Interrupted] = []
    try:
        pending = {pool.submit(_guarded, fn, args): key for key, args in jobs.items()}
        cancelled = False
        beat = time.monotonic()
        while pending:
            done, _ = wait(pending, timeout=_POLL, return_when=FIRST_COMPLETED)
            if heartbeat is not None and not caught and time.monotonic() - beat >= heartbeat[0]:
                beat = time.monotonic()
                heartbeat[1]()
            if (caught or interrupted) and not cancelled:
                for f in pending:
                    f.cancel()  # those no worker has been handed yet
                cancelled = True
            for f in done:
                key = pending.pop(f)
                try:
                    r = _call(f.result, (), key, on_error)
                except (_NotStarted, CancelledError):
                    continue
                except Interrupted as e:
                    interrupted.append(e)
                    continue
                except BrokenProcessPool:
                    if caught:  # a worker stopped by the signal before it had set up its handlers
                        continue
                    raise
                if r is not _FAILED:
                    yield key, r
        if caught or interrupted:
            if interrupted:
                e, more = interrupted[0], len(interrupted) - 1
                if more:
                    raise Interrupted(e.signum, e.step, e.checkpoint,
                                      f"{e.how} (and {more} more run{'s' if more > 1 else ''} stopped"
                                      f"{', each with its checkpoint' if e.checkpoint else ''})")
                raise e
            raise Interrupted(caught[0], None, None)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        # On an error the jobs not started yet still run (their results are
        # reused by a rerun); on a stop they were cancelled above.
        pool.shutdown(wait=True)
