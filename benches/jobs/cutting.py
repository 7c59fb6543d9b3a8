"""Cutting benchmarks (issue 5). Prints JSON.

    python benches/jobs/cutting.py quick                  # T-1..T-4 at --quick size: wall time each (target < 2 min)
    python benches/jobs/cutting.py mass-scaling [S ...] [--seeds 1 2 3]   # T-1, T-4 quick at scalings S vs unscaled
    python benches/jobs/cutting.py full [--case T-4] [--seed 1] [--sleep-speed V] [--base quiet]   # the full paper case: 200 x 40 mm, 160 mm (target < 30 min)
    python benches/jobs/cutting.py damping [C ...] [--seeds 1 2 3]   # T-1 quick at drive dampers c_hp = C (N s/m)
    python benches/jobs/cutting.py scratch [--out DIR]    # the scratch study (issue 14 item 7; target < 20 min)
    python benches/jobs/cutting.py line-load [W ...] [--seeds 1 2 3]   # T-1 quick at line loads F_wob/t = W (N/m)
    python benches/jobs/cutting.py paired A B [--cases T-1 T-4]   # two finished `cases` folders, B - A paired by rock

``paired`` reads two folders that ``pebbledem cases --seeds ...`` wrote with
different options on the same rocks (e.g. ``--start rest`` and ``--start
steady``) and reports, per case and summary figure, both ensembles' means and
spreads and the per-rock difference B − A with its 90% bootstrap interval
(:func:`pebbledem.stats.estimate`), over the seeds both hold.

``mass-scaling`` reports, per case and scaling, the relative difference of
the seed-mean of each summary figure from the unscaled mean (mass_scaling =
1), next to the unscaled seed-to-seed spread; ``full`` runs at the default mass scaling of ``CutConfig``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import sys
import tempfile
from pathlib import Path

from pebbledem.cutting import QUICK
from pebbledem.cutting import CASES, CutConfig, run_cut
from pebbledem.cutting.config import BASES

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "instruments"))
from machine import Window  # noqa: E402

#: Summary figures compared by the mass-scaling check.
FIGURES = ("stick_slip_severity", "vcx_mean", "vcx_std", "vcy_std", "thrust_mean", "thrust_std", "mse_pa", "mean_depth_m")


def _cfg(case: str, quick: bool, **over) -> CutConfig:
    return CutConfig(**(CASES[case] | {"name": case} | (QUICK if quick else {}) | over))


def _run(cfg: CutConfig) -> dict:
    with tempfile.TemporaryDirectory() as d:
        return run_cut(cfg, out=d, progress=False)


def quick() -> dict:
    rows = []
    for case in sorted(CASES):
        s = _run(_cfg(case, True))
        rows.append({"case": case, "wall_seconds": s["wall_seconds"], "steps": s["steps"], "particles": s["particles"],
                     "stick_fraction_cutter": s["stick_fraction_cutter"]} | {k: s[k] for k in FIGURES})
        print(json.dumps(rows[-1]), flush=True)
    return {"benchmark": "cutting-quick", "cases": rows, "max_wall_seconds": max(r["wall_seconds"] for r in rows),
            "target_seconds": 120}


def mass_scaling(scalings: list[float], seeds: list[int], cases: list[str]) -> dict:
    """Each case at each scaling (1 = unscaled first) for every seed (rock).

    The cut of a bouncing cutter is chaotic: one run's statistics move with
    any perturbation. So the check compares seed-ensemble means, and states the
    seed-to-seed spread of the unscaled runs as the noise floor."""
    out = {"benchmark": "cutting-mass-scaling", "figures": list(FIGURES), "seeds": seeds, "cases": {}}
    for case in cases:
        by: dict[float, list[dict]] = {}
        for s in [1.0] + [x for x in scalings if x != 1.0]:
            for seed in seeds:
                r = _run(_cfg(case, True, mass_scaling=s, seed=seed))
                by.setdefault(s, []).append(r)
                print(json.dumps({"case": case, "mass_scaling": s, "seed": seed, "wall_seconds": r["wall_seconds"]}
                                 | {k: r[k] for k in FIGURES}), flush=True)
        ref = {k: statistics.mean(r[k] for r in by[1.0]) for k in FIGURES}
        spread = {k: (statistics.stdev(r[k] for r in by[1.0]) / abs(ref[k]) if len(seeds) > 1 and ref[k] else None)
                  for k in FIGURES}
        rows = []
        for s, runs in by.items():
            mean = {k: statistics.mean(r[k] for r in runs) for k in FIGURES}
            rel = {k: abs(mean[k] - ref[k]) / abs(ref[k]) if ref[k] else abs(mean[k]) for k in FIGURES}
            rows.append({"mass_scaling": s, "wall_seconds_mean": statistics.mean(r["wall_seconds"] for r in runs),
                         "mean": mean, "relative_difference_of_means": rel, "max_relative_difference": max(rel.values())})
        out["cases"][case] = {"unscaled_seed_spread_relative": spread, "rows": rows}
    return out


#: Figures the damping study reports.
STICK = ("stick_fraction_cutter", "stick_fraction_mass", "stick_episodes") + FIGURES


def damping(values: list[float], seeds: list[int], case: str) -> dict:
    """The case at --quick size with the drive's damper c_hp set to each value
    (c_hb = c_hp/gamma follows, as in Table 3), on every seed's rock.

    Reports the damping ratio of the mass stage, zeta = c_hp / (2 sqrt(k_hp
    M_eq)), beside the stick statistics: linear theory of a spring-block with
    velocity-weakening friction predicts steady sliding while the drive's
    damping exceeds the friction's negative damping."""
    out = {"benchmark": "cutting-damping", "case": case, "seeds": seeds, "rows": []}
    for c in values:
        runs = []
        for seed in seeds:
            cfg = _cfg(case, True, c_hp=c, seed=seed, drive="literal")  # c_hp is the mass stage's under this reading
            r = _run(cfg)
            runs.append(r)
            print(json.dumps({"c_hp": c, "seed": seed} | {k: r[k] for k in STICK}), flush=True)
        out["rows"].append({"c_hp": c, "zeta": cfg.drive_damping_ratio, "runs": len(runs)}
                           | {k: statistics.mean(r[k] for r in runs) for k in STICK}
                           | {f"{k}_max": max(r[k] for r in runs) for k in ("stick_fraction_cutter", "stick_episodes")})
    return out


