"""What several cutters on one bit cost: a quick T-4 cut on today's defaults
with 1, 2 and 4 cutters (each on its own rock, one simulation), in runs whose
order rotates; per setting the wall seconds per simulated second, its median
ratio to one cutter's and that ratio over the cutter count (1: N cutters
cost N times one), with the particle counts.

    python benches/jobs/cutters.py                       # 6 mm of cut, 2 rounds, 1 thread
    python benches/jobs/cutters.py --out benches/results/speed/cutters.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "instruments"))


def _one(n: int, cut_length: float, threads: int) -> dict:
    from pebbledem.cutting import QUICK, CutConfig, load_case, run_cut

    cfg = CutConfig.from_dict(load_case("T-4") | QUICK | {"cut_length": cut_length, "threads": threads, "cutters": n})
    t0 = time.perf_counter()
    s = run_cut(cfg, progress=False)
    wall = time.perf_counter() - t0
    return {"cutters": n, "seconds": wall, "simulated_s": s["simulated_time_s"], "steps": s["steps"], "dt_s": s["dt_s"],
            "particles": s["particles"], "neighbour_rebuilds": s["neighbour_rebuilds"],
            "seconds_per_simulated_s": wall / s["simulated_time_s"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cutters", type=int, nargs="+", default=[1, 2, 4])
    ap.add_argument("--cut-length", type=float, default=0.006, help="m of cut per run")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    ns = list(a.cutters)
    if 1 not in ns:
        ns = [1] + ns
    rows, ratios = [], {n: [] for n in ns if n != 1}
    for rep in range(a.repeats):
        order = ns[rep % len(ns):] + ns[:rep % len(ns)]
        runs = {}
        for n in order:
            runs[n] = _one(n, a.cut_length, a.threads) | {"round": rep}
            print(json.dumps(runs[n]), flush=True)
        rows += list(runs.values())
        for n in ratios:
            ratios[n].append(runs[n]["seconds_per_simulated_s"] / runs[1]["seconds_per_simulated_s"])
    try:
        from machine import describe  # the CPU and the host's steal share

        host = describe()
    except Exception:  # noqa: BLE001  (the record stays useful without it)
        host = None
    med = {str(n): statistics.median(v) for n, v in ratios.items()}
    out = {"benchmark": "cutters", "case": "T-4 quick, today's defaults", "cut_length_m": a.cut_length,
           "threads": a.threads, "repeats": a.repeats,
           "median_cost_ratio_per_simulated_second_vs_one": med,
           "median_cost_ratio_per_cutter": {n: v / int(n) for n, v in med.items()},
           "cost_ratios": {str(n): v for n, v in ratios.items()},
           "particles": {str(n): next(r["particles"] for r in rows if r["cutters"] == n) for n in ns},
           "machine": host, "runs": rows}
    print(json.dumps(out))
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
