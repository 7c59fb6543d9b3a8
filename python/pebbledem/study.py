"""The gravel-content study (paper Fig. 8, Fig. 9): UCS tests from 0 to 45%
gravel, several seeds each, run in parallel processes; mean and spread of E and
peak strength against gravel content, set against the paper's trends.

Paper trends (SPEC 6): E rises about linearly with gravel content (+87.86% from
0 to 40%); the peak strength first falls slightly, then rises (+12.41% at 40%).

Each case is recorded in ``DIR/cases/<P_g>_<seed>.json`` as it finishes; a
rerun skips the cases already there.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._core import InputError
from ._pool import run_jobs
from .io import atomic_path, write_json
from .progress import Progress
from .config import Config
from .materials import preferred
from .params import param
from .lab.config import DEFAULT_PLATEN_VELOCITY

__all__ = ["StudyConfig", "run_study", "PAPER_TRENDS"]

PAPER_TRENDS = {"E_change_pct_at_40": 87.86, "peak_change_pct_at_40": 12.41}


@dataclass
class StudyConfig(Config):
    """Inputs of the gravel study (SI)."""

    contents: list[float] = field(default_factory=lambda: [round(0.05 * k, 2) for k in range(10)])
    seeds: list[int] = field(default_factory=lambda: [1, 2, 3])
    width: float = 0.05
    height: float = 0.10
    material: str = field(default_factory=lambda: preferred("sandstone"))  #: calibrated preset when shipped
    gravel_material: str = field(default_factory=lambda: preferred("gravel"))
    #: matrix–gravel contacts: the calibrated interface when shipped (docs/ucs.md)
    interface: str = field(default_factory=lambda: preferred("interface"))
    allow_strong_interface: bool = False  #: allow an interface stiffer or stronger than both neighbours
    #: Young's modulus of the gravel material (Pa) for the Voigt and Reuss
    #: bounds; None: the shipped preset's calibrated value, else no bounds
    gravel_modulus: float | None = None
    platen_velocity: float = DEFAULT_PLATEN_VELOCITY
    #: Raise the gravel's density so its disks have the matrix's stable time
    #: step (explicit mass scaling of the stiff inclusions; see
    #: :func:`pebbledem.density_scaling.dt_matching_density_scale` and docs/ucs.md).
    match_gravel_dt: bool = True
    #: The critical step the UCS tests' automatic step follows.
    critical_step: str = param("critical_step")
    workers: int = 2
    retries: int = 1  #: a failed case is retried on a rerun at most this often

    def validate(self) -> None:
        self.check_types("study config")
        if not self.contents or any(not (0 <= c <= 0.6) for c in self.contents):
            raise InputError(f"invalid input `contents` = {self.contents}: fractions in [0, 0.6]")
        if not self.seeds:
            raise InputError("invalid input `seeds`: at least one seed")
        if self.workers < 1:
            raise InputError(f"invalid input `workers` = {self.workers}: at least 1")
        # The materials, before any case starts (a bad name would fail every case).
        from .materials import check_interface, resolve

        mats = {k: resolve(getattr(self, k)) for k in ("material", "gravel_material", "interface")}
        check_interface(mats["interface"], mats["material"], mats["gravel_material"], self.allow_strong_interface)


def _case(args: tuple) -> dict:
    """One UCS test, in a worker process (1 thread each): its row, returned
    as data (the caller records it; a cluster worker needs no disk of the
    study's)."""
    from .sample import GRAVEL, MATRIX, SampleConfig, make_sample
    from .density_scaling import dt_matching_density_scale
    from .lab import UcsConfig, run_ucs

    cfg_d, content, seed = args
    cfg = StudyConfig(**cfg_d)
    sample = make_sample(
        SampleConfig(width=cfg.width, height=cfg.height, gravel=content, matrix=cfg.material, gravel_material=cfg.gravel_material,
                     interface=cfg.interface, allow_strong_interface=cfg.allow_strong_interface, seed=seed, threads=1)
    )
    scale = dt_matching_density_scale(sample.materials[MATRIX], sample.materials[GRAVEL]) if cfg.match_gravel_dt and content > 0 else 1.0
    ucfg = UcsConfig(width=cfg.width, height=cfg.height, seed=seed, threads=1, platen_velocity=cfg.platen_velocity,
                     gravel_density_scale=scale, critical_step=cfg.critical_step)
    res = run_ucs(ucfg, sample=sample, progress=False)
    row = {"gravel": content, "seed": seed} | {k: res.summary[k] for k in (
        "ucs_pa", "youngs_modulus_pa", "poisson_ratio", "cracks_tensile", "cracks_shear", "cracks_by_material",
        "fragments", "particles", "gravel_fraction_polygons", "gravel_density_scale", "dt_s", "steps", "wall_seconds",
        "stopped_post_peak")}
    row["energy"] = {k: res.summary["energy"][k] for k in ("work_in", "closure_error", "shares")}
    row["curve"] = {"strain": res.strain[::5].tolist(), "stress": res.stress[::5].tolist()}
    row["failure"] = {
        "positions": res.final["positions"].tolist(), "radii": res.final["radii"].tolist(),
        "material_ids": res.final["material_ids"].tolist(), "break_x": res.breaks["x"].tolist(),
        "break_y": res.breaks["y"].tolist(), "break_mode": res.breaks["mode"].tolist(),
    } if seed == cfg.seeds[0] else None
    return row


def run_study(cfg: StudyConfig, out: str | Path, executor: Executor | None = None, progress: bool = True) -> dict:
    """Runs (or completes) the study into ``out``; returns the summary."""
    cfg.validate()
    out = Path(out)
    (out / "cases").mkdir(parents=True, exist_ok=True)
    # Finished cases are reused only by a study of the same inputs (contents
    # and seeds may grow; how many processes run them does not matter).
    inputs = {k: v for k, v in dataclasses.asdict(cfg).items() if k not in ("contents", "seeds", "workers", "retries")}
    kept = out / "inputs.json"
    if kept.exists():
        old = json.loads(kept.read_text())
        diff = sorted(k for k in set(old) | set(inputs) if old.get(k) != inputs.get(k))
        if diff:
            raise InputError(f"{out} holds a study with other inputs ({', '.join(f'{k}: {old.get(k)!r} there, {inputs.get(k)!r} here' for k in diff)}); "
                             "use another --out or remove it")
    else:
        write_json(kept, inputs)
    t0 = time.perf_counter()
    todo, rows = [], []
    for c in cfg.contents:
        for s in cfg.seeds:
            p = out / "cases" / f"{c:.2f}_{s}.json"
            if p.exists():
                try:
                    rows.append(json.loads(p.read_text()))
                    continue
                except json.JSONDecodeError:
                    pass
            fp = out / "cases" / f"{c:.2f}_{s}.failed.json"
            if fp.exists() and json.loads(fp.read_text()).get("attempts", 1) > cfg.retries:
                continue  # gave up on it; listed in `failed`
            todo.append((dataclasses.asdict(cfg), c, s))
    bar = Progress(len(todo) or 1, "gravel study", enabled=progress)
    failed = []
    finished = 0

    def record(key, e):  # a failed case is recorded; the others go on
        nonlocal finished
        fp = out / "cases" / f"{key[0]:.2f}_{key[1]}.failed.json"
        attempts = json.loads(fp.read_text()).get("attempts", 0) + 1 if fp.exists() else 1
        rec = {"gravel": key[0], "seed": key[1], "error": f"{type(e).__name__}: {e}", "attempts": attempts}
        write_json(fp, rec)
        failed.append(rec)
        finished += 1
        bar.update(finished, f"{finished}/{len(todo)} cases")

    # An interruption (Ctrl-C, SIGTERM) is not a failure: it stops the study,
    # keeps every finished case, and a rerun goes on from them.
    jobs = {(a[1], a[2]): (a,) for a in todo}
    for _, row in run_jobs(_case, jobs, min(cfg.workers, os.cpu_count() or 1), executor, on_error=record):
        with atomic_path(out / "cases" / f"{row['gravel']:.2f}_{row['seed']}.json") as tmp:
            tmp.write_text(json.dumps(row))
        rows.append(row)
        finished += 1
        bar.update(finished, f"{finished}/{len(todo)} cases")
    bar.close()
    summary = _summarise(rows, cfg)
    given_up = [json.loads(f.read_text()) for f in sorted((out / "cases").glob("*.failed.json"))]
    summary["failed"] = failed + [g for g in given_up if g not in failed and not any(
        r["gravel"] == g["gravel"] and r["seed"] == g["seed"] for r in rows)]
    summary["wall_seconds"] = time.perf_counter() - t0
    write_json(out / "study.json", {k: v for k, v in summary.items()})
    _figures(rows, summary, out)
    return summary


def _summarise(rows: list[dict], cfg: StudyConfig) -> dict:
    table = []
    for c in sorted({r["gravel"] for r in rows}):
        rs = [r for r in rows if r["gravel"] == c]
        e = np.array([r["youngs_modulus_pa"] for r in rs])
        u = np.array([r["ucs_pa"] for r in rs])
        table.append({
            "gravel": c, "seeds": len(rs),
            "gravel_fraction_polygons_mean": float(np.mean([r["gravel_fraction_polygons"] for r in rs])),
            "E_mean_pa": float(e.mean()), "E_std_pa": float(e.std(ddof=1)) if len(e) > 1 else 0.0,
            "ucs_mean_pa": float(u.mean()), "ucs_std_pa": float(u.std(ddof=1)) if len(u) > 1 else 0.0,
            "cracks_mean": float(np.mean([r["cracks_tensile"] + r["cracks_shear"] for r in rs])),
            # Break modes by material pair (Fig. 9's discussion): the mean count of each.
            "cracks_by_material_mean": {k: float(np.mean([r["cracks_by_material"][k] for r in rs])) for k in rs[0]["cracks_by_material"]},
        })
    by = {round(t["gravel"], 2): t for t in table}
    trends: dict = {"paper": PAPER_TRENDS}
    if 0.0 in by and 0.4 in by:
        e0, e40 = by[0.0]["E_mean_pa"], by[0.4]["E_mean_pa"]
        u0, u40 = by[0.0]["ucs_mean_pa"], by[0.4]["ucs_mean_pa"]
        trends["E_change_pct_at_40"] = 100 * (e40 / e0 - 1)
        trends["peak_change_pct_at_40"] = 100 * (u40 / u0 - 1)
        xs = np.array([t["gravel"] for t in table])
        es = np.array([t["E_mean_pa"] for t in table])
        fit = np.polyfit(xs, es, 1)
        resid = es - np.polyval(fit, xs)
        trends["E_linear_fit_r2"] = float(1 - resid.var() / es.var()) if es.var() > 0 else 1.0
        mids = [t["ucs_mean_pa"] for t in table if 0 < t["gravel"] < 0.4]
        trends["peak_dips_before_rising"] = bool(mids and min(mids) < u0 and u40 > min(mids))
        trends["verdict_E"] = "reproduced" if trends["E_change_pct_at_40"] > 0 and trends["E_linear_fit_r2"] > 0.8 else "not reproduced"
        trends["verdict_peak"] = (
            "reproduced" if trends["peak_dips_before_rising"] and trends["peak_change_pct_at_40"] > 0
            else "partly" if trends["peak_change_pct_at_40"] > 0 or trends["peak_dips_before_rising"] else "not reproduced"
        )
    bounds = None
    eg = gravel_modulus(cfg)
    if 0.0 in by and eg is not None:
        em = by[0.0]["E_mean_pa"]
        bounds = {"matrix_modulus_pa": em, "gravel_modulus_pa": eg, "rows": [
            {"gravel": t["gravel"], "voigt_pa": voigt(em, eg, t["gravel_fraction_polygons_mean"]),
             "reuss_pa": reuss(em, eg, t["gravel_fraction_polygons_mean"])} for t in table]}
        if 0.4 in by:
            p = by[0.4]["gravel_fraction_polygons_mean"]
            trends["voigt_change_pct_at_40"] = 100 * (voigt(em, eg, p) / em - 1)
            trends["reuss_change_pct_at_40"] = 100 * (reuss(em, eg, p) / em - 1)
            trends["E_within_bounds_at_40"] = bool(reuss(em, eg, p) <= by[0.4]["E_mean_pa"] <= voigt(em, eg, p))
    return {"config": dataclasses.asdict(cfg), "table": table, "trends": trends, "bounds": bounds, "cases": len(rows)}


def voigt(e_matrix: float, e_gravel: float, fraction: float) -> float:
    """Voigt (equal strain, upper) bound of a two-phase modulus: (1−f)E_m + f E_g."""
    return (1 - fraction) * e_matrix + fraction * e_gravel


def reuss(e_matrix: float, e_gravel: float, fraction: float) -> float:
    """Reuss (equal stress, lower) bound: 1/((1−f)/E_m + f/E_g)."""
    return 1.0 / ((1 - fraction) / e_matrix + fraction / e_gravel)


def gravel_modulus(cfg: StudyConfig) -> float | None:
    """The gravel material's macro modulus for the bounds: the config's, or
    the verified value of a shipped calibrated preset, or None."""
    if cfg.gravel_modulus is not None:
        return cfg.gravel_modulus
    from .materials import DATA

    f = DATA / f"{cfg.gravel_material}.calibration.json"
    if f.exists():
        return float(json.loads(f.read_text())["verified"]["youngs_modulus_pa"])
    return None


def _figures(rows: list[dict], summary: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import save

    table = summary["table"]
    if not table:
        return
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8), dpi=150)
    first = min(r["seed"] for r in rows)
    for r in sorted((r for r in rows if r["seed"] == first), key=lambda r: r["gravel"]):
        axes[0].plot(100 * np.array(r["curve"]["strain"]), np.array(r["curve"]["stress"]) / 1e6, label=f"{100 * r['gravel']:.0f}%", linewidth=0.9)
    axes[0].set_xlabel("axial strain (%)")
    axes[0].set_ylabel("axial stress (MPa)")
    axes[0].legend(fontsize=6, ncol=2)
    x = 100 * np.array([t["gravel"] for t in table])
    axes[1].errorbar(x, [t["E_mean_pa"] / 1e9 for t in table], yerr=[t["E_std_pa"] / 1e9 for t in table], marker="o", capsize=3)
    if summary.get("bounds"):
        b = summary["bounds"]["rows"]
        axes[1].plot(x, [r["voigt_pa"] / 1e9 for r in b], "k--", linewidth=0.8, label="Voigt bound")
        axes[1].plot(x, [r["reuss_pa"] / 1e9 for r in b], "k:", linewidth=0.8, label="Reuss bound")
        axes[1].set_ylim(0, 1.15 * max(max(t["E_mean_pa"] for t in table), max(r["reuss_pa"] for r in b)) / 1e9)
        axes[1].legend(fontsize=7)
    axes[1].set_xlabel("gravel content (%)")
    axes[1].set_ylabel("E50 (GPa)")
    axes[2].errorbar(x, [t["ucs_mean_pa"] / 1e6 for t in table], yerr=[t["ucs_std_pa"] / 1e6 for t in table], marker="s", capsize=3, color="C3")
    axes[2].set_xlabel("gravel content (%)")
    axes[2].set_ylabel("peak strength (MPa)")
    fig.tight_layout()
    save(fig, out / "fig8_gravel_study.png")
    if "cracks_by_material_mean" in table[0]:
        fig, ax = plt.subplots(figsize=(6, 3.6), dpi=150)
        bottom = np.zeros(len(table))
        for k, colour in (("matrix_tensile", "#e8a09a"), ("matrix_shear", "#9ab4e8"), ("interface_tensile", "#d62728"),
                          ("interface_shear", "#1f5fbf"), ("gravel_tensile", "#7a1010"), ("gravel_shear", "#0a2a70")):
            v = np.array([t["cracks_by_material_mean"].get(k, 0.0) for t in table])
            ax.bar(x, v, width=3.5, bottom=bottom, color=colour, label=k.replace("_", " "))
            bottom += v
        ax.set_xlabel("gravel content (%)")
        ax.set_ylabel("broken bonds at the end (mean over seeds)")
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        save(fig, out / "fig9_break_modes.png")
    fails = sorted((r for r in rows if r.get("failure")), key=lambda r: r["gravel"])
    if fails:
        from .plots import draw_cracks, draw_disks, material_colours

        pick = fails[:: max(1, len(fails) // 5)][:5]
        fig, axes = plt.subplots(1, len(pick), figsize=(2.2 * len(pick), 4.2), dpi=150, squeeze=False)
        for ax, r in zip(axes[0], pick):
            f = r["failure"]
            pos, rad = np.array(f["positions"]), np.array(f["radii"])
            draw_disks(ax, pos, rad, material_colours(f["material_ids"]))
            draw_cracks(ax, f["break_x"], f["break_y"], f["break_mode"], size=0.8)
            ax.set_aspect("equal")
            ax.set_xlim(pos[:, 0].min(), pos[:, 0].max())
            ax.set_ylim(pos[:, 1].min(), pos[:, 1].max())
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"{100 * r['gravel']:.0f}% gravel", fontsize=8)
        fig.tight_layout()
        save(fig, out / "fig9_failure.png")
