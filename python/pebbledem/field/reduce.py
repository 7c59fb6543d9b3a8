"""Section statistics of a log, the paper's Table 6 as reference rows, the
reductions between sections, and the field beside the simulation."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._core import InputError
from .log import REPORT, Log
from .sections import Section, check_sections

__all__ = ["reduce_sections", "rolling", "increments", "on_bottom", "TABLE6", "reference_table", "reductions", "compare",
           "ON_BOTTOM_TOLERANCE_M", "WOB_THRESHOLD_N", "STAND_M"]


#: Default on-bottom rule of time-indexed logs: the bit within this distance
#: of the hole bottom (m; about a foot and a half, above the depth
#: resolution of rig sensors) ...
ON_BOTTOM_TOLERANCE_M = 0.5
#: ... and a weight on bit above this (N; 2 kN, below any drilling WOB, above
#: the hook-load noise of an off-bottom string).
WOB_THRESHOLD_N = 2e3
#: Default rolling window (m): one stand of three ~9.4 m joints.
STAND_M = 28.0


@dataclass
class Increments:
    """What each row of a log drilled: its depth key ``z`` (m; hole depth for
    a time log), the footage ``dz`` (m) and the on-bottom time ``dt`` (s) it
    stands for, the rows whose WOB, torque and RPM count (``use``: on-bottom
    rows of a time log, every row of a depth log) and, for a depth log, each
    row's depth cell ``[lo, hi]`` (midpoints to the neighbours)."""

    z: np.ndarray
    dz: np.ndarray
    dt: np.ndarray
    use: np.ndarray
    lo: np.ndarray | None = None
    hi: np.ndarray | None = None
    rop_valid: np.ndarray | None = None  #: depth log: rows with a finite ROP > 0


def check_options(bit_diameter: float | None, on_bottom_tolerance: float, wob_threshold: float) -> None:
    """The reduction's options, checked before any work."""
    if bit_diameter is not None and not (math.isfinite(bit_diameter) and bit_diameter > 0):
        raise InputError(f"invalid input `bit_diameter` = {bit_diameter} m: a finite number > 0")
    if not (math.isfinite(on_bottom_tolerance) and on_bottom_tolerance > 0):
        raise InputError(f"invalid input `on_bottom_tolerance` = {on_bottom_tolerance} m: a finite number > 0")
    if not (math.isfinite(wob_threshold) and wob_threshold >= 0):
        raise InputError(f"invalid input `wob_threshold` = {wob_threshold} N: a finite number >= 0")


def on_bottom(log: Log, on_bottom_tolerance: float = ON_BOTTOM_TOLERANCE_M, wob_threshold: float = WOB_THRESHOLD_N) -> np.ndarray:
    """Rows of a time-indexed log drilling on bottom: bit depth within the
    tolerance of hole depth and WOB above the threshold (NaN counts as off)."""
    h, b, w = log.curves["hole_depth"], log.curves["bit_depth"], log.curves["wob"]
    with np.errstate(invalid="ignore"):
        return np.isfinite(h) & np.isfinite(b) & np.isfinite(w) & (np.abs(h - b) <= on_bottom_tolerance) & (w > wob_threshold)


