"""Checkpoints of long runs: the full engine state plus the run's own loop
state (partial time series, counters), in one HDF5 file written atomically
(temporary file and rename), so a crash or ``kill -9`` during a write leaves the
previous checkpoint intact.

The one run loop of long jobs is :class:`RunLoop`: the UCS test and the cut
step their simulation in chunks and call :meth:`RunLoop.tick` after each; it
writes a checkpoint when one is due, and on SIGINT/SIGTERM (turned into a flag
by :class:`Interrupts`) writes a final checkpoint and a partial summary and
raises :class:`Interrupted`, whose ``exit_code`` (128 + the signal number) the
CLI returns.
"""

from __future__ import annotations

import json
import signal
import time
from pathlib import Path

import h5py
import numpy as np

from . import _core
from ._core import InputError, PebbledemError
from .io import SEAL_SIZE, atomic_path, open_sealed, seal, write_json

__all__ = ["FORMAT_VERSION", "write_checkpoint", "read_checkpoint", "read_meta", "check_belongs", "Interrupts", "Interrupted", "Checkpointer", "RunLoop"]

FORMAT_VERSION = 1


class Interrupted(PebbledemError):
    """A run stopped on a signal after writing its checkpoint (if it keeps one).

    ``signum`` is the signal, ``step`` the last step done (None: stopped
    between runs, before any step of one), ``checkpoint`` the file written
    (or None), ``at`` where it stopped in words (default: the step, or
    "between runs"); ``exit_code`` is the shell's convention, 128 +
    signal number (130 for Ctrl-C, 143 for SIGTERM)."""

    def __init__(self, signum: int, step: int | None, checkpoint: Path | None = None,
                 how: str = "rerun the same command with --resume to continue", at: str | None = None) -> None:
        self.signum = int(signum)
        self.step = None if step is None else int(step)
        self.checkpoint = checkpoint
        self.how = how
        self.at = at
        hint = f"; checkpoint {checkpoint} written: {how}" if checkpoint else ""
        at = at or ("between runs" if self.step is None else f"at step {self.step}")
        super().__init__(f"interrupted by signal {self.signum} {at}{hint}")

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    def __reduce__(self):  # picklable across worker processes despite the custom signature
        return (Interrupted, (self.signum, self.step, self.checkpoint, self.how, self.at))


def write_checkpoint(path: str | Path, state: bytes, meta: dict, series: dict[str, np.ndarray]) -> None:
    """Writes one checkpoint atomically."""
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w", userblock_size=SEAL_SIZE) as f:
            f.attrs["kind"] = "pebbledem-checkpoint"
            f.attrs["format_version"] = FORMAT_VERSION
            f.attrs["pebbledem_version"] = _core.__version__
            f.attrs["written_at"] = time.time()
            f.attrs["meta"] = json.dumps(meta)
            f.create_dataset("state", data=np.frombuffer(state, dtype=np.uint8))
            g = f.create_group("series")
            for k, v in series.items():
                g.create_dataset(k, data=np.asarray(v, dtype=float))
        seal(tmp)


def _read(path: str | Path, whole: bool) -> tuple[dict, bytes | None, dict[str, np.ndarray]]:
    """(meta, state bytes, series) of a checkpoint, or only its meta (``whole``
    False); the file's kind and format are checked either way, and a bad
    file is an InputError."""
    p = Path(path)
    with open_sealed(p, "checkpoint", " (nothing to resume)") as f:
        try:
            if f.attrs.get("kind") != "pebbledem-checkpoint":
                raise InputError(f"{p} is not a pebbledem checkpoint")
            if int(f.attrs.get("format_version", -1)) != FORMAT_VERSION:
                raise InputError(f"{p}: checkpoint format {f.attrs.get('format_version')} (this pebbledem reads {FORMAT_VERSION})")
            meta = json.loads(f.attrs["meta"])
            if not whole:
                return meta, None, {}
            state = f["state"][()].tobytes()
            series = {k: v[()] for k, v in f["series"].items()}
        except (KeyError, ValueError, TypeError, OSError, RuntimeError, AttributeError) as e:
            raise InputError(f"checkpoint {p} is incomplete or corrupt: {e}") from None
    return meta, state, series


def read_checkpoint(path: str | Path) -> tuple[_core.Simulation, dict, dict[str, np.ndarray]]:
    """(engine simulation, meta, series) of a checkpoint; a bad file is an InputError."""
    meta, state, series = _read(path, whole=True)
    return _core.Simulation.from_state_bytes(state), meta, series


def read_meta(path: str | Path) -> dict:
    """The loop meta of a checkpoint (its ``kind``, ``config``, ``done``, ...)
    without loading the state; a bad file is an InputError."""
    return _read(path, whole=False)[0]


def check_belongs(path: str | Path, meta: dict, kind: str, config: dict) -> None:
    """Refuses (InputError) a checkpoint whose meta is of another kind of run
    or other inputs than ``config``. The thread count is not an input: it
    never changes a result (bit-identical on 1 and 2), so a run may resume
    on another."""
    def inputs(c):
        return {k: v for k, v in c.items() if k != "threads"} if isinstance(c, dict) else c

    if meta.get("kind") != kind or inputs(meta.get("config")) != inputs(config):
        raise InputError(f"checkpoint {path} belongs to another run (kind or inputs differ)")


