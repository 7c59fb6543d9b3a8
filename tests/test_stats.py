"""Ensemble statistics and the verdict rule of the cutting claims (issue 15)."""

import numpy as np
import pytest

import pebbledem as pd
from pebbledem.cutting.claims import cutting_claims
from pebbledem.stats import estimate, paired, verdict


def test_bootstrap_interval_of_the_mean_is_deterministic_and_covers_like_a_90_percent_interval():
    x = [1.0, 2.0, 4.0, 3.0, 5.0]
    a, b = estimate(x), estimate(x)
    assert a == b  # fixed generator: a rerun gives the same interval
    assert a["lo"] < a["mean"] == 3.0 < a["hi"] and a["std"] == pytest.approx(np.std(x, ddof=1)) and a["n"] == 5
    # Coverage on normal samples of 8: the percentile bootstrap of the mean
    # undercovers a little at small n; between 75% and 97% of 400 intervals
    # must hold the true mean (a 90% interval would hold 360).
    rng = np.random.default_rng(3)
    hits = sum(1 for _ in range(400) if (lambda e: e["lo"] <= 0.0 <= e["hi"])(estimate(rng.normal(0.0, 1.0, 8))))
    assert 300 <= hits <= 388, hits


def test_an_interval_needs_two_rocks():
    with pytest.raises(pd.InputError, match="needs at least 2 rocks"):
        estimate([1.0], "T-1 vcx_std")
    with pytest.raises(pd.InputError, match="T-1 vcx_std"):
        estimate([1.0, float("nan")], "T-1 vcx_std")


def test_pairing_by_rock_removes_the_common_spread():
    # Rocks differ by a lot, the cases by a little on every rock: unpaired the
    # interval of the difference spans zero, paired it does not.
    a = {1: 10.0, 2: 20.0, 3: 30.0, 4: 40.0}
    b = {k: v + 1.0 + 0.1 * k for k, v in a.items()}
    d = paired(a, b)
    assert d["rocks"] == [1, 2, 3, 4] and d["lo"] > 0 and verdict(d, +1) == "reproduced" and verdict(d, -1) == "contradicted"
    ua, ub = estimate(a.values()), estimate(b.values())
    assert ua["hi"] > ub["lo"]  # the unpaired intervals overlap
    assert verdict(estimate([-1.0, 1.0, 0.5]), +1) == "inconclusive"


def _rocks(values: dict[str, list[float]], key: str) -> dict[str, list[dict]]:
    base = {"stick_fraction_cutter": 0.1, "stick_slip_severity": 1.0, "thrust_std": 1.0, "vcx_std": 1.0, "vcy_std": 1.0,
            "mse_pa": 1.0, "mean_depth_m": 1.0}
    return {c: [base | {"seed": s + 1, key: v} for s, v in enumerate(vs)] for c, vs in values.items()}


def test_claims_follow_the_interval_rule():
    # T-4's severity below every other case on every rock: reproduced.
    r = _rocks({"T-1": [2.0, 2.2, 2.1, 2.3, 1.9], "T-2": [2.5, 2.4, 2.6, 2.5, 2.7], "T-3": [1.6, 1.5, 1.7, 1.6, 1.4],
                "T-4": [1.0, 1.1, 0.9, 1.0, 1.2]}, "stick_slip_severity")
    v = {c["claim"]: c for c in cutting_claims(r)}
    assert v["T-4 has the least stick-slip"]["verdict"] == "reproduced" and v["T-4 has the least stick-slip"]["rocks"] == 5
    # T-3 below T-4 on every rock: contradicted.
    r = _rocks({"T-1": [2.0, 2.2, 2.1, 2.3, 1.9], "T-2": [2.5, 2.4, 2.6, 2.5, 2.7], "T-3": [0.5, 0.6, 0.4, 0.5, 0.6],
                "T-4": [1.0, 1.1, 0.9, 1.0, 1.2]}, "stick_slip_severity")
    assert {c["claim"]: c for c in cutting_claims(r)}["T-4 has the least stick-slip"]["verdict"] == "contradicted"
    # A difference whose sign changes from rock to rock: inconclusive.
    r = _rocks({"T-1": [2.0, 0.2, 2.1, 0.3, 2.2], "T-2": [2.5, 2.4, 2.6, 2.5, 2.7], "T-3": [1.6, 1.5, 1.7, 1.6, 1.4],
                "T-4": [1.0, 1.1, 0.9, 1.0, 1.2]}, "stick_slip_severity")
    assert {c["claim"]: c for c in cutting_claims(r)}["T-4 has the least stick-slip"]["verdict"] == "inconclusive"
    # No rock of T-2 ever sticks: "every case sticks" is contradicted.
    r = _rocks({"T-1": [0.1, 0.2, 0.1, 0.1, 0.2], "T-2": [0.0] * 5, "T-3": [0.1, 0.1, 0.2, 0.1, 0.3],
                "T-4": [0.1, 0.3, 0.2, 0.2, 0.1]}, "stick_fraction_cutter")
    assert {c["claim"]: c for c in cutting_claims(r)}["every case shows stick-slip (v_cx = 0 moments)"]["verdict"] == "contradicted"
    # One rock: no verdicts at all.
    assert cutting_claims(_rocks({k: [1.0] for k in ("T-1", "T-2", "T-3", "T-4")}, "thrust_std")) == []


