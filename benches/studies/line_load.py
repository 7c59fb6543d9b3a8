"""The line load that holds the paper's 1 mm in steady cutting, argued from
the scratch validation on the defaults, and checked on the cut.

The argument: a cutter that cuts steadily at depth d carries the rock's
normal force F_n = ζ ε d t, so the weight on bit per metre of slice that
holds d is W = F_n / t = ζ ε d. The scratch validation measured F_n at
imposed depths on the cut's own rock (the defaults' dissipation, 40% gravel,
0.3–0.5 mm disks, 1 m/s; `benches/results/scratch-validation/defaults/`):
per rock, F_n / t is interpolated to d = 1 mm in log–log between the two
depths that bracket it (the scratches' measured mean depths), and W is the
mean over the rocks. ``--check`` then runs T-1 at quick size on that line
load on the given rocks and reports the depth it holds.

    python benches/studies/line_load.py --out benches/results/line-load-argued.json
    python benches/studies/line_load.py --check --seeds 1 2 3 4 5 --out benches/results/line-load-argued.json
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ROWS = ROOT / "benches/results/scratch-validation/defaults/rows.jsonl"


def argued_line_load(rows: list[dict], depth: float = 1e-3, gravel: float = 0.4, rmin: float = 0.3e-3,
                     v_t: float = 1.0) -> dict:
    """W = F_n/t at ``depth`` from the scratch rows of the cut's rock (N/m,
    the scratches' thickness is that of their rows' F_n: 1 m), per rock and
    its mean; the rows that bracket ``depth`` in measured mean depth."""
    sel = [r for r in rows if r["gravel"] == gravel and r["rmin_m"] == rmin and r["v_t"] == v_t]
    per_rock = {}
    for seed in sorted({r["seed"] for r in sel}):
        rs = sorted((r for r in sel if r["seed"] == seed), key=lambda r: r["mean_depth_m"])
        below = [r for r in rs if r["mean_depth_m"] <= depth]
        above = [r for r in rs if r["mean_depth_m"] > depth]
        if not below or not above:
            continue
        a, b = below[-1], above[0]
        f = (math.log(depth) - math.log(a["mean_depth_m"])) / (math.log(b["mean_depth_m"]) - math.log(a["mean_depth_m"]))
        w = math.exp(math.log(a["force_n_n"]) + f * (math.log(b["force_n_n"]) - math.log(a["force_n_n"])))
        zeta = a["force_ratio"] + f * (b["force_ratio"] - a["force_ratio"])
        eps = a["specific_energy_pa"] + f * (b["specific_energy_pa"] - a["specific_energy_pa"])
        per_rock[seed] = {"line_load_n_per_m": w, "zeta": zeta, "specific_energy_pa": eps,
                          "bracket_depths_m": [a["mean_depth_m"], b["mean_depth_m"]]}
    ws = [v["line_load_n_per_m"] for v in per_rock.values()]
    return {"depth_m": depth, "gravel": gravel, "rmin_m": rmin, "v_t": v_t, "per_rock": per_rock,
            "line_load_n_per_m": statistics.fmean(ws), "sd_n_per_m": statistics.stdev(ws) if len(ws) > 1 else 0.0,
            "zeta_mean": statistics.fmean(v["zeta"] for v in per_rock.values()),
            "specific_energy_mean_pa": statistics.fmean(v["specific_energy_pa"] for v in per_rock.values())}


def _cut(args) -> dict:
    from pebbledem.cutting import CASES, QUICK, CutConfig, run_cut

    seed, w = args
    cfg = CutConfig(**QUICK, **CASES["T-1"], f_wob=w * CutConfig.default("thickness"), seed=seed, threads=1, name="T-1")
    s = run_cut(cfg, progress=False)
    return {"seed": seed, "line_load_n_per_m": w, "mean_depth_m": s["mean_depth_m"],
            "contact_fraction": s["contact_fraction"], "mse_pa": s["mse_pa"], "stick_fraction_cutter": s["stick_fraction_cutter"],
            "wall_seconds": s["wall_seconds"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="run T-1 at quick size on the argued line load")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    from pebbledem.cutting import LINE_LOADS

    rows = [json.loads(line) for line in ROWS.read_text().splitlines() if line.strip()]
    res = {"study": "line-load-argued", "argument": argued_line_load(rows), "shipped_n_per_m": LINE_LOADS}
    if a.check:
        from pebbledem._pool import run_jobs

        t0 = time.perf_counter()
        w = LINE_LOADS["argued"]
        cuts = [r for _, r in run_jobs(_cut, {f"T-1/{s}": ((s, w),) for s in a.seeds}, a.jobs)]
        cuts.sort(key=lambda r: r["seed"])
        d = [c["mean_depth_m"] for c in cuts]
        res["check"] = {"case": "T-1", "size": "quick", "line_load_n_per_m": w, "cuts": cuts,
                        "mean_depth_m": statistics.fmean(d), "sd_depth_m": statistics.stdev(d) if len(d) > 1 else 0.0,
                        "contact_fraction_mean": statistics.fmean(c["contact_fraction"] for c in cuts),
                        "wall_seconds": time.perf_counter() - t0}
    print(json.dumps(res, indent=1))
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(res, indent=1) + "\n")


if __name__ == "__main__":
    main()
