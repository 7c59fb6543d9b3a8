"""Section statistics of a log, the paper's Table 6 as reference rows, the
reductions between sections, and the field beside the simulation."""

from __future__ import annotations


import numpy as np

from .._core import InputError
from .log import REPORT, Log
from .sections import Section, check_sections

__all__ = ["reduce_sections", "TABLE6", "reference_table", "reductions", "compare"]


def _stats(values: np.ndarray, section: str, curve: str) -> tuple[int, float, float]:
    ok = np.isfinite(values)
    n = int(ok.sum())
    if n == 0:
        raise InputError(f"section `{section}`: no valid {curve} sample")
    v = values[ok]
    return n, float(v.mean()), float(v.std(ddof=1)) if n > 1 else 0.0


def reduce_sections(log: Log, sections: list[Section], baseline: str | None = None) -> list[dict]:
    """Per-section statistics (see module doc), in drilling units."""
    check_sections(sections, log)
    if baseline is not None and baseline not in [s.name for s in sections]:
        raise InputError(f"baseline `{baseline}` is not a section; sections are {[s.name for s in sections]}")
    last_base = max(s.base for s in sections)
    rows = []
    for s in sections:
        m = (log.depth >= s.top) & ((log.depth < s.base) | ((s.base == last_base) & (log.depth <= s.base)))
        if not m.any():
            raise InputError(f"section `{s.name}` ({s.top}–{s.base} m) holds no log row")
        n_w, wm, ws = _stats(log.curves["wob"][m], s.name, "WOB")
        n_r, rm, rs = _stats(log.curves["rop"][m], s.name, "ROP")
        if rm <= 0:
            raise InputError(f"section `{s.name}`: mean ROP {rm * 3600:.3g} m/h is not positive")
        kw, kr = REPORT["wob"][0], REPORT["rop"][0]
        row = {
            "name": s.name,
            "method": s.method,
            "top_m": s.top,
            "base_m": s.base,
            "length_m": s.base - s.top,
            "samples": int(m.sum()),
            "samples_wob": n_w,
            "samples_rop": n_r,
            "wob_mean_kn": wm * kw,
            "wob_std_kn": ws * kw,
            "wob_cv": ws / wm if wm != 0 else float("inf"),
            "rop_mean_m_per_h": rm * kr,
            "rop_std_m_per_h": rs * kr,
            "drilling_hours": (s.base - s.top) / rm / 3600,
        }
        for extra in ("torque", "rpm", "hookload"):
            if extra in log.curves and np.isfinite(log.curves[extra][m]).any():
                _, em, es = _stats(log.curves[extra][m], s.name, extra)
                f, unit = REPORT[extra]
                key = {"kN.m": "kn_m", "rpm": "rpm", "kN": "kn"}[unit]
                row[f"{extra}_mean_{key}"] = em * f
                row[f"{extra}_std_{key}"] = es * f
        rows.append(row)
    _enhance(rows, baseline)
    return rows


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
        {"quantity": "MSE", "field_pct": None, "simulated_pct": pct("mse_pa"), "simulated_key": "mse_pa"},
        {"quantity": "ROP / mean depth of cut", "field_pct": red["rop_mean_pct"], "simulated_pct": pct("mean_depth_m"), "simulated_key": "mean_depth_m"},
    ]
    for r in rows:
        r["field"] = f"{test} vs {against}"
        r["simulation"] = "impact case vs static case"
    return rows
