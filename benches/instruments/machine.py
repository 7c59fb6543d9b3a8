"""What machine a benchmark ran on, and how much of it the host took.

Absolute timings differ between the machines the project runs on (the
slowest Intel Xeon gives a third of the fastest one's rate), so every
timed benchmark should say which CPU it had and the share of CPU time
stolen by other guests while it ran (docs/performance.md)."""

from __future__ import annotations

import os
import platform
from pathlib import Path


def cpu_ticks() -> list[int] | None:
    """The machine's CPU counters (`/proc/stat`, first line), None off Linux."""
    try:
        return [int(x) for x in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
    except (OSError, ValueError, IndexError):
        return None


def steal_fraction(before: list[int], after: list[int]) -> float:
    """The share of the CPU time between two `/proc/stat` readings that the
    hypervisor gave to other guests (the 8th field, steal)."""
    d = [b - a for a, b in zip(before, after)]
    total = sum(d[:8])
    return d[7] / total if total > 0 else 0.0


def idle_fraction(before: list[int], after: list[int]) -> float:
    """The share of the CPU time between two `/proc/stat` readings that no
    process used (idle and iowait: on two cores, a one-thread stretch of a
    two-thread run shows as half idle)."""
    d = [b - a for a, b in zip(before, after)]
    total = sum(d[:8])
    return (d[3] + d[4]) / total if total > 0 else 0.0


def describe() -> dict:
    """The CPU model (`/proc/cpuinfo`, else `platform.processor()`), its
    logical CPU count and the Python implementation's platform string."""
    model = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu_model": model, "cpus": os.cpu_count(), "platform": platform.platform()}


class Window:
    """The steal and idle shares over a stretch of code: `with Window() as w:
    ...`, then `w.report()`."""

    def __enter__(self) -> "Window":
        self.before = cpu_ticks()
        return self

    def __exit__(self, *exc) -> None:
        self.after = cpu_ticks()

    def report(self) -> dict:
        """`machine` (as :func:`describe`), with `steal_fraction` and
        `idle_fraction` over the window where `/proc/stat` could be read."""
        out = describe()
        if self.before is not None and self.after is not None:
            out |= {"steal_fraction": steal_fraction(self.before, self.after),
                    "idle_fraction": idle_fraction(self.before, self.after)}
        return out