class Interrupts:
    """Context manager: SIGINT/SIGTERM set ``.caught`` instead of killing the run."""

    def __init__(self) -> None:
        self.caught: int | None = None
        self._old: dict = {}

    def _handler(self, signum, frame) -> None:  # noqa: ARG002
        self.caught = signum

    def __enter__(self) -> "Interrupts":
        for s in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[s] = signal.signal(s, self._handler)
            except ValueError:  # not the main thread: signals stay as they are
                pass
        return self

    def __exit__(self, *exc) -> None:
        for s, h in self._old.items():
            signal.signal(s, h)


class Checkpointer:
    """Decides when to write: every ``every_steps`` steps or ``every_seconds`` of wall time."""

    def __init__(self, path: str | Path | None, every_steps: int = 0, every_seconds: float = 60.0) -> None:
        self.path = Path(path) if path else None
        self.every_steps = int(every_steps)
        self.every_seconds = float(every_seconds)
        self._last_t = time.perf_counter()
        self._last_step = 0
        self.written = 0
        self.seconds = 0.0

    def due(self, step: int) -> bool:
        if self.path is None:
            return False
        if self.every_steps and step - self._last_step >= self.every_steps:
            return True
        return bool(self.every_seconds) and time.perf_counter() - self._last_t >= self.every_seconds

    def write(self, step: int, state: bytes, meta: dict, series: dict) -> None:
        t = time.perf_counter()
        write_checkpoint(self.path, state, meta, series)
        self.seconds += time.perf_counter() - t
        self._last_t = time.perf_counter()
        self._last_step = step
        self.written += 1


class RunLoop:
    """Checkpoint cadence, SIGINT/SIGTERM, partial summary and resume of one
    chunked run of kind ``kind`` with inputs ``config`` (a dict; a checkpoint
    of another kind or with other inputs is refused on resume).

    ``on_write(path, step)``, when given, is called after each checkpoint
    written (a cluster worker posts it to its client).

    Use as a context manager around the stepping loop::

        loop = RunLoop("cut", cfg.to_dict(), checkpoint=ck, resume=resume, out=out)
        if resume:
            core_sim, meta, series = loop.load()
        with loop:
            while ...:
                sim.run(chunk)
                loop.tick(done, sim, meta, series=lambda: {...}, partial=lambda: {...})
    """

    def __init__(self, kind: str, config: dict, *, checkpoint: str | Path | None = None, every_steps: int = 0,
                 every_seconds: float = 60.0, resume: bool = False, out: str | Path | None = None,
                 on_write=None) -> None:
        if resume and checkpoint is None:
            raise InputError("--resume needs a checkpoint path")
        self.kind = kind
        self.config = config
        self.resume = bool(resume)
        self.out = Path(out) if out is not None else None
        self.ckpt = Checkpointer(checkpoint, every_steps, every_seconds)
        self.on_write = on_write
        self._irq = Interrupts()

    def load(self) -> tuple[_core.Simulation, dict, dict[str, np.ndarray]]:
        """(core simulation, loop meta, series) of the checkpoint to resume."""
        core_sim, meta, series = read_checkpoint(self.ckpt.path)
        check_belongs(self.ckpt.path, meta, self.kind, self.config)
        if "threads" in self.config:
            meta["config"] = dict(meta["config"], threads=self.config["threads"])
            core_sim.set_threads(int(self.config["threads"]))
        return core_sim, meta, series

    def __enter__(self) -> "RunLoop":
        self._irq.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        self._irq.__exit__(*exc)

    @property
    def written(self) -> int:
        """Checkpoints written so far."""
        return self.ckpt.written

    @property
    def seconds(self) -> float:
        """Wall seconds spent writing checkpoints."""
        return self.ckpt.seconds

    def tick(self, done: int, sim, meta: dict, *, series, partial, before_stop=None) -> None:
        """After a chunk ending at step ``done``: a checkpoint of ``sim``,
        ``meta`` and ``series()`` when one is due; on a caught signal also the
        final checkpoint, ``partial()`` merged into OUT/partial_summary.json,
        ``before_stop()`` (e.g. closing a progress bar), then
        :class:`Interrupted`."""
        caught = self._irq.caught
        if caught is None and not self.ckpt.due(done):
            return
        if self.ckpt.path is not None:
            data = series()
            self.ckpt.write(done, sim.to_state_bytes(), meta, data)
            if self.on_write is not None:
                self.on_write(self.ckpt.path, done)
        if caught is None:
            return
        if before_stop is not None:
            before_stop()
        if self.out is not None:
            write_json(self.out / "partial_summary.json", {
                "partial": True, "steps": done, "simulated_time_s": sim.time, **partial(),
                "checkpoint": str(self.ckpt.path) if self.ckpt.path else None, "signal": caught,
            })
        raise Interrupted(caught, done, self.ckpt.path)
