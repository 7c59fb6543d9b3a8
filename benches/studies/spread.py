"""What a spread of bond strengths, or rolling resistance, does to the model
sandstone (issue 42 items 2 and 3): UCS, Brazilian and direct tensile
strengths and their order (rocks: σ_t < BTS < UCS), the SCB toughness K_Ic,
and the scratch's ε/UCS and ζ = F_n/F_s, each at a few values of the option:
the coefficient of variation cv of the bonds' tensile strength and cohesion
(`--vary spread`: `pb_ten_cv` = `pb_coh_cv` = cv, the mean strengths
unchanged) or the rolling-resistance coefficient μ_r (`--vary rolling`:
`rr_fric`).

    python benches/studies/spread.py --out benches/results/spread.json
    python benches/studies/spread.py --vary rolling --values 0 0.1 0.3 --out benches/results/rolling.json
    python benches/studies/spread.py --values 0 0.3 --seeds 1 --no-scratch

Lab tests at their full sizes on 0.3–0.5 mm disks: UCS on a 50 × 100 mm
core, the Brazilian disc of 50 mm, direct tension of a 50 × 100 mm bar, the
SCB half-disc of 50 mm; one rock per seed (each seed draws its own packing
and its own bond strengths). The scratch: the kinematic 1 mm cut of
`scratch_dissipation.py` (0.15–0.25 mm disks, 8 mm of cut, seed 1) at local
damping 0.05 and 0.7. Runs go two at a time on one thread each.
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

RMIN, RMAX = 0.3e-3, 0.5e-3


#: option -> (the fields a value sets, the name tag)
VARY = {"spread": (("pb_ten_cv", "pb_coh_cv"), "cv"), "rolling": (("rr_fric",), "rr")}


def _material(base: str, vary: str, cv: float, folder: str) -> str:
    from pebbledem.materials import dump_toml, resolve

    if cv == 0:
        return base
    m = resolve(base)
    fields, tag = VARY[vary]
    name = f"{m.name}-{tag}{round(100 * cv)}"  # (no dot: TOML reads one as a subtable)
    path = Path(folder) / f"{name}.toml"
    path.write_text(dump_toml({name: m.replace(name=name, **{f: cv for f in fields})}))
    return f"{path}:{name}"


def _lab(args) -> dict:
    from pebbledem.lab import (BrazilianConfig, ScbConfig, TensionConfig, UcsConfig, run_brazilian, run_scb,
                               run_tension, run_ucs)

    base, vary, cv, seed, folder = args
    spec = _material(base, vary, cv, folder)
    common = dict(material=spec, rmin=RMIN, rmax=RMAX, seed=seed, threads=1)
    t0 = time.perf_counter()
    u = run_ucs(UcsConfig(width=0.05, height=0.1, **common), progress=False).summary
    b = run_brazilian(BrazilianConfig(diameter=0.05, **common), progress=False).summary
    t = run_tension(TensionConfig(width=0.05, height=0.1, **common), progress=False).summary
    s = run_scb(ScbConfig(ucs=u["ucs_pa"], **common), progress=False).summary
    row = {"value": cv, VARY[vary][1]: cv, "seed": seed, "ucs_mpa": u["ucs_pa"] / 1e6, "youngs_modulus_gpa": u["youngs_modulus_pa"] / 1e9,
           "poisson_ratio": u["poisson_ratio"], "bts_mpa": b["bts_pa"] / 1e6,
           "tensile_strength_mpa": t["tensile_strength_pa"] / 1e6, "k_ic_mpa_sqrt_m": s["k_ic_mpa_sqrt_m"],
           "ucs_cracks": u["cracks_tensile"] + u["cracks_shear"], "ucs_cracks_tensile": u["cracks_tensile"],
           "wall_seconds": time.perf_counter() - t0}
    row["ucs_over_bts"] = row["ucs_mpa"] / row["bts_mpa"]
    row["tensile_over_bts"] = row["tensile_strength_mpa"] / row["bts_mpa"]
    row["rock_order"] = row["tensile_strength_mpa"] < row["bts_mpa"] < row["ucs_mpa"]
    print(json.dumps(row), flush=True)
    return row


def _scratch(args) -> dict:
    sys.path.insert(0, str(Path(__file__).parent))
    import scratch_dissipation as sd
    from pebbledem.lab import UcsConfig, run_ucs

    base, vary, cv, alpha, folder = args
    spec = _material(base, vary, cv, folder)
    row = sd._scratch((f"{vary}-{cv}/local-{alpha}", spec, alpha, 1.0, 0.008))
    u = run_ucs(UcsConfig(material=spec, width=0.025, height=0.05, rmin=sd.RMIN, rmax=sd.RMAX, seed=1, threads=1),
                progress=False).summary
    out = {"value": cv, VARY[vary][1]: cv, "local_damping": alpha, "ucs_pa": u["ucs_pa"],
           "specific_energy_over_ucs": row["specific_energy_pa"] / u["ucs_pa"],
           **{k: row[k] for k in ("specific_energy_pa", "force_ratio", "contact_fraction", "cracks", "mean_depth_m",
                                  "wall_seconds")}}
    print(json.dumps(out), flush=True)
    return out


def _mean_sd(xs: list[float]) -> dict:
    return {"mean": statistics.fmean(xs), "sd": statistics.stdev(xs) if len(xs) > 1 else 0.0, "n": len(xs)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--material", default="sandstone-calibrated")
    ap.add_argument("--vary", choices=sorted(VARY), default="spread")
    ap.add_argument("--values", type=float, nargs="+", default=[0.0, 0.2, 0.4],
                    help="the option's values: cv (spread) or mu_r (rolling)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--scratch-values", type=float, nargs="+", default=[0.0, 0.4],
                    help="the values the scratch runs at")
    ap.add_argument("--no-scratch", action="store_true")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="write the JSON record here")
    a = ap.parse_args()
    import pebbledem

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as d, ProcessPoolExecutor(a.workers) as pool:
        labs = list(pool.map(_lab, [(a.material, a.vary, cv, s, d) for cv in a.values for s in a.seeds]))
        scratches = [] if a.no_scratch else list(pool.map(
            _scratch, [(a.material, a.vary, cv, alpha, d) for cv in a.scratch_values for alpha in (0.05, 0.7)]))
    keys = ("ucs_mpa", "youngs_modulus_gpa", "poisson_ratio", "bts_mpa", "tensile_strength_mpa", "k_ic_mpa_sqrt_m",
            "ucs_over_bts", "tensile_over_bts")
    by_value = []
    for cv in a.values:
        rows = [r for r in labs if r["value"] == cv]
        by_value.append({"value": cv, **{k: _mean_sd([r[k] for r in rows]) for k in keys},
                      "rock_order_rocks": sum(r["rock_order"] for r in rows), "rocks": len(rows)})
    out = {"benchmark": "spread" if a.vary == "spread" else "rolling", "vary": a.vary, "fields": VARY[a.vary][0],
           "material": a.material, "rmin_m": RMIN, "rmax_m": RMAX, "seeds": a.seeds,
           "by_value": by_value, "lab": labs, "scratch": scratches, "wall_seconds": time.perf_counter() - t0,
           "pebbledem_version": pebbledem.__version__}
    print(json.dumps({"by_value": by_value, "scratch": scratches, "wall_seconds": out["wall_seconds"]}))
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
