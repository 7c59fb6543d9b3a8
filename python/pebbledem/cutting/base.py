"""The rock's base: clamped (`fixed`, the paper's set-up) or absorbing
(`quiet`, a viscous-spring boundary).

A clamped base reflects every wave the cutter sends down, so the 40 mm rock
rings for milliseconds after each hit (docs/validation.md, "The absorbing
base"); below a real bit the formation goes on and the waves leave. The
`quiet` base frees the same bottom layer (the disks with ``y − r`` within
``2 r_max`` of the bottom) and anchors each of its disks
(:meth:`pebbledem.engine.Simulation.set_anchors`) by

- dashpots of the medium's impedance (Lysmer & Kuhlemeyer 1969), per unit
  area ``ρ c_p`` across the base (y) and ``ρ c_s`` along it (x), with
  ``ρ`` the bulk density ``ρ_disk (1 − porosity)`` and the in-plane wave
  speeds of the disk's material, ``c_p² = E/((1 − ν²) ρ)`` and
  ``c_s² = E/(2 (1 + ν) ρ)`` from the 2D Young's modulus and Poisson ratio
  its calibration verified (``data/NAME.calibration.json``);
- springs ``G/(2R)`` per unit area on both axes (the form of Deeks &
  Randolph 1994), with ``R`` the rock's height (the distance from the cut
  to the base), so that the base carries the cutter's mean load (a settlement
  of ``F/(K W t)``, a fraction of a micrometre) while waves above the corner
  frequency ``c_s/(4πH)`` pass through the dashpots;

each disk taking the share ``2 r_i · W / Σ 2 r_j`` of the base's width ``W``
(the layer is two to three disks deep, so the shares add up to ``W`` over
the layer, not over one row), times the thickness ``t``.
"""

from __future__ import annotations

import math

import numpy as np

from ..materials import Material, macro_moduli

__all__ = ["base_layer", "end_layers", "quiet_base", "hold_base"]


def base_layer(pos: np.ndarray, rad: np.ndarray, rmax: float) -> np.ndarray:
    """Indices of the base layer: the disks whose bottom lies within
    ``2 r_max`` of the rock's lowest point (the fixed base of every cut)."""
    return np.flatnonzero(pos[:, 1] - rad < 2 * rmax)


def end_layers(pos: np.ndarray, rad: np.ndarray, rmax: float, clear: float, exclude: np.ndarray) -> np.ndarray:
    """Indices of the two end layers: the disks within ``2 r_max`` of the
    rock's left or right end, below ``clear`` under its top and not in
    ``exclude`` (the base layer)."""
    left, right, top = (pos[:, 0] - rad).min(), (pos[:, 0] + rad).max(), (pos[:, 1] + rad).max()
    near = (pos[:, 0] - rad < left + 2 * rmax) | (pos[:, 0] + rad > right - 2 * rmax)
    return np.setdiff1d(np.flatnonzero(near & (pos[:, 1] < top - clear)), exclude)


def _extent(pos, rad, idx, axis: int) -> float:
    """The length the disks of ``idx`` cover along ``axis`` (m)."""
    return float((pos[idx, axis] + rad[idx]).max() - (pos[idx, axis] - rad[idx]).min())


def _edge(pos, rad, idx, axis_along: int) -> np.ndarray:
    """Each disk's share of the edge its layer lines (m): ``2 r_i L / Σ 2 r_j``
    with ``L`` the layer's extent along the edge (per end for the ends)."""
    if len(idx) == 0:
        return np.zeros(0)
    return 2 * rad[idx] * _extent(pos, rad, idx, axis_along) / float(np.sum(2 * rad[idx]))


def quiet_base(sim, materials: list[Material], layer: np.ndarray, porosity: float, height: float,
               thickness: float, density_scale: float = 1.0, ends: np.ndarray | None = None) -> dict:
    """Anchors the disks of ``layer`` (and of ``ends``, the end layers, when
    given: their normal is x) as the module doc says and returns what
    was set (SI): the count, the base width, and per material the
    impedances ``z_p``, ``z_s`` (Pa·s/m) and the spring per area ``k_area``
    (Pa/m). ``density_scale`` is the run's mass scaling: a rock made
    heavier carries its waves slower, at an impedance ``sqrt(scale)`` times
    higher, and the dashpots follow it."""
    both, k, c, info = _quiet_rows(sim, materials, layer, porosity, height, thickness, density_scale, ends)
    pos = sim.positions()
    sim.set_anchors(both, pos[both], k, c)
    return info


