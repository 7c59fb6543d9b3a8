"""The shipped presets against their targets over several rocks: the UCS,
Young's modulus and Poisson's ratio of each preset's UCS test (the
calibration's specimen, 50 × 100 mm, one thread) on seeds 1–N, the mean
over seeds against the calibration target (paper Table 1 for the
sandstones) and the tolerance the issue asks for (2%).

    python benches/studies/preset_seeds.py --out benches/results/preset-seeds.json
    python benches/studies/preset_seeds.py --presets sandstone-tough --seeds 1 2 3
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path


def _ucs(args) -> dict:
    from pebbledem.lab import UcsConfig, run_ucs

    preset, seed = args
    t0 = time.perf_counter()
    s = run_ucs(UcsConfig(material=preset, seed=seed, threads=1), progress=False).summary
    return {"preset": preset, "seed": seed, "ucs_pa": s["ucs_pa"], "youngs_modulus_pa": s["youngs_modulus_pa"],
            "poisson_ratio": s["poisson_ratio"], "particles": s.get("particles"), "wall_seconds": time.perf_counter() - t0}


def main() -> None:
    from pebbledem._pool import run_jobs
    from pebbledem.materials import DATA

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--presets", nargs="+", default=["sandstone-calibrated", "sandstone-tough"])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--tolerance", type=float, default=0.02)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    import pebbledem

    t0 = time.perf_counter()
    jobs = {f"{p}/{s}": ((p, s),) for p in a.presets for s in a.seeds}
    rows = []
    for _, r in run_jobs(_ucs, jobs, a.jobs):
        print(json.dumps(r), flush=True)
        rows.append(r)
    table = []
    for p in a.presets:
        rs = [r for r in rows if r["preset"] == p]
        target = json.loads((DATA / f"{p}.calibration.json").read_text())["target"]
        entry = {"preset": p, "seeds": sorted(r["seed"] for r in rs)}
        for key, tkey in (("ucs_pa", "ucs_pa"), ("youngs_modulus_pa", "youngs_modulus_pa"), ("poisson_ratio", "poisson_ratio")):
            vals = [r[key] for r in rs]
            mean = statistics.fmean(vals)
            t = target.get(tkey)
            entry[key] = {"mean": mean, "sd": statistics.stdev(vals) if len(vals) > 1 else 0.0, "target": t,
                          "error": mean / t - 1 if t else None,
                          "within_tolerance": abs(mean / t - 1) <= a.tolerance if t else None}
        table.append(entry)
    out = {"study": "preset-seeds", "tolerance": a.tolerance, "table": table, "rows": rows,
           "wall_seconds": time.perf_counter() - t0, "pebbledem_version": pebbledem.__version__}
    print(json.dumps({"table": table}))
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
