"""The paper's claims and the verdicts on them: one verdict per claim of the
report, each computed from the numbers with its reason; the section-4 cutting
claims themselves are judged in :mod:`pebbledem.cutting.claims`."""

from __future__ import annotations

from ..cutting.claims import LOW_CONTACT_FRACTION, MIN_ROCKS, MSE_CLAIM, TOO_FEW, cutting_claims, describe
from ..stats import verdict

__all__ = ["cutting_claims", "describe", "verdicts", "PAPER_FIELD", "FIELD_TOLERANCE_PCT", "LOW_CONTACT_FRACTION", "MSE_CLAIM"]

#: The field reductions the paper reports (section 5, composite impactor
#: against the conventional BHA), percent.
PAPER_FIELD = {"wob_mean_pct": -57.13, "wob_std_pct": -57.29, "rop_mean_pct": 98.31}
#: Percentage points a reduction may differ from the paper's and count as
#: reproduced: Table 6 prints two decimals, which moves the ratios by a few
#: hundredths of a point.
FIELD_TOLERANCE_PCT = 0.05


def _low_contact_note(cuts: list[dict]) -> str:
    """The sentence naming the cuts of a claim that barely touched the rock."""
    if not cuts:
        return ""
    each = ", ".join(f"{c['case']} rock {c['seed']}: {100 * c['contact_fraction']:.1f}% of the records, "
                     f"{c['mse_pa'] / 1e6:.3g} MPa" for c in cuts)
    return (f". On the rock in under {100 * LOW_CONTACT_FRACTION:.0f}% of the records ({each}): the MSE of such a cut "
            "is the work over a sliver of swept rock, ill-conditioned, and can carry its case's mean")


def _too_few_note(c: dict) -> str:
    """The sentence of a claim judged on fewer than MIN_ROCKS rocks."""
    if c.get("verdict") != TOO_FEW:
        return ""
    return (f". On {c['rocks']} rocks, below the {MIN_ROCKS} a verdict needs: the interval rule alone says "
            f"{c['rule_verdict']}")


def _null_note(null: dict, claim: str) -> str:
    """The sentence of the rule's false-positive rate on the null for ``claim``."""
    r = null.get("claims", {}).get(claim)
    if r is None:
        return ""
    return (f". On the null (case labels permuted within the {null['rocks']} rocks, {null['permutations']} "
            f"permutations) the rule decides this claim {100 * r['decided']:.0f}% of the time")


def _contact_note(c: dict) -> str:
    """Every case's share of records with the cutter on the rock."""
    cf = c.get("contact_fraction") or {}
    if not any(x is not None for x in cf.values()):
        return ""
    return ". Cutter on the rock: " + ", ".join(f"{k} {100 * x:.0f}%" for k, x in cf.items() if x is not None)


def _cutting_verdicts(stage: dict, model: str) -> list[dict]:
    """The section-4 claims of one cutting stage, each with its model."""
    null = stage.get("null") or {}
    return [{"claim": c["claim"], "model": model, "paper": f"holds (section 4): {c['direction']}", "ours": describe(c),
             "verdict": c["verdict"],
             "reason": "paired by rock; reproduced when the interval excludes 0 in the paper's direction, "
                       "contradicted when it excludes 0 the other way, else inconclusive (docs/paper.md)"
                       + _too_few_note(c) + _null_note(null, c["claim"]) + _contact_note(c)
                       + _low_contact_note(c.get("low_contact", []))} for c in stage.get("claims", [])]


#: The simulated field claims: (claim, the T-4 vs T-1 change it judges, the
#: paper's direction, the field figure beside it).
FIELD_SIMULATION = [
    ("simulation: impacts reduce thrust fluctuation as the field reduces σ(WOB)", "thrust_std", -1, "wob_std_pct"),
    ("simulation: impacts reduce the WOB fluctuation at the bit as the field reduces σ(WOB)", "force_y_std_n", -1,
     "wob_std_pct"),
    ("simulation: impacts raise the rate of penetration (mean depth of cut) as the field's ROP", "mean_depth_m", +1,
     "rop_mean_pct"),
]


def _pct(e: dict) -> str:
    return f"{e['mean']:+.3g}% [{e['lo']:+.3g}, {e['hi']:+.3g}]"


def _field_simulation_verdict(got: dict, model: str) -> list[dict]:
    """The simulated changes (T-4 against T-1) of one model beside the
    field's: a verdict per claim of :data:`FIELD_SIMULATION` whose change was
    recorded; none without T-1 and T-4 on two rocks."""
    ens = got.get("impact_vs_static") or {}
    out = []
    for claim, key, direction, field_key in FIELD_SIMULATION:
        e = ens.get(f"{key}_change_pct")
        if e is None:
            continue
        extra = (f", mean thrust {_pct(ens['thrust_mean_change_pct'])}" if key == "thrust_std" and "thrust_mean_change_pct" in ens
                 else f", mean WOB at the bit {_pct(ens['mean_force_y_n_change_pct'])}"
                 if key == "force_y_std_n" and "mean_force_y_n_change_pct" in ens else "")
        out.append({"claim": claim, "model": model,
                    "paper": f"{PAPER_FIELD[field_key]:+.2f}% (field)" + (f", mean WOB {PAPER_FIELD['wob_mean_pct']:+.2f}%"
                                                                           if field_key == "wob_std_pct" else ""),
                    "ours": f"{_pct(e)}{extra} (T-4 vs T-1, {100 * e['level']:.0f}% intervals over {e['n']} rocks)",
                    "verdict": verdict(e, direction) if e["n"] >= MIN_ROCKS else TOO_FEW,
                    "reason": f"the sign of the change, paired by rock: reproduced when its interval lies "
                              f"{'below' if direction < 0 else 'above'} 0, contradicted on the other side, else inconclusive"
                              + ("" if e["n"] >= MIN_ROCKS else f"; {e['n']} rocks, below the {MIN_ROCKS} a verdict needs")
                              + "; which simulated figure stands for which field one: docs/field.md"})
    if not out and got.get("compare"):
        row = next(x for x in got["compare"] if x["quantity"].startswith("std WOB"))
        sim = row["simulated_pct"]
        out.append({"claim": FIELD_SIMULATION[0][0], "model": model, "paper": f"{row['field_pct']:+.1f}% (field)",
                    "ours": "n/a" if sim is None else f"{sim:+.1f}% (T-4 vs T-1, one rock)", "verdict": "inconclusive",
                    "reason": "one rock per case: a verdict needs an interval over at least two rocks"})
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
    from . import CUT_STAGES

    for st, model in CUT_STAGES.items():
        v.extend(_cutting_verdicts(res.get(st, {}), model))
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
    # A field stage run before the models were named holds the paper's model's alone.
    models = fl.get("models") or {"paper": {"compare": fl.get("compare"), "impact_vs_static": fl.get("impact_vs_static")}}
    for model, got in models.items():
        v.extend(_field_simulation_verdict(got, model))
    return v