def _quiet_rows(sim, materials, layer, porosity, height, thickness, density_scale, ends):
    """The anchors :func:`quiet_base` sets, unset: ``(disks, k, c, info)``."""
    pos, rad, ids = sim.positions(), sim.radii(), sim.material_ids()
    ends = np.zeros(0, dtype=int) if ends is None else np.asarray(ends)
    width = _extent(pos, rad, layer, 0)
    mid = 0.5 * (pos[layer, 0].min() + pos[layer, 0].max())  # the rock's middle: its ends either side
    left, right = ends[pos[ends, 0] < mid], ends[pos[ends, 0] >= mid]
    both = np.concatenate([layer, left, right])
    per_mat = {}
    for k, m in enumerate(materials):
        e, nu = macro_moduli(m) if np.any(ids[both] == k) else (math.nan, math.nan)
        rho = m.density * density_scale * (1 - porosity)
        g = e / (2 * (1 + nu))
        per_mat[k] = {"material": m.name, "youngs_modulus_pa": e, "poisson_ratio": nu, "bulk_density_kg_m3": rho,
                      "z_p": math.sqrt(rho * e / (1 - nu * nu)), "z_s": math.sqrt(rho * g), "k_area": g / (2 * height)}

    def rows(idx, normal: int):
        area = _edge(pos, rad, idx, 1 - normal) * thickness
        z_p = np.array([per_mat[i]["z_p"] for i in ids[idx]])
        z_s = np.array([per_mat[i]["z_s"] for i in ids[idx]])
        k_a = np.array([per_mat[i]["k_area"] for i in ids[idx]])
        c = np.zeros((len(idx), 2))
        c[:, normal], c[:, 1 - normal] = z_p * area, z_s * area
        return c, np.column_stack([k_a * area, k_a * area])

    parts = [rows(layer, 1), rows(left, 0), rows(right, 0)]
    c = np.concatenate([p[0] for p in parts])
    k = np.concatenate([p[1] for p in parts])
    return both, k, c, {"anchored": int(len(both)), "anchored_ends": int(len(ends)), "fixed": 0, "base_width_m": width,
                        "materials": [per_mat[i] for i in sorted(per_mat) if not math.isnan(per_mat[i]["z_p"])]}


def hold_base(sim, sample, cfg, ends: bool = False, rocks: list[range] | None = None) -> dict:
    """Holds the rock of a cut (``cfg``, a CutConfig; ``sample`` its rock) by
    its base layer as ``cfg.base`` says: clamped, or anchored by
    :func:`quiet_base` (with the end layers below the top quarter when
    ``ends``); returns what held it (the summary's ``base``). ``rocks``:
    the particles of each of several rocks side by side (a bit's cutters),
    each held by its own base (the anchors' shares are per rock)."""
    pos, rad = sim.positions(), sim.radii()
    layer = base_layer(pos, rad, cfg.rmax)
    if cfg.base == "fixed":
        sim.set_fixed(layer)
        return {"anchored": 0, "fixed": int(len(layer))}
    rows = []
    for r in rocks or [range(len(rad))]:
        idx = np.arange(r.start, r.stop)
        lay = idx[base_layer(pos[idx], rad[idx], cfg.rmax)]
        end = idx[end_layers(pos[idx], rad[idx], cfg.rmax, cfg.rock_height / 4, lay - r.start)] if ends else None
        rows.append(_quiet_rows(sim, sample.materials, lay, float(sample.report["porosity"]), cfg.rock_height,
                                cfg.thickness, cfg.mass_scaling, end))
    both = np.concatenate([x[0] for x in rows])
    sim.set_anchors(both, pos[both], np.concatenate([x[1] for x in rows]), np.concatenate([x[2] for x in rows]))
    if len(rows) == 1:
        return rows[0][3]
    info = dict(rows[0][3])
    info.update(anchored=int(sum(x[3]["anchored"] for x in rows)), anchored_ends=int(sum(x[3]["anchored_ends"] for x in rows)),
                base_width_m=[x[3]["base_width_m"] for x in rows])
    return info
