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

With a toughness target (``k_ic_mpa_sqrt_m``, the SCB fracture toughness),
a last stage sets the bonds' fracture energy G_f: a secant search in log K_Ic
against log G_f for the target K_Ic of a 50 mm SCB half-disc (`pebbledem
scb`), every G_f with UCS, E and ν fitted again as above (softening bonds
carry load past their peak: G_f raises the UCS and ν, and the strengths
that land the UCS again lower K_Ic). A K_Ic below what brittle bonds give at
these disk sizes is unreachable (G_f cannot make a bond weaker than
brittle) and reported so. With ``gf_j_per_m2`` the fit runs at that G_f.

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
import statistics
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
    k_ic_pa: float | None = None  #: fracture toughness target, SCB (Pa·√m), optional
    gf: float | None = None  #: the bonds' fracture energy G_f itself (J/m²), optional

    def table(self) -> dict[str, float]:
        """The targets as a dict of summary keys (SI)."""
        t = {"ucs_pa": self.ucs_pa, "youngs_modulus_pa": self.youngs_modulus_pa, "poisson_ratio": self.poisson_ratio}
        if self.tensile_target is not None:
            t[self.tensile_target[0]] = self.tensile_target[1]
        if self.k_ic_pa is not None:
            t["k_ic_pa_sqrt_m"] = self.k_ic_pa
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
        if self.k_ic_pa is not None and self.gf is not None:
            raise InputError("targets name both `k_ic_mpa_sqrt_m` and `gf_j_per_m2`: give one toughness target")
        if self.k_ic_pa is not None and not (math.isfinite(self.k_ic_pa) and 0 < self.k_ic_pa <= 10e6):
            raise InputError(f"invalid target `k_ic_mpa_sqrt_m` = {self.k_ic_pa / 1e6!r}: a toughness in (0, 10] MPa·√m")
        if self.gf is not None and not (math.isfinite(self.gf) and self.gf >= 0):
            raise InputError(f"invalid target `gf_j_per_m2` = {self.gf!r}: a fracture energy >= 0 J/m²")


#: Fracture toughness of the sandstone (Pa·√m; not in the paper): 0.78 MPa·√m,
#: from the tensile strength by Zhang's (2002) K_Ic = σ_t/6.88 (Int. J. Rock
#: Mech. Min. Sci. 39:401–406, a fit over rocks of every kind) with the
#: calibrated sandstone's Brazilian strength 5.4 MPa, within the 0.2–1
#: MPa·√m of sandstones (Atkinson & Meredith 1987; Whittaker, Singh & Sun 1992).
SANDSTONE_K_IC = 0.78e6

#: Paper Table 1 (lab values): the one copy of it in the package; and the
#: tough sandstone: Table 1 with our toughness (:data:`SANDSTONE_K_IC`),
#: started from the calibrated sandstone, for softening bonds.
TARGETS = {
    "sandstone": Targets("sandstone-calibrated", 33.10e6, 8.25e9, 0.33, "sandstone"),
    "sandstone-tough": Targets("sandstone-tough", 33.10e6, 8.25e9, 0.33, "sandstone-calibrated", k_ic_pa=SANDSTONE_K_IC),
    "gravel": Targets("gravel-calibrated", 203.45e6, 70.47e9, 0.177, "gravel"),
}


