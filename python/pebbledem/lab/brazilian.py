"""The Brazilian test: a disc cut from a sample, loaded across a diameter
between two flat platens (ISRM 1978 suggests curved jaws; flat platens are
the usual bonded-particle practice, Potyondy & Cundall 2004).

Measured every ``record_every`` steps: the diametral load F (the mean of the
two platen forces), the platen travel, and the average stress over the
central circle of radius ``centre_fraction · D`` (Love–Weber,
:func:`~pebbledem.lab.common.region_stress`). The tensile strength is

    BTS = 2 F_peak / (π D t)

with D the disc's measured diameter (its width across the loaded diameter) and t the out-of-plane thickness. The elastic centre stress is
checked against the homogeneous disc under diametral point loads (Timoshenko
& Goodier; Frocht): with P = F/t and r₁, r₂ the distances to the load points
(0, ±R),

    σ_x = −(2P/π) [x²(R−y)/r₁⁴ + x²(R+y)/r₂⁴ − 1/D]
    σ_y = −(2P/π) [(R−y)³/r₁⁴ + (R+y)³/r₂⁴ − 1/D]

(centre: σ_x = 2F/(πDt) tension, σ_y = −6F/(πDt)), averaged over the same
central circle. The failure pattern is read off the cracks: *central
splitting* when most cracks lie in the band |x − x_c| ≤ D/6 about the loaded
diameter and they run through its central 60%.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .._core import InputError
from ..sample import Sample
from .common import LabResult, check_sample_size, end_summary, lab_sample, load_to_failure, region_stress, subset, write_lab
from .config import BrazilianConfig
from .figures import plot_brazilian

#: Fewer disks across the diameter than this and the BTS is unreliable (warned).
MIN_DISKS_ACROSS = 60

__all__ = ["run_brazilian", "cut_disc", "disc_stress", "centre_average", "failure_pattern"]


def cut_disc(sample: Sample, diameter: float, flat_angle: float = 0.0) -> Sample:
    """The disc of ``diameter`` about the sample's centre: the disks lying
    wholly inside it, with their bonds; with ``flat_angle`` α > 0 (rad) the
    disc has two loading flats, |y − y_c| ≤ R cos α. A disc larger than the
    sample is an InputError."""
    check_sample_size(sample, f"the disc (diameter {diameter * 1e3:g} mm)", diameter, diameter)
    c = np.array([sample.config.width / 2, sample.config.height / 2])
    d = np.hypot(sample.positions[:, 0] - c[0], sample.positions[:, 1] - c[1])
    keep = (d + sample.radii <= diameter / 2) & (np.abs(sample.positions[:, 1] - c[1]) + sample.radii <= diameter / 2 * np.cos(flat_angle))
    if keep.sum() < 50:
        raise InputError(f"the disc (diameter {diameter * 1e3:g} mm) holds {int(keep.sum())} disks: at least 50 needed")
    return subset(sample, keep)


def disc_stress(x: np.ndarray, y: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(σ_x, σ_y, τ_xy) of a homogeneous disc of ``radius`` under unit
    diametral point loads at (0, ±radius) per unit thickness (tension
    positive; multiply by F/t)."""
    d = 2 * radius
    r1 = x**2 + (radius - y) ** 2
    r2 = x**2 + (radius + y) ** 2
    k = -2.0 / np.pi
    sx = k * (x**2 * (radius - y) / r1**2 + x**2 * (radius + y) / r2**2 - 1.0 / d)
    sy = k * ((radius - y) ** 3 / r1**2 + (radius + y) ** 3 / r2**2 - 1.0 / d)
    txy = -k * (x * (radius - y) ** 2 / r1**2 - x * (radius + y) ** 2 / r2**2)
    return sx, sy, txy


