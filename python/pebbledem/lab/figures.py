"""Figures of the lab tests: the curve of a UCS test, of a Brazilian, a
tension and a biaxial test, the biaxial envelope; the failed specimen of every
test is :func:`pebbledem.plots.plot_fragments`. Each curve figure is drawn
through :func:`pebbledem.plots.figure` (the one preamble)."""

from __future__ import annotations

from pathlib import Path

from ..plots import figure, plot_fragments

__all__ = ["plot_curve", "plot_failure", "plot_brazilian", "plot_tension", "plot_biaxial", "plot_envelope"]


def plot_curve(res, path: Path) -> None:
    """Stress–strain (axial and lateral) curve of a UCS test."""
    with figure(path) as (fig, ax):
        ax.plot(100 * res.strain, res.stress / 1e6, label="axial")
        ax.plot(-100 * res.lateral, res.stress / 1e6, label="lateral (extension plotted negative)", linestyle="--")
        s = res.summary
        ax.axhline(s["ucs_pa"] / 1e6, color="0.7", linewidth=0.8)
        ax.set_xlabel("strain (%)")
        ax.set_ylabel("axial stress (MPa)")
        ax.set_title(f"UCS {s['ucs_pa'] / 1e6:.2f} MPa, E50 {s['youngs_modulus_pa'] / 1e9:.2f} GPa, "
                     f"ν {s['poisson_ratio']:.3f}", fontsize=9)
        ax.legend(fontsize=8)


def plot_failure(res, path: Path) -> None:
    """The failed specimen (paper Fig. 9): fragments in colours, cracks by mode."""
    title = f"{res.summary['fragments']} fragments (≥ 10 disks)"
    plot_fragments(path, res.final, res.fragment_ids, res.breaks, title if res.kind == "ucs" else f"{res.kind}: {title}")


def plot_brazilian(res, path: Path) -> None:
    """Load–strain curve of a Brazilian test with the BTS, and the centre
    stresses against the elastic solution."""
    c, s = res.curve, res.summary
    with figure(path, 1, 2, figsize=(9, 3.6)) as (fig, (ax, bx)):
        ax.plot(100 * c["diametral_strain"], c["tensile_stress"] / 1e6)
        ax.axhline(s["bts_pa"] / 1e6, color="0.7", linewidth=0.8)
        ax.set_xlabel("diametral strain (%)")
        ax.set_ylabel("2F/(πDt) (MPa)")
        ax.set_title(f"BTS {s['bts_pa'] / 1e6:.2f} MPa, {s['pattern']}", fontsize=9)
        th_x, th_y = s["centre_sxx_elastic_factor"], s["centre_syy_elastic_factor"]
        unit = c["tensile_stress"] / 1e6
        bx.plot(unit, c["centre_sxx"] / 1e6, label="σ_x centre (DEM)")
        bx.plot(unit, c["centre_syy"] / 1e6, label="σ_y centre (DEM)")
        bx.plot(unit, th_x * unit, "k--", linewidth=0.8, label="elastic disc")
        bx.plot(unit, -3 * th_y * unit, "k--", linewidth=0.8)
        bx.set_xlabel("2F/(πDt) (MPa)")
        bx.set_ylabel("centre stress, tension + (MPa)")
        bx.legend(fontsize=7)


def plot_tension(res, path: Path) -> None:
    """Stress–strain curve of a direct tension test (gauge and grip strains)."""
    c, s = res.curve, res.summary
    with figure(path) as (fig, ax):
        ax.plot(100 * c["gauge_strain"], c["tensile_stress"] / 1e6, label="gauge strain")
        ax.plot(100 * c["grip_strain"], c["tensile_stress"] / 1e6, "--", label="grip strain")
        ax.axhline(s["tensile_strength_pa"] / 1e6, color="0.7", linewidth=0.8)
        ax.set_xlabel("tensile strain (%)")
        ax.set_ylabel("tensile stress (MPa)")
        ax.set_title(f"σ_t {s['tensile_strength_pa'] / 1e6:.2f} MPa, E_t {s['tensile_modulus_pa'] / 1e9:.2f} GPa", fontsize=9)
        ax.legend(fontsize=8)


def plot_biaxial(res, path: Path) -> None:
    """Axial stress and area strain against axial strain of one biaxial test."""
    c, s = res.curve, res.summary
    with figure(path) as (fig, ax):
        ax.plot(100 * c["axial_strain"], c["axial_stress"] / 1e6, label="σ1")
        ax.plot(100 * c["axial_strain"], c["lateral_stress"] / 1e6, label="σ3 (servo)")
        ax.set_xlabel("axial strain (%)")
        ax.set_ylabel("stress (MPa)")
        bx = ax.twinx()
        bx.plot(100 * c["axial_strain"], 100 * c["area_strain"], color="0.5", linestyle=":", label="area strain")
        bx.set_ylabel("area strain, compaction + (%)")
        ax.set_title(f"σ3 {s['confinement_pa'] / 1e6:g} MPa: peak {s['peak_strength_pa'] / 1e6:.1f}, "
                     f"residual {s['residual_strength_pa'] / 1e6:.1f} MPa", fontsize=9)
        ax.legend(fontsize=8, loc="lower right")


def plot_envelope(report: dict, results: list, path: Path) -> None:
    """Mohr circles at the peaks with the fitted envelope, and the curves."""
    import math

    import numpy as np

    with figure(path, 1, 2, figsize=(10, 4)) as (fig, (ax, bx)):
        th = np.linspace(0, np.pi, 200)
        top = 0.0
        for s3, s1 in zip(report["confinements_pa"], report["peak_strengths_pa"]):
            c, r = (s1 + s3) / 2e6, (s1 - s3) / 2e6
            ax.plot(c + r * np.cos(th), r * np.sin(th), color="C0", linewidth=0.9)
            top = max(top, c + r)
        for key, style, colour, label in (("peak_fit", "--", "k", "peak"), ("residual_fit", ":", "0.4", "residual")):
            fit = report[key]
            if fit and math.isfinite(fit["cohesion_pa"]):
                sig = np.linspace(0, top, 50)
                ax.plot(sig, fit["cohesion_pa"] / 1e6 + sig * math.tan(math.radians(fit["friction_angle_deg"])), style,
                        color=colour, label=f"{label}: c = {fit['cohesion_pa'] / 1e6:.2f} MPa, φ = {fit['friction_angle_deg']:.1f}°")
        ax.set_xlabel("normal stress σ (MPa)")
        ax.set_ylabel("shear stress τ (MPa)")
        ax.set_aspect("equal")
        ax.set_xlim(0, top * 1.02)
        ax.legend(fontsize=7, loc="upper left")
        for r in results:
            c = r.curve
            bx.plot(100 * c["axial_strain"], (c["axial_stress"] - c["lateral_stress"]) / 1e6,
                    label=f"σ3 = {r.summary['confinement_pa'] / 1e6:g} MPa")
        bx.set_xlabel("axial strain (%)")
        bx.set_ylabel("deviator σ1 − σ3 (MPa)")
        bx.legend(fontsize=7)
