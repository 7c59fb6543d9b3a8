"""The matrix-gravel interface as a material of its own (issue 19): refused
when tougher than both neighbours, recorded in summaries, calibrated to the
gravel study's changes, and the bounds the study draws."""

from __future__ import annotations

import json

import pytest

from pebbledem import InputError
from pebbledem.interface import InterfaceTargets, calibrate_interface, load_interface_targets
from pebbledem.materials import check_interface, resolve
from pebbledem.sample import SampleConfig, make_sample
from pebbledem.study import StudyConfig, reuss, run_study, voigt


def test_an_interface_tougher_than_both_neighbours_needs_the_flag(tmp_path):
    m, g = resolve("sandstone"), resolve("gravel")
    strong = m.replace(name="strong", pb_coh=2 * g.pb_coh)
    with pytest.raises(InputError, match="pb_coh .* above both .*allow-strong-interface"):
        check_interface(strong, m, g)
    check_interface(strong, m, g, allow=True)
    check_interface(m.replace(emod=0.5 * (m.emod + g.emod)), m, g)  # between the two: fine
    f = tmp_path / "i.toml"
    f.write_text("[strong]\nbase = \"sandstone\"\nemod_gpa = 500\n")
    with pytest.raises(InputError, match="emod"):
        make_sample(SampleConfig(width=0.01, height=0.01, gravel=0.2, interface=str(f)))
    s = make_sample(SampleConfig(width=0.01, height=0.01, gravel=0.2, interface=str(f), allow_strong_interface=True))
    assert s.interface.emod == pytest.approx(500e9) and s.report["interface"] == "strong"


def test_the_interface_is_recorded_in_the_ucs_summary():
    from pebbledem.lab import UcsConfig, run_ucs

    s = run_ucs(UcsConfig(width=0.01, height=0.02, gravel=0.2, interface="gravel"), progress=False).summary
    assert s["interface"]["name"] == "gravel" and s["interface"]["emod"] == resolve("gravel").emod


def test_voigt_and_reuss_bound_the_modulus():
    assert voigt(8.39e9, 71.18e9, 0.4) == pytest.approx(0.6 * 8.39e9 + 0.4 * 71.18e9)
    r = reuss(8.39e9, 71.18e9, 0.4)
    assert r == pytest.approx(1 / (0.6 / 8.39e9 + 0.4 / 71.18e9))
    assert 100 * (r / 8.39e9 - 1) == pytest.approx(54.5, abs=0.05)  # the issue rounds it to +55% at 40%


def test_interface_targets_are_checked(tmp_path):
    t = load_interface_targets("interface")
    assert (t.e_change_pct, t.peak_change_pct, t.content) == (87.86, 12.41, 0.4)
    f = tmp_path / "t.toml"
    f.write_text('[interface_target]\ne_change_pct = "a lot"\n')
    with pytest.raises(InputError, match="e_change_pct"):
        load_interface_targets(str(f))
    f.write_text("[interface_target]\nseeds = [1, 2]\n")
    with pytest.raises(InputError, match="at least 3"):
        load_interface_targets(str(f))
    f.write_text("[interface_target]\nstiffness = 3\n")
    with pytest.raises(InputError, match="unknown keys"):
        load_interface_targets(str(f))


def test_a_study_folder_is_reused_only_with_the_same_inputs(tmp_path):
    cfg = StudyConfig(contents=[0.0], seeds=[1], width=0.01, height=0.02, workers=1)
    run_study(cfg, tmp_path, progress=False)
    with pytest.raises(InputError, match="interface"):
        run_study(StudyConfig(contents=[0.0], seeds=[1], width=0.01, height=0.02, workers=1, interface="gravel"), tmp_path, progress=False)


@pytest.mark.slow
def test_interface_calibration_moves_towards_its_targets(tmp_path):
    """On 15 x 30 mm cores two evaluations: the second, stiffer and stronger
    interface (the targets ask for more than the matrix's values give) raises
    the E change; history and report are written."""
    t = InterfaceTargets(e_change_pct=150.0, peak_change_pct=40.0, width=0.015, seeds=(1, 2, 3))
    r = calibrate_interface(t, tmp_path, max_iterations=2, workers=2, progress=False)
    h = json.loads((tmp_path / "history.json").read_text())["evaluations"]
    assert len(h) == 2 and h[1]["stiffness_factor"] > 1 and h[1]["strength_factor"] > 1
    assert h[1]["e_change_pct"] > h[0]["e_change_pct"]
    assert r["evaluations"] == 2 and (tmp_path / "interface-calibrated.toml").exists()
    m = resolve(str(tmp_path / "interface-calibrated.toml"))
    check_interface(m, resolve(t.matrix), resolve(t.gravel_material))  # within the neighbours


def test_the_study_and_the_cutting_rocks_use_the_shipped_interface():
    from pebbledem.cutting.config import CutConfig
    from pebbledem.materials import PRESETS

    assert "interface-calibrated" in PRESETS  # python/pebbledem/data/interface-calibrated.toml ships
    assert StudyConfig().interface == CutConfig().interface == "interface-calibrated"
    i, m, g = resolve("interface-calibrated"), resolve("sandstone-calibrated"), resolve("gravel-calibrated")
    check_interface(i, m, g)
    assert m.emod < i.emod < g.emod and m.pb_ten < i.pb_ten < g.pb_ten