def arc_load_stress(x: np.ndarray, y: np.ndarray, radius: float, alpha: float, n: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(σ_x, σ_y, τ_xy) of the disc under a radial load spread uniformly in
    angle over the arcs |θ| ≤ ``alpha`` about (0, ±radius) (Hondros's
    problem, the flattened disc's loading), by superposing ``n`` rotated
    diametral point-load pairs; per unit *vertical* resultant and thickness.
    ``alpha`` = 0 is the point-load solution."""
    if alpha <= 0:
        return disc_stress(x, y, radius)
    th = (np.arange(n) + 0.5) / n * 2 * alpha - alpha
    w = 1.0 / np.sum(np.cos(th))  # the pair weights sum to a unit vertical load
    sx = np.zeros_like(x, dtype=float)
    sy = np.zeros_like(sx)
    txy = np.zeros_like(sx)
    for t in th:
        c, s = np.cos(t), np.sin(t)
        # The pair's own frame: y' along the load line e = (sin t, cos t).
        a, b, tau = disc_stress(x * c - y * s, x * s + y * c, radius)
        sx += w * (a * c * c + b * s * s + 2 * tau * c * s)
        sy += w * (a * s * s + b * c * c - 2 * tau * c * s)
        txy += w * ((b - a) * c * s + tau * (c * c - s * s))
    return sx, sy, txy


def centre_average(fraction: float, alpha: float = 0.0, n: int = 200) -> tuple[float, float]:
    """The elastic σ_x and σ_y averaged over the central circle of radius
    ``fraction · D``, as multiples of the point-load centre values 2F/(πDt)
    and −6F/(πDt), for loads spread over arcs of half-angle ``alpha`` (rad)
    (midpoint quadrature in polar coordinates, n × n)."""
    radius = 1.0
    a = fraction * 2 * radius
    r = (np.arange(n) + 0.5) / n * a
    th = (np.arange(n) + 0.5) / n * 2 * np.pi
    rr, tt = np.meshgrid(r, th)
    sx, sy, _ = arc_load_stress(rr * np.cos(tt), rr * np.sin(tt), radius, alpha)
    w = rr / rr.sum()
    centre_x = 2.0 / (np.pi * 2 * radius)
    return float((sx * w).sum() / centre_x), float((sy * w).sum() / (-3 * centre_x))


def failure_pattern(breaks: dict, centre, diameter: float) -> dict:
    """Where the cracks are: the fraction in the band |x − x_c| ≤ D/6, the
    share of the central 60% of the loaded diameter the band's cracks cover
    (in D/20 bins), the fraction within D/5 of the platen contacts, and the
    pattern these give (``central splitting``, ``platen crushing`` or ``mixed``)."""
    x, y = np.asarray(breaks["x"]), np.asarray(breaks["y"])
    if len(x) == 0:
        return {"pattern": "none", "crack_fraction_central_band": 0.0, "central_coverage": 0.0, "crack_fraction_near_platens": 0.0}
    dx, dy = x - centre[0], y - centre[1]
    band = np.abs(dx) <= diameter / 6
    edges = np.linspace(-0.3 * diameter, 0.3 * diameter, 13)
    hit = np.histogram(dy[band], bins=edges)[0] > 0
    near = (np.abs(dx) <= diameter / 5) & (np.abs(dy) >= diameter / 2 - diameter / 5)
    fb, cov, fp = float(band.mean()), float(hit.mean()), float(near.mean())
    if fb >= 0.5 and cov >= 0.9:
        pattern = "central splitting"
    elif fp >= 0.5:
        pattern = "platen crushing"
    else:
        pattern = "mixed"
    return {"pattern": pattern, "crack_fraction_central_band": fb, "central_coverage": cov, "crack_fraction_near_platens": fp}


def run_brazilian(cfg: BrazilianConfig | None = None, out: str | Path | None = None, progress: bool = True,
                  sample: Sample | None = None) -> LabResult:
    """Runs one Brazilian test; writes its files into ``out`` when given.
    ``sample``: a sample to cut the disc from (else ``cfg.sample`` or a
    generated D × D one)."""
    cfg = cfg or BrazilianConfig()
    cfg.validate()
    t_start = time.perf_counter()
    d_nom = cfg.diameter
    if sample is None:
        sample = lab_sample(cfg, d_nom, d_nom, cfg.thickness)
    disc = cut_disc(sample, d_nom, np.radians(cfg.flat_angle_deg))
    sim = disc.to_simulation(**cfg.engine_params())
    pos, rad = sim.positions(), sim.radii()
    centre = np.array([sample.config.width / 2, sample.config.height / 2])
    lo_y, hi_y = (pos[:, 1] - rad).min(), (pos[:, 1] + rad).max()
    # The measured diameter: the disc's width across the loaded diameter (the
    # flats shorten its height to D cos α); the platens start at its height.
    d = (pos[:, 0] + rad).max() - (pos[:, 0] - rad).min()
    gap0 = hi_y - lo_y
    ext = d
    bottom = sim.add_wall((centre[0] - ext, lo_y), (centre[0] + ext, lo_y))
    top = sim.add_wall((centre[0] + ext, hi_y), (centre[0] - ext, hi_y))
    t = sim.thickness
    a = cfg.centre_fraction * d
    alpha = np.radians(cfg.flat_angle_deg)
    theory_x, theory_y = centre_average(cfg.centre_fraction, alpha)
    max_steps = int(cfg.max_strain * d / (2 * cfg.loading_velocity) / sim.dt) + cfg.ramp_steps + cfg.record_every

    def drive(v: float) -> None:
        sim.set_wall_velocity(bottom, (0.0, v))
        sim.set_wall_velocity(top, (0.0, -v))

    def measure() -> dict:
        f, seg = sim.wall_forces(), sim.wall_segments()
        load = 0.5 * (f[top, 1] - f[bottom, 1])
        s = region_stress(sim, centre, a)
        return {"diametral_strain": (gap0 - (seg[top, 1] - seg[bottom, 1])) / d, "load": load,
                "tensile_stress": 2 * load / (np.pi * d * t), "centre_sxx": s[0], "centre_syy": s[2]}

    curve, peak_k = load_to_failure(sim, cfg, kind="brazilian", out=out, progress=progress, max_steps=max_steps, bonds=disc.bonds,
                                    drive=drive, measure=measure, load="load", stress="tensile_stress",
                                    columns=("diametral_strain", "load", "tensile_stress", "centre_sxx", "centre_syy"))
    peak = float(curve["load"][peak_k])
    common, brk, frag = end_summary(sim, disc, cfg, t_start)
    # The elastic check: records loaded to 25-50% of the peak, before the peak.
    el = (curve["load"] >= 0.25 * peak) & (curve["load"] <= 0.5 * peak) & (np.arange(len(curve["load"])) < peak_k)
    unit = 2 * curve["load"][el] / (np.pi * d * t)  # the elastic centre σ_x of the load
    ratio_x = float(np.mean(curve["centre_sxx"][el] / (theory_x * unit))) if el.any() else float("nan")
    ratio_y = float(np.mean(curve["centre_syy"][el] / (-3 * theory_y * unit))) if el.any() else float("nan")
    bts = 2 * peak / (np.pi * d * t)
    across = d / (2 * float(disc.radii.mean()))
    warnings = [] if across >= MIN_DISKS_ACROSS else [
        f"the disc is {across:.0f} disks across (< {MIN_DISKS_ACROSS}): its flats carry few disks and crush, so the BTS is "
        "low (a 25 mm disc of 0.3-0.5 mm disks gave 3.2 MPa where a 50 mm one gave 5.7, docs/ucs.md)"]
    summary = {
        "bts_pa": float(bts),
        "peak_load_n": float(peak),
        "diametral_strain_at_peak": float(curve["diametral_strain"][peak_k]),
        "diameter_m": float(d),
        "diameter_nominal_m": d_nom,
        "stopped_post_peak": bool(curve["load"][-1] < cfg.stop_fraction * peak),
        "flat_angle_deg": cfg.flat_angle_deg,
        "centre_radius_m": float(a),
        "centre_sxx_elastic_factor": theory_x,
        "centre_syy_elastic_factor": theory_y,
        "centre_sxx_over_elastic": ratio_x,
        "centre_syy_over_elastic": ratio_y,
        "elastic_records": int(el.sum()),
        "disks_across": across,
        "warnings": warnings,
        **failure_pattern(brk, centre, d),
        **common,
    }
    units = {"time": "s", "diametral_strain": "1", "load": "N", "tensile_stress": "Pa", "centre_sxx": "Pa", "centre_syy": "Pa"}
    res = LabResult("brazilian", summary, curve, units, brk, frag, sim.state(), disc)
    if out is not None:
        write_lab(res, cfg, Path(out), plot_brazilian)
    return res
