"""A small progress bar on stderr (no dependency): fraction, rate and ETA."""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]


#: Wall seconds of a run before the bar states an ETA.
MIN_ETA_SECONDS = 5.0


class Progress:
    """Progress over ``total`` units; ``update(done, note)`` redraws at most 5×/s.

    ``start`` is what was already done when this process began (a run resumed
    from a checkpoint): the ETA is the rest at the rate since then, not at the
    rate of ``done / elapsed``, which a resumed run would overstate.
    The ETA is "?" for the first :data:`MIN_ETA_SECONDS` and while nothing
    has been done since the start.
    """

    def __init__(self, total: float, label: str, enabled: bool = True, start: float = 0.0) -> None:
        self.total = max(float(total), 1e-300)
        self.start = min(max(float(start), 0.0), self.total)
        self.label = label
        self.enabled = enabled and sys.stderr is not None
        self.t0 = time.perf_counter()
        self._last = 0.0
        self._tty = self.enabled and sys.stderr.isatty()
        self._decile = -1

    def update(self, done: float, note: str = "") -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        frac = min(done / self.total, 1.0)
        if self._tty:
            if now - self._last < 0.2 and done < self.total:
                return
        else:
            # Not a terminal (a log file, CI): one line per 10%.
            decile = int(10 * frac)
            if decile == self._decile:
                return
            self._decile = decile
        self._last = now
        el = now - self.t0
        rate = (done - self.start) / el if el > 0 else 0.0
        # No ETA from the first seconds (a log's first line comes at once, and
        # a cut resumed mid-stick may not have moved yet) or without progress.
        known = el >= MIN_ETA_SECONDS and rate > 0
        eta = f"{max(self.total - done, 0.0) / rate:6.1f}s" if known else "     ?"
        bar = "#" * int(30 * frac)
        line = f"{self.label} [{bar:<30}] {100 * frac:5.1f}%  {el:6.1f}s  ETA {eta}  {note}"
        sys.stderr.write(f"\r{line}   " if self._tty else line + "\n")
        sys.stderr.flush()

    def close(self) -> None:
        if self._tty:
            sys.stderr.write("\n")
            sys.stderr.flush()
