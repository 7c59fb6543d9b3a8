"""The paper's claims and the verdicts on them: the section-4 cutting claims
checked on a case table, and one verdict (reproduced, partly, not) per claim
of the report, each computed from the numbers with its reason."""

from __future__ import annotations

import json

__all__ = ["cutting_claims", "verdicts", "PAPER_FIELD", "FIELD_TOLERANCE_PCT"]

#: The field reductions the paper reports (section 5, composite impactor
#: against the conventional BHA), percent.
PAPER_FIELD = {"wob_mean_pct": -57.13, "wob_std_pct": -57.29, "rop_mean_pct": 98.31}
#: Percentage points a reduction may differ from the paper's and count as
#: reproduced: Table 6 prints two decimals, which moves the ratios by a few
#: hundredths of a point.
FIELD_TOLERANCE_PCT = 0.05


def cutting_claims(by: dict) -> list[dict]:
    """The paper's claims (SPEC 7) checked on our numbers."""
    out = []
    if all(k in by for k in ("T-1", "T-2", "T-3", "T-4")):
        t1, t2, t3, t4 = (by[k] for k in ("T-1", "T-2", "T-3", "T-4"))
        every = all(by[k]["stick_fraction_cutter"] > 0 for k in by)
        out.append({"claim": "every case shows stick-slip (v_cx = 0 moments)", "holds": every,
                    "numbers": {k: by[k]["stick_fraction_cutter"] for k in by}})
        least = min(by, key=lambda k: by[k]["stick_slip_severity"])
        out.append({"claim": "T-4 has the least stick-slip", "holds": least == "T-4",
                    "numbers": {k: by[k]["stick_slip_severity"] for k in by}})
        smooth = min(by, key=lambda k: by[k]["thrust_std"])
        out.append({"claim": "T-4 has the smallest thrust fluctuation", "holds": smooth == "T-4",
                    "numbers": {k: by[k]["thrust_std"] for k in by}})
        out.append({"claim": "vertical impact alone can worsen the vibration (T-2 vs T-1)",
                    "holds": t2["vcx_std"] > t1["vcx_std"] or t2["vcy_std"] > t1["vcy_std"],
                    "numbers": {"vcx_std": [t1["vcx_std"], t2["vcx_std"]], "vcy_std": [t1["vcy_std"], t2["vcy_std"]]}})
        if t3["mse_pa"] and t2["mse_pa"]:
            out.append({"claim": "horizontal impact lowers MSE more than vertical impact (T-3 < T-2)", "holds": t3["mse_pa"] < t2["mse_pa"],
                        "numbers": {"T-2": t2["mse_pa"], "T-3": t3["mse_pa"]}})
        out.append({"claim": "horizontal impact raises the depth of cut more than vertical (T-3 > T-2)",
                    "holds": t3["mean_depth_m"] > t2["mean_depth_m"], "numbers": {"T-2": t2["mean_depth_m"], "T-3": t3["mean_depth_m"]}})
    return out


def verdicts(res: dict) -> list[dict]:
    """A verdict per claim of the paper (reproduced, partly, not) from the stage results, with the reason."""
    v = []
    for r in res.get("ucs", {}).get("rows", []):
        if not r["material"].endswith("calibrated"):
            continue
        t = r["table1"]
        eu, ee = r["ucs_pa"] / t["ucs_pa"] - 1, r["youngs_modulus_pa"] / t["youngs_modulus_pa"] - 1
        en = r["poisson_ratio"] - t["poisson_ratio"]
        good = abs(eu) <= 0.05 and abs(ee) <= 0.05
        v.append({"claim": f"Table 1 {r['material']}: UCS, E, ν", "paper": f"{t['ucs_pa'] / 1e6:.2f} MPa, {t['youngs_modulus_pa'] / 1e9:.2f} GPa, {t['poisson_ratio']}",
                  "ours": f"{r['ucs_pa'] / 1e6:.2f} MPa, {r['youngs_modulus_pa'] / 1e9:.2f} GPa, {r['poisson_ratio']:.3f}",
                  "verdict": "reproduced" if good and abs(en) <= 0.03 else "partly" if good or abs(eu) <= 0.1 else "not",
                  "reason": f"errors UCS {100 * eu:+.1f}%, E {100 * ee:+.1f}%, ν {en:+.3f} (calibrated on the full 50 × 100 mm core; a quick run uses a 25 × 50 mm core)"})
    tr = res.get("study", {}).get("trends", {})
    if "E_change_pct_at_40" in tr:
        v.append({"claim": "E rises about linearly with gravel content (+87.86% at 40%)", "paper": "+87.86%",
                  "ours": f"{tr['E_change_pct_at_40']:+.1f}% (linear fit R² {tr['E_linear_fit_r2']:.2f})",
                  "verdict": "reproduced" if tr["verdict_E"] == "reproduced" and abs(tr["E_change_pct_at_40"] - 87.86) < 40 else "partly" if tr["verdict_E"] == "reproduced" else "not",
                  "reason": "sign and linearity of the trend; magnitude depends on the gravel/matrix stiffness contrast of the presets"})
        v.append({"claim": "peak strength dips then rises (+12.41% at 40%)", "paper": "+12.41%", "ours": f"{tr['peak_change_pct_at_40']:+.1f}%, dips first: {tr['peak_dips_before_rising']}",
                  "verdict": {"reproduced": "reproduced", "partly": "partly"}.get(tr["verdict_peak"], "not"),
                  "reason": "mean of the seeds at each content"})
    for c in res.get("cutting", {}).get("claims", []):
        v.append({"claim": c["claim"], "paper": "holds (section 4)", "ours": json.dumps(c["numbers"], default=float)[:160],
                  "verdict": "reproduced" if c["holds"] else "not", "reason": "our T-1…T-4 runs (see docs/paper.md for the settings)"})
    fl = res.get("field", {})
    if fl.get("reductions"):
        r = fl["reductions"][0]
        off = {k: r[k] - PAPER_FIELD[k] for k in PAPER_FIELD}
        worst = max(abs(x) for x in off.values())
        same_sign = all((r[k] > 0) == (PAPER_FIELD[k] > 0) for k in PAPER_FIELD)
        v.append({"claim": "field: mean WOB −57.13%, σ(WOB) −57.29%, ROP +98.31%", "paper": "−57.13%, −57.29%, +98.31%",
                  "ours": f"{r['wob_mean_pct']:+.2f}%, {r['wob_std_pct']:+.2f}%, {r['rop_mean_pct']:+.2f}%",
                  "verdict": "reproduced" if worst <= FIELD_TOLERANCE_PCT else "partly" if same_sign else "not",
                  "reason": f"reduced from the section values (largest difference from the paper's percentages "
                            f"{worst:.2f} points; {FIELD_TOLERANCE_PCT} allowed for the rounding of Table 6)"})
    if fl.get("compare"):
        row = next(x for x in fl["compare"] if x["quantity"].startswith("std WOB"))
        sim = row["simulated_pct"]
        v.append({"claim": "simulation: impacts reduce thrust fluctuation as the field reduces σ(WOB)", "paper": f"{row['field_pct']:+.1f}% (field)",
                  "ours": "n/a" if sim is None else f"{sim:+.1f}% (T-4 vs T-1)",
                  "verdict": "n/a" if sim is None else "reproduced" if sim < -20 else "partly" if sim < 0 else "not",
                  "reason": "same sign and order of magnitude counts as reproduced"})
    return v
