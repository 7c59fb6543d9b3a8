"""Lab tests beyond UCS (issue 18): the Brazilian disc against the elastic
solution, the biaxial servo, the order of the strengths, the Mohr–Coulomb
fit, the tensile calibration stage and the refusals of bad input."""

from __future__ import annotations

import json
import math

import h5py
import numpy as np
import pytest

from pebbledem import InputError
from pebbledem.cli import main
from pebbledem.lab.biaxial import mohr_coulomb, run_biaxial, run_biaxial_series
from pebbledem.lab.brazilian import arc_load_stress, centre_average, cut_disc, disc_stress, run_brazilian
from pebbledem.lab.config import BiaxialConfig, BrazilianConfig, TensionConfig
from pebbledem.lab.tension import run_tension
from pebbledem.sample import SampleConfig, make_sample
from pebbledem.lab import UcsConfig, run_ucs

W = 0.025  # the small sample of these tests: 25 x 50 mm, 25 mm disc


@pytest.fixture(scope="module")
def small():
    return make_sample(SampleConfig(width=W, height=2 * W, seed=3))


def test_disc_solution_is_the_closed_form():
    """Point loads: the centre values 2/(πD), −6/(πD) and a traction-free rim;
    arc loads: Hondros's centre value (sin 2α − α)/α, per vertical resultant."""
    r = 0.5
    sx, sy, _ = disc_stress(np.array([0.0]), np.array([0.0]), r)
    assert sx[0] == pytest.approx(2 / (np.pi * 2 * r), rel=1e-12)
    assert sy[0] == pytest.approx(-6 / (np.pi * 2 * r), rel=1e-12)
    th = np.radians([20.0, 50.0, 110.0, 160.0, 200.0, 300.0])  # away from the load points at ±90°
    x, y = r * np.cos(th), r * np.sin(th)
    sx, sy, txy = disc_stress(x, y, r)
    srr = sx * np.cos(th) ** 2 + sy * np.sin(th) ** 2 + 2 * txy * np.sin(th) * np.cos(th)
    trt = (sy - sx) * np.sin(th) * np.cos(th) + txy * (np.cos(th) ** 2 - np.sin(th) ** 2)
    assert np.abs(srr).max() < 1e-9 and np.abs(trt).max() < 1e-9
    a = math.radians(10.0)
    sx, sy, _ = arc_load_stress(np.array([0.0]), np.array([0.0]), r, a)
    hondros = (math.sin(2 * a) - a) / a * (a / math.sin(a))  # Hondros's P is p·α·D·t, ours the vertical resultant
    assert sx[0] * np.pi * 2 * r / 2 == pytest.approx(hondros, rel=1e-3)
    fx, fy = centre_average(1e-3, a)
    assert fx == pytest.approx(hondros, rel=2e-3)


@pytest.mark.slow
def test_brazilian_centre_stress_matches_the_elastic_disc():
    """The DEM disc's average stress over the central circle (radius D/6),
    loaded to 25–50% of its peak, against the elastic disc's over the same
    circle: σ_y within 10%, σ_x within 20% (measured on a 50 mm disc: 0.99
    and 0.88; discreteness and compression-only unbonded contacts)."""
    r = run_brazilian(BrazilianConfig(diameter=0.03, seed=2), progress=False)
    s = r.summary
    assert s["elastic_records"] >= 10
    assert abs(s["centre_syy_over_elastic"] - 1) <= 0.10, s
    assert abs(s["centre_sxx_over_elastic"] - 1) <= 0.20, s
    assert s["bts_pa"] == pytest.approx(2 * s["peak_load_n"] / (np.pi * s["diameter_m"] * s["thickness_m"]))
    assert s["pattern"] in ("central splitting", "platen crushing", "mixed")


@pytest.mark.slow
def test_servo_holds_its_confinement(small):
    cfg = BiaxialConfig(width=W, height=2 * W, residual_strain=0.002)
    s = run_biaxial(cfg, 2e6, sample=small, progress=False).summary
    assert s["confinement_error_to_peak"] <= 0.01, s
    assert s["peak_strength_pa"] > 2e6 and s["reached_residual"]


@pytest.mark.slow
def test_strengths_fall_in_order(small):
    """BTS < UCS < biaxial peaks rising with σ3, and σ_t < UCS, on one sample.
    (Direct tension against the Brazilian value: the model gives σ_t > BTS,
    see docs/ucs.md; asserted here as measured so a change is seen.)"""
    ucs = run_ucs(UcsConfig(width=W, height=2 * W), sample=small, progress=False).summary["ucs_pa"]
    disc_sample = make_sample(SampleConfig(width=W, height=W, seed=3))
    bts = run_brazilian(BrazilianConfig(diameter=W), sample=disc_sample, progress=False).summary["bts_pa"]
    st = run_tension(TensionConfig(width=W, height=2 * W), sample=small, progress=False).summary["tensile_strength_pa"]
    series = run_biaxial_series(BiaxialConfig(width=W, height=2 * W, confinements=[1e6, 3e6], residual_strain=0.002),
                                sample=small, progress=False)
    peaks = series["peak_strengths_pa"]
    assert bts < ucs < peaks[0] < peaks[1]
    assert st < ucs
    assert 3 < ucs / bts < 12
    assert st > bts  # the 2D parallel bond's inversion (documented); flips if a flaw model lands