def full(case: str, sleep_speed: float | None = None, seed: int = 1, base: str = "fixed") -> dict:
    """One full-size cut of rock ``seed`` (``sleep_speed``: sleeping of
    quiet rock, m/s, or none)."""
    cfg = _cfg(case, False, sleep_speed=sleep_speed, seed=seed, base=base)
    with Window() as w:
        s = _run(cfg)
    return {"benchmark": "cutting-full", "case": case, "config": dataclasses.asdict(cfg), "wall_seconds": s["wall_seconds"],
            "target_seconds": 600} | {k: s[k] for k in ("particles", "steps", "simulated_time_s", "mass_scaling") + FIGURES
                                      + ("contact_fraction", "sleep_speed", "pair_chunks_skipped_share", "resting_particles_end",
                                         "neighbour_rebuilds")} | {"machine": w.report()}


def scratch(out: str | None) -> dict:
    """The scratch study at its defaults (pebbledem.cutting.scratch): the
    wall time is the figure (target 20 minutes), the rows are the result."""
    from pebbledem.cutting.scratch import ScratchConfig, run_scratch_study

    r = run_scratch_study(ScratchConfig(), out=out)
    return {"benchmark": "scratch-study", "wall_seconds": r["wall_seconds"], "target_seconds": 1200} | r


def line_load(loads: list[float], seeds: list[int], thickness: float, drive: str) -> dict:
    """T-1 at quick size with F_wob = W·t for each line load W (N/m): the
    depth the drive holds. The cut depends on t only through W (a test shows
    it), so one t stands for all."""
    out = {"benchmark": "cutting-line-load", "thickness_m": thickness, "seeds": seeds, "drive": drive, "rows": []}
    for w in loads:
        runs = []
        for seed in seeds:
            r = _run(_cfg("T-1", True, f_wob=w * thickness, thickness=thickness, seed=seed, drive=drive))
            runs.append(r)
            print(json.dumps({"line_load_n_per_m": w, "seed": seed, "wall_seconds": r["wall_seconds"]}
                             | {k: r[k] for k in STICK}), flush=True)
        out["rows"].append({"line_load_n_per_m": w, "f_wob_n": w * thickness,
                            "mean": {k: statistics.mean(r[k] for r in runs) for k in STICK},
                            "std": {k: statistics.stdev(r[k] for r in runs) if len(runs) > 1 else 0.0 for k in STICK},
                            "wall_seconds_mean": statistics.mean(r["wall_seconds"] for r in runs)})
    return out


