"""The paper's claims and the verdicts on them: the section-4 cutting claims
judged on ensembles of rocks (reproduced, contradicted, inconclusive from
intervals, :mod:`pebbledem.stats`), and one verdict per claim of the report,
each computed from the numbers with its reason."""

from __future__ import annotations

import numpy as np

from ..stats import Estimate, estimate, paired, verdict

__all__ = ["cutting_claims", "describe", "verdicts", "PAPER_FIELD", "FIELD_TOLERANCE_PCT", "LOW_CONTACT_FRACTION"]

#: The field reductions the paper reports (section 5, composite impactor
#: against the conventional BHA), percent.
PAPER_FIELD = {"wob_mean_pct": -57.13, "wob_std_pct": -57.29, "rop_mean_pct": 98.31}
#: Percentage points a reduction may differ from the paper's and count as
#: reproduced: Table 6 prints two decimals, which moves the ratios by a few
#: hundredths of a point.
FIELD_TOLERANCE_PCT = 0.05


#: The claims whose estimates are labelled by case alone (their metric is
#: the claim's): named once for :func:`cutting_claims` and :func:`describe`.
EVERY_CASE_STICKS = "every case shows stick-slip (v_cx = 0 moments)"
T4_LEAST_STICK = "T-4 has the least stick-slip"
T4_SMALLEST_THRUST_STD = "T-4 has the smallest thrust fluctuation"
MSE_CLAIM = "horizontal impact lowers MSE more than vertical impact (T-3 < T-2)"

#: Share of the measuring window's records below which a cut counts as
#: barely touching the rock: its MSE (the work over the swept volume)
#: divides by a sliver of rock, and one such cut can carry a case's mean
#: (the full run's T-4 on rock 5: 0.6% of the records on the rock, 488 MPa
#: against a median of 4.2; docs/cutting.md). Such cuts are named beside
#: the MSE claim; the claim itself is judged on every rock.
LOW_CONTACT_FRACTION = 0.05


def _sign_claim(claim: str, estimates: dict[str, Estimate], direction: int, combine: str, numbers: dict) -> dict:
    """A claim about the sign of one or more paired differences: each judged by
    :func:`pebbledem.stats.verdict`; ``combine`` = ``all`` (every difference
    must be reproduced; any contradicted contradicts) or ``any`` (one
    reproduced suffices; all contradicted contradict)."""
    each = {k: verdict(e, direction) for k, e in estimates.items()}
    vs = list(each.values())
    if combine == "all":
        v = "reproduced" if all(x == "reproduced" for x in vs) else "contradicted" if "contradicted" in vs else "inconclusive"
    else:
        v = "reproduced" if "reproduced" in vs else "contradicted" if all(x == "contradicted" for x in vs) else "inconclusive"
    return {"claim": claim, "verdict": v, "each": each, "estimates": estimates, "numbers": numbers,
            "direction": "> 0" if direction > 0 else "< 0"}