def load_targets(spec: str) -> Targets:
    """``sandstone``, ``gravel`` or a TOML file with a ``[target]`` table:
    ``name``, ``ucs_mpa``, ``youngs_modulus_gpa``, ``poisson_ratio``, ``start``
    and optionally one of ``bts_mpa`` (Brazilian) or ``tensile_mpa`` (direct
    tension), and one of ``k_ic_mpa_sqrt_m`` (SCB toughness) or
    ``gf_j_per_m2`` (the bonds' fracture energy)."""
    if spec in TARGETS:
        return TARGETS[spec]
    p = Path(spec)
    if not p.suffix == ".toml":
        raise InputError(f"unknown calibration target `{spec}`: sandstone, gravel or FILE.toml")
    doc = read_toml(p, "target file")
    d = doc.get("target")
    if not isinstance(d, dict):
        raise InputError(f"target file {p}: needs a [target] table with ucs_mpa, youngs_modulus_gpa, poisson_ratio")
    known = {"name", "ucs_mpa", "youngs_modulus_gpa", "poisson_ratio", "start", "bts_mpa", "tensile_mpa", "k_ic_mpa_sqrt_m",
             "gf_j_per_m2"}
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
        k_ic_pa=number("k_ic_mpa_sqrt_m", 1e6, required=False),
        gf=number("gf_j_per_m2", 1.0, required=False),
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


def _mean_trial(mat: Material, width: float, seeds: list[int], threads: int, velocity: float) -> dict:
    """The UCS test of ``mat`` on each rock of ``seeds``: with one seed its
    summary, with several the first one's with the UCS, E and ν replaced by
    their means over the rocks (``by_seed`` keeps each; ``wall_seconds``
    is the sum)."""
    runs = [_trial(mat, width, s, threads, velocity) for s in seeds]
    if len(runs) == 1:
        return runs[0]
    keys = ("ucs_pa", "youngs_modulus_pa", "poisson_ratio")
    out = dict(runs[0]) | {k: statistics.fmean(r[k] for r in runs) for k in keys}
    out["wall_seconds"] = sum(r["wall_seconds"] for r in runs)
    out["by_seed"] = [{"seed": s} | {k: r[k] for k in keys} for s, r in zip(seeds, runs)]
    return out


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


def _scb_trial(mat: Material, seed: int, threads: int) -> dict:
    """The SCB test (`pebbledem scb` defaults: a 50 mm half-disc) of ``mat``."""
    from .lab.config import ScbConfig
    from .lab.scb import run_scb

    cfg = ScbConfig(seed=seed, threads=threads)
    return run_scb(cfg, sample=_trial_sample(mat, cfg.diameter, 0.5 * cfg.diameter + 2 * cfg.rmax, seed, threads),
                   progress=False).summary


