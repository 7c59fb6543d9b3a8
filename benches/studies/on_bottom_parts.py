"""What each part of the drill-string issue contributes to a cutter that
stays on the rock: T-1 at quick size on today's defaults, on several rocks,
under settings that add one part at a time (the argued line load, the axial
stage, a wear flat, several cutters) and that take each part alone on the
paper's load; per setting the contact fraction of
the measuring window (the bit's and the least cutter's), the mean depth,
the MSE and the stick fraction, each as mean, spread and per rock. Rows are
appended to ``DIR/rows.jsonl`` as they finish and reused on a rerun.

    python benches/studies/on_bottom_parts.py --out benches/results/on-bottom-parts
    python benches/studies/on_bottom_parts.py --settings argued argued+hookload --seeds 1 2 3 4 5 --out DIR
    python benches/studies/on_bottom_parts.py --size full --settings argued+hookload --seeds 1 2 --out DIR

``--size full`` runs the paper's rock and cut (200 × 40 mm, 160 mm of cut)
instead of the quick one; rows keep their size (rows without one are
quick), and the table has a row per case, setting and size.
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
import time
from pathlib import Path

#: name -> the CutConfig fields it sets over T-1 quick on today's defaults
SETTINGS = {
    "paper": {},
    "argued": {"line_load": "argued"},
    "argued+hookload": {"line_load": "argued", "axial": "hookload"},
    "argued+hookload+flat": {"line_load": "argued", "axial": "hookload", "wear_flat": 0.5e-3},
    "argued+hookload+4-cutters": {"line_load": "argued", "axial": "hookload", "cutters": 4},
    # each part alone on the paper's load
    "hookload": {"axial": "hookload"},
    "flat": {"wear_flat": 0.5e-3},
    "4-cutters": {"cutters": 4},
}


def _fields(setting: str) -> dict:
    from pebbledem.cutting import LINE_LOADS, CutConfig

    f = dict(SETTINGS[setting])
    if "line_load" in f:
        f["f_wob"] = LINE_LOADS[f.pop("line_load")] * CutConfig.default("thickness")
    return f


def _cut(args) -> dict:
    from pebbledem.cutting import CASES, QUICK, CutConfig, run_cut

    setting, seed, case, size = args
    cfg = CutConfig(**((QUICK if size == "quick" else {}) | CASES[case] | _fields(setting)
                       | {"seed": seed, "threads": 1, "name": case}))
    s = run_cut(cfg, progress=False)
    return {"setting": setting, "seed": seed, "case": case, "size": size, "contact_fraction": s["contact_fraction"],
            "contact_fraction_least_cutter": s["contact_fraction_least_cutter"], "mean_depth_m": s["mean_depth_m"],
            "mse_pa": s["mse_pa"], "stick_fraction_cutter": s["stick_fraction_cutter"],
            "line_load_n_per_m": s["line_load_n_per_m"], "cutters": s["cutters"], "axial": s["axial"],
            "wear_flat_m": s["wear_flat_m"], "simulated_time_s": s["simulated_time_s"], "wall_seconds": s["wall_seconds"]}


def _stats(vals: list[float]) -> dict:
    return {"mean": statistics.fmean(vals), "sd": statistics.stdev(vals) if len(vals) > 1 else 0.0,
            "min": min(vals), "max": max(vals)}


def main() -> None:
    from pebbledem._pool import run_jobs

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--cases", nargs="+", default=["T-1"], help="T-1 … T-4 (rows without a case are T-1's)")
    ap.add_argument("--size", choices=["quick", "full"], default="quick")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows_path = out / "rows.jsonl"
    done = [json.loads(x) for x in rows_path.read_text().splitlines() if x.strip()] if rows_path.exists() else []
    for r in done:
        r.setdefault("case", "T-1")
        r.setdefault("size", "quick")
    have = {(r["setting"], r["seed"], r["case"], r["size"]) for r in done}
    todo = {f"{c}/{s}/{k}/{a.size}": ((s, k, c, a.size),) for c in a.cases for s in a.settings for k in a.seeds
            if (s, k, c, a.size) not in have}
    t0 = time.perf_counter()
    for _, r in run_jobs(_cut, todo, a.jobs):
        print(json.dumps(r), flush=True)
        with rows_path.open("a") as f:
            f.write(json.dumps(r) + "\n")
        done.append(r)
    table = []
    for size, c, s in itertools.product(("quick", "full"), ("T-1", "T-2", "T-3", "T-4"), SETTINGS):
        rs = sorted((r for r in done if r["setting"] == s and r["case"] == c and r["size"] == size and r["seed"] in a.seeds),
                    key=lambda r: r["seed"])
        if not rs:
            continue
        table.append({"case": c, "setting": s, "size": size, "fields": SETTINGS[s], "seeds": [r["seed"] for r in rs],
                      **{k: _stats([r[k] for r in rs]) for k in ("contact_fraction", "contact_fraction_least_cutter",
                                                                 "mean_depth_m", "mse_pa", "stick_fraction_cutter")},
                      "compute_seconds": sum(r["wall_seconds"] for r in rs)})
    res = {"study": "on-bottom-parts", "defaults": "today's", "table": table,
           "wall_seconds_this_run": time.perf_counter() - t0}
    (out / "summary.json").write_text(json.dumps(res, indent=1) + "\n")
    for t in table:
        print(f"{t['size']:5s} {t['case']} {t['setting']:28s} on rock {t['contact_fraction']['mean']:.2f} ({t['contact_fraction']['min']:.2f}-"
              f"{t['contact_fraction']['max']:.2f})  depth {1e3 * t['mean_depth_m']['mean']:.3f} mm  "
              f"MSE {t['mse_pa']['mean'] / 1e6:.1f} MPa")


if __name__ == "__main__":
    main()