def cutting_claims(by_rock: dict[str, list[dict]]) -> list[dict]:
    """The paper's section-4 claims (SPEC 7) judged on ensembles: ``by_rock``
    maps a case (T-1 … T-4) to its runs' summaries, one per rock (``seed``).
    Case differences are paired by rock; each claim is reproduced,
    contradicted or inconclusive by the interval rule of
    :mod:`pebbledem.stats`. Fewer than two rocks in any case: no claims
    (an interval needs two; never a verdict on one rock)."""
    names = ("T-1", "T-2", "T-3", "T-4")
    if not all(k in by_rock for k in names) or min(len(by_rock[k]) for k in names) < 2:
        return []
    val = {k: {r["seed"]: r for r in by_rock[k]} for k in names}

    def per(case: str, key: str) -> dict:
        return {s: r[key] for s, r in val[case].items()}

    def diff(a: str, b: str, key: str) -> Estimate:
        return paired(per(a, key), per(b, key), f"{b} - {a} {key}")

    def means(key: str) -> dict:
        return {k: float(np.mean(list(per(k, key).values()))) for k in names}

    out = []
    sticks = {k: estimate(per(k, "stick_fraction_cutter").values(), f"{k} stick_fraction_cutter") for k in names}
    each = {k: "reproduced" if e["lo"] > 0 else "contradicted" if e["hi"] == 0 else "inconclusive" for k, e in sticks.items()}
    vs = list(each.values())
    out.append({"claim": EVERY_CASE_STICKS,
                "verdict": "reproduced" if all(x == "reproduced" for x in vs) else "contradicted" if "contradicted" in vs else "inconclusive",
                "each": each, "estimates": sticks, "numbers": means("stick_fraction_cutter"), "direction": "> 0 in every case"})
    out.append(_sign_claim(T4_LEAST_STICK, {f"{k} - T-4": diff("T-4", k, "stick_slip_severity") for k in names[:3]},
                           +1, "all", means("stick_slip_severity")))
    out.append(_sign_claim(T4_SMALLEST_THRUST_STD, {f"{k} - T-4": diff("T-4", k, "thrust_std") for k in names[:3]},
                           +1, "all", means("thrust_std")))
    out.append(_sign_claim("vertical impact alone can worsen the vibration (T-2 vs T-1)",
                           {f"T-2 - T-1 {k}": diff("T-1", "T-2", k) for k in ("vcx_std", "vcy_std")}, +1, "any",
                           {k: means(k) for k in ("vcx_std", "vcy_std")}))
    if all(r["mse_pa"] is not None for k in ("T-2", "T-3") for r in val[k].values()):
        mse = _sign_claim(MSE_CLAIM, {"T-3 - T-2 mse_pa": diff("T-2", "T-3", "mse_pa")}, -1, "all", means("mse_pa"))
        # Summaries written before the contact share was recorded have none: not flagged.
        mse["low_contact"] = [{"case": k, "seed": s, "contact_fraction": r["contact_fraction"], "mse_pa": r["mse_pa"]}
                              for k in ("T-2", "T-3") for s, r in sorted(val[k].items())
                              if r.get("contact_fraction", 1.0) < LOW_CONTACT_FRACTION]
        out.append(mse)
    out.append(_sign_claim("horizontal impact raises the depth of cut more than vertical (T-3 > T-2)",
                           {"T-3 - T-2 mean_depth_m": diff("T-2", "T-3", "mean_depth_m")}, +1, "all", means("mean_depth_m")))
    return out


#: The summary keys the claims compare: the name people read, the factor
#: from SI to the unit shown, and that unit.
METRICS = {"stick_fraction_cutter": ("stick fraction", 1.0, ""), "stick_slip_severity": ("severity", 1.0, ""),
           "thrust_std": ("σ thrust", 1e-3, " kN"), "vcx_std": ("σ v_cx", 1.0, " m/s"), "vcy_std": ("σ v_cy", 1.0, " m/s"),
           "mse_pa": ("MSE", 1e-6, " MPa"), "mean_depth_m": ("depth", 1e3, " mm")}
#: The metric of the claims whose estimates are labelled by case alone.
_CLAIM_METRIC = {EVERY_CASE_STICKS: "stick_fraction_cutter", T4_LEAST_STICK: "stick_slip_severity",
                 T4_SMALLEST_THRUST_STD: "thrust_std"}


def describe(c: dict) -> str:
    """One line of a cutting claim's numbers for people: each estimate's mean
    and interval in the metric's unit (kN, MPa, mm, m/s), 3 significant
    figures, the metric named as people read it ("T-3 − T-2 depth")."""
    first = next(iter(c["estimates"].values()))
    parts = []
    for k, e in c["estimates"].items():
        key = next((m for m in METRICS if k.endswith(" " + m)), None)
        label = k[: -len(key) - 1] if key else k
        key = key or _CLAIM_METRIC.get(c["claim"])
        name, f, unit = METRICS[key] if key else ("", 1.0, "")
        s = "+" if " - " in label else ""  # a difference shows its sign
        label = f"{label} {name}".strip().replace(" - ", " − ")
        parts.append(f"{label}: {e['mean'] * f:{s}.3g} [{e['lo'] * f:{s}.3g}, {e['hi'] * f:{s}.3g}]{unit}")
    return f"{'; '.join(parts)} ({100 * first['level']:.0f}% intervals over {first['n']} rocks)"