def test_mohr_coulomb_fit_recovers_c_and_phi():
    c, phi = 5e6, math.radians(35)
    n = (1 + math.sin(phi)) / (1 - math.sin(phi))
    s3 = np.array([1e6, 4e6, 8e6])
    fit = mohr_coulomb(s3, 2 * c * math.sqrt(n) + n * s3)
    assert fit["cohesion_pa"] == pytest.approx(c, rel=1e-9)
    assert fit["friction_angle_deg"] == pytest.approx(35.0, rel=1e-9)
    assert fit["r2"] == pytest.approx(1.0)
    with pytest.raises(InputError, match="at least 2 distinct"):
        mohr_coulomb([1e6], [2e7])


def test_bad_input_is_refused_before_work(small, tmp_path):
    with pytest.raises(InputError, match="larger than the sample"):
        cut_disc(small, 0.04)
    with pytest.raises(InputError, match="confinements"):
        BiaxialConfig(confinements=[0.0, 1e6]).validate()
    with pytest.raises(InputError, match="above the UCS's order"):
        run_biaxial_series(BiaxialConfig(confinements=[1e6, 80e6]), progress=False)
    with pytest.raises(InputError, match="grip_depth"):
        TensionConfig(height=0.02, grip_depth=0.01).validate()
    with pytest.raises(InputError, match="diameter"):
        BrazilianConfig(diameter=-1.0).validate()
    tiny = make_sample(SampleConfig(width=0.004, height=0.004, seed=1))
    with pytest.raises(InputError, match="at least 50"):
        cut_disc(tiny, 0.004)
    path = tmp_path / "s.h5"
    small.save(path)
    assert main(["brazilian", "--sample", str(path), "--diameter", "0.04", "--out", str(tmp_path / "b"), "--quiet"]) == 2
    assert not (tmp_path / "b").exists()


@pytest.mark.slow
def test_brazilian_command_writes_self_describing_files(tmp_path, capsys):
    out = tmp_path / "bz"
    assert main(["brazilian", "--diameter", "0.02", "--out", str(out), "--quiet"]) == 0
    s = json.loads(capsys.readouterr().out)
    for f in ("summary.json", "curve.csv", "brazilian.h5", "curve.png", "failure.png"):
        assert (out / f).exists(), f
    with h5py.File(out / "brazilian.h5") as h:
        assert h.attrs["units_system"] == "SI" and h.attrs["kind"] == "brazilian"
        assert h["curve/load"].attrs["units"] == "N"
        assert json.loads(h.attrs["inputs"])["diameter"] == 0.02
    assert s["bts_pa"] > 0 and (out / "vtk").is_dir()


@pytest.mark.slow
def test_calibration_reports_an_unreachable_tensile_ratio(tmp_path):
    """UCS/BTS = 40 is far beyond a 2D parallel-bonded disk packing: the
    stage tries ρ = c̄/σ̄_c at its bounds and says so, with the closest."""
    from pebbledem.calibrate import RHO_MAX, RHO_MIN, Targets, calibrate, load_targets

    t = Targets("tiny-t", 30e6, 7e9, 0.2, "sandstone", bts_pa=0.75e6)
    r = calibrate(t, tmp_path, trial_width=0.015, full_width=0.015, max_trials=2, full_iterations=0, tensile_trials=5,
                  progress=False)
    tr = r["tensile"]
    assert tr["key"] == "bts_pa" and not tr["converged"]
    assert not tr["reachable"] and "did not reach" in tr["note"]
    assert sorted(e["rho"] for e in tr["evaluations"])[::2] == pytest.approx([RHO_MIN, RHO_MAX])
    assert tr["ratios_reached"][1] < 20 and tr["closest"]["ucs_over_tensile"] == pytest.approx(tr["ratios_reached"][1])
    hist = json.loads((tmp_path / "history.json").read_text())["trials"]
    assert any(row["kind"] == "tensile" for row in hist)
    f = tmp_path / "t.toml"
    f.write_text('[target]\nucs_mpa = 30\nyoungs_modulus_gpa = 7\npoisson_ratio = 0.2\nbts_mpa = "three"\n')
    with pytest.raises(InputError, match="bts_mpa"):
        load_targets(str(f))
    f.write_text("[target]\nucs_mpa = 30\nyoungs_modulus_gpa = 7\npoisson_ratio = 0.2\nbts_mpa = 3\ntensile_mpa = 2\n")
    with pytest.raises(InputError, match="one tensile target"):
        load_targets(str(f))
    f.write_text("[target]\nucs_mpa = 30\nyoungs_modulus_gpa = 7\npoisson_ratio = 0.2\nbts_mpa = 40\n")
    with pytest.raises(InputError, match="bts_pa"):
        load_targets(str(f))


def test_a_larger_sample_is_cut_to_the_specimen(small):
    from pebbledem.lab.common import specimen

    cut = specimen(TensionConfig(), small, 0.02, 0.04, "the tension sample")
    p, r = cut.positions, cut.radii
    assert 0 < len(r) < len(small.radii)
    assert np.all(np.abs(p[:, 0] - W / 2) + r <= 0.01 + 1e-12) and np.all(np.abs(p[:, 1] - W) + r <= 0.02 + 1e-12)
    assert len(cut.bonds) and cut.bonds.max() < len(r)
    # every bond kept joins the same two disks as in the sample
    keep = np.flatnonzero((np.abs(small.positions[:, 0] - W / 2) + small.radii <= 0.01) & (np.abs(small.positions[:, 1] - W) + small.radii <= 0.02))
    old = {tuple(b) for b in small.bonds.tolist()}
    assert all((keep[i], keep[j]) in old for i, j in cut.bonds.tolist())
    assert specimen(TensionConfig(), small, W, 2 * W, "the tension sample") is small
    with pytest.raises(InputError, match="larger than the sample"):
        specimen(TensionConfig(), small, 0.03, 0.04, "the tension sample")
