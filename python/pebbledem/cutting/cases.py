"""The paper's case set T-1 … T-4 on one or several rocks: each finished run
reused, seed means, the cross-case table and figures, and the paper's claims
checked (:mod:`pebbledem.cutting.claims`)."""

from __future__ import annotations

import dataclasses
import json
import math
from concurrent.futures import Executor
from pathlib import Path

import numpy as np

from .._core import InputError
from .._pool import check_workers, run_jobs
from ..checkpoint import Interrupted, check_belongs, read_meta
from ..io import write_json
from ..stats import estimate
from .claims import cutting_claims, null_rates
from .config import EARLIER, CutConfig, load_case
from .figures import plot_cases
from .run import run_cut

__all__ = ["CHECKPOINT", "TABLE_KEYS", "run_cases", "check_checkpoint_every", "in_progress", "representative", "resolution",
           "impact_vs_static"]


#: The checkpoint file of a cut in progress, in its run folder (``run_cases(checkpoint_every=...)``).
CHECKPOINT = "checkpoint.h5"

#: Summary figures of the cross-case table (means over seeds when several).
TABLE_KEYS = ("stick_fraction_cutter", "stick_fraction_mass", "stick_episodes", "stick_slip_severity", "vcx_std",
              "vcy_std", "thrust_mean", "thrust_std", "mse_pa", "mean_depth_m", "cracks_tensile", "cracks_shear",
              "fragments", "stripped_gravels", "contact_fraction")


