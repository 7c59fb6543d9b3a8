"""What a cut measures: stick-slip statistics, forces, work, MSE, depth,
cracks and chips, from the recorded series and the final state."""

from __future__ import annotations

import numpy as np

from .. import _core
from ..fragments import fragments
from .config import CutConfig

__all__ = ["SERIES", "stick_stats", "summarise"]

#: Columns of the recorded time series, in order (SI): time, driving point,
#: mass position and velocity, cutter position, velocities, drive thrust, the
#: rock's force on the cutter, depth of cut and bonds broken so far.
SERIES = ("time", "x_p", "x_m", "v_m", "x_c", "y_c", "v_cx", "v_cy", "thrust", "f_x", "f_y", "depth", "bonds_broken")


def stick_stats(v: np.ndarray, v_ref: float, threshold: float) -> tuple[float, int]:
    """Fraction of samples with |v| < threshold·v_ref, and number of stick episodes."""
    stuck = np.abs(v) < threshold * v_ref
    episodes = int(np.sum(stuck[1:] & ~stuck[:-1]) + (1 if len(stuck) and stuck[0] else 0))
    return float(stuck.mean()) if len(stuck) else 0.0, episodes


def summarise(cfg: CutConfig, sim, sample, ts: dict, body: int) -> dict:
    """The summary of a finished cut (SI; the keys of summary.json)."""
    n = len(ts["time"])
    steady = ts["x_c"] >= 0.1 * min(cfg.cut_length, ts["x_c"].max()) if n else np.zeros(0, bool)
    if steady.sum() < 3:
        steady = np.ones(n, bool)
    vcx, vm = ts["v_cx"][steady], ts["v_m"][steady]
    frac_c, episodes = stick_stats(vcx, cfg.v_t, cfg.stick_threshold)
    frac_m, _ = stick_stats(vm, cfg.v_t, cfg.stick_threshold)
    vmean = float(vcx.mean())
    # Work done on the rock: −∫ F_contact · v dt (F_contact is the rock's force on the cutter).
    dx = np.diff(np.concatenate([[0.0], ts["x_c"]]))
    dy = np.diff(np.concatenate([[0.0], ts["y_c"]]))
    work = float(-np.sum(ts["f_x"] * dx + ts["f_y"] * dy))
    depth = ts["depth"][steady]
    mean_depth = float(np.clip(depth, 0, None).mean())
    swept = mean_depth * float(ts["x_c"][-1]) * cfg.thickness
    b = sim.bonds()
    ok = b["state"] == 1
    frag = fragments(sim.particles, b["i"][ok], b["j"][ok])
    sizes = np.bincount(frag)
    main = int(np.argmax(sizes))
    detached = frag != main
    rad = sim.radii()
    detached_volume = float(np.sum(np.pi * rad[detached] ** 2) * cfg.thickness)
    brk = sim.breaks()
    # Gravel stripped whole: a polygon whose particles all left the main rock together.
    stripped = 0
    if len(sample.polygons):
        inside = _core.containing_polygon(sample.positions, sample.polygons)
        for k in range(len(sample.polygons)):
            members = np.flatnonzero(inside == k)
            if len(members) >= 3 and detached[members].all() and len(set(frag[members])) == 1:
                stripped += 1
    removed = swept if swept > 0 else float("nan")
    return {
        "case": cfg.name,
        "q_h": cfg.q_h, "q_v": cfg.q_v, "freq_hz": cfg.freq, "f_wob_n": cfg.f_wob, "v_t": cfg.v_t,
        "stick_threshold_m_per_s": cfg.stick_threshold * cfg.v_t,
        "stick_fraction_cutter": frac_c,
        "stick_fraction_mass": frac_m,
        "stick_episodes": episodes,
        "stick_slip_severity": float((vcx.max() - vcx.min()) / (2 * vmean)) if vmean > 0 else float("inf"),
        "vcx_mean": vmean,
        "vcx_std": float(vcx.std()),
        "vcy_std": float(ts["v_cy"][steady].std()),
        "vcx_quartiles": [float(q) for q in np.percentile(vcx, [0, 25, 50, 75, 100])],
        "vcy_quartiles": [float(q) for q in np.percentile(ts["v_cy"][steady], [0, 25, 50, 75, 100])],
        "thrust_mean": float(np.nanmean(ts["thrust"][steady])) if not cfg.kinematic else float(-ts["f_x"][steady].mean()),
        "thrust_std": float(np.nanstd(ts["thrust"][steady])) if not cfg.kinematic else float(ts["f_x"][steady].std()),
        "mean_force_x_n": float(-ts["f_x"][steady].mean()),
        "mean_force_y_n": float(ts["f_y"][steady].mean()),
        "work_j": work,
        "mse_pa": work / removed if removed == removed and removed > 0 else None,
        "mse_detached_pa": work / detached_volume if detached_volume > 0 else None,
        "removed_volume_swept_m3": swept,
        "removed_volume_detached_m3": detached_volume,
        "mean_depth_m": mean_depth,
        "cracks_tensile": int(np.sum(brk["mode"] == 0)),
        "cracks_shear": int(np.sum(brk["mode"] == 1)),
        "fragments": int(np.sum(sizes[np.arange(len(sizes)) != main] >= 2)),
        "stripped_gravels": stripped,
        "cut_length_m": float(ts["x_c"][-1]) if len(ts["x_c"]) else 0.0,
        "simulated_time_s": float(sim.time),
        "steps": int(sim.step_count),
        "dt_s": float(sim.dt),
        "escaped_particles": int(len(sim.escaped())),
        "neighbour_rebuilds": int(sim.rebuild_count),
        "mass_scaling": cfg.mass_scaling,
        "thickness_m": cfg.thickness,
        "particles": int(sim.particles),
        "kinematic": cfg.kinematic,
        "seed": cfg.seed,
        "pebbledem_version": _core.__version__,
    }
