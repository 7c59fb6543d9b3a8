"""Checkpoints of long runs: the full engine state plus the run's own loop
state (partial time series, counters), in one HDF5 file written atomically
(temporary file and rename), so a crash or ``kill -9`` during a write leaves the
previous checkpoint intact.

Signals: :class:`Interrupts` turns SIGINT and SIGTERM into a flag that the run
loops check between chunks; they then write a final checkpoint and a partial
summary, and raise :class:`Interrupted` (the CLI exits non-zero and says how to
resume).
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
from .io import SEAL_SIZE, atomic_path, open_sealed, seal

__all__ = ["FORMAT_VERSION", "write_checkpoint", "read_checkpoint", "Interrupts", "Interrupted", "Checkpointer"]

FORMAT_VERSION = 1


class Interrupted(PebbledemError):
    """A run stopped on SIGINT/SIGTERM after writing its checkpoint."""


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


def read_checkpoint(path: str | Path) -> tuple[_core.Simulation, dict, dict[str, np.ndarray]]:
    """(engine simulation, meta, series) of a checkpoint; a bad file is an InputError."""
    p = Path(path)
    with open_sealed(p, "checkpoint", " (nothing to resume)") as f:
        try:
            if f.attrs.get("kind") != "pebbledem-checkpoint":
                raise InputError(f"{p} is not a pebbledem checkpoint")
            if int(f.attrs.get("format_version", -1)) != FORMAT_VERSION:
                raise InputError(f"{p}: checkpoint format {f.attrs.get('format_version')} (this pebbledem reads {FORMAT_VERSION})")
            meta = json.loads(f.attrs["meta"])
            state = f["state"][()].tobytes()
            series = {k: v[()] for k, v in f["series"].items()}
        except (KeyError, ValueError, TypeError, OSError, RuntimeError, AttributeError) as e:
            raise InputError(f"checkpoint {p} is incomplete or corrupt: {e}") from None
    return _core.Simulation.from_state_bytes(state), meta, series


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
