"""Parameter sweeps of cutting (or UCS) cases on any ``concurrent.futures``
executor: local processes by default, a dask.distributed cluster with
``--scheduler tcp://HOST:PORT`` or ``--cluster slurm|pbs`` (each case's
inputs and results travel as data: the workers need no shared disk,
:mod:`pebbledem.cluster`); and an impact optimiser built on top.

A sweep file (TOML)::

    kind = "cut"                 # or "ucs"
    [base]                       # fixed CutConfig (or UcsConfig) fields, SI
    rock_width = 0.06
    rock_height = 0.02
    cut_length = 0.03
    model = "on-bottom"          # optional (cut): a cutting model's settings
    [grid]                       # every combination is one case
    q_h = [0.0, 0.2, 0.4]
    q_v = [0.0, 0.2, 0.4]
    seed = [1]

Each finished case is recorded in ``DIR/cases/<id>.json``; a rerun skips those
and retries failed ones (up to ``retries``). A failed case is recorded with its
error and the others continue. Results land in ``DIR/results.csv`` with heat
maps of stick–slip severity and MSE over q_h × q_v.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import time
from concurrent.futures import Executor, ProcessPoolExecutor
from pathlib import Path

import numpy as np

from ._core import InputError
from ._pool import check_workers, run_jobs
from .checkpoint import Interrupted
from .config import read_toml
from .io import atomic_path, write_csv, write_json
from .progress import Progress

__all__ = ["load_sweep", "expand", "run_cases_on", "run_sweep", "executor_for", "optimise", "OBJECTIVES"]

RESULT_KEYS = ["stick_slip_severity", "stick_fraction_cutter", "vcx_std", "vcy_std", "thrust_mean", "thrust_std", "mse_pa",
               "mean_depth_m", "cracks_tensile", "cracks_shear", "ucs_pa", "youngs_modulus_pa", "poisson_ratio", "wall_seconds"]


def _fields(kind: str) -> set[str]:
    if kind == "cut":
        from .cutting.config import CutConfig

        return set(CutConfig.keys())
    if kind == "ucs":
        from .lab.config import UcsConfig

        return set(UcsConfig.keys())
    raise InputError(f"sweep `kind` = {kind!r}: \"cut\" or \"ucs\"")


def load_sweep(path: str | Path) -> dict:
    """Reads and validates a sweep file; every error names the key."""
    p = Path(path)
    d = read_toml(p, "sweep file")
    return validate_sweep(d, str(p))


def validate_sweep(d: dict, source: str = "sweep") -> dict:
    unknown = sorted(set(d) - {"kind", "base", "grid", "retries"})
    if unknown:
        raise InputError(f"{source}: unknown top-level keys {unknown}; allowed: kind, base, grid, retries")
    kind = d.get("kind", "cut")
    if not isinstance(kind, str):
        raise InputError(f"{source}: `kind` = {kind!r}: \"cut\" or \"ucs\"")
    allowed = _fields(kind)
    base, grid = d.get("base", {}), d.get("grid", {})
    if not isinstance(base, dict) or not isinstance(grid, dict):
        raise InputError(f"{source}: `base` and `grid` must be tables")
    if kind == "cut" and "model" in base:  # a named model stands for its settings
        from .cutting.config import apply_model

        if any(k in grid for k in ("axial", "f_wob", "cutters", "wear_flat")):
            raise InputError(f"{source}: base `model` sets axial, f_wob, cutters and wear_flat: the grid may not vary them")
        base = apply_model({k: v for k, v in base.items() if k != "model"}, base["model"])
    for where, keys in (("base", base), ("grid", grid)):
        bad = sorted(set(keys) - allowed)
        if bad:
            raise InputError(f"{source}: unknown {where} keys {bad}; allowed: {sorted(allowed)}")
    if not grid:
        raise InputError(f"{source}: `grid` is empty; give at least one parameter with a list of values")
    for k, v in grid.items():
        if not isinstance(v, list) or not v:
            raise InputError(f"{source}: grid `{k}` must be a non-empty list; got {v!r}")
        for x in v:
            if isinstance(x, (int, float)) and not isinstance(x, bool) and (not math.isfinite(x) or (k in NON_NEGATIVE and x < 0)):
                raise InputError(f"{source}: grid `{k}` value {x!r} is impossible (must be finite{' and >= 0' if k in NON_NEGATIVE else ''})")
    cases = expand(kind, base, grid)
    # Validate every case's configuration before any starts.
    for c in cases:
        try:
            _config(kind, c["params"]).validate()
        except TypeError as e:  # a value of the wrong type (a string for a number, ...)
            raise InputError(f"{source}: case {c['grid']}: {e}") from None
    retries = d.get("retries", 1)
    if not isinstance(retries, int) or isinstance(retries, bool) or retries < 0:
        raise InputError(f"{source}: `retries` = {retries!r}: an integer >= 0")
    return {"kind": kind, "base": base, "grid": grid, "retries": retries, "cases": cases}


NON_NEGATIVE = {"q_h", "q_v", "freq", "f_wob", "gravel", "seed", "mass_scaling", "thickness", "cut_length"}


def expand(kind: str, base: dict, grid: dict) -> list[dict]:
    """All combinations of the grid over the base, each with a stable id."""
    keys = sorted(grid)
    out = []
    for combo in itertools.product(*(grid[k] for k in keys)):
        params = dict(base) | dict(zip(keys, combo))
        cid = hashlib.sha1(json.dumps([kind, params], sort_keys=True).encode()).hexdigest()[:12]
        out.append({"id": cid, "kind": kind, "params": params, "grid": dict(zip(keys, combo))})
    return out


def _config(kind: str, params: dict):
    if kind == "cut":
        from .cutting.config import CutConfig

        return CutConfig.from_dict({"threads": 1} | params, "sweep case")
    from .lab.config import UcsConfig

    return UcsConfig.from_dict({"threads": 1} | params, "sweep case")


def run_case(case: dict) -> dict:
    """Runs one case (in a worker process or on a Dask worker); a failure is
    returned as a record with its error (plain strings cross any executor)."""
    t0 = time.perf_counter()
    try:
        cfg = _config(case["kind"], case["params"])
        if case["kind"] == "cut":
            from .cutting import run_cut

            s = run_cut(cfg, progress=False)
        else:
            from .lab import run_ucs

            s = run_ucs(cfg, progress=False).summary
    except Interrupted:  # a stop, not a failure: the sweep stops, a rerun runs the case
        raise
    except Exception as e:  # recorded by the caller; the sweep goes on
        return {"id": case["id"], "status": "failed", "grid": case["grid"], "params": case["params"],
                "error": f"{type(e).__name__}: {e}", "case_seconds": time.perf_counter() - t0}
    return {"id": case["id"], "status": "ok", "grid": case["grid"], "params": case["params"], "summary": s,
            "case_seconds": time.perf_counter() - t0}


def executor_for(scheduler: str | None, workers: int = 2, cluster: str | None = None,
                 cluster_config: str | Path | None = None) -> Executor:
    """A process pool of ``workers`` (no ``scheduler`` nor ``cluster``), or a
    :class:`~pebbledem.cluster.ClusterExecutor` on the Dask scheduler at
    ``scheduler`` or on a batch-queue cluster (``cluster`` = slurm/pbs, set
    up from ``cluster_config``), checked reachable and of this pebbledem
    version before anything starts (:func:`pebbledem.cluster.connect`)."""
    if scheduler is None and cluster is None:
        return ProcessPoolExecutor(max_workers=workers)
    from .cluster import connect

    return connect(scheduler, cluster, cluster_config)


def run_cases_on(cases: list[dict], out: Path, executor: Executor | None, retries: int = 1, progress: bool = True,
                 workers: int = 2) -> list[dict]:
    """Runs cases not yet recorded in ``out/cases`` on ``executor`` (None: a
    pool of ``workers`` local processes, which SIGINT or SIGTERM stops
    cleanly, see :func:`pebbledem._pool.run_jobs`); returns every record. An
    interrupted case is not recorded: a rerun runs it."""
    if executor is None:
        check_workers("workers", workers)
    cdir = out / "cases"
    cdir.mkdir(parents=True, exist_ok=True)
    records, todo = {}, []
    for c in cases:
        p = cdir / f"{c['id']}.json"
        if p.exists():
            try:
                r = json.loads(p.read_text())
                if r["status"] == "ok" or r.get("attempts", 1) > retries:
                    records[c["id"]] = r
                    continue
            except (json.JSONDecodeError, KeyError):
                pass
        todo.append(c)
    bar = Progress(len(todo) or 1, "sweep", enabled=progress)
    by_id = {c["id"]: c for c in todo}
    finished = 0

    def record(cid: str, r: dict | None, e: Exception | None = None) -> None:
        nonlocal finished
        if e is not None or r["status"] != "ok":  # recorded; the others go on
            c = by_id[cid]
            prev = cdir / f"{cid}.json"
            attempts = 1
            if prev.exists():
                try:
                    attempts = json.loads(prev.read_text()).get("attempts", 0) + 1
                except json.JSONDecodeError:
                    pass
            msg = r["error"] if e is None else f"{type(e).__name__}: {e}"
            r = {"id": cid, "status": "failed", "grid": c["grid"], "params": c["params"], "error": msg, "attempts": attempts}
        with atomic_path(cdir / f"{cid}.json") as tmp:
            tmp.write_text(json.dumps(r))
        records[cid] = r
        finished += 1
        bar.update(finished, f"{finished}/{len(todo)}")

    for cid, r in run_jobs(run_case, {c["id"]: (c,) for c in todo}, workers, executor,
                           on_error=lambda cid, e: record(cid, None, e)):
        record(cid, r)
    bar.close()
    return [records[c["id"]] for c in cases if c["id"] in records]


def _table(records: list[dict], out: Path) -> list[dict]:
    rows = []
    for r in records:
        row = {"id": r["id"], "status": r["status"]} | r["grid"]
        s = r.get("summary", {})
        for k in RESULT_KEYS:
            if k in s:
                row[k] = s[k]
        if r["status"] != "ok":
            row["error"] = r.get("error", "")
        rows.append(row)
    write_csv(out / "results.csv", rows)
    return rows


def _heatmaps(rows: list[dict], out: Path) -> None:
    ok = [r for r in rows if r["status"] == "ok" and "q_h" in r and "q_v" in r]
    if len({r["q_h"] for r in ok}) < 2 or len({r["q_v"] for r in ok}) < 2:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import save

    qh = sorted({r["q_h"] for r in ok})
    qv = sorted({r["q_v"] for r in ok})
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8), dpi=150)
    for ax, key, label in zip(axes, ("stick_slip_severity", "mse_pa"), ("stick-slip severity", "MSE (MPa)")):
        z = np.full((len(qv), len(qh)), np.nan)
        for r in ok:
            vals = [x.get(key) for x in ok if x["q_h"] == r["q_h"] and x["q_v"] == r["q_v"] and x.get(key) is not None]
            if vals:
                z[qv.index(r["q_v"]), qh.index(r["q_h"])] = np.mean(vals) / (1e6 if key == "mse_pa" else 1)
        im = ax.imshow(z, origin="lower", aspect="auto", extent=(min(qh), max(qh), min(qv), max(qv)))
        fig.colorbar(im, ax=ax, label=label)
        ax.set_xlabel("q_h")
        ax.set_ylabel("q_v")
        ax.set_title(label, fontsize=9)
    fig.tight_layout()
    save(fig, out / "heatmaps.png")


def run_sweep(spec: dict, out: str | Path, executor: Executor | None = None, progress: bool = True,
              workers: int = 2) -> dict:
    """Runs a validated sweep (see :func:`load_sweep`) into ``out``, on
    ``executor`` or (None) on ``workers`` local processes."""
    out = Path(out)
    t0 = time.perf_counter()
    records = run_cases_on(spec["cases"], out, executor, spec.get("retries", 1), progress, workers)
    rows = _table(records, out)
    _heatmaps(rows, out)
    summary = {"kind": spec["kind"], "cases": len(records), "ok": sum(r["status"] == "ok" for r in records),
               "failed": [r for r in rows if r["status"] != "ok"], "wall_seconds": time.perf_counter() - t0,
               "serial_seconds": float(sum(r.get("case_seconds", 0.0) for r in records))}
    write_json(out / "sweep.json", summary)
    return summary


#: Objectives of the optimiser (lower is better).
OBJECTIVES = {
    "severity": lambda s: s["stick_slip_severity"],
    "mse": lambda s: (s["mse_pa"] or float("inf")) / 1e6,
    "weighted": lambda s: s["stick_slip_severity"] + (s["mse_pa"] or float("inf")) / 1e8,
}


def _settings(base: dict, qh: list[float], qv: list[float], seeds: list[int]) -> list[list[dict]]:
    """The cases of every (q_h, q_v) setting, one per seed (settings in grid order)."""
    return [expand("cut", base, {"q_h": [h], "q_v": [v], "seed": seeds}) for h in qh for v in qv]


def _check_seeds(seeds: list[int]) -> list[int]:
    """The rocks of an optimiser run, refused unless distinct integers."""
    seeds = list(seeds)
    if len(set(seeds)) != len(seeds) or not all(isinstance(k, int) for k in seeds):
        raise InputError(f"invalid input `seeds` = {seeds}: distinct integers")
    return seeds


def _by_setting(recs: list[dict], f) -> dict[tuple, dict[int, float]]:
    """(q_h, q_v) → {seed: objective ``f`` of its summary} of the finished runs."""
    by: dict[tuple, dict[int, float]] = {}
    for r in recs:
        if r["status"] == "ok":
            by.setdefault((r["grid"]["q_h"], r["grid"]["q_v"]), {})[r["grid"]["seed"]] = float(f(r["summary"]))
    return by


def optimise(base: dict, out: str | Path, *, objective: str = "severity", budget: int = 16, q_max: float = 0.6,
             executor: Executor | None = None, seed: int = 1, seeds: list[int] | None = None, progress: bool = True,
             workers: int = 2) -> dict:
    """Finds q_h, q_v in [0, q_max] minimising an objective within ``budget``
    settings: a coarse grid (half the budget), then a finer grid around the
    best point (the rest). Every setting runs on each of ``seeds``' rocks
    (default ``[seed]``), and its objective is the mean over them; with two
    rocks or more each setting also gets the 90% bootstrap interval of its
    mean, and the settings that cannot be told from the best (the interval of
    their paired difference from it includes zero) are reported as tied.
    Reports the best setting, the explored surface and whether the paper's
    conclusion (a high horizontal share, q_h = 40%, impact angle
    atan(q_h/q_v) = 70°) holds in our model: ``holds`` at the best setting,
    and a ``verdict`` over the tied ones (reproduced when all of them satisfy
    it, contradicted when none does, else inconclusive; one rock:
    inconclusive)."""
    from .stats import estimate, paired

    if objective not in OBJECTIVES:
        raise InputError(f"objective `{objective}`: one of {sorted(OBJECTIVES)}")
    if budget < 4:
        raise InputError(f"budget = {budget}: at least 4 runs")
    seeds = _check_seeds(seeds or [seed])
    out = Path(out)
    f = OBJECTIVES[objective]
    n1 = max(2, int(math.isqrt(budget // 2)))
    grid1 = [float(x) for x in np.linspace(0.0, q_max, n1)]
    ex = executor  # None: local worker processes

    def mean(v: dict[int, float]) -> float:
        return float(np.mean(list(v.values())))

    cases = [c for st in _settings(base, grid1, grid1, seeds) for c in st]
    recs = run_cases_on(cases, out, ex, 1, progress, workers)
    by = _by_setting(recs, f)
    if not by:
        raise InputError("every optimiser run failed; see the case records")
    bh, bv = min(by, key=lambda k: mean(by[k]))
    left = budget - n1 * n1
    n2 = max(2, int(math.isqrt(max(left, 4))))
    h = grid1[1] - grid1[0]
    qh = sorted({float(x) for x in np.clip(np.linspace(bh - h / 2, bh + h / 2, n2), 0, q_max)})
    qv = sorted({float(x) for x in np.clip(np.linspace(bv - h / 2, bv + h / 2, n2), 0, q_max)})
    second = _settings(base, qh, qv, seeds)[: max(left, 0)]
    recs += run_cases_on([c for st in second for c in st], out, ex, 1, progress, workers)
    by = _by_setting(recs, f)
    bh, bv = best_key = min(by, key=lambda k: mean(by[k]))
    rows = _table(recs, out)
    _heatmaps(rows, out)

    def angle_of(q_h: float, q_v: float) -> float:
        return math.degrees(math.atan2(q_h, q_v)) if (q_h or q_v) else 0.0

    def paper_rule(q_h: float, q_v: float) -> bool:
        return bool(q_h >= q_v and abs(angle_of(q_h, q_v) - 70.0) <= 20.0)

    best_runs = {r["grid"]["seed"]: r["summary"] for r in recs if r["status"] == "ok" and (r["grid"]["q_h"], r["grid"]["q_v"]) == best_key}
    settings = []
    tied = [best_key]
    for k, v in sorted(by.items()):
        row = {"q_h": k[0], "q_v": k[1], "impact_angle_deg": angle_of(*k), "value": mean(v), "rocks": len(v)}
        if len(seeds) > 1 and len(v) > 1:
            e = estimate(list(v.values()), f"{objective} at q_h={k[0]}, q_v={k[1]}")
            row |= {"interval_90": [e["lo"], e["hi"]], "std": e["std"]}
            if k != best_key and len(set(v) & set(by[best_key])) > 1:
                d = paired(by[best_key], v, "difference from the best")
                row["difference_from_best"] = {"mean": d["mean"], "interval_90": [d["lo"], d["hi"]]}
                if not d["lo"] > 0:
                    tied.append(k)
        settings.append(row)
    holds = [paper_rule(*k) for k in tied]
    verdict = ("inconclusive" if len(seeds) < 2 else "reproduced" if all(holds) else "contradicted" if not any(holds)
               else "inconclusive")
    best_row = next(r for r in settings if (r["q_h"], r["q_v"]) == best_key)
    result = {
        "objective": objective, "budget": budget, "runs": len({r["id"] for r in recs}), "seeds": seeds,
        "best": {"q_h": bh, "q_v": bv, "impact_angle_deg": angle_of(bh, bv), "value": best_row["value"],
                 "interval_90": best_row.get("interval_90"),
                 "stick_slip_severity": float(np.mean([s["stick_slip_severity"] for s in best_runs.values()])),
                 "mse_pa": (float(np.mean([s["mse_pa"] for s in best_runs.values()]))
                            if all(s["mse_pa"] is not None for s in best_runs.values()) else None)},
        "settings": settings,
        "tied_with_best": [{"q_h": k[0], "q_v": k[1]} for k in tied],
        "paper_conclusion": {"q_h": 0.4, "impact_angle_deg": 70.0, "holds": paper_rule(bh, bv), "verdict": verdict,
                             "note": "holds when the best setting has the larger horizontal share and an impact angle within "
                                     "20 degrees of 70; the verdict asks the same of every setting tied with the best "
                                     "(reproduced: all, contradicted: none, else inconclusive; one rock: inconclusive)"},
    }
    write_json(out / "optimise.json", result)
    return result


#: The helix angles of the composite impactor's load-transmission rods that
#: the paper's tool offers (Zhang et al. 2023, section 5: 10°, 50° and 70°).
ROD_ANGLES = (10.0, 50.0, 70.0)
#: The rod the paper chose for its field test.
PAPER_ANGLE = 70.0
#: The angles ``optimise --angles`` scans by default: the three rods and the
#: two ends (a purely axial and a purely torsional impact).
DEFAULT_ANGLES = (0.0, 10.0, 50.0, 70.0, 90.0)


def angle_to_q(angle_deg: float, amplitude: float) -> tuple[float, float]:
    """(q_h, q_v) of an impact of amplitude coefficient ``amplitude`` through a
    rod of helix angle ``angle_deg``.

    The impactor's hammer strikes the rod's helical end face, inclined at α to
    the plane normal to the bit's axis; a blow along the face's normal (tilted
    by α from the axis) splits into an axial component ∝ cos α and a
    torsional one ∝ sin α, so the paper's coefficients are
    q_v = q cos α and q_h = q sin α, and α = atan(q_h / q_v) (the paper pairs
    its "large torsional impact component" with its largest angle, 70°). The
    two ends are exact: 0° gives (0, q), 90° gives (q, 0)."""
    if not (isinstance(angle_deg, (int, float)) and math.isfinite(angle_deg) and 0.0 <= angle_deg <= 90.0):
        raise InputError(f"invalid input `angles` = {angle_deg!r}: degrees in [0, 90]")
    if not (isinstance(amplitude, (int, float)) and math.isfinite(amplitude) and amplitude > 0.0):
        raise InputError(f"invalid input `amplitude` = {amplitude!r}: a coefficient > 0")
    a = math.radians(angle_deg)
    return round(amplitude * math.sin(a), 12), round(amplitude * math.cos(a), 12)


def choice_verdict(by: dict) -> tuple[str, str]:
    """The verdict on the paper's 70° rod and its reason, from ``by``:
    angle (deg) → {rock seed: objective value} (lower is better). Each other
    rod of :data:`ROD_ANGLES` scanned is compared with 70° by the paired 90%
    interval of (rod − 70°): *contradicted* when some rod is better (the
    interval below zero), *reproduced* when every rod is worse (above zero),
    else *inconclusive*; ``too few rocks`` when a compared angle ran on fewer
    than :data:`pebbledem.cutting.claims.MIN_ROCKS` rocks, ``not judged``
    without 70° or without another rod."""
    from .cutting.claims import MIN_ROCKS, TOO_FEW
    from .stats import paired

    rods = [a for a in ROD_ANGLES if a != PAPER_ANGLE and by.get(a)]
    if not by.get(PAPER_ANGLE) or not rods:
        return "not judged", "the scan lacks 70 degrees or every other rod of the tool (10, 50)"
    rocks = min(len(set(by[PAPER_ANGLE]) & set(by[a])) for a in rods)
    if rocks < MIN_ROCKS:
        return TOO_FEW, f"{rocks} rocks in common; a verdict needs {MIN_ROCKS}"
    d = {a: paired(by[PAPER_ANGLE], by[a], f"{a} deg minus 70 deg") for a in rods}
    worse = [a for a in rods if d[a]["lo"] > 0]
    better = [a for a in rods if d[a]["hi"] < 0]
    verdict = "contradicted" if better else "reproduced" if len(worse) == len(rods) else "inconclusive"
    return verdict, (f"rods better than 70 degrees: {better}; worse: {worse}; of {rods} on {rocks} rocks "
                     "(the paired 90% interval of rod minus 70 degrees excludes zero)")


def angle_scan(base: dict, out: str | Path, *, angles=DEFAULT_ANGLES, amplitude: float = 0.4,
               objective: str = "severity", seeds: list[int] | None = None, executor: Executor | None = None,
               progress: bool = True, workers: int = 2) -> dict:
    """The impactor's angle as the tool offers it: every angle of ``angles``
    (mapped to (q_h, q_v) by :func:`angle_to_q` at one ``amplitude``) and no
    impact at all, each on every rock of ``seeds``; the objective's mean over
    rocks with its 90% interval per angle, every angle's paired difference from
    the paper's 70° and from no impact, and a verdict on the paper's choice of
    the 70° rod over the tool's other rods (:func:`choice_verdict`). Writes
    ``angles.json``, ``results.csv`` and ``angles.png`` under ``out``; a case
    already finished there is reused, as in :func:`run_sweep`."""
    from .stats import estimate, paired

    if objective not in OBJECTIVES:
        raise InputError(f"objective `{objective}`: one of {sorted(OBJECTIVES)}")
    angles = [float(a) if isinstance(a, (int, float)) else a for a in angles]
    if not angles:
        raise InputError("invalid input `angles` = []: at least one angle in [0, 90] degrees")
    qs = {a: angle_to_q(a, amplitude) for a in angles}  # validates every angle and the amplitude
    if len(set(angles)) != len(angles):
        raise InputError(f"invalid input `angles` = {angles}: distinct angles")
    seeds = _check_seeds(seeds or [1])
    out = Path(out)
    f = OBJECTIVES[objective]
    settings = {"none": (0.0, 0.0)} | qs
    cases = [c for qh, qv in settings.values() for c in _settings(base, [qh], [qv], seeds)[0]]
    t0 = time.perf_counter()
    recs = run_cases_on(cases, out, executor, 1, progress, workers)
    by_q = _by_setting(recs, f)
    runs: dict[tuple, dict[int, dict]] = {}
    for r in recs:
        if r["status"] == "ok":
            runs.setdefault((r["grid"]["q_h"], r["grid"]["q_v"]), {})[r["grid"]["seed"]] = r["summary"]
    by = {name: by_q.get(q, {}) for name, q in settings.items()}
    if not any(by.values()):
        raise InputError("every angle-scan run failed; see the case records")
    _table(recs, out)

    def interval(v: dict[int, float], what: str):
        if len(v) < 2:
            return None
        e = estimate(list(v.values()), what)
        return [e["lo"], e["hi"]]

    def diff(a: dict, b: dict, what: str):
        if len(set(a) & set(b)) < 2:
            return None
        d = paired(a, b, what)
        return {"mean": d["mean"], "interval_90": [d["lo"], d["hi"]], "rocks": d["rocks"]}

    table = []
    for name, (qh, qv) in settings.items():
        v = by[name]
        row = {"angle_deg": None if name == "none" else name, "q_h": qh, "q_v": qv, "rocks": len(v),
               "value": float(np.mean(list(v.values()))) if v else None,
               "interval_90": interval(v, f"{objective} at {name}"),
               "contact_fraction": (float(np.mean([s["contact_fraction"] for s in runs[(qh, qv)].values()]))
                                    if v else None),
               "stick_fraction_cutter": (float(np.mean([s["stick_fraction_cutter"] for s in runs[(qh, qv)].values()]))
                                         if v else None)}
        if name != "none":
            row["difference_from_no_impact"] = diff(by["none"], v, f"{objective} at {name} deg minus no impact")
            if PAPER_ANGLE in by and name != PAPER_ANGLE:
                row["difference_from_70"] = diff(by[PAPER_ANGLE], v, f"{objective} at {name} deg minus 70 deg")
        table.append(row)
    scanned = [r for r in table if r["angle_deg"] is not None and r["value"] is not None]
    best = min(scanned, key=lambda r: r["value"]) if scanned else None
    verdict, why = choice_verdict(by)
    result = {
        "objective": objective, "models": sorted({s.get("model") for v in runs.values() for s in v.values()} - {None}), "amplitude": amplitude, "angles_deg": angles,
        "seeds": seeds,
        "mapping": "q_h = amplitude sin(angle), q_v = amplitude cos(angle); angle = atan(q_h / q_v)",
        "settings": table,
        "best": None if best is None else {k: best[k] for k in ("angle_deg", "q_h", "q_v", "value", "interval_90")},
        "paper_choice": {"angle_deg": PAPER_ANGLE, "rods_deg": list(ROD_ANGLES), "verdict": verdict, "why": why},
        "wall_seconds": time.perf_counter() - t0,
        "serial_seconds": float(sum(r.get("case_seconds", 0.0) for r in recs)),
    }
    write_json(out / "angles.json", result)
    _angle_plot(table, objective, out)
    return result


def _angle_plot(table: list[dict], objective: str, out: Path) -> None:
    pts = [r for r in table if r["angle_deg"] is not None and r["value"] is not None]
    if not pts:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import save

    fig, ax = plt.subplots(figsize=(5.5, 3.6), dpi=150)
    x = [r["angle_deg"] for r in pts]
    y = [r["value"] for r in pts]
    lo = [r["value"] - r["interval_90"][0] if r["interval_90"] else 0.0 for r in pts]
    hi = [r["interval_90"][1] - r["value"] if r["interval_90"] else 0.0 for r in pts]
    ax.errorbar(x, y, yerr=[lo, hi], fmt="o-", capsize=3, label="impact (mean, 90% interval)")
    none = next((r for r in table if r["angle_deg"] is None and r["value"] is not None), None)
    if none is not None:
        ax.axhline(none["value"], color="k", ls="--", lw=1, label="no impact")
    for a in ROD_ANGLES:
        ax.axvline(a, color="0.8", lw=0.8, zorder=0)
    ax.set_xlabel("impact angle atan(q_h/q_v) (deg)")
    ax.set_ylabel(objective)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, out / "angles.png")
