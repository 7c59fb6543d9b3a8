"""The scratch validation (issue 42 item 4): ε/UCS and ζ = F_n/F_s of a sharp
cutter's kinematic scratch against the depth, set beside the rock's
intrinsic length ℓ = (K_Ic/UCS)² and the disk size, at several disk sizes,
two cutting speeds and several rocks, gravel-free and with gravel: where
the ductile plateau (ε ≈ UCS; Richard et al. 2012) is and where the cut
turns brittle.

    python benches/studies/scratch_validation.py --out benches/results/scratch-validation
    python benches/studies/scratch_validation.py --sizes 0.3,0.5 --depths 2 4 --seeds 1 --speeds 1 --gravel 0 \\
        --out /tmp/sv     # one size, two depths: minutes

Each size first gets the material's UCS (25 × 50 mm core) and K_Ic (50 mm
SCB) on its disks (seed 1), hence ℓ. A scratch row is one kinematic cut
(constant speed and depth, the cutter's default geometry) of a rock sized to
its depth d: 6d + 4 mm of cut on a rock 6d + 16 mm longer than the cut
(the cutter's room) and 4d + 4 mm high (the cases' "rock height ≥ 4 ×
depth" rule), with gravel at least the quick cut's 60 × 20 mm (room for its
polygons, circumradii up to 5 mm; ε is set beside the matrix's UCS at that
size); a rock the sample cannot make is printed as an error, not kept as a
row; the depths are given as multiples of the
mean disk radius R̄. Rows are appended to ``rows.jsonl`` in the output folder
as they finish, and a rerun skips the rows already there (so the study can be
stopped and resumed); ``scratch-validation.json`` gathers them with the
table by size, speed and gravel content (means and spreads over rocks) and
``fig_validation.png`` draws ε/UCS against d/ℓ.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path


def _key(r: dict) -> str:
    return f"{r['rmin_m']:.6g},{r['rmax_m']:.6g}/d{r['depth_over_radius']:g}/v{r['v_t']:g}/g{r['gravel']:g}/s{r['seed']}"


def _material_props(args) -> dict:
    from pebbledem.lab import ScbConfig, UcsConfig, run_scb, run_ucs

    material, rmin, rmax = args
    t0 = time.perf_counter()
    u = run_ucs(UcsConfig(material=material, width=0.025, height=0.05, rmin=rmin, rmax=rmax, seed=1, threads=1),
                progress=False).summary
    s = run_scb(ScbConfig(material=material, rmin=rmin, rmax=rmax, seed=1, threads=1, ucs=u["ucs_pa"]),
                progress=False).summary
    k = s["k_ic_mpa_sqrt_m"] * 1e6
    return {"rmin_m": rmin, "rmax_m": rmax, "ucs_pa": u["ucs_pa"], "k_ic_pa_sqrt_m": k,
            "intrinsic_length_m": (k / u["ucs_pa"]) ** 2, "mean_radius_m": s["mean_radius_m"],
            "wall_seconds": time.perf_counter() - t0}


def _scratch(args) -> dict:
    from pebbledem.cutting import QUICK, CutConfig, run_cut

    material, gravel_material, rmin, rmax, ratio, v, gravel, seed, alpha, beta, beta_cutter = args
    from pebbledem import InputError

    rbar = 0.5 * (rmin + rmax)
    d = ratio * rbar
    cut = 6 * d + 0.004
    width, height = cut + 6 * d + 0.016, 4 * d + 0.004
    if gravel > 0:  # room for the gravel (circumradii up to 5 mm): at least the quick cut's rock
        width, height = max(width, QUICK["rock_width"]), max(height, QUICK["rock_height"])
    c = CutConfig(kinematic=True, gravel=gravel, depth_of_cut=d, rmin=rmin, rmax=rmax, local_damping=alpha, seed=seed,
                  rock_damping=beta, contact_damping=beta_cutter, rock_width=width, rock_height=height, cut_length=cut,
                  v_t=v, matrix=material, gravel_material=gravel_material, threads=1, name=f"scratch-{ratio:g}")
    t0 = time.perf_counter()
    try:
        s = run_cut(c, progress=False)
    except InputError as e:  # a rock the sample cannot make: said, not a row
        return {"error": str(e), "rmin_m": rmin, "depth_over_radius": ratio, "v_t": v, "gravel": gravel, "seed": seed}
    fs, fn, dm = s["mean_force_x_n"], s["mean_force_y_n"], s["mean_depth_m"]
    return {"rmin_m": rmin, "rmax_m": rmax, "depth_over_radius": ratio, "depth_m": d, "v_t": v, "gravel": gravel,
            "seed": seed, "local_damping": alpha, "rock_damping": beta, "contact_damping": beta_cutter, "force_s_n": fs, "force_n_n": fn, "mean_depth_m": dm,
            "specific_energy_pa": fs / (dm * c.thickness) if dm > 0 else float("nan"),
            "force_ratio": fn / fs if fs > 0 else float("nan"), "contact_fraction": s["contact_fraction"],
            "energy_closure_error": s["energy"]["closure_error"], "energy_shares": s["energy"].get("shares"),
            "particles": s["particles"], "steps": s["steps"], "rock_width_m": width, "rock_height_m": height,
            "wall_seconds": time.perf_counter() - t0}


def _table(rows: list[dict], props: dict) -> list[dict]:
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["rmin_m"], r["rmax_m"], r["v_t"], r["gravel"], r["depth_over_radius"]), []).append(r)
    out = []
    for (rmin, rmax, v, g, ratio), rs in sorted(groups.items()):
        p = props[f"{rmin:.6g},{rmax:.6g}"]
        eps = [r["specific_energy_pa"] / p["ucs_pa"] for r in rs]
        zeta = [r["force_ratio"] for r in rs]
        sd = (lambda x: statistics.stdev(x) if len(x) > 1 else 0.0)
        out.append({"rmin_m": rmin, "rmax_m": rmax, "v_t": v, "gravel": g, "depth_over_radius": ratio,
                    "depth_over_intrinsic_length": rs[0]["depth_m"] / p["intrinsic_length_m"], "rocks": len(rs),
                    "specific_energy_over_ucs": statistics.fmean(eps), "specific_energy_over_ucs_sd": sd(eps),
                    "force_ratio": statistics.fmean(zeta), "force_ratio_sd": sd(zeta),
                    "contact_fraction": statistics.fmean(r["contact_fraction"] for r in rs)})
    return out


def _trends(table: list[dict]) -> list[dict]:
    """Per series (size, speed, gravel): the slope of log ε against log d
    over its depths beyond ℓ (the brittle regime; linear elastic fracture
    mechanics gives −1/2, ε ∝ K_Ic/√d) and over its depths below ℓ (the
    ductile plateau: 0), by least squares on the means over rocks."""
    import math

    series: dict = {}
    for t in table:
        series.setdefault((t["rmin_m"], t["rmax_m"], t["v_t"], t["gravel"]), []).append(t)
    out = []
    for (rmin, rmax, v, g), ts in sorted(series.items()):
        for regime, keep in (("brittle", lambda x: x > 1.0), ("ductile", lambda x: x <= 1.0)):
            pts = [(math.log(t["depth_over_intrinsic_length"]), math.log(t["specific_energy_over_ucs"]))
                   for t in ts if keep(t["depth_over_intrinsic_length"]) and t["specific_energy_over_ucs"] > 0]
            if len(pts) < 2:
                continue
            mx = statistics.fmean(x for x, _ in pts)
            my = statistics.fmean(y for _, y in pts)
            sxx = sum((x - mx) ** 2 for x, _ in pts)
            slope = sum((x - mx) * (y - my) for x, y in pts) / sxx if sxx > 0 else float("nan")
            out.append({"rmin_m": rmin, "rmax_m": rmax, "v_t": v, "gravel": g, "regime": regime, "depths": len(pts),
                        "slope_log_eps_log_d": slope, "fracture_mechanics_slope": -0.5 if regime == "brittle" else 0.0})
    return out


def _figure(table: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    series: dict = {}
    for t in table:
        series.setdefault((t["rmin_m"], t["rmax_m"], t["v_t"], t["gravel"]), []).append(t)
    for (rmin, rmax, v, g), ts in series.items():
        ax.errorbar([t["depth_over_intrinsic_length"] for t in ts], [t["specific_energy_over_ucs"] for t in ts],
                    yerr=[t["specific_energy_over_ucs_sd"] for t in ts], marker="o", capsize=2,
                    label=f"{1e3 * rmin:g}–{1e3 * rmax:g} mm, {v:g} m/s, gravel {g:g}")
    ax.axhspan(0.8, 1.25, color="0.9", label="target plateau")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("depth / intrinsic length d/ℓ")
    ax.set_ylabel("ε / UCS")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    from pebbledem._pool import run_jobs
    from pebbledem.cutting import CutConfig

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--material", default=CutConfig.default("matrix"), help="the matrix (default: the cut's, %(default)s)")
    ap.add_argument("--gravel-material", default="gravel-calibrated")
    ap.add_argument("--sizes", nargs="+", default=["0.3,0.5", "0.15,0.25", "0.075,0.125"],
                    help="disk radius ranges rmin,rmax in mm (default %(default)s)")
    ap.add_argument("--depths", type=float, nargs="+", default=[2, 3, 5, 8, 12, 20],
                    help="depths as multiples of the mean disk radius (default %(default)s)")
    ap.add_argument("--speeds", type=float, nargs="+", default=[1.0, 0.2], help="cutting speeds, m/s")
    ap.add_argument("--gravel", type=float, nargs="+", default=[0.0, 0.4], help="gravel contents")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--local-damping", type=float, default=CutConfig.default("local_damping"),
                    help="local damping of the cuts (default: the cut's, %(default)s)")
    ap.add_argument("--rock-damping", type=lambda x: None if x == "none" else float(x),
                    default=CutConfig.default("rock_damping"),
                    help="contact dashpots of the rock, or none (default: the cut's, %(default)s)")
    ap.add_argument("--contact-damping", type=float, default=CutConfig.default("contact_damping"),
                    help="the cutter's contact dashpot (default: the cut's, %(default)s)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", required=True, help="folder for rows.jsonl, scratch-validation.json, fig_validation.png")
    a = ap.parse_args()
    import pebbledem

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    sizes = [tuple(1e-3 * float(x) for x in s.split(",")) for s in a.sizes]
    # Each size's UCS and K_Ic, kept in the folder (a resumed run reuses them).
    props_file = out / "materials.json"
    props = json.loads(props_file.read_text()) if props_file.exists() else {}
    if props.pop("material", a.material) != a.material:
        props = {}
    need = {f"{lo:.6g},{hi:.6g}": ((a.material, lo, hi),) for lo, hi in sizes if f"{lo:.6g},{hi:.6g}" not in props}
    for key, r in run_jobs(_material_props, need, a.jobs):
        props[key] = r
    props_file.write_text(json.dumps({"material": a.material, **props}, indent=1) + "\n")
    rows_file = out / "rows.jsonl"
    done = [json.loads(x) for x in rows_file.read_text().splitlines()] if rows_file.exists() else []
    have = {_key(r) for r in done}
    jobs = {}
    for lo, hi in sizes:
        for ratio in a.depths:
            for v in a.speeds:
                for g in a.gravel:
                    for s in a.seeds:
                        args = (a.material, a.gravel_material, lo, hi, ratio, v, g, s, a.local_damping, a.rock_damping,
                                a.contact_damping)
                        key = _key({"rmin_m": lo, "rmax_m": hi, "depth_over_radius": ratio, "v_t": v, "gravel": g,
                                    "seed": s})
                        if key not in have:
                            jobs[key] = (args,)
    print(json.dumps({"rows_done": len(done), "rows_to_run": len(jobs)}), flush=True)
    with rows_file.open("a") as fh:
        for _, r in run_jobs(_scratch, jobs, a.jobs):
            if "error" in r:
                print(json.dumps(r), flush=True)
                continue
            fh.write(json.dumps(r) + "\n")
            fh.flush()
            done.append(r)
            print(json.dumps({k: r[k] for k in ("rmin_m", "depth_over_radius", "v_t", "gravel", "seed",
                                                  "specific_energy_pa", "force_ratio", "contact_fraction", "wall_seconds")}),
                  flush=True)
    table = _table([r for r in done if f"{r['rmin_m']:.6g},{r['rmax_m']:.6g}" in props], props)
    result = {"study": "scratch-validation", "material": a.material, "gravel_material": a.gravel_material,
              "local_damping": a.local_damping, "rock_damping": a.rock_damping,
              "contact_damping": a.contact_damping, "materials_by_size": props, "table": table, "trends": _trends(table), "rows": done,
              "wall_seconds_this_run": time.perf_counter() - t0,
              # the study's compute over every run that added to the folder (one core each)
              "compute_seconds": {"scratches": sum(r["wall_seconds"] for r in done),
                                  "materials": sum(p.get("wall_seconds", 0.0) for p in props.values())}, "pebbledem_version": pebbledem.__version__,
              "targets": {"specific_energy_over_ucs": [0.8, 1.25], "force_ratio": [0.5, 0.8]}}
    tmp = out / "scratch-validation.json.tmp"
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    tmp.replace(out / "scratch-validation.json")
    if table:
        _figure(table, out / "fig_validation.png")
    print(json.dumps({"wall_seconds_this_run": result["wall_seconds_this_run"], "rows": len(done)}))


if __name__ == "__main__":
    main()
