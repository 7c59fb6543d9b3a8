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

With a tensile target (``bts_mpa``, the Brazilian tensile strength, or
``tensile_mpa``, the direct tensile strength), a last stage on the full size
(after the verification; the Brazilian value of a small disc is not the full
one's) moves the bond strengths' ratio ρ = c̄/σ̄_c: the contact and bond laws
being homogeneous of degree one in the strengths, UCS/σ_t depends on ρ alone
and both strengths scaled together move UCS and σ_t alike. So each step runs
a UCS and a tensile test, at the current ρ and at both bounds [:data:`RHO_MIN`, :data:`RHO_MAX`]
(the strengths' geometric mean held), then bisects log ρ between the pair that
brackets the target, and finally scales both strengths by UCS_target/UCS.
A target outside the ratios the bounds give is reported unreachable for the
2D parallel bond, with the closest parameters and the ratio they reached.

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
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ._core import InputError
from .config import read_toml
from .io import write_json
from .materials import Material, dump_toml, resolve
from .sample import SampleConfig, make_sample
from .lab import DEFAULT_PLATEN_VELOCITY, UcsConfig, run_ucs

__all__ = ["Targets", "TARGETS", "load_targets", "calibrate"]

#: Largest stiffness ratio κ* the search may use.
KRATIO_MAX = 6.0
#: Bounds of the bond strength ratio ρ = c̄/σ̄_c the tensile stage may use.
RHO_MIN, RHO_MAX = 0.1, 10.0


@dataclass(frozen=True)
class Targets:
    """Lab targets (SI) and the material to start from."""

    name: str
    ucs_pa: float
    youngs_modulus_pa: float
    poisson_ratio: float
    start: str  #: preset or FILE.toml[:NAME] to start from
    bts_pa: float | None = None  #: Brazilian tensile strength target (Pa), optional
    tensile_pa: float | None = None  #: direct tensile strength target (Pa), optional

    def table(self) -> dict[str, float]:
        """The targets as a dict of summary keys (SI)."""
        t = {"ucs_pa": self.ucs_pa, "youngs_modulus_pa": self.youngs_modulus_pa, "poisson_ratio": self.poisson_ratio}
        if self.tensile_target is not None:
            t[self.tensile_target[0]] = self.tensile_target[1]
        return t

    @property
    def tensile_target(self) -> tuple[str, float] | None:
        """(summary key, value) of the tensile target: ``bts_pa`` or
        ``tensile_strength_pa``; None without one."""
        if self.bts_pa is not None:
            return "bts_pa", self.bts_pa
        if self.tensile_pa is not None:
            return "tensile_strength_pa", self.tensile_pa
        return None

    def validate(self) -> None:
        for k in ("ucs_pa", "youngs_modulus_pa"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0):
                raise InputError(f"invalid target `{k}` = {v!r}: a finite number > 0")
        if not (isinstance(self.poisson_ratio, (int, float)) and 0 < self.poisson_ratio < 0.5):
            raise InputError(f"invalid target `poisson_ratio` = {self.poisson_ratio!r}: a number in (0, 0.5)")
        if self.bts_pa is not None and self.tensile_pa is not None:
            raise InputError("targets name both `bts_mpa` and `tensile_mpa`: give one tensile target")
        for k in ("bts_pa", "tensile_pa"):
            v = getattr(self, k)
            if v is None:
                continue
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and 0 < v < self.ucs_pa):
                raise InputError(f"invalid target `{k}` = {v!r}: a finite number in (0, ucs = {self.ucs_pa}) Pa")


#: Paper Table 1 (lab values): the one copy of it in the package.
TARGETS = {
    "sandstone": Targets("sandstone-calibrated", 33.10e6, 8.25e9, 0.33, "sandstone"),
    "gravel": Targets("gravel-calibrated", 203.45e6, 70.47e9, 0.177, "gravel"),
}


def load_targets(spec: str) -> Targets:
    """``sandstone``, ``gravel`` or a TOML file with a ``[target]`` table:
    ``name``, ``ucs_mpa``, ``youngs_modulus_gpa``, ``poisson_ratio``, ``start``
    and optionally one of ``bts_mpa`` (Brazilian) or ``tensile_mpa`` (direct
    tension)."""
    if spec in TARGETS:
        return TARGETS[spec]
    p = Path(spec)
    if not p.suffix == ".toml":
        raise InputError(f"unknown calibration target `{spec}`: sandstone, gravel or FILE.toml")
    doc = read_toml(p, "target file")
    d = doc.get("target")
    if not isinstance(d, dict):
        raise InputError(f"target file {p}: needs a [target] table with ucs_mpa, youngs_modulus_gpa, poisson_ratio")
    known = {"name", "ucs_mpa", "youngs_modulus_gpa", "poisson_ratio", "start", "bts_mpa", "tensile_mpa"}
    bad = sorted(set(d) - known)
    if bad:
        raise InputError(f"target file {p}: unknown keys {bad}; allowed: {sorted(known)}")

    def number(key: str, scale: float, required: bool = True) -> float | None:
        if key not in d:
            if required:
                raise InputError(f"target file {p}: [target] needs `{key}`")
            return None
        v = d[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise InputError(f"target file {p}: invalid input `{key}` = {v!r}: must be a number")
        return float(v) * scale

    t = Targets(
        str(d.get("name", p.stem + "-calibrated")),
        number("ucs_mpa", 1e6),
        number("youngs_modulus_gpa", 1e9),
        number("poisson_ratio", 1.0),
        str(d.get("start", "sandstone")),
        bts_pa=number("bts_mpa", 1e6, required=False),
        tensile_pa=number("tensile_mpa", 1e6, required=False),
    )
    t.validate()
    return t


def _bounded(factor: float, lo: float = 0.5, hi: float = 2.0) -> float:
    return min(max(factor, lo), hi)


def _trial_sample(mat: Material, width: float, height: float, seed: int, threads: int):
    """A trial sample of the packing of ``seed`` with ``mat`` as its matrix
    (the packing does not depend on the material, so every trial shares it)."""
    sample = make_sample(SampleConfig(width=width, height=height, seed=seed, threads=threads, matrix="sandstone"))
    sample.materials = [mat, sample.materials[1]]
    return sample


def _trial(mat: Material, width: float, seed: int, threads: int, velocity: float) -> dict:
    sample = _trial_sample(mat, width, 2 * width, seed, threads)
    res = run_ucs(UcsConfig(width=width, height=2 * width, seed=seed, threads=threads, platen_velocity=velocity), sample=sample, progress=False)
    return res.summary


def _tensile_trial(mat: Material, width: float, seed: int, threads: int, velocity: float, key: str) -> dict:
    """The tensile test of a target key on a trial sample of ``width``: a
    Brazilian disc of diameter ``width`` or a ``width × 2·width`` direct tension."""
    from .lab.brazilian import run_brazilian
    from .lab.config import BrazilianConfig, TensionConfig
    from .lab.tension import run_tension

    if key == "bts_pa":
        return run_brazilian(BrazilianConfig(diameter=width, seed=seed, threads=threads, loading_velocity=velocity),
                             sample=_trial_sample(mat, width, width, seed, threads), progress=False).summary
    return run_tension(TensionConfig(width=width, height=2 * width, seed=seed, threads=threads, loading_velocity=velocity),
                       sample=_trial_sample(mat, width, 2 * width, seed, threads), progress=False).summary


def calibrate(
    target: Targets,
    out: str | Path,
    *,
    trial_width: float = 0.025,
    full_width: float = 0.05,
    max_trials: int = 12,
    full_iterations: int = 4,
    tensile_trials: int = 8,
    tolerance: float = 0.02,
    nu_tolerance: float = 0.03,
    tensile_tolerance: float = 0.05,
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

    tkey = target.tensile_target

    def record(kind: str, m: Material, s: dict, tensile: dict | None = None) -> dict:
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
        if tensile is not None:
            tv = tensile[tkey[0]]
            row[tkey[0]] = tv
            row["ucs_over_tensile"] = s["ucs_pa"] / tv
            row["errors"]["tensile"] = tv / tkey[1] - 1
            row["strength_ratio_coh_over_ten"] = m.pb_coh / m.pb_ten
            row["wall_seconds"] += tensile["wall_seconds"]
        history.append(row)
        write_json(out / "history.json", {"target": dataclasses.asdict(target), "trials": history})
        if progress:
            e = row["errors"]
            extra = "" if tensile is None else (
                f"  {tkey[0]} {row[tkey[0]] / 1e6:6.2f} MPa ({100 * e['tensile']:+6.2f}%)  UCS/T {row['ucs_over_tensile']:.2f}")
            print(
                f"calibrate {kind} {row['trial']:2d}: UCS {s['ucs_pa'] / 1e6:7.2f} MPa ({100 * e['ucs']:+6.2f}%)  "
                f"E {s['youngs_modulus_pa'] / 1e9:6.2f} GPa ({100 * e['youngs_modulus']:+6.2f}%)  "
                f"nu {s['poisson_ratio']:.3f} ({e['poisson_ratio']:+.3f})" + extra,
                file=sys.stderr, flush=True,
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
    tensile_report = None
    if tkey is not None:
        # The ratio stage runs at full size: the Brazilian value of a small disc
        # is not that of the full one (a 25 mm disc of 0.3-0.5 mm disks crushes
        # at its flats: 3.2 against 5.7 MPa at 50 mm, docs/ucs.md).
        mat, tensile_report = _ratio_stage(mat, target, tkey, full_width, seed, threads, platen_velocity, tensile_trials,
                                           tolerance, tensile_tolerance, record)
        verify = _trial(mat, full_width, seed, threads, platen_velocity)
        tv = _tensile_trial(mat, full_width, seed, threads, platen_velocity, tkey[0])
        vrow = record("verify-tensile", mat, verify, tv)
        tensile_report["full_size"] = {tkey[0]: tv[tkey[0]], "ucs_over_tensile": verify["ucs_pa"] / tv[tkey[0]],
                                       "error": tv[tkey[0]] / tkey[1] - 1}
        tensile_report["within_tolerance"] = abs(tv[tkey[0]] / tkey[1] - 1) <= tensile_tolerance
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
        "tensile": tensile_report,
        "note": (
            "" if nu_ok else
            f"the 2D bonded-disk model did not reach nu = {target.poisson_ratio} (kappa* capped at {KRATIO_MAX}); "
            f"closest found {verify['poisson_ratio']:.3f}"
        ) + ("" if within_tol else " UCS/E not within tolerance after the full-size refinement; see history.json")
        + ("" if tensile_report is None or tensile_report["within_tolerance"] else
           f" {tkey[0]} {tensile_report['full_size'][tkey[0]] / 1e6:.3g} MPa against {tkey[1] / 1e6:.3g} at full size. "
           + tensile_report["note"]),
    }
    write_json(out / "calibration.json", report)
    return report


def _ratio_stage(mat: Material, target: Targets, tkey: tuple[str, float], width: float, seed: int, threads: int,
                 velocity: float, trials: int, tolerance: float, tensile_tolerance: float, record) -> tuple[Material, dict]:
    """The tensile stage (module docstring): finds ρ = c̄/σ̄_c giving the
    target UCS/σ_t, then scales both strengths to the UCS; returns the
    closest material found and the stage's report.

    UCS/σ_t depends on ρ alone, so each evaluation holds the strengths'
    geometric mean and sets their ratio: first at the current ρ and at both
    bounds (a target outside the ratios these give is unreachable), then by
    bisection in log ρ between the two that bracket it."""
    key, t_target = tkey
    r_target = target.ucs_pa / t_target
    gmean = math.sqrt(mat.pb_ten * mat.pb_coh)
    evals: list[dict] = []

    def evaluate(rho: float) -> dict:
        m = mat.replace(pb_ten=gmean / math.sqrt(rho), pb_coh=gmean * math.sqrt(rho))
        s = _trial(m, width, seed, threads, velocity)
        tv = _tensile_trial(m, width, seed, threads, velocity, key)
        row = record("tensile", m, s, tv)
        ev = {"rho": rho, "ratio": row["ucs_over_tensile"], "ucs_pa": s["ucs_pa"], key: tv[key], "material": m}
        evals.append(ev)
        return ev

    def miss(ev: dict) -> float:
        return abs(math.log(ev["ratio"] / r_target))

    rho0 = min(max(mat.pb_coh / mat.pb_ten, RHO_MIN), RHO_MAX)
    for rho in (rho0, RHO_MIN, RHO_MAX)[: max(trials, 1)]:
        if evals and min(miss(e) for e in evals) <= math.log1p(tensile_tolerance):
            break
        evaluate(rho)
    ratios = [e["ratio"] for e in evals]
    reachable = min(ratios) <= r_target <= max(ratios) if len(evals) >= 3 else True
    if reachable and len(evals) >= 3:
        by_rho = sorted(evals, key=lambda e: e["rho"])
        lo, hi = by_rho[0], by_rho[-1]
        # The bracketing pair: neighbours in ρ whose ratios straddle the target.
        for a, b in zip(by_rho, by_rho[1:]):
            if (a["ratio"] - r_target) * (b["ratio"] - r_target) <= 0:
                lo, hi = a, b
                break
        while len(evals) < trials and min(miss(e) for e in evals) > math.log1p(tensile_tolerance):
            mid = evaluate(math.sqrt(lo["rho"] * hi["rho"]))
            if (lo["ratio"] - r_target) * (mid["ratio"] - r_target) <= 0:
                hi = mid
            else:
                lo = mid
    best = min(evals, key=miss)
    # Both strengths scaled together move UCS and σ_t alike: land the UCS.
    uf = _bounded(target.ucs_pa / best["ucs_pa"])
    out = best["material"].replace(pb_ten=best["material"].pb_ten * uf, pb_coh=best["material"].pb_coh * uf)
    converged = miss(best) <= math.log1p(tensile_tolerance)
    note = ""
    if not reachable:
        note = (f"the 2D parallel bond did not reach UCS/{key} = {r_target:.2f}: c/sigma_c from {RHO_MIN:g} to {RHO_MAX:g} "
                f"gives {min(ratios):.2f}-{max(ratios):.2f}; closest {best['ratio']:.2f} at c/sigma_c = {best['rho']:.3g}")
    elif not converged:
        note = f"UCS/{key} = {r_target:.2f} not met within {trials} tensile trials; closest {best['ratio']:.2f}"
    return out, {
        "key": key,
        "target_pa": t_target,
        "target_ratio": r_target,
        "reachable": reachable,
        "converged": converged,
        "ratios_reached": [min(ratios), max(ratios)],
        "evaluations": [{k: v for k, v in e.items() if k != "material"} for e in evals],
        "closest": {"ucs_over_tensile": best["ratio"], "strength_ratio_coh_over_ten": best["rho"],
                    "pb_ten_pa": out.pb_ten, "pb_coh_pa": out.pb_coh},
        "note": note,
    }