def _toughness_stage(mat: Material, verify: dict, vrow: dict, target: Targets, fit, seed: int, threads: int, trials: int,
                     k_tolerance: float) -> tuple[Material, dict, dict, dict]:
    """The toughness stage (module docstring): the bonds' G_f for the target
    K_Ic of the SCB test, every G_f with UCS, E and ν fitted again (``fit``:
    softening bonds raise the UCS and ν); a secant in log K_Ic against log G_f
    across those fits. Returns (material, its full-size summary and record,
    the stage's report)."""
    kt = target.k_ic_pa
    evals: list[dict] = []

    def scb(m: Material, s: dict) -> float:
        k = _scb_trial(m, seed, threads)["k_ic_pa_sqrt_m"]
        evals.append({"pb_gf": m.pb_gf, "k_ic_pa_sqrt_m": k, "pb_ten_pa": m.pb_ten, "pb_coh_pa": m.pb_coh,
                      "kratio": m.kratio, "ucs_pa": s["ucs_pa"], "poisson_ratio": s["poisson_ratio"]})
        print(f"calibrate toughness: G_f {m.pb_gf:8.2f} J/m²  K_Ic {k / 1e6:.3f} MPa√m", file=sys.stderr, flush=True)
        return k

    k0 = scb(mat, verify)
    best = (abs(math.log(k0 / kt)), mat, verify, vrow, k0)
    note = ""
    if k0 > kt * (1 + k_tolerance) and mat.pb_gf == 0:
        note = (f"K_Ic {kt / 1e6:.3g} MPa√m is below what brittle bonds give at these disk sizes ({k0 / 1e6:.3g}): "
                "G_f cannot lower it; smaller disks can")
    else:
        # G_f of the brittle bonds' own toughness: the elastic energy a bond
        # of the mean disk holds at its peak, σ̄_c²/(2k̄_n), k̄_n = Ē/(2R̄).
        r_mean = 0.5 * (SampleConfig.rmin + SampleConfig.rmax)
        pts = [(max(mat.pb_gf, mat.pb_ten**2 / (2 * mat.pb_emod / (2 * r_mean))), k0)]
        for _ in range(max(trials, 1)):
            if abs(pts[-1][1] / kt - 1) <= k_tolerance:
                break
            (g1, k1), (g2, k2) = pts[-2:] if len(pts) >= 2 else ((pts[-1][0], pts[-1][1] / 2**0.5), pts[-1])
            # K ∝ G_f^n: n from the last two fits (first step: K² ∝ G_f)
            n = math.log(k2 / k1) / math.log(g2 / g1) if g1 != g2 and k1 != k2 else 0.5
            n = min(max(n, 0.1), 1.0)
            gf = g2 * (kt / k2) ** (1 / n)
            gf = min(max(gf, 0.25 * g2), 8 * g2)
            mat, verify, vrow, _ = fit(mat.replace(pb_gf=gf), "-toughness")
            k = scb(mat, verify)
            pts.append((gf, k))
            if abs(math.log(k / kt)) < best[0]:
                best = (abs(math.log(k / kt)), mat, verify, vrow, k)
        _, mat, verify, vrow, k0 = best
        if abs(k0 / kt - 1) > k_tolerance:
            note = f"K_Ic {kt / 1e6:.3g} MPa√m not met within {trials} toughness fits; closest {k0 / 1e6:.3g} at G_f {mat.pb_gf:.4g}"
    return mat, verify, vrow, {"gf_j_per_m2": mat.pb_gf, "k_ic_pa_sqrt_m": k0, "target_pa_sqrt_m": kt,
                               "brittle_k_ic_pa_sqrt_m": evals[0]["k_ic_pa_sqrt_m"],
                               "converged": abs(k0 / kt - 1) <= k_tolerance, "evaluations": evals, "note": note}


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
    toughness_trials: int = 5,
    toughness_tolerance: float = 0.03,
    seed: int = 1,
    threads: int = 2,
    platen_velocity: float = DEFAULT_PLATEN_VELOCITY,
    progress: bool = True,
    verify_seeds: list[int] | None = None,
) -> dict:
    """Calibrates ``target.start`` to ``target``; writes ``out/history.json``,
    ``out/<name>.toml`` and ``out/calibration.json``; returns the report.
    The trials run on the rock of ``seed``; the full-size verification (and
    its refinement) on the mean over the rocks of ``verify_seeds`` (default:
    ``seed`` alone), so that the material meets its target as a mean over
    rocks rather than on one."""
    target.validate()
    vseeds = list(verify_seeds) if verify_seeds else [seed]
    if len(set(vseeds)) != len(vseeds) or any(not isinstance(s, int) or s < 0 for s in vseeds):
        raise InputError(f"invalid input `verify_seeds` = {vseeds}: distinct whole numbers >= 0")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    mat = resolve(target.start).replace(name=target.name, source=f"calibrated to {target}")
    history: list[dict] = []
    t0 = time.perf_counter()
    tkey = target.tensile_target

    def record(kind: str, m: Material, s: dict, tensile: dict | None = None) -> dict:
        row = {
            "trial": len(history),
            "kind": kind,
            "params": {k: m.to_core()[k] for k in ("emod", "pb_emod", "kratio", "pb_kratio", "pb_ten", "pb_coh", "pb_gf")},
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

    def fit(mat: Material, kind: str = "") -> tuple[Material, dict, dict, bool]:
        """UCS, E and ν at the material's G_f: the trials on the small
        sample, then the full size; returns (the closest full-size material,
        its summary, its record, whether the trials converged)."""
        prev, nu_reachable, converged = None, True, False
        for _ in range(max_trials):
            s = _trial(mat, trial_width, seed, threads, platen_velocity)
            row = record("trial" + kind, mat, s)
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
            verify = _mean_trial(mat, full_width, vseeds, threads, platen_velocity)
            vrow = record("verify" + kind, mat, verify)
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
        return mat, verify, vrow, converged

    mat, verify, vrow, converged = fit(mat.replace(pb_gf=target.gf or 0.0))
    tensile_report = None
    if tkey is not None:
        # The ratio stage runs at full size: the Brazilian value of a small disc
        # is not that of the full one (a 25 mm disc of 0.3-0.5 mm disks crushes
        # at its flats: 3.2 against 5.7 MPa at 50 mm, docs/ucs.md).
        mat, tensile_report = _ratio_stage(mat, target, tkey, full_width, seed, threads, platen_velocity, tensile_trials,
                                           tolerance, tensile_tolerance, record)
        verify = _mean_trial(mat, full_width, vseeds, threads, platen_velocity)
        tv = _tensile_trial(mat, full_width, seed, threads, platen_velocity, tkey[0])
        vrow = record("verify-tensile", mat, verify, tv)
        tensile_report["full_size"] = {tkey[0]: tv[tkey[0]], "ucs_over_tensile": verify["ucs_pa"] / tv[tkey[0]],
                                       "error": tv[tkey[0]] / tkey[1] - 1}
        tensile_report["within_tolerance"] = abs(tv[tkey[0]] / tkey[1] - 1) <= tensile_tolerance
    toughness_report = None
    if target.k_ic_pa is not None:
        mat, verify, vrow, toughness_report = _toughness_stage(mat, verify, vrow, target, fit, seed, threads,
                                                               toughness_trials, toughness_tolerance)
    elif target.gf is not None:
        toughness_report = {"gf_j_per_m2": target.gf, "k_ic_pa_sqrt_m": _scb_trial(mat, seed, threads)["k_ic_pa_sqrt_m"],
                            "note": ""}
    ve = vrow["errors"]
    within_tol = abs(ve["ucs"]) <= tolerance and abs(ve["youngs_modulus"]) <= tolerance
    nu_ok = abs(ve["poisson_ratio"]) <= nu_tolerance
    toml_path = out / f"{target.name}.toml"
    toml_path.write_text(
        f"# {target.name}: calibrated by `pebbledem calibrate` to UCS {target.ucs_pa / 1e6} MPa, "
        f"E {target.youngs_modulus_pa / 1e9} GPa, nu {target.poisson_ratio}"
        + (f", K_Ic {target.k_ic_pa / 1e6} MPa sqrt(m)" if target.k_ic_pa is not None else "")
        + (f", G_f {target.gf} J/m2" if target.gf is not None else "") + "\n" + dump_toml({target.name: mat}),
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
        "verify_seeds": vseeds,
        "verified_by_seed": verify.get("by_seed"),
        "verified_errors": ve,
        "trials": len(history),
        "material_toml": str(toml_path),
        "wall_seconds": time.perf_counter() - t0,
        "tensile": tensile_report,
        "toughness": toughness_report,
        "note": (
            "" if nu_ok else
            f"the 2D bonded-disk model did not reach nu = {target.poisson_ratio} (kappa* capped at {KRATIO_MAX}); "
            f"closest found {verify['poisson_ratio']:.3f}"
        ) + ("" if within_tol else " UCS/E not within tolerance after the full-size refinement; see history.json")
        + ("" if tensile_report is None or tensile_report["within_tolerance"] else
           f" {tkey[0]} {tensile_report['full_size'][tkey[0]] / 1e6:.3g} MPa against {tkey[1] / 1e6:.3g} at full size. "
           + tensile_report["note"])
        + ("" if toughness_report is None or not toughness_report["note"] else " " + toughness_report["note"]),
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
