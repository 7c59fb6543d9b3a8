"""The paper's section-4 cutting claims judged on ensembles of rocks:
each reproduced, contradicted or inconclusive from paired intervals
(:mod:`pebbledem.stats`), with a line of its numbers for people. Used by
``cases`` (and so ``paper``, ``optimise``); the report's verdicts
(:mod:`pebbledem.paper.claims`) build on them."""

from __future__ import annotations

import numpy as np

from ..stats import Estimate, estimate, paired, verdict

__all__ = ["cutting_claims", "describe", "null_rates", "EVERY_CASE_STICKS", "T4_LEAST_STICK", "T4_SMALLEST_THRUST_STD",
           "MSE_CLAIM", "LOW_CONTACT_FRACTION", "METRICS", "MIN_ROCKS", "TOO_FEW", "NULL_PERMUTATIONS"]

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
#: against a median of 4.2; docs/validation.md, "The study at full size"). Such cuts are named beside
#: the MSE claim; the claim itself is judged on every rock.
LOW_CONTACT_FRACTION = 0.05

#: Rocks below which a claim gets no verdict, only ``too few rocks`` (its
#: estimates and what the interval rule alone would say, ``rule_verdict``,
#: are kept): a percentile interval of n paired differences excludes zero
#: whenever all n share a sign, which chance alone gives 2·2⁻ⁿ of the time
#: (25% at n = 3, 6% at n = 5), and three-rock verdicts flipped against five
#: (docs/validation.md, "The ensemble study at quick size").
MIN_ROCKS = 5
#: The verdict of a claim judged on fewer than :data:`MIN_ROCKS` rocks.
TOO_FEW = "too few rocks"
#: Permutations of the null of :func:`null_rates` (a rate's standard error
#: at 10% is 1.5 points).
NULL_PERMUTATIONS = 400
#: The generator seed of those permutations (a rerun gives the same rates).
NULL_SEED = 20240671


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


def cutting_claims(by_rock: dict[str, list[dict]], fast: bool = False) -> list[dict]:
    """The paper's section-4 claims (SPEC 7) judged on ensembles: ``by_rock``
    maps a case (T-1 … T-4) to its runs' summaries, one per rock (``seed``).
    Case differences are paired by rock; each claim is reproduced,
    contradicted or inconclusive by the interval rule of
    :mod:`pebbledem.stats` on :data:`MIN_ROCKS` rocks or more, and
    ``too few rocks`` below (``rule_verdict``: the rule's alone; ``rocks``:
    the fewest an estimate of the claim had). Each claim carries every
    case's mean contact fraction (``contact_fraction``: the share of the
    measuring window's records with the cutter on the rock). Fewer than two
    rocks in any case: no claims (an interval needs two; never a verdict on
    one rock). ``fast``: the intervals as :func:`pebbledem.stats.estimate`'s
    ``fast`` computes them (for a null's thousands)."""
    names = ("T-1", "T-2", "T-3", "T-4")
    if not all(k in by_rock for k in names) or min(len(by_rock[k]) for k in names) < 2:
        return []
    val = {k: {r["seed"]: r for r in by_rock[k]} for k in names}

    def per(case: str, key: str) -> dict:
        return {s: r[key] for s, r in val[case].items()}

    def diff(a: str, b: str, key: str) -> Estimate:
        return paired(per(a, key), per(b, key), f"{b} - {a} {key}", fast=fast)

    def means(key: str) -> dict:
        return {k: float(np.mean(list(per(k, key).values()))) for k in names}

    out = []
    sticks = {k: estimate(per(k, "stick_fraction_cutter").values(), f"{k} stick_fraction_cutter", fast=fast) for k in names}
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
    # Summaries written before the contact share was recorded have none.
    contact = {k: (float(np.mean(v)) if (v := [r["contact_fraction"] for r in val[k].values() if "contact_fraction" in r])
                   else None) for k in names}
    for c in out:
        c["rocks"] = min(e["n"] for e in c["estimates"].values())
        c["rule_verdict"] = c["verdict"]
        if c["rocks"] < MIN_ROCKS:
            c["verdict"] = TOO_FEW
        c["contact_fraction"] = contact
    return out


def null_rates(by_rock: dict[str, list[dict]], permutations: int = NULL_PERMUTATIONS, seed: int = NULL_SEED) -> dict:
    """The verdict rule's false-positive rate on a null of the same rocks:
    the four cases' labels permuted within each rock (every rock's four
    cuts kept, which case each stands for drawn at random), so that no case
    differs from another but by chance, and every claim judged again by the
    interval rule (``rule_verdict``). Per claim the share of permutations
    that reproduce it and that decide it either way (``decided``: the
    false-positive rate of a verdict); ``any_claim``: the share in which at
    least one comparison is decided. "Every case shows stick–slip" is no
    comparison between cases (a permutation leaves its values) and has no
    null. Only rocks every case ran on count; fewer than two: ``{}``."""
    names = ("T-1", "T-2", "T-3", "T-4")
    if not all(k in by_rock for k in names):
        return {}
    val = {k: {r["seed"]: r for r in by_rock[k]} for k in names}
    rocks = sorted(set.intersection(*(set(v) for v in val.values())))
    if len(rocks) < 2:
        return {}
    rng = np.random.default_rng(seed)
    counts: dict[str, list[int]] = {}
    any_claim = 0
    for _ in range(permutations):
        perm: dict[str, list[dict]] = {k: [] for k in names}
        for s in rocks:
            for k, j in zip(names, rng.permutation(len(names))):
                perm[k].append(val[names[j]][s])
        decided = False
        for c in cutting_claims(perm, fast=True):
            if c["claim"] == EVERY_CASE_STICKS:
                continue
            n = counts.setdefault(c["claim"], [0, 0])
            n[0] += c["rule_verdict"] == "reproduced"
            n[1] += c["rule_verdict"] in ("reproduced", "contradicted")
            decided |= c["rule_verdict"] in ("reproduced", "contradicted")
        any_claim += decided
    return {"permutations": permutations, "rocks": len(rocks), "seed": seed,
            "claims": {k: {"reproduced": r / permutations, "decided": d / permutations} for k, (r, d) in counts.items()},
            "any_claim": any_claim / permutations}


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
