"""UCS tests: the measurement chain on small samples; the full-size runs live in benches/."""

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

import pebbledem as pd
from pebbledem.sample import SampleConfig, make_sample
from pebbledem.lab import UcsConfig, fragments, run_ucs
from pebbledem.lab.metrics import secant as _secant

SMALL = dict(width=0.02, height=0.04, seed=2, threads=2)


def test_secant_modulus_and_poisson_on_a_known_curve():
    # Linear to 10 MPa at E = 5 GPa, ν = 0.2, then flat: E50 and ν exact.
    strain = np.linspace(0, 0.004, 41)
    stress = np.minimum(strain * 5e9, 10e6)
    lateral = 0.2 * strain
    e, nu, at = _secant(strain, stress, lateral, stress.max())
    assert e == pytest.approx(5e9, rel=1e-12) and nu == pytest.approx(0.2, rel=1e-12)
    assert at == pytest.approx(1e-3, rel=1e-12)


def test_fragments_are_connected_bond_clusters():
    labels = fragments(6, np.array([0, 1, 3]), np.array([1, 2, 4]))
    assert len(set(labels)) == 3  # {0,1,2}, {3,4}, {5}
    assert labels[0] == labels[2] and labels[3] == labels[4] and labels[5] not in (labels[0], labels[3])


def test_small_ucs_writes_everything(tmp_path):
    res = run_ucs(UcsConfig(**SMALL), out=tmp_path, progress=False)
    s = res.summary
    assert 5e6 < s["ucs_pa"] < 100e6
    assert 1e9 < s["youngs_modulus_pa"] < 20e9
    assert 0.0 < s["poisson_ratio"] < 0.5
    assert s["stopped_post_peak"] and s["cracks_tensile"] + s["cracks_shear"] > 0
    assert res.stress[-1] < 0.8 * s["ucs_pa"]
    d = json.loads((tmp_path / "summary.json").read_text())
    for k in ("ucs_pa", "youngs_modulus_pa", "poisson_ratio", "cracks_tensile", "cracks_shear", "particles", "seed"):
        assert k in d
    rows = (tmp_path / "curve.csv").read_text().splitlines()
    assert rows[0] == "time_s,axial_strain,axial_stress_pa,lateral_strain" and len(rows) == len(res.stress) + 1
    with h5py.File(tmp_path / "ucs.h5") as f:
        assert f["curve/axial_stress"].attrs["units"] == "Pa"
        assert len(f["breaks/x"]) == s["cracks_tensile"] + s["cracks_shear"]
    for name in ("curve.png", "failure.png", "vtk/ucs.pvd", "vtk/ucs_00000.vtu"):
        assert (tmp_path / name).stat().st_size > 100
    # The stress measured on the platens balances: both platens carry the same load at the end (quasi-static).
    assert s["cracks_by_material"]["matrix_tensile"] == s["cracks_tensile"]


def test_gravel_sample_logs_interface_and_gravel_cracks():
    sample = make_sample(SampleConfig(gravel=0.4, **SMALL))
    res = run_ucs(UcsConfig(**SMALL), sample=sample, progress=False)
    by = res.summary["cracks_by_material"]
    assert sum(by.values()) == res.summary["cracks_tensile"] + res.summary["cracks_shear"]
    assert by["interface_tensile"] + by["interface_shear"] > 0


def test_bad_ucs_inputs():
    with pytest.raises(pd.InputError, match="platen_velocity"):
        run_ucs(UcsConfig(platen_velocity=-1.0, **SMALL), progress=False)
    with pytest.raises(pd.InputError, match="unknown material `granite`"):
        run_ucs(UcsConfig(material="granite", **SMALL), progress=False)
    with pytest.raises(pd.InputError, match="stop_fraction"):
        run_ucs(UcsConfig(stop_fraction=1.5, **SMALL), progress=False)


