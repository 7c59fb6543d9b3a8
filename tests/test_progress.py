"""The progress bar's ETA, fresh and after a resume (a run from a checkpoint)."""

from __future__ import annotations

import re

import pytest

import pebbledem.progress as progress
from pebbledem.progress import Progress


class Clock:
    """A perf_counter that moves only when told."""

    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def clock(monkeypatch):
    c = Clock()
    monkeypatch.setattr(progress.time, "perf_counter", c)
    return c


def eta_of(line: str) -> float:
    return float(re.search(r"ETA\s+(\S+)s", line).group(1))


def test_eta_of_a_fresh_run_is_the_rest_at_the_mean_rate(clock, capsys):
    bar = Progress(10.0, "job")
    clock.t += 20.0
    bar.update(4.0)  # 0.2 units/s, 6 left
    assert eta_of(capsys.readouterr().err) == pytest.approx(30.0, abs=0.05)


def test_eta_of_a_resumed_run_counts_only_the_work_since_the_resume(clock, capsys):
    # Resumed at half way; 10% more in 100 s: the other 40% take 400 s. The
    # rate of done / elapsed (what the bar said before) would give 100 / 0.6
    # * 0.4 = 67 s, six times too soon.
    bar = Progress(1.0, "cut", start=0.5)
    clock.t += 100.0
    bar.update(0.6)
    line = capsys.readouterr().err
    assert "60.0%" in line
    assert eta_of(line) == pytest.approx(400.0, abs=0.05)


def test_no_progress_since_the_resume_gives_no_eta(clock, capsys):
    bar = Progress(1.0, "cut", start=0.5)
    clock.t += 10.0
    bar.update(0.5)
    assert "ETA      ?" in capsys.readouterr().err


def test_no_eta_from_the_first_seconds(clock, capsys):
    # A log's first line comes at once: a cut resumed at 82.4% printed "ETA
    # 8733 s" 0.8 s in, from a cutter that had barely moved (it took 16 min).
    bar = Progress(1.0, "cut", start=0.824)
    clock.t += 0.8
    bar.update(0.8241)
    assert "ETA      ?" in capsys.readouterr().err
    clock.t += 60.0
    bar.update(0.9)  # the next decile: a rate over a minute
    assert eta_of(capsys.readouterr().err) == pytest.approx(0.1 / (0.076 / 60.8), rel=1e-3)