def _low_contact_note(cuts: list[dict]) -> str:
    """The sentence naming the cuts of a claim that barely touched the rock."""
    if not cuts:
        return ""
    each = ", ".join(f"{c['case']} rock {c['seed']}: {100 * c['contact_fraction']:.1f}% of the records, "
                     f"{c['mse_pa'] / 1e6:.3g} MPa" for c in cuts)
    return (f". On the rock in under {100 * LOW_CONTACT_FRACTION:.0f}% of the records ({each}): the MSE of such a cut "
            "is the work over a sliver of swept rock, ill-conditioned, and can carry its case's mean")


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
    fitted = "calibrated" in str(res.get("study", {}).get("interface", ""))
    circular = (" The interface is calibrated to the paper's two 40% values on full-size cores (docs/ucs.md), so at 40% "
                "this is a check of that calibration at this size, not a prediction; the other contents are.") if fitted else ""
    if "E_change_pct_at_40" in tr:
        v.append({"claim": "E rises about linearly with gravel content (+87.86% at 40%)", "paper": "+87.86%",
                  "ours": f"{tr['E_change_pct_at_40']:+.1f}% (linear fit R² {tr['E_linear_fit_r2']:.2f})",
                  "verdict": "reproduced" if tr["verdict_E"] == "reproduced" and abs(tr["E_change_pct_at_40"] - 87.86) < 40 else "partly" if tr["verdict_E"] == "reproduced" else "not",
                  "reason": "sign and linearity of the trend; magnitude depends on the gravel/matrix stiffness contrast of the presets "
                            "and on the interface." + circular})
        v.append({"claim": "peak strength dips then rises (+12.41% at 40%)", "paper": "+12.41%", "ours": f"{tr['peak_change_pct_at_40']:+.1f}%, dips first: {tr['peak_dips_before_rising']}",
                  "verdict": {"reproduced": "reproduced", "partly": "partly"}.get(tr["verdict_peak"], "not"),
                  "reason": "mean of the seeds at each content." + circular})
    for c in res.get("cutting", {}).get("claims", []):
        v.append({"claim": c["claim"], "paper": f"holds (section 4): {c['direction']}", "ours": describe(c),
                  "verdict": c["verdict"],
                  "reason": "paired by rock; reproduced when the interval excludes 0 in the paper's direction, "
                            "contradicted when it excludes 0 the other way, else inconclusive (docs/cutting.md)"
                            + _low_contact_note(c.get("low_contact", []))})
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
    ens = fl.get("impact_vs_static") or {}
    if "thrust_std_change_pct" in ens:
        e, m = ens["thrust_std_change_pct"], ens["thrust_mean_change_pct"]
        field_std, field_mean = PAPER_FIELD["wob_std_pct"], PAPER_FIELD["wob_mean_pct"]
        v.append({"claim": "simulation: impacts reduce thrust fluctuation as the field reduces σ(WOB)",
                  "paper": f"σ(WOB) {field_std:+.2f}%, mean WOB {field_mean:+.2f}% (field)",
                  "ours": f"σ thrust {e['mean']:+.3g}% [{e['lo']:+.3g}, {e['hi']:+.3g}], mean thrust {m['mean']:+.3g}% "
                          f"[{m['lo']:+.3g}, {m['hi']:+.3g}] (T-4 vs T-1, {100 * e['level']:.0f}% intervals over {e['n']} rocks)",
                  "verdict": verdict(e, -1),
                  "reason": "the sign of the change of σ thrust, paired by rock: reproduced when its interval lies below 0, "
                            "contradicted above 0, else inconclusive"})
    elif fl.get("compare"):
        row = next(x for x in fl["compare"] if x["quantity"].startswith("std WOB"))
        sim = row["simulated_pct"]
        v.append({"claim": "simulation: impacts reduce thrust fluctuation as the field reduces σ(WOB)", "paper": f"{row['field_pct']:+.1f}% (field)",
                  "ours": "n/a" if sim is None else f"{sim:+.1f}% (T-4 vs T-1, one rock)",
                  "verdict": "inconclusive",
                  "reason": "one rock per case: a verdict needs an interval over at least two rocks"})
    return v