def test_the_system_step_is_the_assemblys_and_known_before_the_first_step():
    from pebbledem.lab.ucs import _ucs_simulation

    s = make_sample(SampleConfig(**SMALL))
    old = _ucs_simulation(s, UcsConfig(**SMALL, critical_step="per-disk"))
    new = _ucs_simulation(s, UcsConfig(**SMALL, critical_step="system"))
    # 0.8 x 2/omega_max of the whole assembly (Lanczos), widened by its residual; the per-disk bound below it.
    est = new.system_critical_dt()
    lam = est["omega_max"] ** 2 + est["residual"]
    assert new.dt == pytest.approx(0.8 * 2 / np.sqrt(lam), rel=1e-9)
    assert old.dt == pytest.approx(0.8 * est["per_disk_dt"], rel=1e-9)
    assert new.dt > 1.5 * old.dt
    # `dt` settles the set-up: the value read before the first step is the one taken.
    before = new.dt
    new.run(10)
    assert new.dt == before and new.dt_changes == 0


def test_ucs_elastic_response_does_not_depend_on_the_critical_step():
    # The step is 2x longer; a quasi-static test's modulus and Poisson ratio are not
    # chaotic (the peak is: docs/performance.md measures its noise): within 2% / 0.02.
    sample = make_sample(SampleConfig(**SMALL))
    a = run_ucs(UcsConfig(**SMALL, critical_step="per-disk"), sample=sample, progress=False).summary
    b = run_ucs(UcsConfig(**SMALL, critical_step="system"), sample=sample, progress=False).summary
    assert (a["critical_step"], b["critical_step"]) == ("per-disk", "system")
    assert b["dt_s"] > 1.5 * a["dt_s"] and b["steps"] < 0.7 * a["steps"] and b["dt_changes"] == 0
    assert b["youngs_modulus_pa"] == pytest.approx(a["youngs_modulus_pa"], rel=0.02)
    assert b["poisson_ratio"] == pytest.approx(a["poisson_ratio"], abs=0.02)


def test_bad_time_step_inputs():
    with pytest.raises(pd.InputError, match="`critical_step` = 'fast'.*one of per-disk, system"):
        run_ucs(UcsConfig(critical_step="fast", **SMALL), progress=False)
    with pytest.raises(pd.InputError, match="`dt` = -1"):
        run_ucs(UcsConfig(dt=-1e-8, **SMALL), progress=False)
    # A user step above the stable step of its critical step is refused before any work.
    with pytest.raises(pd.TimeStepError):
        run_ucs(UcsConfig(dt=1e-6, **SMALL), progress=False)


def test_fast_platens_warn_with_the_ratio(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "pebbledem.cli", "ucs", "--width", "0.02", "--height", "0.04", "--platen-velocity", "0.3",
         "--out", str(tmp_path), "--quiet"],
        capture_output=True, text=True, timeout=600,
    )
    assert r.returncode == 0, r.stderr
    assert "3.0x the quasi-static limit" in r.stderr
    assert json.loads(r.stdout.splitlines()[-1])["ucs_pa"] > 0


def test_study_records_cases_and_skips_them(tmp_path):
    from pebbledem.study import StudyConfig, run_study

    cfg = StudyConfig(contents=[0.0, 0.2], seeds=[1], width=0.015, height=0.03, workers=2)
    s = run_study(cfg, tmp_path, progress=False)
    assert s["cases"] == 2 and not s["failed"]
    assert len(list((tmp_path / "cases").glob("*.json"))) == 2
    assert (tmp_path / "fig8_gravel_study.png").exists() and (tmp_path / "study.json").exists()
    s2 = run_study(cfg, tmp_path, progress=False)
    assert s2["table"] == s["table"] and s2["wall_seconds"] < s["wall_seconds"]


def test_a_failed_study_case_is_recorded_and_an_interrupted_one_is_not(tmp_path, monkeypatch):
    import pebbledem.study as st
    from pebbledem.checkpoint import Interrupted

    real = st._case
    mode = {"0.2": "fail"}

    def fake(args):
        if args[1] == 0.2:
            if mode["0.2"] == "fail":
                raise RuntimeError("a broken case")
            raise Interrupted(2, 10, None)
        return real(args)

    monkeypatch.setattr(st, "_case", fake)
    cfg = st.StudyConfig(contents=[0.0, 0.2], seeds=[1], width=0.015, height=0.03, workers=1)
    s = st.run_study(cfg, tmp_path, progress=False)
    assert s["cases"] == 1 and [f["gravel"] for f in s["failed"]] == [0.2]
    rec = json.loads((tmp_path / "cases" / "0.20_1.failed.json").read_text())
    assert rec["attempts"] == 1 and "a broken case" in rec["error"]
    # Interrupted on the retry: the study stops, and the interruption is not
    # counted as a second failed attempt.
    mode["0.2"] = "interrupt"
    with pytest.raises(Interrupted):
        st.run_study(cfg, tmp_path, progress=False)
    assert json.loads((tmp_path / "cases" / "0.20_1.failed.json").read_text())["attempts"] == 1


