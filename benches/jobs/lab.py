"""Lab-test benchmarks (issue 18). Prints JSON.

    python benches/jobs/lab.py single        # Brazilian (50 mm disc), tension (50 x 100 mm): each < 60 s; a three-confinement biaxial series < 180 s
    python benches/jobs/lab.py quasistatic   # the biaxial peak at 0.05 vs 0.025 m/s, the BTS at 0.025 vs 0.0125 m/s
    python benches/jobs/lab.py materials     # Table 2 as-is and the calibrated presets through UCS, Brazilian, tension, biaxial

Every test runs on two threads on the calibrated sandstone (seed 1) unless
the row says otherwise.
"""

from __future__ import annotations

import json
import sys
import time

from pebbledem.lab.biaxial import run_biaxial, run_biaxial_series
from pebbledem.lab.brazilian import run_brazilian
from pebbledem.lab.config import BiaxialConfig, BrazilianConfig, TensionConfig
from pebbledem.lab.tension import run_tension
from pebbledem.sample import SampleConfig, make_sample
from pebbledem.lab import UcsConfig, run_ucs

MATERIAL = "sandstone-calibrated"
#: Confinements of a material's envelope as fractions of its UCS (1, 4, 8 MPa for the sandstone).
CONFINEMENT_FRACTIONS = (0.03, 0.12, 0.24)


def _keys(s: dict, *names: str) -> dict:
    return {k: s[k] for k in names}


def single() -> dict:
    t = time.perf_counter()
    b = run_brazilian(BrazilianConfig(material=MATERIAL), progress=False).summary
    tb = time.perf_counter() - t
    t = time.perf_counter()
    s = run_tension(TensionConfig(material=MATERIAL), progress=False).summary
    tt = time.perf_counter() - t
    t = time.perf_counter()
    x = run_biaxial_series(BiaxialConfig(material=MATERIAL), progress=False)
    tx = time.perf_counter() - t
    return {
        "benchmark": "lab-single", "material": MATERIAL, "threads": 2,
        "brazilian": {"seconds": tb, "target_seconds": 60} | _keys(b, "bts_pa", "pattern", "particles", "steps", "centre_sxx_over_elastic", "centre_syy_over_elastic"),
        "tension": {"seconds": tt, "target_seconds": 60} | _keys(s, "tensile_strength_pa", "tensile_modulus_pa", "particles", "steps", "rupture_height_fraction"),
        "biaxial_series": {"seconds": tx, "target_seconds": 180, "confinements_pa": x["confinements_pa"], "peak_strengths_pa": x["peak_strengths_pa"],
                           "residual_strengths_pa": x["residual_strengths_pa"], "peak_fit": x["peak_fit"], "residual_fit": x["residual_fit"],
                           "confinement_error_to_peak": x["confinement_error_to_peak"],
                           "steps": [r["steps"] for r in x["tests"]], "test_seconds": [r["wall_seconds"] for r in x["tests"]]},
    }


def quasistatic() -> dict:
    sample = make_sample(SampleConfig(seed=1, matrix=MATERIAL))
    rows = []
    for v in (0.05, 0.025):
        r = run_biaxial(BiaxialConfig(material=MATERIAL, loading_velocity=v), 4e6, sample=sample, progress=False).summary
        rows.append({"test": "biaxial 4 MPa", "loading_velocity": v} | _keys(r, "peak_strength_pa", "residual_strength_pa", "steps", "wall_seconds"))
        print(json.dumps(rows[-1]), flush=True)
    disc = make_sample(SampleConfig(seed=1, width=0.05, height=0.05, matrix=MATERIAL))
    for v in (0.025, 0.0125):
        r = run_brazilian(BrazilianConfig(material=MATERIAL, loading_velocity=v, ramp_steps=int(8000 * 0.025 / v)), sample=disc, progress=False).summary
        rows.append({"test": "brazilian", "loading_velocity": v} | _keys(r, "bts_pa", "pattern", "steps", "wall_seconds"))
        print(json.dumps(rows[-1]), flush=True)
    return {"benchmark": "lab-quasistatic", "rows": rows,
            "biaxial_peak_relative_difference": abs(rows[0]["peak_strength_pa"] / rows[1]["peak_strength_pa"] - 1),
            "bts_relative_difference": abs(rows[2]["bts_pa"] / rows[3]["bts_pa"] - 1)}


def materials() -> dict:
    rows = []
    for name in ("sandstone", "sandstone-calibrated", "gravel", "gravel-calibrated"):
        t0 = time.perf_counter()
        core = make_sample(SampleConfig(seed=1, matrix=name))
        disc = make_sample(SampleConfig(seed=1, width=0.05, height=0.05, matrix=name))
        u = run_ucs(UcsConfig(seed=1), sample=core, progress=False).summary
        b = run_brazilian(BrazilianConfig(material=name), sample=disc, progress=False).summary
        s = run_tension(TensionConfig(material=name), sample=core, progress=False).summary
        conf = [round(f * u["ucs_pa"] / 1e6) * 1e6 for f in CONFINEMENT_FRACTIONS]
        x = run_biaxial_series(BiaxialConfig(material=name, confinements=conf), sample=core, progress=False)
        rows.append({
            "material": name, "ucs_pa": u["ucs_pa"], "youngs_modulus_pa": u["youngs_modulus_pa"], "bts_pa": b["bts_pa"],
            "brazilian_pattern": b["pattern"], "tensile_strength_pa": s["tensile_strength_pa"], "tensile_modulus_pa": s["tensile_modulus_pa"],
            "ucs_over_bts": u["ucs_pa"] / b["bts_pa"], "ucs_over_tensile": u["ucs_pa"] / s["tensile_strength_pa"],
            "tensile_over_bts": s["tensile_strength_pa"] / b["bts_pa"],
            "confinements_pa": conf, "peak_strengths_pa": x["peak_strengths_pa"], "residual_strengths_pa": x["residual_strengths_pa"],
            "peak_fit": x["peak_fit"], "residual_fit": x["residual_fit"], "confinement_error_to_peak": x["confinement_error_to_peak"],
            "confinement_errors_to_peak": [t["confinement_error_to_peak"] for t in x["tests"]],
            "confinement_errors_to_95pct_peak": [t["confinement_error_to_95pct_peak"] for t in x["tests"]],
            "seconds": time.perf_counter() - t0,
        })
        print(json.dumps(rows[-1]), flush=True)
    return {"benchmark": "lab-materials", "seed": 1, "rows": rows}


if __name__ == "__main__":
    which = sys.argv[1] if len(sys.argv) > 1 else "single"
    fn = {"single": single, "quasistatic": quasistatic, "materials": materials}.get(which)
    if fn is None:
        sys.exit(f"unknown benchmark {which!r}: single, quasistatic or materials")
    print(json.dumps(fn(), indent=1))