def run_cases(names: list[str], out: str | Path, base: dict | None = None, progress: bool = True,
              seeds: list[int] | None = None, workers: int = 1, executor: Executor | None = None,
              checkpoint_every: float | None = None) -> dict:
    """Runs named cases (T-1 … T-4) into ``out/<case>/`` (a case already there
    with the same inputs is reused), then the cross-case figures (paper
    Fig. 15, 16), the table and the claims.

    With several ``seeds`` every case runs on each seed's rock, into
    ``out/<case>/seed-<s>/``; the table holds the seed means (with their
    standard deviations beside them) and the claims are judged on paired
    differences with intervals (:mod:`pebbledem.cutting.claims`): one cut of a
    bouncing cutter is chaotic, and a single rock cannot tell two cases apart
    (docs/validation.md). ``workers`` > 1 runs the missing cuts in that many
    processes, one thread each (results do not depend on it); ``executor``
    (e.g. :func:`pebbledem.sweep.executor_for` with a Dask scheduler) runs them
    there instead: on a :class:`~pebbledem.cluster.ClusterExecutor` each cut's
    inputs travel to a worker and its run folder comes back as data, so the
    workers need no disk in common with this process (:mod:`pebbledem.cluster`);
    on any other executor the run folders must be on a disk the workers share.

    ``checkpoint_every`` (wall seconds): each cut keeps a checkpoint in its
    folder (:data:`CHECKPOINT`), written that often and on SIGINT/SIGTERM; a
    cut whose folder holds one resumes from it, bit-identically and on any
    thread count (a checkpoint of other inputs is refused by name), and the
    file goes when the cut has finished. So a long ensemble can be stopped and
    continued without losing the cut in progress."""
    out = Path(out)
    seeds = list(seeds) if seeds else [int((base or {}).get("seed", 1))]
    if len(set(seeds)) != len(seeds):
        raise InputError(f"invalid input `seeds` = {seeds}: each seed once")
    check_workers("workers", workers)
    check_checkpoint_every(checkpoint_every)
    plan: dict[str, list[tuple[Path, CutConfig]]] = {}
    # A case is named by its name (T-1, or a TOML file's `name`, else its
    # stem), never by the path it came from: its runs go to out/<name>/.
    specs = {spec: load_case(spec) for spec in names}
    named = [specs[spec]["name"] for spec in names]
    if len(set(named)) != len(named):
        raise InputError(f"invalid input `cases` = {names}: two cases named alike ({named}); each case name once")
    for spec in names:
        name = specs[spec]["name"]
        plan[name] = []
        for seed in seeds:
            d = out / name if len(seeds) == 1 else out / name / f"seed-{seed}"
            cfg = CutConfig.from_dict((base or {}) | specs[spec] | {"seed": seed}, f"case {name}")
            cfg.validate()  # every case checked before any runs
            plan[name].append((d, cfg))
    done: dict[Path, dict] = {d: _reuse(d, cfg) for jobs in plan.values() for d, cfg in jobs if (d / "summary.json").exists()}
    todo = [(d, cfg) for jobs in plan.values() for d, cfg in jobs if d not in done]
    if checkpoint_every is not None:
        for d, cfg in todo:  # a checkpoint of other inputs refused before any cut runs
            if (d / CHECKPOINT).exists():
                check_belongs(d / CHECKPOINT, read_meta(d / CHECKPOINT), "cut", _stored(cfg))
    parallel = workers > 1 or executor is not None
    # In worker processes one thread each (results do not depend on it).
    jobs = {d: (dataclasses.replace(cfg, threads=1) if parallel else cfg, d, progress and not parallel, checkpoint_every)
            for d, cfg in todo}
    # With workers, each cut's bar is off: a line per cut in progress instead,
    # as often as the cuts checkpoint.
    labels = {d: f"{name} seed {cfg.seed}" for name, runs in plan.items() for d, cfg in runs if d in jobs}
    beat = (float(checkpoint_every), lambda: _report_in_progress(labels)) if progress and parallel and checkpoint_every else None
    traffic = []
    if _on_cluster(executor):  # workers that share no disk: inputs and results travel as data
        from ..cluster import run_cuts

        runs = run_cuts(executor, {d: job[0] for d, job in jobs.items()}, checkpoint_every, CHECKPOINT, heartbeat=beat)
    else:
        runs = ((d, s, None) for d, s in run_jobs(_run_one, jobs, workers, executor, heartbeat=beat))
    for d, s, t in runs:
        done[d] = s
        if t is not None:
            traffic.append({"folder": d.relative_to(out).as_posix()} | t)
        if progress and parallel:
            print(f"cases: {s['case']} seed {s['seed']} done in {s['wall_seconds']:.0f} s", flush=True)
    by_rock = {name: [done[d] for d, _ in jobs] for name, jobs in plan.items()}
    dirs = {name: [d for d, _ in jobs] for name, jobs in plan.items()}
    rows = [_seed_mean(by_rock[name]) for name in named]
    models = {name: sorted({model_of(r) for r in by_rock[name]}) for name in named}
    table = [{k: r[k] for k in ("case", "q_h", "q_v", "seeds") + TABLE_KEYS} | {"model": "/".join(models[r["case"]])}
             | {f"{k}_seed_std": r[f"{k}_seed_std"] for k in TABLE_KEYS if f"{k}_seed_std" in r} for r in rows]
    claims = cutting_claims(by_rock)
    null = null_rates(by_rock) if claims else {}
    result = {"seeds": seeds, "model": "/".join(sorted({m for ms in models.values() for m in ms})), "table": table,
              "claims": claims, "representative": representative(by_rock), "resolution": resolution(by_rock),
              "impact_vs_static": impact_vs_static(by_rock), "null": null}
    if traffic:
        result["cluster_traffic"] = traffic
    write_json(out / "cases.json", result)  # before the figures: a figure that fails loses no result
    plot_cases(out, rows, by_rock, dirs)
    return result


def model_of(summary: dict) -> str:
    """The cutting model (:data:`~pebbledem.cutting.config.MODELS`) of a cut's
    summary; one written before the models were named has none, and its model
    is read off its stored inputs as a run now would."""
    if "model" in summary:
        return summary["model"]
    return CutConfig.from_dict({k: v for k, v in summary["config"].items() if k in CutConfig.keys()}, "stored cut").model


def _on_cluster(executor) -> bool:
    """Whether ``executor`` runs on a Dask cluster (:mod:`pebbledem.cluster`)."""
    from ..cluster import ClusterExecutor

    return isinstance(executor, ClusterExecutor)