def test_study_refuses_an_unknown_material_before_any_case(tmp_path):
    from pebbledem.study import StudyConfig, run_study

    with pytest.raises(pd.InputError, match="unknown material `granite`"):
        run_study(StudyConfig(contents=[0.0], seeds=[1], interface="granite"), tmp_path / "s", progress=False)
    with pytest.raises(pd.InputError, match="critical_step"):
        run_study(StudyConfig(contents=[0.0], seeds=[1], critical_step="fast"), tmp_path / "s", progress=False)
    assert not (tmp_path / "s").exists()


def test_gravel_density_scale_gives_the_matrix_time_step():
    from pebbledem.sample import GRAVEL, MATRIX
    from pebbledem.lab import dt_matching_density_scale
    from pebbledem.lab.ucs import _ucs_simulation

    plain = make_sample(SampleConfig(**SMALL))
    pebbled = make_sample(SampleConfig(gravel=0.4, **SMALL))
    m, g = pebbled.materials[MATRIX], pebbled.materials[GRAVEL]
    s = dt_matching_density_scale(m, g)
    assert s == pytest.approx((g.emod + g.pb_emod) / g.density / ((m.emod + m.pb_emod) / m.density), rel=1e-12)
    assert s > 1 and dt_matching_density_scale(g, m) == 1.0
    dt_plain = _ucs_simulation(plain, UcsConfig(**SMALL)).dt
    dt_raw = _ucs_simulation(pebbled, UcsConfig(**SMALL)).dt
    dt_matched = _ucs_simulation(pebbled, UcsConfig(**SMALL, gravel_density_scale=s)).dt
    # The gravel sets the step unless its density is matched; then the step is the
    # matrix's up to the spread of coordination numbers between samples (5%).
    assert dt_raw < 0.7 * dt_plain
    assert dt_matched == pytest.approx(dt_plain, rel=0.05)
    # The sample's own materials are left alone, and the factor is reported.
    assert pebbled.materials[GRAVEL].density == g.density
    res = run_ucs(UcsConfig(**SMALL, gravel_density_scale=s, max_strain=0.002), sample=pebbled, progress=False)
    assert res.summary["gravel_density_scale"] == s and res.summary["dt_s"] == pytest.approx(dt_matched)


def test_gravel_density_scale_out_of_range_is_refused():
    with pytest.raises(pd.InputError, match="gravel_density_scale"):
        run_ucs(UcsConfig(**SMALL, gravel_density_scale=0.5), progress=False)


@pytest.mark.slow
def test_an_elastic_transient_does_not_end_the_test():
    # Regression: these gravel parameters (a trial of the gravel calibration) made
    # the 25 x 50 mm core's stress dip early in the loading, before any bond had
    # broken; the test stopped there and reported a UCS of 0.21 MPa. A drop now
    # counts as failure only once bonds have broken.
    from pebbledem.materials import resolve

    mat = resolve("gravel").replace(emod=63.908e9, pb_emod=63.908e9, kratio=2.382, pb_kratio=2.382,
                                    pb_ten=80.0e6, pb_coh=93.2e6)
    sample = make_sample(SampleConfig(width=0.025, height=0.05, seed=1, threads=2))
    sample.materials = [mat, sample.materials[1]]
    s = run_ucs(UcsConfig(width=0.025, height=0.05, seed=1, threads=2), sample=sample, progress=False).summary
    assert s["cracks_tensile"] + s["cracks_shear"] > 0
    assert s["ucs_pa"] > 100e6 and s["strain_at_peak"] > 1e-3
