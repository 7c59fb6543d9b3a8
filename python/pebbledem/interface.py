"""Calibration of the matrix–gravel interface to the gravel study (paper Fig. 8).

The paper gives no interface micro-parameters, yet they decide how much
gravel stiffens and strengthens the rock: with the matrix's values at the
interface, E rises +42% from 0 to 40% gravel where the paper has +87.86%, and
the peak +6.4% where it has +12.41% (docs/ucs.md). Here the interface is a
material of its own, started from the matrix's values and moved along two
axes with the matrix and gravel held:

- its stiffness, E* = Ē* (κ*, κ̄* kept), which sets the E change;
- its strengths, σ̄_c and c̄ scaled together (their ratio kept), which set
  the peak change.

Each evaluation runs the UCS test of the 40% cores on every seed (the gravel
study's machinery: ``DIR/iter-<k>-stiffness-<f>-strengths-<f>/``), the 0% cores once (the interface does
not enter them), and takes the mean changes. The update works in the logarithms of the two factors: the first two steps
are diagonal secant steps (slopes guessed, then from the last two
evaluations); from three evaluations on, both responses are planes through
the last three (cross effects included: a stiffer interface also lowers the
peak) and the step solves them for the targets; bounded to a factor e per step
and to the neighbours: from a quarter of the weaker one's values up to the
stiffer and stronger one's, or 4 × those with ``allow_strong``.
A target the bounds cannot reach is reported, with the closest evaluation.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ._core import InputError
from .config import read_toml
from .io import write_json
from .materials import Material, describe, dump_toml, preferred, resolve

__all__ = ["InterfaceTargets", "load_interface_targets", "calibrate_interface", "PAPER_FIG8"]

#: Paper Fig. 8 at 40% gravel against 0% (percent).
PAPER_FIG8 = {"e_change_pct": 87.86, "peak_change_pct": 12.41}

#: Guessed slopes (percentage points per unit of log factor) of the first step.
_FIRST_SLOPES = {"e": 40.0, "peak": 10.0}


@dataclass(frozen=True)
class InterfaceTargets:
    """What the interface must give: the changes of E and peak strength from
    0% to ``content`` gravel (percent), on ``seeds``, within ``tolerance_pct``
    points each."""

    name: str = "interface-calibrated"
    e_change_pct: float = PAPER_FIG8["e_change_pct"]
    peak_change_pct: float = PAPER_FIG8["peak_change_pct"]
    content: float = 0.4
    seeds: tuple[int, ...] = (1, 2, 3)
    tolerance_pct: float = 10.0
    matrix: str = dataclasses.field(default_factory=lambda: preferred("sandstone"))
    gravel_material: str = dataclasses.field(default_factory=lambda: preferred("gravel"))
    allow_strong: bool = False  #: let the interface exceed both neighbours (up to 4x)
    width: float = 0.05  #: core width (m); height 2x

    def validate(self) -> None:
        for k in ("e_change_pct", "peak_change_pct", "tolerance_pct", "content"):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"invalid interface target `{k}` = {v!r}: must be a number")
        if not (0 < self.content <= 0.6):
            raise InputError(f"invalid interface target `content` = {self.content}: a fraction in (0, 0.6]")
        if isinstance(self.width, bool) or not isinstance(self.width, (int, float)) or not (0.005 <= self.width <= 0.2):
            raise InputError(f"invalid interface target `width` = {self.width!r}: a number in [0.005, 0.2] (m)")
        if not (0 < self.tolerance_pct <= 50):
            raise InputError(f"invalid interface target `tolerance_pct` = {self.tolerance_pct}: a number in (0, 50]")
        if len(self.seeds) < 3 or any(isinstance(s, bool) or not isinstance(s, int) for s in self.seeds):
            raise InputError(f"invalid interface target `seeds` = {list(self.seeds)}: at least 3 integer seeds")


def load_interface_targets(spec: str) -> InterfaceTargets:
    """``interface`` (paper Fig. 8) or a TOML file with an ``[interface_target]``
    table: ``name``, ``e_change_pct``, ``peak_change_pct``, ``content``,
    ``seeds``, ``tolerance_pct``, ``matrix``, ``gravel_material``, ``allow_strong``, ``width``."""
    if spec == "interface":
        t = InterfaceTargets()
        t.validate()
        return t
    p = Path(spec)
    d = read_toml(p, "target file").get("interface_target")
    if not isinstance(d, dict):
        raise InputError(f"target file {p}: needs an [interface_target] table")
    known = {f.name for f in dataclasses.fields(InterfaceTargets)}
    bad = sorted(set(d) - known)
    if bad:
        raise InputError(f"target file {p}: unknown keys {bad} in [interface_target]; allowed: {sorted(known)}")
    if "seeds" in d:
        if not isinstance(d["seeds"], list):
            raise InputError(f"target file {p}: invalid input `seeds` = {d['seeds']!r}: a list of integers")
        d = d | {"seeds": tuple(d["seeds"])}
    t = InterfaceTargets(**d)
    t.validate()
    return t


def _interface(start: Material, e_factor: float, s_factor: float, name: str) -> Material:
    return start.replace(name=name, emod=start.emod * e_factor, pb_emod=start.pb_emod * e_factor,
                         pb_ten=start.pb_ten * s_factor, pb_coh=start.pb_coh * s_factor,
                         source=f"calibrated interface: matrix stiffness x {e_factor:.4g}, strengths x {s_factor:.4g}")


#: The weakest and softest interface the search tries, as a factor of the
#: weaker neighbour's values (a weak cement at the grain boundary is a real
#: possibility; below a quarter the gravel is barely attached).
WEAK_FLOOR = 0.25


def _bounds(matrix: Material, gravel: Material, allow: bool) -> dict[str, tuple[float, float]]:
    """log-factor bounds of (stiffness, strength) relative to the matrix: from
    :data:`WEAK_FLOOR` × the weaker neighbour up to the stiffer and stronger
    neighbour (×4 with ``allow``), so that the interface never exceeds both
    unless allowed (:func:`~pebbledem.materials.check_interface`)."""
    e_hi = min(max(gravel.emod, matrix.emod) / matrix.emod, max(gravel.pb_emod, matrix.pb_emod) / matrix.pb_emod)
    s_hi = min(max(gravel.pb_ten, matrix.pb_ten) / matrix.pb_ten, max(gravel.pb_coh, matrix.pb_coh) / matrix.pb_coh)
    e_lo = WEAK_FLOOR * min(gravel.emod, matrix.emod) / matrix.emod
    s_lo = WEAK_FLOOR * min(gravel.pb_ten / matrix.pb_ten, gravel.pb_coh / matrix.pb_coh, 1.0)
    if allow:
        e_hi, s_hi = 4 * e_hi, 4 * s_hi
    return {"e": (math.log(e_lo), math.log(e_hi)), "peak": (math.log(s_lo), math.log(s_hi))}


def _plane_step(points: list[tuple[dict, dict]], goal: dict, bounds: dict) -> dict | None:
    """From three evaluations, the responses as planes in the two log
    factors (r = a + B·x, exact through the three points: the cross effects
    included, e.g. a stiffer interface lowers the peak), and the x that meets
    the goal, each factor moved at most by e and kept in its bounds; None when
    the three points are too close to collinear to define the planes."""
    import numpy as np

    keys = ("e", "peak")
    a = np.array([[1.0, p[0]["e"], p[0]["peak"]] for p in points])
    if abs(np.linalg.det(a)) < 1e-3:
        return None
    coef = {k: np.linalg.solve(a, np.array([p[1][k] for p in points])) for k in keys}
    b = np.array([[coef[k][1], coef[k][2]] for k in keys])
    if abs(np.linalg.det(b)) < 1e-6:
        return None
    x = np.linalg.solve(b, np.array([goal[k] - coef[k][0] for k in keys]))
    last = points[-1][0]
    return {k: float(min(max(last[k] + max(-1.0, min(1.0, x[i] - last[k])), bounds[k][0]), bounds[k][1])) for i, k in enumerate(keys)}


def _study(target: InterfaceTargets, interface_spec: str, contents: list[float], out: Path, workers: int) -> dict:
    from .study import StudyConfig, run_study

    cfg = StudyConfig(contents=contents, seeds=list(target.seeds), width=target.width, height=2 * target.width,
                      material=target.matrix, gravel_material=target.gravel_material,
                      interface=interface_spec, allow_strong_interface=target.allow_strong, workers=workers)
    s = run_study(cfg, out, progress=False)
    if s["failed"]:
        raise InputError(f"interface calibration: {len(s['failed'])} UCS cases failed in {out}: {s['failed'][0]['error']}")
    return {round(t["gravel"], 2): t for t in s["table"]}


def calibrate_interface(target: InterfaceTargets, out: str | Path, *, max_iterations: int = 8, workers: int = 2,
                        progress: bool = True) -> dict:
    """Finds the interface for ``target``; writes ``out/<name>.toml``,
    ``out/history.json`` (every evaluation as it finishes) and
    ``out/calibration.json``; returns the report."""
    target.validate()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    matrix, gravel = resolve(target.matrix), resolve(target.gravel_material)
    start = matrix
    bounds = _bounds(matrix, gravel, target.allow_strong)
    base = _study(target, "interface", [0.0], out / "base", workers)[0.0]  # no interface in a 0% core
    e0, p0 = base["E_mean_pa"], base["ucs_mean_pa"]
    goal = {"e": target.e_change_pct, "peak": target.peak_change_pct}
    x = {"e": 0.0, "peak": 0.0}  # log factors (matrix values to start)
    history: list[dict] = []
    points: list[tuple[dict, dict]] = []  # (log factors, responses) of every evaluation
    prev = None
    for it in range(max_iterations):
        mat = _interface(start, math.exp(x["e"]), math.exp(x["peak"]), target.name)
        # Named by its factors: a rerun into the same folder reuses an
        # evaluation only for the same interface (the study caches by folder).
        folder = out / f"iter-{it}-stiffness-{math.exp(x['e']):.6f}-strengths-{math.exp(x['peak']):.6f}"
        folder.mkdir(parents=True, exist_ok=True)
        toml = folder / "interface.toml"
        toml.write_text(dump_toml({target.name: mat}), encoding="utf-8")
        row40 = _study(target, f"{toml}:{target.name}", [target.content], folder, workers)[round(target.content, 2)]
        resp = {"e": 100 * (row40["E_mean_pa"] / e0 - 1), "peak": 100 * (row40["ucs_mean_pa"] / p0 - 1)}
        err = {k: resp[k] - goal[k] for k in goal}
        history.append({
            "iteration": it, "stiffness_factor": math.exp(x["e"]), "strength_factor": math.exp(x["peak"]),
            "interface": describe(mat), "e_change_pct": resp["e"], "peak_change_pct": resp["peak"],
            "e_std_pa": row40["E_std_pa"], "ucs_std_pa": row40["ucs_std_pa"], "errors_pct_points": err,
        })
        write_json(out / "history.json", {"target": dataclasses.asdict(target), "base": base, "evaluations": history})
        if progress:
            print(f"interface {it}: stiffness x{math.exp(x['e']):.3f} strengths x{math.exp(x['peak']):.3f}: "
                  f"E {resp['e']:+.1f}% (target {goal['e']:+.1f}), peak {resp['peak']:+.1f}% (target {goal['peak']:+.1f})", file=sys.stderr, flush=True)
        if all(abs(err[k]) <= target.tolerance_pct / 2 for k in goal):
            break  # well inside the tolerance: stop spending runs
        points.append((dict(x), resp))
        new = _plane_step(points[-3:], goal, bounds) if len(points) >= 3 else None
        if new is None:
            new = {}
            for k in goal:
                slope = _FIRST_SLOPES[k]
                if prev is not None and abs(x[k] - prev[0][k]) > 1e-6:
                    s = (resp[k] - prev[1][k]) / (x[k] - prev[0][k])
                    if s > 1.0:  # both responses rise with their factor; a flat or inverted secant is noise
                        slope = s
                step = max(-1.0, min(1.0, (goal[k] - resp[k]) / slope))
                new[k] = min(max(x[k] + step, bounds[k][0]), bounds[k][1])
        stuck = [k for k in goal if abs(new[k] - x[k]) < 1e-9 and abs(err[k]) > target.tolerance_pct]
        prev = (dict(x), resp)
        if stuck:
            break
        x = new
    best = min(history, key=lambda h: max(abs(v) for v in h["errors_pct_points"].values()))
    within = all(abs(v) <= target.tolerance_pct for v in best["errors_pct_points"].values())
    mat = Material(**{k: v for k, v in best["interface"].items()})
    toml_path = out / f"{target.name}.toml"
    toml_path.write_text(
        f"# {target.name}: calibrated by `pebbledem calibrate --target interface` to E {target.e_change_pct:+g}% and peak "
        f"{target.peak_change_pct:+g}% at {100 * target.content:g}% gravel (matrix {target.matrix}, gravel {target.gravel_material})\n"
        + dump_toml({target.name: mat}), encoding="utf-8")
    note = ""
    if not within:
        at = [k for k in ("e", "peak") if abs(math.log(best["stiffness_factor" if k == "e" else "strength_factor"]) - bounds[k][1]) < 1e-6
              or abs(math.log(best["stiffness_factor" if k == "e" else "strength_factor"]) - bounds[k][0]) < 1e-6]
        note = (f"no interface within the bounds reached the targets within {target.tolerance_pct:g} points: closest E "
                f"{best['e_change_pct']:+.1f}%, peak {best['peak_change_pct']:+.1f}%" + (f" (at the bound of {', '.join(at)})" if at else ""))
    report = {
        "target": dataclasses.asdict(target),
        "base_0pct": {"E_mean_pa": e0, "ucs_mean_pa": p0, "seeds": base["seeds"]},
        "within_tolerance": within,
        "best": best,
        "evaluations": len(history),
        "material_toml": str(toml_path),
        "bounds_log_factors": bounds,
        "wall_seconds": time.perf_counter() - t0,
        "note": note,
    }
    write_json(out / "calibration.json", report)
    return report
