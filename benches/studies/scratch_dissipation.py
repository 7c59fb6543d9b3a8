"""The scratch at 1 mm under each dissipation setting, on brittle and on
softening bonds (issue 41 item 4): ε/UCS, ζ = F_n/F_s, the share of the
records with the cutter on the rock, and the energy budget of each run
(where the cutter's work went).

    python benches/studies/scratch_dissipation.py --out benches/results/scratch-dissipation
    python benches/studies/scratch_dissipation.py --materials sandstone-calibrated --settings local-0.05

Settings (the table of issue 41): local damping 0.05 (the cutting default)
and 0.7 (quasi-static); no local damping with contact dashpots β = 0.1, 0.3,
0.7 (normal and shear); and β = 0.3 at 0.2 m/s. Every run is a kinematic cut
(constant speed, depth 1 mm) through homogeneous rock of 0.15–0.25 mm disks,
one rock (seed 1), 30 × 12 mm, 8 mm of cut. The UCS that ε is set against
is the material's, measured on a 25 × 50 mm core of the same disks.
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from pathlib import Path

#: name -> (local damping, dashpot ratio β, cutter speed m/s)
SETTINGS = {
    "local-0.05": (0.05, 0.0, 1.0),
    "local-0.7": (0.7, 0.0, 1.0),
    "dashpots-0.1": (0.0, 0.1, 1.0),
    "dashpots-0.3": (0.0, 0.3, 1.0),
    "dashpots-0.7": (0.0, 0.7, 1.0),
    "dashpots-0.3-slow": (0.0, 0.3, 0.2),
}
RMIN, RMAX = 0.15e-3, 0.25e-3


def _material_with_dashpots(spec: str, beta: float, folder: Path) -> str:
    """A TOML material: ``spec`` with damp_n = damp_s = β."""
    if beta == 0:
        return spec
    from pebbledem.materials import dump_toml, resolve

    m = resolve(spec)
    name = f"{m.name}-beta{round(100 * beta)}"  # (no dot: TOML reads one as a subtable)
    path = folder / f"{name}.toml"
    path.write_text(dump_toml({name: m.replace(name=name, damp_n=beta, damp_s=beta)}))
    return f"{path}:{name}"


def _scratch(args) -> dict:
    from pebbledem.cutting import CutConfig, run_cut

    name, material, alpha, v, cut_length = args
    c = CutConfig(kinematic=True, gravel=0.0, depth_of_cut=1e-3, rmin=RMIN, rmax=RMAX, local_damping=alpha, seed=1,
                  rock_damping=None, contact_damping=0.0,  # the setting's dashpots are the material's own
                  rock_width=0.03, rock_height=0.012, cut_length=cut_length, v_t=v, matrix=material, threads=1, name=name)
    s = run_cut(c, progress=False)
    fs, fn, dm = s["mean_force_x_n"], s["mean_force_y_n"], s["mean_depth_m"]
    return {"name": name, "force_s_n": fs, "force_n_n": fn, "mean_depth_m": dm,
            "specific_energy_pa": fs / (dm * c.thickness) if dm > 0 else float("nan"),
            "force_ratio": fn / fs if fs > 0 else float("nan"), "contact_fraction": s["contact_fraction"],
            "cracks": s["cracks_tensile"] + s["cracks_shear"], "energy": s["energy"], "wall_seconds": s["wall_seconds"],
            "particles": s["particles"], "steps": s["steps"]}


def main() -> None:
    from pebbledem._pool import run_jobs
    from pebbledem.lab import UcsConfig, run_ucs

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--materials", nargs="+", default=["sandstone-calibrated", "sandstone-tough"])
    ap.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    ap.add_argument("--cut-length", type=float, default=0.008)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=None, help="folder for scratch-dissipation.json and fig_energy.png")
    a = ap.parse_args()
    t0 = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix="scratch-dissipation-"))
    ucs = {}
    for m in a.materials:
        s = run_ucs(UcsConfig(material=m, width=0.025, height=0.05, rmin=RMIN, rmax=RMAX, threads=2), progress=False).summary
        ucs[m] = s["ucs_pa"]
        print(json.dumps({"material": m, "ucs_pa": s["ucs_pa"], "particles": s["particles"]}), flush=True)
    jobs = {}
    for m in a.materials:
        for st in a.settings:
            alpha, beta, v = SETTINGS[st]
            name = f"{m}/{st}"
            jobs[name] = ((name, _material_with_dashpots(m, beta, tmp), alpha, v, a.cut_length),)
    rows = []
    for name, r in run_jobs(_scratch, jobs, a.jobs):
        m, st = name.split("/")
        r |= {"material": m, "setting": st, "local_damping": SETTINGS[st][0], "dashpots": SETTINGS[st][1],
              "v_t": SETTINGS[st][2], "ucs_pa": ucs[m], "specific_energy_over_ucs": r["specific_energy_pa"] / ucs[m]}
        print(json.dumps({k: v for k, v in r.items() if k != "energy"} | {"shares": r["energy"]["shares"],
                                                                         "closure_error": r["energy"]["closure_error"]}),
              flush=True)
        rows.append(r)
    rows.sort(key=lambda r: (a.materials.index(r["material"]), a.settings.index(r["setting"])))
    import pebbledem

    out = {"study": "scratch-dissipation", "depth_of_cut_m": 1e-3, "rmin_m": RMIN, "rmax_m": RMAX, "seed": 1,
           "cut_length_m": a.cut_length, "ucs_pa": ucs, "rows": rows, "wall_seconds": time.perf_counter() - t0,
           "pebbledem_version": pebbledem.__version__,
           "sharp_cutter_force_ratio": math.tan(math.radians(15.0) + math.atan(0.7 * 0.82))}
    print(json.dumps({"wall_seconds": out["wall_seconds"]}))
    if a.out:
        from pebbledem.energy import plot_budget

        d = Path(a.out)
        d.mkdir(parents=True, exist_ok=True)
        (d / "scratch-dissipation.json").write_text(json.dumps(out, indent=1) + "\n")
        plot_budget({f"{r['material'].replace('sandstone-', '')}\n{r['setting']}\nε/UCS {r['specific_energy_over_ucs']:.2f}":
                     r["energy"] for r in rows}, d / "fig_energy.png", title="Scratch at 1 mm: where the cutter's work goes")


if __name__ == "__main__":
    main()
