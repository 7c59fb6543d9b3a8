"""What a cut measures: stick-slip statistics, forces, work, MSE, depth,
cracks and chips, from the recorded series and the final state."""

from __future__ import annotations

import numpy as np

from .. import _core
from ..energy import energy_summary
from ..fragments import fragments
from ..materials import describe
from .config import CutConfig

__all__ = ["SERIES", "WINDOW_KEYS", "flight_stats", "stick_stats", "summarise", "window_figures"]

#: Columns of the recorded time series, in order (SI): time, driving point,
#: mass position and velocity, cutter position, velocities, drive thrust, the
#: rock's force on the cutter, depth of cut and bonds broken so far.
#: ``depth`` is the cutting edge's depth below the rock's original surface at
#: the edge's position (NaN before the edge reaches the rock); ``work`` the
#: work done on the rock so far, integrated every step in the core (J).
SERIES = ("time", "x_p", "x_m", "v_m", "x_c", "y_c", "v_cx", "v_cy", "thrust", "f_x", "f_y", "depth", "bonds_broken", "work")


class SurfaceProfile:
    """The rock's original top surface as a function of x: in bins of
    ``bin`` m (two largest radii), the highest disk top ``y + R`` of the disks
    centred in the bin, linearly interpolated between bin centres; NaN off
    the rock."""

    def __init__(self, x: np.ndarray, y: np.ndarray) -> None:
        self.x, self.y = x, y
        self.mean = float(np.mean(y))

    @classmethod
    def of(cls, pos: np.ndarray, rad: np.ndarray, rmax: float) -> "SurfaceProfile":
        width = 2.0 * rmax
        lo, hi = float(pos[:, 0].min()), float(pos[:, 0].max())
        nb = max(1, int(np.ceil((hi - lo) / width)))
        k = np.minimum(((pos[:, 0] - lo) / width).astype(int), nb - 1)
        top = np.full(nb, -np.inf)
        np.maximum.at(top, k, pos[:, 1] + rad)
        ok = np.isfinite(top)
        return cls(lo + (np.arange(nb)[ok] + 0.5) * width, top[ok])

    def at(self, x: float | np.ndarray) -> float | np.ndarray:
        """Surface height at ``x`` (m); NaN beyond the first and last bin centres."""
        return np.interp(x, self.x, self.y, left=np.nan, right=np.nan)


def stick_stats(v: np.ndarray, v_ref: float, threshold: float) -> tuple[float, int]:
    """Fraction of samples with |v| < threshold·v_ref, and number of stick episodes."""
    stuck = np.abs(v) < threshold * v_ref
    episodes = int(np.sum(stuck[1:] & ~stuck[:-1]) + (1 if len(stuck) and stuck[0] else 0))
    return float(stuck.mean()) if len(stuck) else 0.0, episodes


def flight_stats(ts: dict, f_down: float, vertical_mass: float) -> dict:
    """How much of a cut the cutter spends off the rock, from the recorded
    series (SI).

    A record is *airborne* when the rock's force on the cutter is zero on both
    axes. Off the rock nothing but the downward push ``f_down`` (the weight on
    bit plus the vertical impact's mean, N) acts on the cutter vertically, so
    each flight is ballistic: ``v̇_cy = −f_down / vertical_mass``. The longest
    flight's fitted deceleration is returned beside that closed form as a
    check of the vertical dynamics, with its launch speed (the fit at the
    flight's first record) and duration, and the edge's highest point above
    the rock's original surface (``depth`` negated) over the whole cut.
    ``flights`` counts airborne runs of at least three records."""
    fx, fy, t, vy = (np.asarray(ts[k], dtype=float) for k in ("f_x", "f_y", "time", "v_cy"))
    air = (fx == 0.0) & (fy == 0.0)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], air.astype(np.int8), [0]))))
    runs = [(a, b) for a, b in zip(edges[::2], edges[1::2]) if b - a >= 3]
    out = {"airborne_fraction": float(air.mean()) if len(air) else 0.0, "flights": len(runs),
           "deceleration_closed_form_m_per_s2": f_down / vertical_mass, "longest_flight_s": 0.0,
           "longest_flight_launch_m_per_s": None, "longest_flight_deceleration_m_per_s2": None}
    depth = np.asarray(ts["depth"], dtype=float)
    out["max_height_above_surface_m"] = float(-np.nanmin(depth)) if np.isfinite(depth).any() else None
    if runs:
        a, b = max(runs, key=lambda r: r[1] - r[0])
        # The first and last records of a flight may hold a partial step of contact.
        tt, vv = t[a + 1:b - 1], vy[a + 1:b - 1]
        out["longest_flight_s"] = float(t[b - 1] - t[a])
        if len(tt) >= 2:
            slope, icept = np.polyfit(tt, vv, 1)
            out["longest_flight_deceleration_m_per_s2"] = float(-slope)
            out["longest_flight_launch_m_per_s"] = float(slope * t[a] + icept)  # the fit at the first airborne record
    return out


