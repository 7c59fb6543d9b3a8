"""Why a softening bond cannot give the model sandstone Table 1's UCS and a
literature K_Ic at once (issue 41): UCS and the SCB toughness of one rock, at
one disk size, across the bonds' fracture energy G_f and strength ratio
ρ = c̄/σ̄_c, the bond strengths held at the calibrated sandstone's.

A calibration holds the UCS, so what it can reach is set by the ratio
UCS/K_Ic (in √m⁻¹) the bond law gives: the strengths scale UCS and K_Ic
together (both laws are homogeneous of degree one in them at a fixed
softening ratio r_f), and only G_f and ρ move the ratio. Table 1's sandstone
with K_Ic 0.78 MPa·√m asks for 33.1/0.78 = 42.4.

    python benches/studies/toughness_ratio.py --out benches/results/toughness-ratio.json

Each point is one UCS test (25 × 50 mm) and one SCB test (50 mm half-disc,
a/R 0.5, S/R 0.8) on 0.3–0.5 mm disks, seed 1; about 10–25 s a point here.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

#: (G_f in J/m², c̄ scale, σ̄_c scale) of the scan: brittle, then G_f at the
#: calibrated ratio ρ = 1.2 and at ρ = 2.4 and 3.6 (tension-led), then ρ
#: lowered to 0.6 and 0.42 (shear-led: under tension the Mohr–Coulomb
#: strength c̄ − σ·tan φ̄ is gone before σ̄_c is reached).
POINTS = [
    (0.0, 1.0, 1.0), (0.0, 2.0, 1.0),
    (30.0, 1.0, 1.0), (100.0, 1.0, 1.0), (300.0, 1.0, 1.0), (1000.0, 1.0, 1.0),
    (100.0, 2.0, 1.0), (300.0, 2.0, 1.0), (100.0, 3.0, 1.0), (300.0, 3.0, 1.0),
    (100.0, 0.5, 1.0), (100.0, 0.35, 1.0),
]


def point(base, gf: float, coh_scale: float, ten_scale: float, rmin: float, rmax: float, seed: int, threads: int,
          tmp: Path) -> dict:
    from pebbledem.lab import ScbConfig, UcsConfig, run_scb, run_ucs
    from pebbledem.materials import dump_toml

    m = base.replace(name="scan", pb_gf=gf, pb_coh=base.pb_coh * coh_scale, pb_ten=base.pb_ten * ten_scale)
    f = tmp / f"scan-{gf:g}-{coh_scale:g}-{ten_scale:g}.toml"
    f.write_text(dump_toml({"scan": m}))
    spec = f"{f}:scan"
    t0 = time.perf_counter()
    u = run_ucs(UcsConfig(material=spec, width=0.025, height=0.05, rmin=rmin, rmax=rmax, seed=seed, threads=threads),
                progress=False).summary
    t1 = time.perf_counter()
    s = run_scb(ScbConfig(material=spec, rmin=rmin, rmax=rmax, seed=seed, threads=threads, ucs=u["ucs_pa"]),
                progress=False).summary
    t2 = time.perf_counter()
    row = {
        "gf_j_per_m2": gf, "coh_over_ten": m.pb_coh / m.pb_ten, "pb_ten_pa": m.pb_ten, "pb_coh_pa": m.pb_coh,
        # r_f = 2·G_f·k̄_n/σ̄_c² at the mean pair (k̄_n = Ē*/(R_i + R_j)), 1: brittle
        "softening_ratio": max(1.0, 2.0 * gf * m.pb_emod / (rmin + rmax) / m.pb_ten ** 2),
        "ucs_mpa": u["ucs_pa"] / 1e6, "youngs_modulus_gpa": u["youngs_modulus_pa"] / 1e9,
        "poisson_ratio": u["poisson_ratio"], "ucs_cracks_tensile": u["cracks_tensile"], "ucs_cracks_shear": u["cracks_shear"],
        "k_ic_mpa_sqrt_m": s["k_ic_mpa_sqrt_m"], "scb_cracks_tensile": s["cracks_tensile"],
        "scb_cracks_shear": s["cracks_shear"], "scb_softening_j": s["energy"]["softening"],
        "ucs_over_k_ic_per_sqrt_m": u["ucs_pa"] / (s["k_ic_mpa_sqrt_m"] * 1e6),
        "ucs_seconds": t1 - t0, "scb_seconds": t2 - t1,
    }
    print(json.dumps(row), flush=True)
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--material", default="sandstone-calibrated", help="the brittle material the scan starts from")
    ap.add_argument("--size", default="0.3,0.5", help="disk radius range rmin,rmax in mm (default %(default)s)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=None, help="write the JSON record here")
    a = ap.parse_args()
    import pebbledem
    from pebbledem.materials import resolve

    base = resolve(a.material)
    rmin, rmax = (1e-3 * float(x) for x in a.size.split(","))
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as d:
        rows = [point(base, gf, cs, ts, rmin, rmax, a.seed, a.threads, Path(d)) for gf, cs, ts in POINTS]
    out = {"benchmark": "toughness-ratio", "material": a.material, "rmin_m": rmin, "rmax_m": rmax, "seed": a.seed,
           "target_ucs_over_k_ic_per_sqrt_m": 33.10e6 / 0.78e6, "points": rows, "wall_seconds": time.perf_counter() - t0,
           "pebbledem_version": pebbledem.__version__}
    print(json.dumps({k: v for k, v in out.items() if k != "points"}))
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
