"""Direct tension: a rectangular sample pulled apart by its bonded end rows.

The disks whose centres lie within ``grip_depth`` of the top and bottom faces
are the grips: held (every degree of freedom) and moved apart at the loading
speed (ramped like the UCS platens). The pull is the mean of the two grips'
reactions, T = (−Σ_top F_y + Σ_bottom F_y)/2, and the tensile stress
σ = T/(W t) on the initial width W. The strain is read between two gauge
rows at a quarter and three quarters of the height (the disks within R_max of
those lines), ε = (L − L₀)/L₀, away from the grips' end effects. From the
curve: the tensile strength σ_t (the peak), the tensile modulus (secant at
50% of the peak), and the height of the rupture (the mean height of the
cracks, as a fraction of the free length between the grips).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .._core import InputError
from ..sample import Sample
from .common import LabResult, end_summary, load_to_failure, secant_modulus, specimen, write_lab
from .config import TensionConfig
from .figures import plot_tension

__all__ = ["run_tension"]


def run_tension(cfg: TensionConfig | None = None, out: str | Path | None = None, progress: bool = True,
                sample: Sample | None = None) -> LabResult:
    """Runs one direct tension test; writes its files into ``out`` when given."""
    cfg = cfg or TensionConfig()
    cfg.validate()
    t_start = time.perf_counter()
    sample = specimen(cfg, sample, cfg.width, cfg.height, "the tension sample")
    sim = sample.to_simulation(**cfg.engine_params())
    pos, rad = sim.positions(), sim.radii()
    lo, hi = (pos - rad[:, None]).min(axis=0), (pos + rad[:, None]).max(axis=0)
    w0, h0 = hi[0] - lo[0], hi[1] - lo[1]
    rmax = rad.max()
    depth = cfg.grip_depth or 3 * rmax
    bottom = np.flatnonzero(pos[:, 1] < lo[1] + depth)
    top = np.flatnonzero(pos[:, 1] > hi[1] - depth)
    y_lo, y_hi = lo[1] + h0 / 4, lo[1] + 3 * h0 / 4
    g_lo = np.flatnonzero(np.abs(pos[:, 1] - y_lo) <= rmax)
    g_hi = np.flatnonzero(np.abs(pos[:, 1] - y_hi) <= rmax)
    if min(len(bottom), len(top), len(g_lo), len(g_hi)) == 0:
        raise InputError("sample too small for the grips and gauges of a tension test: no disks near the end faces or gauge lines")
    sim.set_fixed(np.concatenate([bottom, top]), True)
    gauge0 = pos[g_hi, 1].mean() - pos[g_lo, 1].mean()
    t = sim.thickness
    max_steps = int(cfg.max_strain * h0 / (2 * cfg.loading_velocity) / sim.dt) + cfg.ramp_steps + cfg.record_every
    grip_gap0 = pos[top, 1].mean() - pos[bottom, 1].mean()

    def drive(v: float) -> None:
        vel, omega = sim.velocities(), sim.angular_velocities()
        vel[top] = (0.0, v)
        vel[bottom] = (0.0, -v)
        sim.set_velocities(vel, omega)

    def measure() -> dict:
        f, p = sim.forces(), sim.positions()
        force = 0.5 * (-f[top, 1].sum() + f[bottom, 1].sum())
        return {"gauge_strain": (p[g_hi, 1].mean() - p[g_lo, 1].mean() - gauge0) / gauge0,
                "grip_strain": (p[top, 1].mean() - p[bottom, 1].mean() - grip_gap0) / grip_gap0,
                "force": force, "tensile_stress": force / (w0 * t)}

    curve, peak_k = load_to_failure(sim, cfg, kind="tension", out=out, progress=progress, max_steps=max_steps, bonds=sample.bonds,
                                    drive=drive, measure=measure, load="force", stress="tensile_stress",
                                    columns=("gauge_strain", "grip_strain", "force", "tensile_stress"))
    peak = float(curve["force"][peak_k])
    common, brk, frag = end_summary(sim, sample, cfg, t_start)
    sigma_t = peak / (w0 * t)
    modulus, e_half = secant_modulus(curve["gauge_strain"], curve["tensile_stress"], sigma_t)
    free_lo, free_hi = lo[1] + depth, hi[1] - depth
    rupture = float((np.mean(brk["y"]) - free_lo) / (free_hi - free_lo)) if len(brk["y"]) else float("nan")
    summary = {
        "tensile_strength_pa": float(sigma_t),
        "tensile_modulus_pa": float(modulus),
        "modulus_definition": "secant at 50% of peak, gauge strain",
        "gauge_strain_at_peak": float(curve["gauge_strain"][peak_k]),
        "gauge_strain_at_half_peak": e_half,
        "peak_force_n": float(peak),
        "width_m": float(w0),
        "height_m": float(h0),
        "grip_depth_m": float(depth),
        "grip_particles": int(len(top) + len(bottom)),
        "gauge_length_m": float(gauge0),
        "rupture_height_fraction": rupture,
        "stopped_post_peak": bool(curve["force"][-1] < cfg.stop_fraction * peak),
        **common,
    }
    units = {"time": "s", "gauge_strain": "1", "grip_strain": "1", "force": "N", "tensile_stress": "Pa"}
    res = LabResult("tension", summary, curve, units, brk, frag, sim.state(), sample)
    if out is not None:
        write_lab(res, cfg, Path(out), plot_tension)
    return res