#: The figures :func:`window_figures` gives, in the summary's order.
WINDOW_KEYS = ("stick_fraction_cutter", "stick_fraction_mass", "stick_episodes", "stick_slip_severity", "vcx_mean",
               "vcx_std", "vcy_std", "vcx_quartiles", "vcy_quartiles", "thrust_mean", "thrust_std", "mean_force_x_n",
               "mean_force_y_n", "force_y_std_n", "contact_fraction", "contact_fraction_cutters",
               "contact_fraction_least_cutter", "mean_depth_cutters_m", "work_j", "mse_pa", "removed_volume_swept_m3",
               "mean_depth_m", "measuring_window_s")


def window_figures(cfg: CutConfig, ts: dict, steady: np.ndarray) -> dict:
    """The figures of a cut that its recorded series give over the records
    ``steady`` (a boolean mask; the summary's measuring window is the cutter
    past 10% of its travel): stick–slip, velocity and force statistics, the
    contact fractions, the work on the rock, each cutter's depth, the swept
    volume and MSE = work / swept volume (SI; the keys of
    :data:`WINDOW_KEYS`, as in summary.json). Another window (a fixed
    distance past the start, to compare sizes) is another mask."""
    n = len(ts["time"])
    vcx, vm = ts["v_cx"][steady], ts["v_m"][steady]
    frac_c, episodes = stick_stats(vcx, cfg.v_t, cfg.stick_threshold)
    frac_m, _ = stick_stats(vm, cfg.v_t, cfg.stick_threshold)
    vmean = float(vcx.mean())
    i0 = int(np.argmax(steady)) if n else 0
    w_all = ts["work"]
    work = float(w_all[-1] - (w_all[i0 - 1] if i0 > 0 else 0.0)) if n else 0.0
    n_cut = cfg.cutters
    cut_depths = [ts["depth"]] if n_cut == 1 else [ts["cutter_depth"][:, k] for k in range(n_cut)]
    depths, swepts = [], []
    for d_k in cut_depths:
        inrock = steady & np.isfinite(d_k)
        depth = np.clip(d_k[inrock], 0, None)
        depths.append(float(depth.mean()) if len(depth) else 0.0)
        xe = ts["x_c"][inrock]
        swepts.append(float(np.sum(0.5 * (depth[1:] + depth[:-1]) * np.diff(xe)) * cfg.thickness) if len(depth) > 1 else 0.0)
    mean_depth, swept = float(np.mean(depths)), float(np.sum(swepts))
    if n_cut == 1:
        on_rock = [float(np.mean(np.hypot(ts["f_x"][steady], ts["f_y"][steady]) > 0)) if n else 0.0]
    else:
        fk = ts["cutter_force"][steady]
        on_rock = [float(np.mean(np.hypot(fk[:, k, 0], fk[:, k, 1]) > 0)) if n else 0.0 for k in range(n_cut)]
    removed = swept if swept > 0 else float("nan")
    return {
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
        "force_y_std_n": float(ts["f_y"][steady].std()),
        "contact_fraction": float(np.mean(np.hypot(ts["f_x"][steady], ts["f_y"][steady]) > 0)) if n else 0.0,
        "contact_fraction_cutters": on_rock,
        "contact_fraction_least_cutter": min(on_rock),
        "mean_depth_cutters_m": depths,
        "work_j": work,
        "mse_pa": work / removed if removed == removed and removed > 0 else None,
        "removed_volume_swept_m3": swept,
        "mean_depth_m": mean_depth,
        "measuring_window_s": [float(ts["time"][i0]), float(ts["time"][-1])] if n else None,
    }