def check_checkpoint_every(value: float | None) -> None:
    """Refuses a ``checkpoint_every`` that is neither None nor seconds > 0."""
    if value is not None and not (isinstance(value, (int, float)) and not isinstance(value, bool)
                                  and math.isfinite(value) and value > 0):
        raise InputError(f"invalid input `checkpoint_every` = {value!r}: seconds, a finite number > 0 (or none for no checkpoints)")


def representative(by_rock: dict[str, list[dict]]) -> dict[str, int]:
    """Each case's representative rock: the seed whose stick–slip severity is
    nearest the case's median over rocks (Fig. 14 is drawn from it)."""
    out = {}
    for name, runs in by_rock.items():
        med = float(np.median([r["stick_slip_severity"] for r in runs]))
        out[name] = int(min(runs, key=lambda r: (abs(r["stick_slip_severity"] - med), r["seed"]))["seed"])
    return out


def resolution(by_rock: dict[str, list[dict]]) -> dict:
    """Whether every cut was resolved by its rock: the rock at least 4 × the
    run's mean depth of cut deep (issue 15); the runs that were not, named."""
    shallow = [{"case": name, "seed": r["seed"], "mean_depth_m": r["mean_depth_m"], "rock_height_m": r["config"]["rock_height"]}
               for name, runs in by_rock.items() for r in runs
               if "config" in r and 4 * r["mean_depth_m"] > r["config"]["rock_height"]]
    return {"rule": "rock_height >= 4 x mean_depth_m", "resolved": not shallow, "shallow_runs": shallow}


#: The figures :func:`impact_vs_static` compares, and the field figure each
#: stands for (docs/field.md, "Which simulated figure stands for which"):
#: the drive's thrust for the torque-side load, the rock's vertical force on
#: the cutter (its mean and spread) for the weight on bit at the bit, the
#: mean depth of cut for the rate of penetration (the cutter's speed is the
#: drive's in every case, so ROP ∝ depth).
IMPACT_FIGURES = {"thrust_mean": "mean thrust", "thrust_std": "σ thrust", "mean_force_y_n": "mean WOB at the bit",
                  "force_y_std_n": "σ WOB at the bit", "mean_depth_m": "ROP (mean depth of cut)"}


def impact_vs_static(by_rock: dict[str, list[dict]]) -> dict:
    """T-4 against T-1 as the field compares the composite impactor with the
    conventional BHA: the per-rock change (%) of each figure of
    :data:`IMPACT_FIGURES`, with the interval over rocks (paired by rock);
    a figure some summary lacks (written before it was recorded) is left out."""
    if not all(k in by_rock and len(by_rock[k]) >= 2 for k in ("T-1", "T-4")):
        return {}
    t1, t4 = ({r["seed"]: r for r in by_rock[k]} for k in ("T-1", "T-4"))
    common = sorted(set(t1) & set(t4))
    out = {}
    for key in IMPACT_FIGURES:
        if not all(t1[s].get(key) is not None and t4[s].get(key) is not None for s in common):
            continue
        pct = [100.0 * (t4[s][key] / t1[s][key] - 1.0) for s in common if t1[s][key]]
        if len(pct) >= 2:
            out[f"{key}_change_pct"] = estimate(pct, f"T-4 vs T-1 {key} change")
    return out


def in_progress(d: Path) -> dict | None:
    """How far the cut of folder ``d`` is, from its checkpoint (None: no
    checkpoint, or the cut has finished): ``steps``, ``wall_seconds`` and,
    where the checkpoint has it (not those of earlier versions), ``cut_so_far_m``."""
    ck = d / CHECKPOINT
    if not ck.exists() or (d / "summary.json").exists():
        return None
    try:
        m = read_meta(ck)
    except (InputError, OSError):  # being replaced this instant: next time
        return None
    return {"steps": int(m["done"]), "wall_seconds": float(m.get("wall_seconds", 0.0)),
            "cut_so_far_m": m.get("cut_so_far_m"), "cut_length_m": m["config"].get("cut_length")}