def test_below_five_rocks_a_claim_gets_no_verdict():
    # Three rocks whose differences share a sign: the rule alone says
    # reproduced (as it would by chance one time in four), the verdict is
    # "too few rocks"; every case's contact share rides along.
    from pebbledem.cutting.claims import MIN_ROCKS, T4_LEAST_STICK, TOO_FEW

    r = _rocks({"T-1": [2.0, 2.2, 2.1], "T-2": [2.5, 2.4, 2.6], "T-3": [1.6, 1.5, 1.7], "T-4": [1.0, 1.1, 0.9]}, "stick_slip_severity")
    for k, rocks in r.items():
        for x in rocks:
            x["contact_fraction"] = 0.5 if k == "T-4" else 0.8
    c = {x["claim"]: x for x in cutting_claims(r)}[T4_LEAST_STICK]
    assert (c["verdict"], c["rule_verdict"], c["rocks"]) == (TOO_FEW, "reproduced", 3) and MIN_ROCKS == 5
    assert c["contact_fraction"] == pytest.approx({"T-1": 0.8, "T-2": 0.8, "T-3": 0.8, "T-4": 0.5})
    from pebbledem.paper.claims import verdicts

    v = {x["claim"]: x for x in verdicts({"cutting": {"claims": [c]}})}[T4_LEAST_STICK]
    assert v["verdict"] == TOO_FEW and "the interval rule alone says reproduced" in v["reason"]
    assert "Cutter on the rock: T-1 80%, T-2 80%, T-3 80%, T-4 50%" in v["reason"]


def test_the_fast_interval_is_the_bootstrap_interval():
    rng = np.random.default_rng(11)
    for n in (2, 3, 5, 8):
        for _ in range(20):
            x = rng.normal(0.0, 1.0, n)
            a, b = estimate(x), estimate(x, fast=True)
            assert a["lo"] == pytest.approx(b["lo"], rel=1e-12, abs=1e-15)
            assert a["hi"] == pytest.approx(b["hi"], rel=1e-12, abs=1e-15)
            assert a["mean"] == b["mean"] and a["std"] == b["std"]


def test_the_null_measures_the_rules_false_positive_rate():
    # Cases that do not differ (each rock's four values drawn from one
    # distribution, rocks apart): on the null (labels permuted within rocks)
    # a claim of one comparison is decided at least as often as chance alone
    # gives the rule (n differences sharing a sign, 2·2⁻ⁿ = 6.25% at n = 5)
    # and, the percentile bootstrap undercovering at five values, well more
    # (about 20% here), never near always.
    from pebbledem.cutting.claims import EVERY_CASE_STICKS, null_rates

    rng = np.random.default_rng(5)
    keys = ("stick_fraction_cutter", "stick_slip_severity", "thrust_std", "vcx_std", "vcy_std", "mse_pa", "mean_depth_m")
    r = {c: [{"seed": s, **{k: float(10 + s + rng.normal()) for k in keys}} for s in range(1, 6)] for c in ("T-1", "T-2", "T-3", "T-4")}
    null = null_rates(r)
    assert null["rocks"] == 5 and null["permutations"] == 400 and EVERY_CASE_STICKS not in null["claims"]
    depth = "horizontal impact raises the depth of cut more than vertical (T-3 > T-2)"
    one = null["claims"][depth]
    assert 0.0625 <= one["decided"] <= 0.35 and one["reproduced"] <= one["decided"], one
    assert null == null_rates(r)  # seeded: a rerun gives the same rates
    assert max(x["decided"] for x in null["claims"].values()) <= null["any_claim"] <= 1
    # A real effect (T-3 deeper than T-2 on every rock by far more than the
    # noise) is reproduced, and the permutations take it away: on the null
    # each rock's T-3 − T-2 has a random sign.
    for x in r["T-3"]:
        x["mean_depth_m"] += 20.0
    assert {c["claim"]: c for c in cutting_claims(r)}[depth]["verdict"] == "reproduced"
    assert null_rates(r, permutations=100)["claims"][depth]["decided"] <= 0.5


def test_mse_claim_names_the_cuts_that_barely_touched_the_rock():
    # A cut on the rock in under 5% of its records removes a sliver, and its
    # MSE is ill-conditioned: the claim names it (case, rock, share, MPa) and
    # the verdict's reason says so; the verdict itself uses every rock.
    from pebbledem.paper.claims import LOW_CONTACT_FRACTION, MSE_CLAIM, verdicts

    r = _rocks({"T-1": [5e6] * 3, "T-2": [6e6, 7e6, 8e6], "T-3": [4e6, 5e6, 488e6], "T-4": [5e6] * 3}, "mse_pa")
    for k, rocks in r.items():
        for x in rocks:
            x["contact_fraction"] = 0.2
    r["T-3"][2]["contact_fraction"] = 0.006
    c = {x["claim"]: x for x in cutting_claims(r)}[MSE_CLAIM]
    assert c["low_contact"] == [{"case": "T-3", "seed": 3, "contact_fraction": 0.006, "mse_pa": 488e6}]
    assert c["rule_verdict"] == "inconclusive", "rock 3's difference of +480 MPa is still counted"
    reason = {v["claim"]: v for v in verdicts({"cutting": {"claims": [c]}})}[MSE_CLAIM]["reason"]
    assert f"under {100 * LOW_CONTACT_FRACTION:.0f}% of the records (T-3 rock 3: 0.6% of the records, 488 MPa)" in reason
    # At the threshold, or without a recorded share: not named.
    r["T-3"][2]["contact_fraction"] = LOW_CONTACT_FRACTION
    del r["T-2"][0]["contact_fraction"]
    c = {x["claim"]: x for x in cutting_claims(r)}[MSE_CLAIM]
    assert c["low_contact"] == []
    assert "sliver" not in {v["claim"]: v for v in verdicts({"cutting": {"claims": [c]}})}[MSE_CLAIM]["reason"]