def summarise(cfg: CutConfig, sim, sample, ts: dict, body: int, *, edge0: tuple[float, float] | None = None,
              surface: SurfaceProfile | None = None, rocks: list[range] | None = None) -> dict:
    """The summary of a finished cut (SI; the keys of summary.json).

    The measuring window is the steady part of the cut (the cutter past 10%
    of its travel). Over that one window: the work done on the rock (the
    core's every-step integral, its increase over the window), the depth of
    the cutting edge below the original surface at the edge's position, and
    the swept volume ``t·∫ max(depth, 0) dx_edge``; MSE = work / swept volume.
    Chips are counted against the bonded clusters at t = 0: a particle is
    detached when it belonged to the main rock then and not to the main rock
    at the end.

    With several cutters (``rocks``: each one's particles; ``ts`` with
    ``cutter_depth`` and ``cutter_force``), the forces, work and velocities
    are the bit's; each cutter's depth, swept volume and contact fraction are
    its own, the swept volume is their sum and the mean depth their mean;
    the main rock is each rock's own largest cluster."""
    n = len(ts["time"])
    steady = ts["x_c"] >= 0.1 * min(cfg.cut_length, ts["x_c"].max()) if n else np.zeros(0, bool)
    if steady.sum() < 3:
        steady = np.ones(n, bool)
    w = window_figures(cfg, ts, steady)
    swept, work = w["removed_volume_swept_m3"], w["work_j"]
    b = sim.bonds()
    ok = b["state"] == 1
    frag = fragments(sim.particles, b["i"][ok], b["j"][ok])
    frag0 = fragments(sim.particles, sample.bonds[:, 0], sample.bonds[:, 1]) if len(sample.bonds) else np.arange(sim.particles)
    main0 = np.zeros(sim.particles, bool)
    detached = np.zeros(sim.particles, bool)
    mains = []
    for r in rocks or [range(sim.particles)]:
        idx = np.arange(r.start, r.stop)
        m0 = idx[frag0[idx] == np.argmax(np.bincount(frag0[idx]))]
        main_k = int(np.argmax(np.bincount(frag[m0])))  # the final cluster holding most of the original rock
        main0[m0] = True
        detached[m0[frag[m0] != main_k]] = True
        mains.append(main_k)
    sizes = np.bincount(frag)
    from_rock = np.bincount(frag, weights=main0.astype(float), minlength=len(sizes))
    chips = ~np.isin(np.arange(len(sizes)), mains) & (sizes >= 2) & (from_rock == sizes)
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
    return {
        "case": cfg.name,
        "q_h": cfg.q_h, "q_v": cfg.q_v, "freq_hz": cfg.freq, "f_wob_n": cfg.f_wob, "v_t": cfg.v_t,
        "stick_threshold_m_per_s": cfg.stick_threshold * cfg.v_t,
        **{k: w[k] for k in WINDOW_KEYS[:15]},  # through contact_fraction
        "cutters": cfg.cutters,
        "rock_seeds": cfg.rock_seeds(),
        **{k: w[k] for k in WINDOW_KEYS[15:20]},  # each cutter's contact and depth, the work, MSE
        "mse_detached_pa": work / detached_volume if detached_volume > 0 else None,
        "removed_volume_swept_m3": swept,
        "removed_volume_detached_m3": detached_volume,
        "mean_depth_m": w["mean_depth_m"],
        "depth_definition": "cutting edge below the original surface at the edge's x, over the measuring window",
        "measuring_window_s": w["measuring_window_s"],
        "back_rake_deg": cfg.back_rake_deg,
        "wear_flat_m": cfg.wear_flat,
        "cutter_mass_kg": cfg.cutter_mass,
        "vertical_mass_kg": cfg.vertical_inertia if not cfg.kinematic else None,
        "line_load_n_per_m": cfg.f_wob / cfg.thickness,
        "line_load_reading": cfg.line_load_reading,
        "model": cfg.model,
        "bit_f_wob_n": cfg.slice_params()["f_wob"],
        "drive_reading": cfg.drive,
        "drive_start": cfg.start,
        "interface": describe(sample.interface),
        "drive_on_slice": cfg.drive_params() if not cfg.kinematic else None,
        "axial": cfg.axial,
        "axial_on_slice": cfg.axial_params() if not cfg.kinematic else None,
        "contact_damping": cfg.contact_damping,
        "rock_damping": cfg.rock_damping,
        "local_damping": cfg.local_damping,
        "matrix": cfg.matrix,
        "materials": cfg.materials(),
        "cracks_tensile": int(np.sum(brk["mode"] == 0)),
        "cracks_shear": int(np.sum(brk["mode"] == 1)),
        "fragments": int(chips.sum()),
        "stripped_gravels": stripped,
        "cut_length_m": float(ts["x_c"][-1]) if len(ts["x_c"]) else 0.0,
        "simulated_time_s": float(sim.time),
        "steps": int(sim.step_count),
        "dt_s": float(sim.dt),
        "dt_changes": int(sim.dt_changes),
        "critical_step": cfg.critical_step,
        "sleep_speed": cfg.sleep_speed,
        "resting_particles_end": int(sim.resting()),
        "pair_chunks_skipped_share": (lambda c: c[1] / c[0] if c[0] else 0.0)(sim.pair_chunks()),
        "escaped_particles": int(len(sim.escaped())),
        "neighbour_rebuilds": int(sim.rebuild_count),
        "mass_scaling": cfg.mass_scaling,
        "thickness_m": cfg.thickness,
        "particles": int(sim.particles),
        "kinematic": cfg.kinematic,
        "seed": cfg.seed,
        "config": cfg.to_dict(),
        "energy": energy_summary(sim),
        "pebbledem_version": _core.__version__,
    }
