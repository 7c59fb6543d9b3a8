"""Automatic calibration of micro-parameters to lab UCS targets (SPEC 6).

The paper calibrates by trial and error; we automate it with a damped
fixed-point iteration on the three near-proportional responses of a bonded-disk
model, which converges in a handful of UCS runs where a generic optimiser needs
dozens:

- macro E scales with the moduli: ``E* ← E*·(E_target/E)`` and ``Ē* = E*``;
- UCS scales with the bond strengths: ``σ̄_c, c̄ ← ·(UCS_target/UCS)`` (their
  ratio kept, so the failure mode mix is kept);
- ν rises with the stiffness ratio: ``κ* = κ̄*`` updated by a secant step on
  ``ν(κ*)`` (bounded to [1, 6]).

Trials run on a smaller sample first (cheap); the parameters are then verified
on the full-size sample and, when the full sample misses the tolerance (size
matters: E and ν of a 25 mm and a 50 mm core differ by 10–20%), refined there
by the same updates for up to ``full_iterations`` more runs. At either size,
once E and ν are within tolerance, only the bond strengths move (the quasi-static curve
scales nearly with them, so a step or two lands the UCS).

Trial samples are ``trial_width × 2·trial_width`` with the same disk sizes;
the values reported are those of the last full-size run. Every trial is
appended to ``history.json`` as it finishes (kept on failure too). A target
the 2D model cannot reach (ν above what κ* ≤ 6 gives) is reported as such,
with the closest value found.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path

from ._core import InputError
from .config import read_toml
from .io import write_json
from .materials import Material, dump_toml, resolve
from .sample import SampleConfig, make_sample
from .ucs import DEFAULT_PLATEN_VELOCITY, UcsConfig, run_ucs

__all__ = ["Targets", "TARGETS", "load_targets", "calibrate"]

#: Largest stiffness ratio κ* the search may use.
KRATIO_MAX = 6.0


@dataclass(frozen=True)
class Targets:
    """Lab targets (SI) and the material to start from."""

    name: str
    ucs_pa: float
    youngs_modulus_pa: float
    poisson_ratio: float
    start: str  #: preset or FILE.toml[:NAME] to start from

    def table(self) -> dict[str, float]:
        """The targets as a dict of summary keys (SI)."""
        return {"ucs_pa": self.ucs_pa, "youngs_modulus_pa": self.youngs_modulus_pa, "poisson_ratio": self.poisson_ratio}

    def validate(self) -> None:
        for k in ("ucs_pa", "youngs_modulus_pa"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"invalid target `{k}` = {v}: a finite number > 0")
        if not (0 < self.poisson_ratio < 0.5):
            raise InputError(f"invalid target `poisson_ratio` = {self.poisson_ratio}: a number in (0, 0.5)")


#: Paper Table 1 (lab values): the one copy of it in the package.
TARGETS = {
    "sandstone": Targets("sandstone-calibrated", 33.10e6, 8.25e9, 0.33, "sandstone"),
    "gravel": Targets("gravel-calibrated", 203.45e6, 70.47e9, 0.177, "gravel"),
}


def load_targets(spec: str) -> Targets:
    """``sandstone``, ``gravel`` or a TOML file with a ``[target]`` table:
    ``name``, ``ucs_mpa``, ``youngs_modulus_gpa``, ``poisson_ratio``, ``start``."""
    if spec in TARGETS:
        return TARGETS[spec]
    p = Path(spec)
    if not p.suffix == ".toml":
        raise InputError(f"unknown calibration target `{spec}`: sandstone, gravel or FILE.toml")
    doc = read_toml(p, "target file")
    try:
        d = doc["target"]
        t = Targets(
            str(d.get("name", p.stem + "-calibrated")),
            float(d["ucs_mpa"]) * 1e6,
            float(d["youngs_modulus_gpa"]) * 1e9,
            float(d["poisson_ratio"]),
            str(d.get("start", "sandstone")),
        )
    except (KeyError, ValueError, TypeError, AttributeError) as e:
        raise InputError(f"target file {p}: needs [target] with ucs_mpa, youngs_modulus_gpa, poisson_ratio ({e})") from None
    t.validate()
    return t


def _bounded(factor: float, lo: float = 0.5, hi: float = 2.0) -> float:
    return min(max(factor, lo), hi)


def _trial(mat: Material, width: float, seed: int, threads: int, velocity: float) -> dict:
    sample = make_sample(SampleConfig(width=width, height=2 * width, seed=seed, threads=threads, matrix="sandstone"))
    sample.materials = [mat, sample.materials[1]]
    res = run_ucs(UcsConfig(width=width, height=2 * width, seed=seed, threads=threads, platen_velocity=velocity), sample=sample, progress=False)
    return res.summary


def calibrate(
    target: Targets,
    out: str | Path,
    *,
    trial_width: float = 0.025,
    full_width: float = 0.05,
    max_trials: int = 12,
    full_iterations: int = 4,
    tolerance: float = 0.02,
    nu_tolerance: float = 0.03,
    seed: int = 1,
    threads: int = 2,
    platen_velocity: float = DEFAULT_PLATEN_VELOCITY,
    progress: bool = True,
) -> dict:
    """Calibrates ``target.start`` to ``target``; writes ``out/history.json``,
    ``out/<name>.toml`` and ``out/calibration.json``; returns the report."""
    target.validate()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    mat = resolve(target.start).replace(name=target.name, source=f"calibrated to {target}")
    history: list[dict] = []
    t0 = time.perf_counter()
    prev = None  # (kratio, nu) of the previous trial, for the ν secant

    def record(kind: str, m: Material, s: dict) -> dict:
        row = {
            "trial": len(history),
            "kind": kind,
            "params": {k: m.to_core()[k] for k in ("emod", "pb_emod", "kratio", "pb_kratio", "pb_ten", "pb_coh")},
            "ucs_pa": s["ucs_pa"],
            "youngs_modulus_pa": s["youngs_modulus_pa"],
            "poisson_ratio": s["poisson_ratio"],
            "errors": {
                "ucs": s["ucs_pa"] / target.ucs_pa - 1,
                "youngs_modulus": s["youngs_modulus_pa"] / target.youngs_modulus_pa - 1,
                "poisson_ratio": s["poisson_ratio"] - target.poisson_ratio,
            },
            "particles": s["particles"],
            "wall_seconds": s["wall_seconds"],
        }
        history.append(row)
        write_json(out / "history.json", {"target": dataclasses.asdict(target), "trials": history})
        if progress:
            e = row["errors"]
            print(
                f"calibrate {kind} {row['trial']:2d}: UCS {s['ucs_pa'] / 1e6:7.2f} MPa ({100 * e['ucs']:+6.2f}%)  "
                f"E {s['youngs_modulus_pa'] / 1e9:6.2f} GPa ({100 * e['youngs_modulus']:+6.2f}%)  "
                f"nu {s['poisson_ratio']:.3f} ({e['poisson_ratio']:+.3f})",
                flush=True,
            )
        return row

    converged = False
    nu_reachable = True

    def update(m: Material, s: dict, prev, strengths_only: bool = False):
        """One damped fixed-point step; returns (material, prev, nu_reachable).

        With ``strengths_only`` only σ̄_c and c̄ move: the elastic response is
        then untouched and, the contact and bond laws being homogeneous of
        degree one, the quasi-static stress–strain curve scales nearly with
        the strengths (exactly but for contacts that close across the packing's
        fixed gaps), so the UCS update lands within a step or two instead of
        wandering with a re-drawn failure path."""
        # Each factor is bounded to [1/2, 2]: one odd trial (a run that failed
        # early, say) must not throw the search orders of magnitude away.
        uf = _bounded(target.ucs_pa / s["ucs_pa"])
        if strengths_only:
            return m.replace(pb_ten=m.pb_ten * uf, pb_coh=m.pb_coh * uf), prev, True
        k, nu = m.kratio, s["poisson_ratio"]
        reachable = True
        if prev is not None and abs(nu - prev[1]) > 1e-4:
            k_new = k + (target.poisson_ratio - nu) * (k - prev[0]) / (nu - prev[1])
        else:
            k_new = k * (1.0 + 2.0 * (target.poisson_ratio - nu))
        k_new = min(max(k_new, 1.0), KRATIO_MAX)
        if k >= KRATIO_MAX and nu < target.poisson_ratio - nu_tolerance:
            reachable = False
            k_new = k
        ef = _bounded(target.youngs_modulus_pa / s["youngs_modulus_pa"])
        m = m.replace(
            emod=m.emod * ef, pb_emod=m.pb_emod * ef, kratio=k_new, pb_kratio=k_new,
            pb_ten=m.pb_ten * uf, pb_coh=m.pb_coh * uf,
        )
        return m, (k, nu), reachable

    def elastic_ok(row: dict, nu_required: bool) -> bool:
        e = row["errors"]
        return abs(e["youngs_modulus"]) <= tolerance and (abs(e["poisson_ratio"]) <= nu_tolerance or not nu_required)

    def within(row: dict, nu_required: bool) -> bool:
        return abs(row["errors"]["ucs"]) <= tolerance and elastic_ok(row, nu_required)

    prev = None
    for _ in range(max_trials):
        s = _trial(mat, trial_width, seed, threads, platen_velocity)
        row = record("trial", mat, s)
        if within(row, nu_reachable):
            converged = True
            break
        mat, prev, reach = update(mat, s, prev, strengths_only=elastic_ok(row, nu_reachable))
        nu_reachable = nu_reachable and reach
    # Verify on the full sample; refine there (same updates) while it misses.
    # ν counts again: size changes it (a κ* cap on the small sample is not one here).
    prev = None
    nu_reachable = True
    best = None  # (score, material, summary, row): the closest full-size run wins
    for it in range(full_iterations + 1):
        verify = _trial(mat, full_width, seed, threads, platen_velocity)
        vrow = record("verify", mat, verify)
        e = vrow["errors"]
        score = max(abs(e["ucs"]), abs(e["youngs_modulus"])) + max(0.0, abs(e["poisson_ratio"]) - nu_tolerance)
        if best is None or score < best[0]:
            best = (score, mat, verify, vrow)
        if within(vrow, nu_reachable) or it == full_iterations:
            break
        mat, prev, reach = update(mat, verify, prev, strengths_only=elastic_ok(vrow, nu_reachable))
        nu_reachable = nu_reachable and reach
    # Failure in a bonded-disk sample is stochastic: the fixed point wanders by a
    # few percent around the target, so the closest full-size run is kept.
    _, mat, verify, vrow = best
    ve = vrow["errors"]
    within_tol = abs(ve["ucs"]) <= tolerance and abs(ve["youngs_modulus"]) <= tolerance
    nu_ok = abs(ve["poisson_ratio"]) <= nu_tolerance
    toml_path = out / f"{target.name}.toml"
    toml_path.write_text(
        f"# {target.name}: calibrated by `pebbledem calibrate` to UCS {target.ucs_pa / 1e6} MPa, "
        f"E {target.youngs_modulus_pa / 1e9} GPa, nu {target.poisson_ratio}\n" + dump_toml({target.name: mat}),
        encoding="utf-8",
    )
    report = {
        "target": dataclasses.asdict(target),
        "converged_on_trials": converged,
        "verified_within_tolerance": within_tol,
        "tolerance": tolerance,
        "nu_tolerance": nu_tolerance,
        "poisson_ratio_within_tolerance": nu_ok,
        "verified": {k: verify[k] for k in ("ucs_pa", "youngs_modulus_pa", "poisson_ratio", "particles")},
        "verified_errors": ve,
        "trials": len(history),
        "material_toml": str(toml_path),
        "wall_seconds": time.perf_counter() - t0,
        "note": (
            "" if nu_ok else
            f"the 2D bonded-disk model did not reach nu = {target.poisson_ratio} (kappa* capped at {KRATIO_MAX}); "
            f"closest found {verify['poisson_ratio']:.3f}"
        ) + ("" if within_tol else " UCS/E not within tolerance after the full-size refinement; see history.json"),
    }
    write_json(out / "calibration.json", report)
    return report
