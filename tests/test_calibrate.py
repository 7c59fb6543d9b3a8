"""Calibration: the search loop on tiny samples, its files, bad targets."""

import json

import pytest

import pebbledem as pd
from pebbledem.calibrate import TARGETS, Targets, calibrate, load_targets


@pytest.mark.slow
def test_calibration_moves_towards_the_target_and_writes_its_files(tmp_path):
    t = Targets("tiny-calibrated", 30e6, 7e9, 0.2, "sandstone")
    r = calibrate(t, tmp_path, trial_width=0.015, full_width=0.015, max_trials=3, full_iterations=0, progress=False)
    h = json.loads((tmp_path / "history.json").read_text())["trials"]
    assert len(h) == r["trials"] >= 2
    first, last = h[0]["errors"], h[-1]["errors"]
    # The proportional updates shrink the E and UCS errors from Table 2's start.
    assert abs(last["youngs_modulus"]) < abs(first["youngs_modulus"])
    m = pd.resolve(str(tmp_path / "tiny-calibrated.toml"))
    assert m.name == "tiny-calibrated" and m.emod != pd.preset("sandstone").emod
    assert set(r) >= {"verified", "verified_errors", "verified_within_tolerance", "poisson_ratio_within_tolerance", "note"}


def test_targets_from_table1_and_files(tmp_path):
    assert TARGETS["sandstone"].ucs_pa == 33.10e6 and TARGETS["gravel"].youngs_modulus_pa == 70.47e9
    p = tmp_path / "t.toml"
    p.write_text('[target]\nname = "x"\nucs_mpa = 50\nyoungs_modulus_gpa = 10\npoisson_ratio = 0.25\n')
    assert load_targets(str(p)).ucs_pa == 50e6
    p.write_text('[target]\nucs_mpa = -5\nyoungs_modulus_gpa = 10\npoisson_ratio = 0.25\n')
    with pytest.raises(pd.InputError, match="ucs_pa"):
        load_targets(str(p))
    with pytest.raises(pd.InputError, match="unknown calibration target"):
        load_targets("granite")


def test_toughness_targets_are_read_and_checked(tmp_path):
    # The tough sandstone's K_Ic (Zhang 2002 from the calibrated BTS); a
    # file's `k_ic_mpa_sqrt_m` or `gf_j_per_m2`, not both, in range.
    assert TARGETS["sandstone-tough"].k_ic_pa == 0.78e6 and TARGETS["sandstone"].k_ic_pa is None
    p = tmp_path / "t.toml"
    base = '[target]\nucs_mpa = 50\nyoungs_modulus_gpa = 10\npoisson_ratio = 0.25\n'
    p.write_text(base + "k_ic_mpa_sqrt_m = 0.9\n")
    t = load_targets(str(p))
    assert t.k_ic_pa == pytest.approx(0.9e6) and t.table()["k_ic_pa_sqrt_m"] == pytest.approx(0.9e6)
    p.write_text(base + "gf_j_per_m2 = 120\n")
    assert load_targets(str(p)).gf == 120.0
    for extra, says in (("k_ic_mpa_sqrt_m = 0.9\ngf_j_per_m2 = 120\n", "both"), ("k_ic_mpa_sqrt_m = -1\n", "k_ic_mpa_sqrt_m"),
                        ("gf_j_per_m2 = -3\n", "gf_j_per_m2")):
        p.write_text(base + extra)
        with pytest.raises(pd.InputError, match=says):
            load_targets(str(p))


def test_calibration_takes_the_spread_and_rolling_resistance_of_its_start(tmp_path):
    """The spread and the rolling coefficient are inputs of a calibration:
    they come with the start material, stay through every trial and are
    written into the calibrated material."""
    start = tmp_path / "start.toml"
    start.write_text('[spread]\nbase = "sandstone"\npb_ten_cv = 0.25\npb_coh_cv = 0.15\nrr_fric = 0.2\n')
    t = Targets("spread-calibrated", 9e6, 4e9, 0.2, f"{start}:spread")
    calibrate(t, tmp_path / "out", trial_width=0.008, full_width=0.008, max_trials=1, full_iterations=0, progress=False)
    m = pd.resolve(str(tmp_path / "out" / "spread-calibrated.toml"))
    assert (m.pb_ten_cv, m.pb_coh_cv, m.rr_fric) == (0.25, 0.15, 0.2)


def test_the_verification_meets_the_mean_over_its_rocks(tmp_path):
    """With `verify_seeds` the full-size verification is the mean over those
    rocks: the report's verified UCS and E are the means of its rocks' own."""
    import statistics

    t = Targets("mean-calibrated", 9e6, 4e9, 0.2, "sandstone")
    r = calibrate(t, tmp_path / "out", trial_width=0.008, full_width=0.008, max_trials=1, full_iterations=0,
                  progress=False, verify_seeds=[1, 2])
    assert r["verify_seeds"] == [1, 2] and [x["seed"] for x in r["verified_by_seed"]] == [1, 2]
    for k in ("ucs_pa", "youngs_modulus_pa"):
        vals = [x[k] for x in r["verified_by_seed"]]
        assert vals[0] != vals[1]  # two rocks, two results
        assert r["verified"][k] == statistics.fmean(vals)
    with pytest.raises(pd.InputError, match="verify_seeds"):
        calibrate(t, tmp_path / "bad", verify_seeds=[1, 1], progress=False)
