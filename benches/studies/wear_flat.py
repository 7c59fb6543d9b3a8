"""The E–S diagram of a worn cutter (Detournay, Richard & Shepherd 2008):
kinematic scratches at one depth with wear flats of several lengths on
several rocks; each gives E = F_s/(d t) and S = F_n/(d t), and the points
of the worn cutters lie on the friction line E = E_0 + μ S, whose slope μ is
set beside the cutter's contact friction (μ_s, and μ_d = 0.7 μ_s).

    python benches/studies/wear_flat.py --out benches/results/wear-flat.json
    python benches/studies/wear_flat.py --flats 0 1 --seeds 1 --out /tmp/wf.json     # two scratches: minutes

Gravel-free rock on the cut's defaults (its matrix and dissipation), the
quick rock's disks, 1 m/s, the cutter's default geometry; the rock sized to
the cut as in the scratch validation (6d + 4 mm of cut, the rock 6d + 16 mm
longer and 4d + 4 mm high). The slope is fitted per rock over its flats
(least squares), then averaged over the rocks.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path


def _scratch(args) -> dict:
    from pebbledem.cutting import CutConfig, run_cut

    flat, seed, depth, rmin, rmax = args
    cut = 6 * depth + 0.004
    c = CutConfig(kinematic=True, gravel=0.0, depth_of_cut=depth, rmin=rmin, rmax=rmax, seed=seed, threads=1,
                  rock_width=cut + 6 * depth + 0.016, rock_height=4 * depth + 0.004, cut_length=cut, wear_flat=flat,
                  name=f"flat-{flat:g}")
    t0 = time.perf_counter()
    s = run_cut(c, progress=False)
    area = depth * c.thickness  # the nominal cross-section of the cut
    return {"wear_flat_m": flat, "seed": seed, "depth_m": depth, "force_s_n": s["mean_force_x_n"],
            "force_n_n": s["mean_force_y_n"], "mean_depth_m": s["mean_depth_m"],
            "E_pa": s["mean_force_x_n"] / area, "S_pa": s["mean_force_y_n"] / area,
            "contact_fraction": s["contact_fraction"], "energy_closure_error": s["energy"]["closure_error"],
            "wall_seconds": time.perf_counter() - t0}


def _fit(points: list[tuple[float, float]]) -> tuple[float, float]:
    mx = statistics.fmean(x for x, _ in points)
    my = statistics.fmean(y for _, y in points)
    sxx = sum((x - mx) ** 2 for x, _ in points)
    slope = sum((x - mx) * (y - my) for x, y in points) / sxx if sxx > 0 else float("nan")
    return slope, my - slope * mx


def main() -> None:
    from pebbledem._pool import run_jobs
    from pebbledem.cutting import CutConfig

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--flats", type=float, nargs="+", default=[0.0, 0.5, 1.0], help="wear-flat lengths, mm")
    ap.add_argument("--depth", type=float, default=1.0, help="depth of cut, mm")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    import pebbledem

    c0 = CutConfig()
    t0 = time.perf_counter()
    jobs = {f"{f}/{s}": ((1e-3 * f, s, 1e-3 * a.depth, c0.rmin, c0.rmax),) for f in a.flats for s in a.seeds}
    rows = []
    for _, r in run_jobs(_scratch, jobs, a.jobs):
        print(json.dumps(r), flush=True)
        rows.append(r)
    per_rock = {}
    for s in a.seeds:
        pts = [(r["S_pa"], r["E_pa"]) for r in rows if r["seed"] == s]
        if len(pts) >= 2:
            slope, e0 = _fit(pts)
            per_rock[s] = {"friction_slope": slope, "E0_pa": e0}
    slopes = [v["friction_slope"] for v in per_rock.values()]
    out = {"study": "wear-flat", "depth_m": 1e-3 * a.depth, "flats_m": [1e-3 * f for f in a.flats], "seeds": a.seeds,
           "matrix": c0.matrix, "rows": rows, "per_rock": per_rock,
           "friction_slope_mean": statistics.fmean(slopes) if slopes else None,
           "friction_slope_sd": statistics.stdev(slopes) if len(slopes) > 1 else None,
           "contact_friction": {"mu_s": c0.mu_s, "mu_d": c0.mu_d_ratio * c0.mu_s},
           "wall_seconds": time.perf_counter() - t0, "pebbledem_version": pebbledem.__version__}
    print(json.dumps({k: out[k] for k in ("friction_slope_mean", "friction_slope_sd", "contact_friction")}))
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
