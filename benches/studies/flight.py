"""How much of each finished cut the cutter spends off the rock (issue 15).

Reads finished cut folders (``summary.json`` + ``cut.h5``, as ``cut``,
``cases`` and ``paper`` write them; the committed full-size bank keeps only
the summaries, so its cuts are rerun with ``pebbledem paper --full`` first)
and prints one JSON object: per cut, :func:`pebbledem.cutting.metrics.flight_stats`
(airborne share of the records, flights, the longest flight's launch speed,
duration and fitted deceleration against the closed form F_down / m_v, the
edge's highest point above the original surface), the drive's velocity range
after the first tenth of the records and the stick measures, then the means per
case::

    python benches/studies/flight.py out/paper-full/cutting
    python benches/studies/flight.py out/paper/cutting out/cases-steady

F_down is the weight on bit plus the mean of the vertical impact
(q_v F_wob / 2), the only vertical force on a cutter off the rock.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np

from pebbledem.cutting.metrics import flight_stats


def one(d: Path) -> dict:
    s = json.loads((d / "summary.json").read_text())
    with h5py.File(d / "cut.h5") as f:
        ts = {k: f["series"][k][:] for k in f["series"]}
    f_down = s["f_wob_n"] * (1.0 + 0.5 * s["q_v"])
    tail = ts["v_m"][len(ts["v_m"]) // 10:]
    return {"cut": str(d), "case": s["case"], "seed": s["seed"], "drive_start": s.get("drive_start", "rest"),
            **flight_stats(ts, f_down, s["vertical_mass_kg"]),
            "v_m_range_m_per_s": [float(tail.min()), float(tail.max())],
            **{k: s[k] for k in ("contact_fraction", "stick_fraction_cutter", "stick_slip_severity", "vcx_std", "mean_depth_m")}}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folders", nargs="+", help="folders searched for finished cuts (summary.json beside cut.h5)")
    a = ap.parse_args(argv)
    cuts = sorted({p.parent for root in a.folders for p in Path(root).rglob("summary.json") if (p.parent / "cut.h5").exists()})
    if not cuts:
        print(f"flight: no finished cut under {a.folders}", file=sys.stderr)
        return 1
    rows = [one(d) for d in cuts]
    by_case: dict = {}
    for r in rows:
        by_case.setdefault(f"{r['case']} ({r['drive_start']})", []).append(r)
    keys = ("airborne_fraction", "longest_flight_s", "max_height_above_surface_m", "contact_fraction",
            "stick_fraction_cutter", "stick_slip_severity")
    means = {c: {"rocks": len(rs)} | {k: float(np.mean([r[k] for r in rs if r[k] is not None])) for k in keys}
             for c, rs in by_case.items()}
    print(json.dumps({"cuts": rows, "means": means}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
