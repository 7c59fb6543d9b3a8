"""What the cut's defaults cost per simulated second: a quick T-4 cut (the
quick rock, 40% gravel, the drive and both impacts) under today's defaults
(softening matrix, contact dashpots, no local damping) against the defaults
they replaced (brittle matrix, local damping 0.05, no dashpots), against
the softening matrix under the old dissipation (what each part costs) and
on the axial stage (`--axial hookload`), in
runs whose order rotates; the median ratio of wall seconds per simulated
second, and each setting's step and particle count.

    python benches/jobs/cut_defaults.py                # 10 mm of cut, 3 rounds, 1 thread (~5 min)
    python benches/jobs/cut_defaults.py --out benches/results/speed/cut-defaults.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "instruments"))

#: name -> the CutConfig fields it sets over today's defaults ("previous":
#: pebbledem.cutting.BRITTLE_CUT, filled in by main)
SETTINGS = {
    "current": {},
    "previous": None,
    "tough-old-dissipation": {"local_damping": 0.05, "rock_damping": None, "contact_damping": 0.0},
    "hookload": {"axial": "hookload"},  # today's defaults on the axial stage
}


def _one(fields: dict, cut_length: float, threads: int) -> dict:
    from pebbledem.cutting import QUICK, CutConfig, load_case, run_cut

    cfg = CutConfig.from_dict(load_case("T-4") | QUICK | {"cut_length": cut_length, "threads": threads} | fields)
    t0 = time.perf_counter()
    s = run_cut(cfg, progress=False)
    wall = time.perf_counter() - t0
    return {"seconds": wall, "simulated_s": s["simulated_time_s"], "steps": s["steps"], "dt_s": s["dt_s"],
            "particles": s["particles"], "contact_fraction": s["contact_fraction"],
            "seconds_per_simulated_s": wall / s["simulated_time_s"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cut-length", type=float, default=0.01, help="m of cut per run")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    from pebbledem.cutting import BRITTLE_CUT

    SETTINGS["previous"] = dict(BRITTLE_CUT)
    names = list(SETTINGS)
    rows, ratios = [], {k: [] for k in names if k != "previous"}
    for rep in range(a.repeats):
        order = names[rep % len(names):] + names[:rep % len(names)]
        runs = {}
        for k in order:
            runs[k] = _one(SETTINGS[k], a.cut_length, a.threads) | {"setting": k, "round": rep}
            print(json.dumps(runs[k]), flush=True)
        rows += list(runs.values())
        for k in ratios:
            ratios[k].append(runs[k]["seconds_per_simulated_s"] / runs["previous"]["seconds_per_simulated_s"])
    first = {k: next(r for r in rows if r["setting"] == k) for k in names}
    try:
        from machine import describe  # the CPU and the host's steal share

        host = describe()
    except Exception:  # noqa: BLE001  (the record stays useful without it)
        host = None
    out = {"benchmark": "cut-defaults", "case": "T-4 quick", "cut_length_m": a.cut_length, "threads": a.threads,
           "repeats": a.repeats, "settings": SETTINGS,
           "median_cost_ratio_per_simulated_second_vs_previous": {k: statistics.median(v) for k, v in ratios.items()},
           "cost_ratios": ratios, "dt_s": {k: first[k]["dt_s"] for k in names},
           "particles": {k: first[k]["particles"] for k in names}, "machine": host, "runs": rows}
    print(json.dumps(out))
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