def _report_in_progress(labels: dict[Path, str]) -> None:
    """One line per cut in progress (from its last checkpoint)."""
    for d, label in labels.items():
        p = in_progress(d)
        if p is None:
            continue
        at = (f"{100 * p['cut_so_far_m'] / p['cut_length_m']:.0f}% of the cut ({1e3 * p['cut_so_far_m']:.1f} of "
              f"{1e3 * p['cut_length_m']:.0f} mm), " if p["cut_so_far_m"] is not None and p["cut_length_m"] else "")
        print(f"cases: {label}: {at}step {p['steps']:,}, {p['wall_seconds']:.0f} s so far "
              "(at its last checkpoint)", flush=True)


def _run_one(cfg: CutConfig, d: Path, progress: bool, checkpoint_every: float | None = None) -> dict:
    """One cut (in this process or a worker), from its checkpoint when
    ``checkpoint_every`` is set and the folder holds one."""
    if checkpoint_every is None:
        return run_cut(cfg, out=d, progress=progress)
    ck = d / CHECKPOINT
    try:
        s = run_cut(cfg, out=d, progress=progress, checkpoint=ck, checkpoint_every_seconds=float(checkpoint_every),
                    resume=ck.exists())
    except Interrupted as e:  # an ensemble resumes its cuts by itself
        raise Interrupted(e.signum, e.step, e.checkpoint, "the same command again resumes this cut") from None
    # Finished: its summary is written, the checkpoint and a partial summary
    # of an earlier interruption are stale.
    ck.unlink(missing_ok=True)
    (d / "partial_summary.json").unlink(missing_ok=True)
    return s


def _stored(cfg: CutConfig) -> dict:
    """``cfg``'s inputs in the form a summary or checkpoint stores (JSON)."""
    return json.loads(json.dumps(cfg.to_dict()))


def _reuse(d: Path, cfg: CutConfig) -> dict:
    """The finished run in ``d`` when it was run with ``cfg``'s inputs; a run
    with other inputs (or without its inputs recorded) is refused by name, so
    a changed option never silently reuses a stale result."""
    old = json.loads((d / "summary.json").read_text())
    new = _stored(cfg)
    if "config" not in old:
        raise InputError(f"{d} holds a run without its inputs recorded (an older pebbledem): use another --out or remove it")
    # Threads do not change a result (bit-identical on 1 and 2); a field the
    # stored run predates counts at its default (fields are added with the
    # default that keeps the earlier behaviour, or with what it meant then in
    # EARLIER).
    was = {k: old["config"].get(k, EARLIER.get(k, CutConfig.default(k))) for k in new} | old["config"]
    diff = sorted(k for k in set(was) | set(new) if k != "threads" and was.get(k) != new.get(k))
    if diff:
        k = diff[0]
        raise InputError(f"{d} holds a run with other inputs ({len(diff)} differ, e.g. `{k}` = {was.get(k)!r} there, "
                         f"{new.get(k)!r} now): use another --out or remove it")
    # A material named alike but recalibrated since (runs stored before the
    # materials were recorded are taken by their names alone).
    if "materials" in old:
        now = json.loads(json.dumps(cfg.materials()))
        for role, params in now.items():
            moved = sorted(k for k in params if old["materials"].get(role, {}).get(k) != params[k])
            if moved:
                raise InputError(f"{d} holds a run on another {role} `{params['name']}` ({', '.join(moved)} differ from "
                                 f"today's): use another --out or remove it")
    return old


def _seed_mean(runs: list[dict]) -> dict:
    """One row for a case: its summary when one seed ran, else the seed means of
    the table figures and quartiles, with ``<key>_seed_std`` beside each figure."""
    row = dict(runs[0]) | {"seeds": [r["seed"] for r in runs]}
    if len(runs) == 1:
        return row
    for k in TABLE_KEYS:
        v = np.array([r[k] if r[k] is not None else np.nan for r in runs], dtype=float)
        row[k] = float(np.nanmean(v)) if np.isfinite(v).any() else None
        row[f"{k}_seed_std"] = float(np.nanstd(v, ddof=1)) if np.isfinite(v).sum() > 1 else None
    for k in ("vcx_quartiles", "vcy_quartiles"):
        row[k] = np.mean([r[k] for r in runs], axis=0).tolist()
    return row
