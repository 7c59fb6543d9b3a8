"""Drilling sections: depth intervals with a method name, from the command
line, a TOML or a CSV file, checked against the log."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._core import InputError
from ..config import read_toml
from .log import UNITS, Log, norm_unit

__all__ = ["Section", "parse_section", "load_sections", "check_sections"]


@dataclass
class Section:
    """A depth interval (m) drilled with one method."""

    name: str
    top: float
    base: float
    method: str = ""


def parse_section(text: str) -> Section:
    """``NAME:TOP:BASE[:METHOD]`` (metres)."""
    parts = text.split(":")
    if len(parts) not in (3, 4):
        raise InputError(f"section {text!r}: expected NAME:TOP:BASE[:METHOD] (metres)")
    try:
        return Section(parts[0], float(parts[1]), float(parts[2]), parts[3] if len(parts) == 4 else "")
    except ValueError:
        raise InputError(f"section {text!r}: TOP and BASE must be numbers (metres)") from None


def load_sections(path: str | Path) -> list[Section]:
    """Sections from TOML (``[[section]]`` with name, top, base, method and an
    optional top-level ``depth_unit = "m" | "ft"``) or CSV (name, top, base, method)."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"sections file {p} does not exist")
    if p.suffix.lower() == ".toml":
        d = read_toml(p, "sections file")
        f = UNITS["depth"].get(norm_unit(d.get("depth_unit", "m")))
        if f is None:
            raise InputError(f"{p}: depth_unit {d.get('depth_unit')!r} unknown; use m or ft")
        out = []
        for k, s in enumerate(d.get("section", [])):
            try:
                out.append(Section(str(s["name"]), float(s["top"]) * f, float(s["base"]) * f, str(s.get("method", ""))))
            except (KeyError, TypeError, ValueError):
                raise InputError(f"{p}: section {k + 1} needs name, top and base (numbers)") from None
    else:
        out = []
        with p.open(newline="", encoding="utf-8") as fh:
            for k, row in enumerate(csv.DictReader(fh)):
                try:
                    top = row.get("top_m", row.get("top"))
                    base = row.get("base_m", row.get("base"))
                    out.append(Section(row["name"], float(top), float(base), row.get("method", "") or ""))
                except (KeyError, TypeError, ValueError):
                    raise InputError(f"{p}: row {k + 1} needs name, top_m and base_m (numbers)") from None
    if not out:
        raise InputError(f"{p}: no sections")
    return out


def check_sections(sections: list[Section], log: Log) -> None:
    names = [s.name for s in sections]
    if len(set(names)) != len(names):
        raise InputError(f"section names repeat: {names}")
    lo, hi = float(log.depth.min()), float(log.depth.max())
    # A section may reach one sample spacing past the first or last row.
    tol = float(np.median(np.diff(log.depth))) if len(log.depth) > 1 else 0.0
    tol = max(1.01 * tol, 1e-6)
    for s in sections:
        if not (math.isfinite(s.top) and math.isfinite(s.base) and s.base > s.top):
            raise InputError(f"section `{s.name}`: base {s.base} m must be below top {s.top} m")
        if s.top < lo - tol or s.base > hi + tol:
            raise InputError(f"section `{s.name}` ({s.top}–{s.base} m) lies outside the log's depths {lo}–{hi} m")
    srt = sorted(sections, key=lambda s: s.top)
    for a, b in zip(srt, srt[1:]):
        if b.top < a.base - 1e-9:
            raise InputError(f"sections `{a.name}` ({a.top}–{a.base} m) and `{b.name}` ({b.top}–{b.base} m) overlap")
