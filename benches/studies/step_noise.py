"""Does the system's critical step change results beyond their noise? (issue 16 item 1). Prints JSON.

    python benches/studies/step_noise.py ucs [--workers 2]    # UCS and Brazilian cores: the old step's noise against the new step, half the old step as reference
    python benches/studies/step_noise.py cut [--workers 2]    # quick T-1..T-4 on rocks 1-3 at both steps, paired by rock
    python benches/studies/step_noise.py sleep [--sleep-speed 1e-6] [--seeds 1 2 3] [--cases T-1 T-4]   # quick cuts without and with sleeping, paired by rock
    python benches/studies/step_noise.py base [--seeds 1 2 3] [--out DIR]   # quick cuts on the clamped and the absorbing base (both awake)
    python benches/studies/step_noise.py quiet-sleep [--sleep-speed 1e-6] [--out DIR]   # on the absorbing base, without and with sleeping

The noise of a lab test is measured as what the test gives when nothing but
the time step moves by a few percent: the per-disk step (the old default)
and user steps of 0.96, 0.98, 1.02 and 1.04 times it. A failure path is
chaotic (docs/performance.md: steps 3% apart moved one core's peak by 2.9%),
so these five runs are five draws of the same physics; their spread is the
run-to-run noise of one specimen. The system step's result (and user
steps 0.96 and 0.98 times it: above it the mode refuses a user step) are then set against that family: `z` is the
distance from the family mean in family standard deviations. A run at half
the old step is the reference for the step error of both.

A cut is chaotic at a larger scale (one rock's depth of cut moved from 0.19 to
1.97 mm between the two steps), so its noise is the rock-to-rock
spread: every case on rocks 1-3 at both steps, and the system-minus-per-disk
difference, paired by rock, with the 90% bootstrap interval of its mean
(`pebbledem.stats.paired`), beside the per-disk spread over rocks; and,
pooled over the four cases, the twelve paired differences of each figure
against the pooled within-case spread (with three rocks a percentile
bootstrap interval excludes zero whenever the three differences share a
sign, a chance of 1 in 4 with no effect at all: read the per-case flags
against that rate).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

FACTORS = (0.96, 0.98, 1.02, 1.04)
SYSTEM_FACTORS = (0.96, 0.98)
#: A reference at half the old step: is the result converged in the step?
HALF = 0.5
UCS_KEYS = ("ucs_pa", "youngs_modulus_pa", "poisson_ratio")


def _specimens() -> dict:
    """The specimens: the calibrated sandstone core, a 40% gravel core as the
    study runs it (calibrated interface, gravel density matched), a Brazilian disc."""
    from pebbledem.materials import preferred

    return {
        "sandstone-core": {"test": "ucs", "cfg": {"material": preferred("sandstone"), "seed": 1, "threads": 1}},
        "gravel40-core": {"test": "ucs", "cfg": {"material": preferred("sandstone"), "gravel": 0.4, "gravel_material": preferred("gravel"),
                                                 "interface": preferred("interface"), "seed": 1, "threads": 1}, "match_gravel_dt": True},
        "sandstone-brazilian": {"test": "brazilian", "cfg": {"material": preferred("sandstone"), "seed": 1, "threads": 1}},
    }


def _one(args: tuple) -> dict:
    """One test of specimen ``name`` at ``critical_step`` and user step ``dt`` (None: automatic)."""
    name, spec, critical_step, dt = args
    from pebbledem.lab.brazilian import run_brazilian
    from pebbledem.lab.config import BrazilianConfig
    from pebbledem.sample import GRAVEL, MATRIX, make_sample
    from pebbledem.lab import UcsConfig, dt_matching_density_scale, run_ucs

    kw = dict(spec["cfg"], critical_step=critical_step, dt=dt)
    if spec["test"] == "ucs":
        cfg = UcsConfig(**kw)
        sample = make_sample(cfg.sample_config(cfg.width, cfg.height))
        if spec.get("match_gravel_dt"):
            cfg.gravel_density_scale = dt_matching_density_scale(sample.materials[MATRIX], sample.materials[GRAVEL])
        s = run_ucs(cfg, sample=sample, progress=False).summary
        values = {k: s[k] for k in UCS_KEYS}
    else:
        s = run_brazilian(BrazilianConfig(**kw), progress=False).summary
        values = {"bts_pa": s["bts_pa"]}
    return {"specimen": name, "critical_step": critical_step, "user_dt": dt, "dt_s": s["dt_s"], "dt_changes": s["dt_changes"],
            "steps": s["steps"], "wall_seconds": s["wall_seconds"]} | values


def _run(jobs: list[tuple], workers: int, done: list[dict]) -> list[dict]:
    """Runs the jobs not in ``done`` (rows of an earlier, interrupted run:
    ``--reuse``); each row also goes to stderr as it finishes."""
    def key(name, critical_step, dt):
        return name, critical_step, None if dt is None else float(f"{dt:.12e}")

    have = {key(r["specimen"], r["critical_step"], r["user_dt"]): r for r in done}
    rows = [have[key(n, cs, dt)] for n, _, cs, dt in jobs if key(n, cs, dt) in have]
    todo = [j for j in jobs if key(j[0], j[2], j[3]) not in have]
    with ProcessPoolExecutor(workers) as ex:
        for r in ex.map(_one, todo):
            print(json.dumps(r), file=sys.stderr, flush=True)
            rows.append(r)
    return rows


def ucs(workers: int, reuse: str | None = None) -> dict:
    specs = _specimens()
    t0 = time.perf_counter()
    done = [json.loads(line) for line in Path(reuse).read_text().splitlines() if line.startswith("{")] if reuse else []
    # The automatic steps first: they set the user steps of the families.
    auto = _run([(n, s, cs, None) for n, s in specs.items() for cs in ("per-disk", "system")], workers, done)
    step = {(r["specimen"], r["critical_step"]): r["dt_s"] for r in auto}
    # User steps are allowed up to the system's stable step: run them in that mode.
    jobs = [(n, s, "system", f * step[(n, "per-disk")]) for n, s in specs.items() for f in FACTORS]
    # (the system step is the largest the mode allows: its family lies below it)
    jobs += [(n, s, "system", f * step[(n, "system")]) for n, s in specs.items() for f in SYSTEM_FACTORS]
    jobs += [(n, s, "system", HALF * step[(n, "per-disk")]) for n, s in specs.items()]
    rows = auto + _run(jobs, workers, done)
    out = {}
    for n in specs:
        old = [r for r in rows if r["specimen"] == n and (r["user_dt"] is None and r["critical_step"] == "per-disk"
                                                          or r["user_dt"] is not None and abs(r["user_dt"] / step[(n, "per-disk")] - 1) < 0.05)]
        half = [r for r in rows if r["specimen"] == n and r["user_dt"] is not None and abs(r["user_dt"] / step[(n, "per-disk")] - HALF) < 1e-6]
        new = [r for r in rows if r["specimen"] == n and r not in old and r not in half]
        keys = [k for k in old[0] if k in UCS_KEYS or k == "bts_pa"]
        comp = {}
        for k in keys:
            fam = [r[k] for r in old]
            mean, sd = statistics.mean(fam), statistics.stdev(fam)
            sysv = next(r[k] for r in new if r["user_dt"] is None)
            comp[k] = {"old_family_mean": mean, "old_family_std": sd, "old_family_range": [min(fam), max(fam)],
                       "old_family_rel_std_pct": 100 * sd / abs(mean),
                       "system": sysv, "system_family": [r[k] for r in new],
                       "system_family_mean": statistics.mean(r[k] for r in new),
                       "change_pct": 100 * (sysv / mean - 1), "z": (sysv - mean) / sd if sd > 0 else float("inf"),
                       "family_mean_change_pct": 100 * (statistics.mean(r[k] for r in new) / mean - 1),
                       "half_step": half[0][k], "old_minus_half_pct": 100 * (mean / half[0][k] - 1),
                       "system_minus_half_pct": 100 * (sysv / half[0][k] - 1)}
        out[n] = {"per_disk_dt_s": step[(n, "per-disk")], "system_dt_s": step[(n, "system")],
                  "step_ratio": step[(n, "system")] / step[(n, "per-disk")],
                  "steps_per_disk": next(r["steps"] for r in auto if r["specimen"] == n and r["critical_step"] == "per-disk"),
                  "steps_system": next(r["steps"] for r in auto if r["specimen"] == n and r["critical_step"] == "system"),
                  "wall_per_disk_s": next(r["wall_seconds"] for r in auto if r["specimen"] == n and r["critical_step"] == "per-disk"),
                  "wall_system_s": next(r["wall_seconds"] for r in auto if r["specimen"] == n and r["critical_step"] == "system"),
                  "compare": comp}
    return {"benchmark": "step-noise-ucs", "factors_of_the_old_step": FACTORS, "specimens": out, "rows": rows,
            "wall_seconds": time.perf_counter() - t0}


def cut(workers: int, out_dir: str | None) -> dict:
    """Quick T-1..T-4 on rocks 1-3 at the per-disk and the system step."""
    return compare_cuts({"per-disk": {"critical_step": "per-disk"}, "system": {"critical_step": "system"}}, workers, out_dir,
                        "step-noise-cut", seeds=[1, 2, 3], cases=["T-1", "T-2", "T-3", "T-4"])


def sleep(workers: int, out_dir: str | None, speed: float, seeds: list[int], cases: list[str]) -> dict:
    """Quick cuts without and with sleeping below ``speed`` (m/s), paired by rock."""
    return compare_cuts({"awake": {"sleep_speed": None}, "sleep": {"sleep_speed": speed}}, workers, out_dir, "sleep-effect-cut",
                        seeds=seeds, cases=cases)


def base(workers: int, out_dir: str | None, seeds: list[int], cases: list[str]) -> dict:
    """Quick cuts on the clamped base and on the absorbing one (both awake),
    paired by rock: what the quiet base moves (docs/theory.md)."""
    return compare_cuts({"fixed": {"base": "fixed", "sleep_speed": None}, "quiet": {"base": "quiet", "sleep_speed": None}},
                        workers, out_dir, "base-effect-cut", seeds=seeds, cases=cases)


def quiet_sleep(workers: int, out_dir: str | None, speed: float, seeds: list[int], cases: list[str]) -> dict:
    """Quick cuts on the absorbing base without and with sleeping below
    ``speed`` (m/s), paired by rock: what sleeping saves and moves there."""
    return compare_cuts({"quiet": {"base": "quiet", "sleep_speed": None}, "quiet-sleep": {"base": "quiet", "sleep_speed": speed}},
                        workers, out_dir, "quiet-sleep-effect-cut", seeds=seeds, cases=cases)


def compare_cuts(settings: dict[str, dict], workers: int, out_dir: str | None, name: str, *, seeds: list[int],
                 cases: list[str]) -> dict:
    """Every case of ``cases`` on every rock of ``seeds`` at quick size under
    the two ``settings`` (name -> CutConfig fields; the first is the
    reference ``a``, the second ``b``): per case and figure the b-minus-a
    difference paired by rock with its 90% bootstrap interval beside a's
    spread over rocks, and the differences pooled over the cases against
    the pooled within-case spread."""
    from pebbledem.cutting import QUICK, run_cases
    from pebbledem.cutting.cases import TABLE_KEYS
    from pebbledem.stats import estimate, paired

    (na, fa), (nb, fb) = settings.items()
    root = Path(out_dir or tempfile.mkdtemp(prefix=f"{name}-"))
    t0 = time.perf_counter()
    runs = {}
    for cs, fields in settings.items():
        # A setting whose cuts all finished in ROOT/<setting> before (an
        # earlier run with the same --out) is read back, not run again.
        done = all((root / cs / c / f"seed-{s}" / "summary.json").exists() for c in cases for s in seeds)
        if not done:
            run_cases(cases, root / cs, dict(QUICK, **fields), progress=False, seeds=seeds, workers=workers)
        runs[cs] = {c: {s: json.loads((root / cs / c / f"seed-{s}" / "summary.json").read_text()) for s in seeds} for c in cases}
    keys = [k for k in TABLE_KEYS if k not in ("stick_episodes",)] + ["mean_force_x_n", "mean_force_y_n", "vcx_mean"]
    table = {}
    for c in cases:
        table[c] = {}
        for k in keys:
            a = {s: runs[na][c][s][k] for s in seeds if runs[na][c][s].get(k) is not None}
            b = {s: runs[nb][c][s][k] for s in seeds if runs[nb][c][s].get(k) is not None}
            if len(set(a) & set(b)) < 2:
                continue
            d = paired(a, b, k)
            spread = estimate(list(a.values()), k)
            table[c][k] = {"a_mean": spread["mean"], "a_rock_std": spread["std"], "b_mean": statistics.mean(b.values()),
                           "difference_mean": d["mean"], "difference_interval_90": [d["lo"], d["hi"]],
                           "difference_over_rock_std": d["mean"] / spread["std"] if spread["std"] > 0 else None,
                           "interval_excludes_zero": bool(d["lo"] > 0 or d["hi"] < 0)}
    # Pooled over the cases: the paired differences of a figure against
    # a's spread over rocks within a case (pooled variance).
    pooled = {}
    for k in keys:
        diffs = [runs[nb][c][s][k] - runs[na][c][s][k] for c in cases for s in seeds
                 if runs[nb][c][s].get(k) is not None and runs[na][c][s].get(k) is not None]
        var = [statistics.variance([runs[na][c][s][k] for s in seeds]) for c in cases
               if all(runs[na][c][s].get(k) is not None for s in seeds)]
        if len(diffs) < 2 or not var:
            continue
        e = estimate(diffs, k)
        sd = statistics.mean(var) ** 0.5
        pooled[k] = {"pairs": len(diffs), "difference_mean": e["mean"], "difference_interval_90": [e["lo"], e["hi"]],
                     "a_rock_std_pooled": sd, "difference_over_rock_std": e["mean"] / sd if sd > 0 else None,
                     "interval_excludes_zero": bool(e["lo"] > 0 or e["hi"] < 0)}
    speed = {cs: {"wall_seconds": sum(runs[cs][c][s]["wall_seconds"] for c in cases for s in seeds),
                  "steps": sum(runs[cs][c][s]["steps"] for c in cases for s in seeds),
                  "dt_s": [runs[cs][c][s]["dt_s"] for c in cases for s in seeds],
                  "dt_changes": sum(runs[cs][c][s]["dt_changes"] for c in cases for s in seeds)} for cs in runs}
    flagged = sorted(f"{c} {k}" for c in table for k, v in table[c].items() if v["interval_excludes_zero"])
    return {"benchmark": name, "a": {na: fa}, "b": {nb: fb}, "quick": QUICK, "seeds": seeds, "cases": cases, "out": str(root),
            "table": table, "pooled": pooled, "speed": speed, "differences_with_interval_excluding_zero": flagged,
            "comparisons": sum(len(v) for v in table.values()), "wall_seconds": time.perf_counter() - t0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["ucs", "cut", "sleep", "base", "quiet-sleep"])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="cut: where the runs go (default a temporary folder)")
    ap.add_argument("--reuse", default=None, help="ucs: rows (JSON lines, as printed on stderr) of an interrupted run to keep")
    ap.add_argument("--sleep-speed", type=float, default=1e-6, help="sleep, quiet-sleep: the speed of sleeping, m/s")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3], help="sleep, base, quiet-sleep: rocks")
    ap.add_argument("--cases", nargs="+", default=["T-1", "T-2", "T-3", "T-4"], help="sleep, base, quiet-sleep: cases")
    a = ap.parse_args()
    if a.what == "ucs":
        res = ucs(a.workers, a.reuse)
    elif a.what == "cut":
        res = cut(a.workers, a.out)
    elif a.what == "base":
        res = base(a.workers, a.out, a.seeds, a.cases)
    elif a.what == "quiet-sleep":
        res = quiet_sleep(a.workers, a.out, a.sleep_speed, a.seeds, a.cases)
    else:
        res = sleep(a.workers, a.out, a.sleep_speed, a.seeds, a.cases)
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