#: Summary figures ``paired`` compares.
PAIRED = ("stick_fraction_cutter", "stick_slip_severity", "vcx_std", "vcy_std", "thrust_mean", "thrust_std", "mse_pa",
          "mean_depth_m", "contact_fraction")


def paired(a: str, b: str, cases: list[str]) -> dict:
    """B − A per rock for each case and figure of :data:`PAIRED`."""
    from pebbledem.stats import estimate
    from pebbledem.stats import paired as paired_difference

    def load(root: str, case: str) -> dict[int, dict]:
        runs = (json.loads(p.read_text()) for p in Path(root, case).glob("seed-*/summary.json"))
        return {r["seed"]: r for r in runs}

    out = {"benchmark": "cutting-paired", "a": a, "b": b, "cases": {}}
    for case in cases:
        ra, rb = load(a, case), load(b, case)
        seeds = sorted(set(ra) & set(rb))
        if len(seeds) < 2:
            raise SystemExit(f"paired: {case} has {len(seeds)} rocks in both folders; an interval needs two")
        row = {"seeds": seeds, "rocks_that_stuck": [sum(r[s]["stick_fraction_cutter"] > 0 for s in seeds) for r in (ra, rb)]}
        for k in PAIRED:
            row[k] = {"a": estimate([ra[s][k] for s in seeds], f"{case} A {k}"),
                      "b": estimate([rb[s][k] for s in seeds], f"{case} B {k}"),
                      "b_minus_a": paired_difference({s: ra[s][k] for s in seeds}, {s: rb[s][k] for s in seeds},
                                                     f"{case} B - A {k}")}
        out["cases"][case] = row
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    sub.add_parser("quick")
    m = sub.add_parser("mass-scaling")
    m.add_argument("scalings", nargs="*", type=float, default=[4.0, 10.0, 100.0])
    m.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    m.add_argument("--cases", nargs="+", default=["T-1", "T-4"], choices=sorted(CASES))
    f = sub.add_parser("full")
    f.add_argument("--case", default="T-4", choices=sorted(CASES))
    f.add_argument("--sleep-speed", type=float, default=None, help="sleeping of quiet rock below this speed, m/s (default off)")
    f.add_argument("--base", choices=BASES, default="fixed", help="the rock's base (default fixed, the paper's)")
    f.add_argument("--seed", type=int, default=1, help="the rock (default 1)")
    d = sub.add_parser("damping")
    d.add_argument("values", nargs="*", type=float, default=[5e4, 1e3, 2e2])
    d.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    d.add_argument("--case", default="T-1", choices=sorted(CASES))
    sc = sub.add_parser("scratch")
    sc.add_argument("--out", default=None, help="write scratch.json and fig_scratch.png here")
    ll = sub.add_parser("line-load")
    ll.add_argument("loads", nargs="*", type=float, default=[2e3, 5e3, 1e4, 2.5e4])
    ll.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ll.add_argument("--thickness", type=float, default=1.0)
    ll.add_argument("--drive", default=CutConfig.default("drive"), choices=["literal", "table-b"],
                    help="reading of Table 3's damper (default table-b)")
    pr = sub.add_parser("paired")
    pr.add_argument("a")
    pr.add_argument("b")
    pr.add_argument("--cases", nargs="+", default=["T-1", "T-4"], choices=sorted(CASES))
    a = ap.parse_args()
    if a.what == "paired":
        r = paired(a.a, a.b, a.cases)
    elif a.what == "scratch":
        r = scratch(a.out)
    elif a.what == "line-load":
        r = line_load(a.loads, a.seeds, a.thickness, a.drive)
    elif a.what == "quick":
        r = quick()
    elif a.what == "mass-scaling":
        r = mass_scaling(a.scalings, a.seeds, a.cases)
    elif a.what == "damping":
        r = damping(a.values, a.seeds, a.case)
    else:
        r = full(a.case, a.sleep_speed, a.seed, a.base)
    print(json.dumps(r, indent=2))


if __name__ == "__main__":
    main()
