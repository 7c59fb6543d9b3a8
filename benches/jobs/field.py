"""Field-log benchmark: one-million-row logs reduced to section statistics.
Prints JSON: for a depth-indexed log, seconds to read the CSV (and the LAS
with --las) and to reduce (issue 6: under 5 s); for a time-indexed log (time,
bit depth, hole depth, WOB, RPM, torque; on and off bottom), seconds to read
it and to reduce it with on-bottom detection, MSE and the rolling statistics
(issue 17: the reduction under 2 s).

    python benches/jobs/field.py [--rows 1000000] [--las]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from pebbledem import field as fd


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rows", type=int, default=1_000_000)
    ap.add_argument("--las", action="store_true", help="also time lasio on a LAS file of the same size")
    a = ap.parse_args()
    n = a.rows
    rng = np.random.default_rng(0)
    depth = 2600.0 + np.arange(n) * (1000.0 / n)
    wob = 80e3 + 20e3 * rng.standard_normal(n)
    rop = (2.5 + 0.5 * rng.standard_normal(n)) / 3600
    out = {"benchmark": "field", "rows": n}
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "log.csv"
        with p.open("w") as fh:
            fh.write("DEPT (m),WOB (kN),ROP (m/h)\n")
            np.savetxt(fh, np.column_stack([depth, wob / 1e3, rop * 3600]), delimiter=",", fmt="%.6f")
        t = time.perf_counter()
        log = fd.read_csv(p)
        out["read_csv_seconds"] = time.perf_counter() - t
        sections = [fd.Section(f"s{k}", 2600.0 + 100 * k, 2700.0 + 100 * k) for k in range(10)]
        t = time.perf_counter()
        rows = fd.reduce_sections(log, sections, "s0")
        out["reduce_seconds"] = time.perf_counter() - t
        out["sections"] = len(rows)
        if a.las:
            import lasio

            las = lasio.LASFile()
            las.append_curve("DEPT", depth, unit="m")
            las.append_curve("WOB", wob / 1e3, unit="kN")
            las.append_curve("ROP", rop * 3600, unit="m/h")
            q = Path(d) / "log.las"
            with q.open("w") as fh:
                las.write(fh)
            t = time.perf_counter()
            fd.read_las(q)
            out["read_las_seconds"] = time.perf_counter() - t
    out["total_csv_seconds"] = out["read_csv_seconds"] + out["reduce_seconds"]
    out["target_seconds"] = 5.0
    out["time_log"] = time_log(n, rng)
    print(json.dumps(out, indent=2))


def time_log(n: int, rng) -> dict:
    """A one-second time log: drilling at about 8 m/h on bottom, with a
    connection (bit 3 m off bottom, no WOB, 10 minutes) every 28 m."""
    t = np.arange(n, dtype=float)
    rop = np.clip(8.0 + 2.0 * rng.standard_normal(n), 0.5, None) / 3600
    on = (np.arange(n) % 13_200) >= 600  # 10 minutes off in every ~3.7 h (28 m at 8 m/h)
    hole = 3000.0 + np.concatenate([[0.0], np.cumsum(np.where(on, rop, 0.0)[:-1])])
    bit = np.where(on, hole, hole - 3.0)
    wob = np.where(on, 80.0 + 10.0 * rng.standard_normal(n), 0.0)
    rpm = np.where(on, 120.0, 0.0)
    tq = np.where(on, 12.0 + rng.standard_normal(n), 0.0)
    out = {"rows": n}
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "time.csv"
        with p.open("w") as fh:
            fh.write("TIME (s),BDEP (m),HDEP (m),WOB (kN),RPM (rpm),TQ (kN.m)\n")
            np.savetxt(fh, np.column_stack([t, bit, hole, wob, rpm, tq]), delimiter=",", fmt="%.6f")
        tt = time.perf_counter()
        log = fd.read_csv(p)
        out["read_csv_seconds"] = time.perf_counter() - tt
    top, base = float(log.depth[0]), float(log.depth[-1])
    edges = np.linspace(top, base, 11)
    sections = [fd.Section(f"s{k}", float(edges[k]), float(edges[k + 1])) for k in range(10)]
    tt = time.perf_counter()
    rows = fd.reduce_sections(log, sections, bit_diameter=8.5 * 0.0254)
    roll = fd.rolling(log)
    out["reduce_seconds"] = time.perf_counter() - tt
    out["sections"] = len(rows)
    out["rolling_windows"] = int(len(roll["depth_m"]))
    out["on_bottom_fraction"] = float(sum(r["on_bottom_rows"] for r in rows) / n)
    out["rop_m_per_h_section_0"] = rows[0]["rop_mean_m_per_h"]
    out["target_reduce_seconds"] = 2.0
    return out


if __name__ == "__main__":
    main()
