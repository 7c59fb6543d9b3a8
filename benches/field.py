"""Field-log benchmark (issue 6): a one-million-row log reduced to section
statistics. Prints JSON: seconds to read the CSV, to read the LAS (lasio), and
to reduce (the figure the issue sets at under 5 s).

    python benches/field.py [--rows 1000000]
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
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