def increments(log: Log, on_bottom_tolerance: float = ON_BOTTOM_TOLERANCE_M, wob_threshold: float = WOB_THRESHOLD_N) -> Increments:
    """Footage and on-bottom time of every row (see :class:`Increments`).

    Depth log: row i stands for the depth cell between the midpoints to its
    neighbours (the first and last rows' cells reach as far beyond them); it
    drilled that cell at its ROP, so ``dt = dz / ROP_i``; rows without a finite ROP > 0
    drilled nothing we can time (``dz = dt = 0``, counted). Time log: the
    interval from row k to row k + 1 counts when row k is on bottom:
    ``dz = max(0, h_{k+1} − h_k)``, ``dt = t_{k+1} − t_k``."""
    if log.index == "time":
        ob = on_bottom(log, on_bottom_tolerance, wob_threshold)
        h, t = log.curves["hole_depth"], log.time
        dh = np.zeros(len(h))
        dt = np.zeros(len(h))
        step_h = np.diff(h)
        dh[:-1] = np.where(np.isfinite(step_h), np.maximum(step_h, 0.0), 0.0)
        dt[:-1] = np.diff(t)
        return Increments(h, np.where(ob, dh, 0.0), np.where(ob, dt, 0.0), ob)
    z = log.depth
    mid = 0.5 * (z[1:] + z[:-1])
    if len(z) > 1:  # the end rows get full cells too: half a spacing beyond them
        lo = np.concatenate([[z[0] - (mid[0] - z[0])], mid])
        hi = np.concatenate([mid, [z[-1] + (z[-1] - mid[-1])]])
    else:
        lo, hi = z.copy(), z.copy()
    rop = log.curves["rop"]
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(rop) & (rop > 0)
    dz = np.where(ok, hi - lo, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        dt = np.where(ok, dz / np.where(ok, rop, 1.0), 0.0)
    return Increments(z, dz, dt, np.ones(len(z), bool), lo, hi, ok)


def _stats(values: np.ndarray, section: str, curve: str) -> tuple[int, float, float]:
    ok = np.isfinite(values)
    n = int(ok.sum())
    if n == 0:
        raise InputError(f"section `{section}`: no valid {curve} sample")
    v = values[ok]
    return n, float(v.mean()), float(v.std(ddof=1)) if n > 1 else 0.0


def _section_rows(inc: Increments, s: Section, last_base: float) -> np.ndarray:
    z = inc.z
    with np.errstate(invalid="ignore"):
        return (z >= s.top) & ((z < s.base) | ((s.base == last_base) & (z <= s.base)))


def _footage_time(inc: Increments, s: Section, m: np.ndarray, log: Log) -> tuple[np.ndarray, np.ndarray]:
    """Per-row footage and on-bottom time inside section ``s``: a depth log's
    cells clipped to the section, a time log's increments of its rows."""
    if inc.lo is None:
        return np.where(m, inc.dz, 0.0), np.where(m, inc.dt, 0.0)
    over = np.clip(np.minimum(inc.hi, s.base) - np.maximum(inc.lo, s.top), 0.0, None)
    dz = np.where(inc.rop_valid, over, 0.0)
    rop = log.curves["rop"]
    with np.errstate(divide="ignore", invalid="ignore"):
        dt = np.where(inc.rop_valid, dz / np.where(inc.rop_valid, rop, 1.0), 0.0)
    return dz, dt


def _mse(log: Log, use: np.ndarray, dz: np.ndarray, dt: np.ndarray, bit_diameter: float) -> dict:
    """Teale's (1965) mechanical specific energy of a section as work over
    volume: ``MSE = Σ WOB·Δz/(A·ΣΔz) + Σ ω·T·Δt/(A·ΣΔz)``, which for constant
    drilling parameters is ``WOB/A + 2πN·T/(A·ROP)``; Pa."""
    area = math.pi * bit_diameter ** 2 / 4
    w, tq, om = log.curves["wob"], log.curves["torque"], log.curves["rpm"]
    ok = use & np.isfinite(w) & np.isfinite(tq) & np.isfinite(om) & (dz + dt > 0)
    foot = float(dz[ok].sum())
    if foot <= 0:
        return {"mse_mpa": None, "mse_wob_mpa": None, "mse_rotary_mpa": None, "mse_rows": int(ok.sum())}
    axial = float(np.sum(w[ok] * dz[ok])) / (area * foot)
    rotary = float(np.sum(om[ok] * tq[ok] * dt[ok])) / (area * foot)
    return {"mse_mpa": (axial + rotary) / 1e6, "mse_wob_mpa": axial / 1e6, "mse_rotary_mpa": rotary / 1e6,
            "mse_rows": int(ok.sum()), "bit_diameter_m": bit_diameter}


def reduce_sections(log: Log, sections: list[Section], baseline: str | None = None, *, bit_diameter: float | None = None,
                    on_bottom_tolerance: float = ON_BOTTOM_TOLERANCE_M, wob_threshold: float = WOB_THRESHOLD_N) -> list[dict]:
    """Per-section statistics (see the module doc and docs/field.md), in
    drilling units. A section's ROP is its footage over its on-bottom time
    (``rop_mean_m_per_h``; the arithmetic mean of the ROP samples is
    ``rop_sample_mean_m_per_h``); ``drilling_hours`` is that on-bottom time.
    With ``bit_diameter`` (m) and torque and rotary speed in the log, the
    mechanical specific energy and its WOB and rotary parts."""
    check_options(bit_diameter, on_bottom_tolerance, wob_threshold)
    check_sections(sections, log)
    if baseline is not None and baseline not in [s.name for s in sections]:
        raise InputError(f"baseline `{baseline}` is not a section; sections are {[s.name for s in sections]}")
    inc = increments(log, on_bottom_tolerance, wob_threshold)
    last_base = max(s.base for s in sections)
    kw, kr = REPORT["wob"][0], REPORT["rop"][0]
    rows = []
    for s in sections:
        m = _section_rows(inc, s, last_base)
        if not m.any():
            raise InputError(f"section `{s.name}` ({s.top}–{s.base} m) holds no log row")
        use = m & inc.use
        if not use.any():
            raise InputError(f"section `{s.name}` ({s.top}–{s.base} m): no on-bottom row "
                             f"(bit within {on_bottom_tolerance} m of hole depth and WOB above {wob_threshold / 1e3:g} kN)")
        dz, dt = _footage_time(inc, s, m, log)
        foot, hours = float(dz.sum()), float(dt.sum()) / 3600
        if not hours > 0 or not foot > 0:
            what = "no valid ROP sample" if log.index == "depth" else "no footage drilled on bottom"
            raise InputError(f"section `{s.name}` ({s.top}–{s.base} m): {what}, so no ROP")
        n_w, wm, ws = _stats(log.curves["wob"][use], s.name, "WOB")
        rop = foot / hours / 3600
        row = {
            "name": s.name,
            "method": s.method,
            "top_m": s.top,
            "base_m": s.base,
            "length_m": s.base - s.top,
            "index": log.index,
            "samples": int(m.sum()),
            "samples_wob": n_w,
            "wob_mean_kn": wm * kw,
            "wob_std_kn": ws * kw,
            "wob_cv": ws / wm if wm != 0 else float("inf"),
            "footage_m": foot,
            "drilling_hours": hours,
            "rop_mean_m_per_h": rop * kr,
        }
        if "rop" in log.curves and np.isfinite(log.curves["rop"][use]).any():
            n_r, rm, rs = _stats(log.curves["rop"][use], s.name, "ROP")
            row |= {"samples_rop": n_r, "rop_sample_mean_m_per_h": rm * kr, "rop_std_m_per_h": rs * kr}
        if log.index == "depth":
            row["rop_invalid_rows"] = int((m & ~inc.rop_valid).sum())
        else:
            off = m & ~inc.use
            t = log.time
            step = np.zeros(len(t))
            step[:-1] = np.diff(t)
            row |= {"on_bottom_rows": int(use.sum()), "off_bottom_rows": int(off.sum()),
                    "off_bottom_hours": float(step[off].sum()) / 3600}
        for extra in ("torque", "rpm", "hookload"):
            if extra in log.curves and np.isfinite(log.curves[extra][use]).any():
                _, em, es = _stats(log.curves[extra][use], s.name, extra)
                f, unit = REPORT[extra]
                key = {"kN.m": "kn_m", "rpm": "rpm", "kN": "kn"}[unit]
                row[f"{extra}_mean_{key}"] = em * f
                row[f"{extra}_std_{key}"] = es * f
        if bit_diameter is not None:
            if "torque" in log.curves and "rpm" in log.curves:
                row |= _mse(log, use, dz, dt, bit_diameter)
            else:
                missing = [c for c in ("torque", "rpm") if c not in log.curves]
                row |= {"mse_mpa": None, "mse_note": f"no {' and '.join(missing)} curve: MSE needs torque and rotary speed"}
        rows.append(row)
    _enhance(rows, baseline)
    return rows


def rolling(log: Log, window: float = STAND_M, step: float | None = None, *, on_bottom_tolerance: float = ON_BOTTOM_TOLERANCE_M,
            wob_threshold: float = WOB_THRESHOLD_N) -> dict[str, np.ndarray]:
    """Moving-window statistics against depth: for windows of ``window`` m
    centred every ``step`` m (default a quarter window), the mean and σ of
    WOB and torque over the rows that count (on-bottom rows of a time log)
    and the ROP as footage over on-bottom time; drilling units. A window with
    no row gives NaN there."""
    if not (math.isfinite(window) and window > 0):
        raise InputError(f"invalid input `window` = {window} m: a finite number > 0")
    step = window / 4 if step is None else step
    if not (math.isfinite(step) and step > 0):
        raise InputError(f"invalid input `step` = {step} m: a finite number > 0")
    check_options(None, on_bottom_tolerance, wob_threshold)
    inc = increments(log, on_bottom_tolerance, wob_threshold)
    order = np.argsort(inc.z, kind="stable")
    z = inc.z[order]
    keep = np.isfinite(z)
    order, z = order[keep], z[keep]
    lo_z, hi_z = float(z[0]), float(z[-1])
    if hi_z - lo_z <= window:
        centres = np.array([0.5 * (lo_z + hi_z)])
    else:
        centres = np.arange(lo_z + window / 2, hi_z - window / 2 + 1e-9 * window, step)
    a = np.searchsorted(z, centres - window / 2, side="left")
    b = np.searchsorted(z, centres + window / 2, side="left")

    def csum(x: np.ndarray) -> np.ndarray:
        return np.concatenate([[0.0], np.cumsum(x)])

    def win(x: np.ndarray) -> np.ndarray:
        c = csum(x)
        return c[b] - c[a]

    out = {"depth_m": centres, "window_m": np.full(len(centres), window)}
    foot, t = win(inc.dz[order]), win(inc.dt[order])
    with np.errstate(divide="ignore", invalid="ignore"):
        out["rop_m_per_h"] = np.where(t > 0, foot / np.where(t > 0, t, 1.0), np.nan) * REPORT["rop"][0]
    use = inc.use[order]
    for curve, key in (("wob", "wob"), ("torque", "torque")):
        if curve not in log.curves:
            continue
        v = log.curves[curve][order]
        ok = use & np.isfinite(v)
        ref = float(np.mean(v[ok])) if ok.any() else 0.0
        x = np.where(ok, v - ref, 0.0)
        n, s1, s2 = win(ok.astype(float)), win(x), win(x * x)
        with np.errstate(divide="ignore", invalid="ignore"):
            mean = np.where(n > 0, s1 / np.where(n > 0, n, 1.0), np.nan)
            var = np.where(n > 1, (s2 - n * mean ** 2) / np.where(n > 1, n - 1, 1.0), np.nan)
        f, unit = REPORT[curve]
        u = {"kN": "kn", "kN.m": "kn_m"}[unit]
        out[f"{key}_mean_{u}"] = (mean + ref) * f
        out[f"{key}_std_{u}"] = np.sqrt(np.clip(var, 0.0, None)) * f
        if curve == "wob":
            out["samples"] = n
    return out


def _enhance(rows: list[dict], baseline: str | None) -> None:
    base = next((r for r in rows if r["name"] == baseline), rows[0])
    for r in rows:
        r["rop_enhancement_pct"] = 100.0 * (r["rop_mean_m_per_h"] / base["rop_mean_m_per_h"] - 1.0)
        r["wob_mean_change_pct"] = 100.0 * (r["wob_mean_kn"] / base["wob_mean_kn"] - 1.0)
        r["wob_std_change_pct"] = 100.0 * (r["wob_std_kn"] / base["wob_std_kn"] - 1.0) if base["wob_std_kn"] else float("nan")
        r["baseline"] = base["name"]


#: Paper Table 6 (Well T1), summary values as published: these are not a log.
TABLE6 = [
    {"name": "conventional", "method": "conventional double-stabiliser BHA", "top_m": 2612.0, "base_m": 2850.0,
     "wob_mean_kn": 115.27, "wob_std_kn": 22.97, "rop_mean_m_per_h": 1.77},
    {"name": "turbine", "method": "turbine drill", "top_m": 2850.0, "base_m": 3207.0,
     "wob_mean_kn": 49.95, "wob_std_kn": 11.21, "rop_mean_m_per_h": 2.25},
    {"name": "composite-impactor", "method": "composite impactor", "top_m": 3207.0, "base_m": 3569.0,
     "wob_mean_kn": 49.42, "wob_std_kn": 9.81, "rop_mean_m_per_h": 3.51},
]


def reference_table(baseline: str = "conventional") -> list[dict]:
    """Table 6 as section rows, with every derived quantity computed (not typed in)."""
    rows = []
    for r in TABLE6:
        row = dict(r)
        row["source"] = "Zhang et al. 2023, Table 6 (published summary values, not a log)"
        row["length_m"] = row["base_m"] - row["top_m"]
        row["wob_cv"] = row["wob_std_kn"] / row["wob_mean_kn"]
        row["drilling_hours"] = row["length_m"] / row["rop_mean_m_per_h"]
        row["samples"] = None
        rows.append(row)
    if baseline not in [r["name"] for r in rows]:
        raise InputError(f"baseline `{baseline}` is not a Table 6 section: {[r['name'] for r in rows]}")
    _enhance(rows, baseline)
    return rows


def reductions(rows: list[dict], test: str, against: str) -> dict:
    """Changes of section ``test`` against ``against`` (percent)."""
    by = {r["name"]: r for r in rows}
    for n in (test, against):
        if n not in by:
            raise InputError(f"section `{n}` not found; sections are {sorted(by)}")
    a, b = by[test], by[against]
    return {
        "test": test,
        "against": against,
        "wob_mean_pct": 100 * (a["wob_mean_kn"] / b["wob_mean_kn"] - 1),
        "wob_std_pct": 100 * (a["wob_std_kn"] / b["wob_std_kn"] - 1),
        "wob_cv_pct": 100 * (a["wob_cv"] / b["wob_cv"] - 1),
        "rop_mean_pct": 100 * (a["rop_mean_m_per_h"] / b["rop_mean_m_per_h"] - 1),
    }


def _by(rows: list[dict], name: str) -> dict:
    return next((r for r in rows if r["name"] == name), {})


def _mse_pct(rows: list[dict], test: str, against: str) -> float | None:
    """Change of the field MSE of ``test`` against ``against`` (percent), when both have one."""
    a, b = _by(rows, test).get("mse_mpa"), _by(rows, against).get("mse_mpa")
    return 100.0 * (a / b - 1.0) if a is not None and b else None


def compare(field_rows: list[dict], test: str, against: str, static: dict, impact: dict) -> list[dict]:
    """One table: the field's reductions (``test`` against ``against``) beside
    the simulated ones (cutting summary ``impact`` against ``static``)."""
    red = reductions(field_rows, test, against)

    def pct(key: str) -> float | None:
        a, b = impact.get(key), static.get(key)
        if a is None or b is None or b == 0:
            return None
        return 100.0 * (a / b - 1.0)

    rows = [
        {"quantity": "mean WOB / mean thrust", "field_pct": red["wob_mean_pct"], "simulated_pct": pct("thrust_mean"), "simulated_key": "thrust_mean"},
        {"quantity": "std WOB / std thrust", "field_pct": red["wob_std_pct"], "simulated_pct": pct("thrust_std"), "simulated_key": "thrust_std"},
        {"quantity": "CV of WOB / CV of thrust", "field_pct": red["wob_cv_pct"],
         "simulated_pct": (100 * ((impact["thrust_std"] / impact["thrust_mean"]) / (static["thrust_std"] / static["thrust_mean"]) - 1)
                           if all(k in d for d in (impact, static) for k in ("thrust_std", "thrust_mean")) else None),
         "simulated_key": "thrust_std/thrust_mean"},
        {"quantity": "std of cutter velocity v_cx", "field_pct": None, "simulated_pct": pct("vcx_std"), "simulated_key": "vcx_std"},
        {"quantity": "stick-slip severity", "field_pct": None, "simulated_pct": pct("stick_slip_severity"), "simulated_key": "stick_slip_severity"},
        {"quantity": "MSE", "field_pct": _mse_pct(field_rows, test, against), "simulated_pct": pct("mse_pa"), "simulated_key": "mse_pa",
         "field_mpa": {n: _by(field_rows, n).get("mse_mpa") for n in (test, against)},
         "simulated_mpa": {k: (d.get("mse_pa") / 1e6 if d.get("mse_pa") is not None else None) for k, d in (("impact", impact), ("static", static))}},
        {"quantity": "ROP / mean depth of cut", "field_pct": red["rop_mean_pct"], "simulated_pct": pct("mean_depth_m"), "simulated_key": "mean_depth_m"},
    ]
    for r in rows:
        r["field"] = f"{test} vs {against}"
        r["simulation"] = "impact case vs static case"
    return rows
