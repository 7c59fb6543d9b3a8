"""The axial drill-string stage of a cutter, against closed forms: the
static settlement under the hookload, a flight after a hit, and a cut on
it; bad inputs refused before work."""

import numpy as np
import pytest

import pebbledem as pd
from pebbledem.cutting import CutConfig, run_cut
from pebbledem.materials import preset

R = 0.5e-3
SQUARE = [(-1e-3, 0.0), (1e-3, 0.0), (1e-3, 2e-3), (-1e-3, 2e-3)]


def _cutter_on_a_disk(hook_force: float, m_axial: float, k_bit: float, c_bit: float, gap: float = 1e-7):
    """A 2 × 2 mm square body resting (a gap above) on one fixed disk, on an
    axial stage holding ``hook_force``."""
    sim = pd.Simulation([(0.0, -R - gap)], [R], [0], [preset("sandstone-tough")], local_damping=0.0)
    sim.set_fixed([0])
    body = sim.add_body(SQUARE, 0.01, dynamic=True)
    sim.set_body_impact(body, f_wob=hook_force)
    sim.set_body_axial(body, feed_rate=0.0, hook_force=hook_force, k_axial=0.0, c_axial=0.0, m_axial=m_axial,
                       k_bit_axial=k_bit, c_bit_axial=c_bit)
    sim.set_body_contact_damping(body, 0.5)
    return sim, body


def test_static_settlement_under_the_hookload():
    # At rest on the disk the rock carries the hookload and the bit stage is
    # compressed by F/k_bit (the mass and the cutter have stopped).
    # (the bit stage critically damped for the axial mass: it settles within
    # a few of its periods, 2π√(M/k) = 0.6 ms)
    f, k_bit, m_axial = 50.0, 1e7, 0.1
    sim, body = _cutter_on_a_disk(f, m_axial, k_bit, 2 * np.sqrt(k_bit * m_axial))
    while sim.time < 0.01:
        sim.run(2000)
    st = sim.body_state(body)
    assert st["contact_force"][1] == pytest.approx(f, rel=1e-3), st
    assert st["wob"] == pytest.approx(f, rel=1e-3), st
    assert st["axial_mass_disp"] - st["displacement"][1] * -1 == pytest.approx(f / k_bit, rel=1e-3), st
    assert abs(st["axial_mass_vel"]) < 1e-6 and abs(st["velocity"][1]) < 1e-6, st


def test_a_flight_after_a_hit_follows_the_closed_form():
    # Thrown up at v0 off the rock, the cutter and the axial mass (held
    # together by the stiff bit stage) fly against the hookload on the mass:
    # their centre at v0 − a t, a = F/(M + m), the cutter ringing about it
    # on the bit stage, v(t) = v0 − a t + (a/ω) sin ωt with
    # ω = √(k (1/M + 1/m)); the apex near v0/a.
    f, m_axial, v0 = 50.0, 2.0, 0.05
    sim = pd.Simulation([(0.0, -0.05)], [R], [0], [preset("sandstone-tough")], local_damping=0.0)
    sim.set_fixed([0])
    body = sim.add_body(SQUARE, 0.01, dynamic=True, velocity=(0.0, v0))
    sim.set_body_impact(body, f_wob=f)
    sim.set_body_axial(body, feed_rate=0.0, hook_force=f, k_axial=0.0, c_axial=0.0, m_axial=m_axial,
                       k_bit_axial=1e7, c_bit_axial=0.0)
    apex = v0 * (m_axial + 0.01) / f
    t, v = [], []
    while sim.time < 1.5 * apex:
        sim.run(200)
        t.append(sim.time)
        v.append(sim.body_state(body)["velocity"][1])
    t, v = np.array(t), np.array(v)
    a, w = f / (m_axial + 0.01), np.sqrt(1e7 * (1 / m_axial + 1 / 0.01))
    expect = v0 - a * t + a / w * np.sin(w * t)
    assert np.max(np.abs(v - expect)) < 1e-3 * v0, np.max(np.abs(v - expect))
    k = int(np.argmax(v < 0))  # the first record past the apex; the crossing interpolated
    t_apex = t[k - 1] + (t[k] - t[k - 1]) * v[k - 1] / (v[k - 1] - v[k])
    assert t_apex == pytest.approx(apex, rel=0.01), (t_apex, apex)


def test_a_cut_on_the_hookload_stage_runs_and_says_so():
    cfg = CutConfig(rock_width=0.03, rock_height=0.012, cut_length=0.008, gravel=0.3, seed=2, threads=2,
                    mass_scaling=100.0, axial="hookload", q_v=0.4)
    s = run_cut(cfg, progress=False)
    assert s["axial"] == "hookload" and s["axial_on_slice"]["hook_force"] == cfg.f_wob
    assert s["axial_on_slice"]["k_axial"] == 0.0 and s["axial_on_slice"]["m_axial"] == cfg.m_axial * cfg.thickness
    assert s["vertical_mass_kg"] == cfg.cutter_mass  # the cutter's own: the stage's mass holds it
    assert s["energy"]["closure_error"] < 0.025 and s["contact_fraction"] > 0


def test_the_assembly_on_the_hookload_rises_by_the_impulse_of_the_rocks_push(tmp_path):
    # benches/studies/axial_bounce.py's law: the cutter and the axial mass
    # together feel only the rock's push and the hook, so from rest the mass
    # rises by the double integral of (f_y - F_hook)/m over the records. A
    # light mass (500 kg a metre) makes the rise large against the bit
    # stage's compression; the records sample f_y every 20 us: 2%.
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benches" / "studies" / "axial_bounce.py"
    spec = importlib.util.spec_from_file_location("axial_bounce_study", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    from pebbledem.cutting import CASES, QUICK

    # The quick rock at its own density (a heavy rock's push moves slower
    # than the records follow), 8 mm of T-1.
    cfg = CutConfig(**(QUICK | CASES["T-1"] | dict(cut_length=0.008, seed=1, threads=2, axial="hookload",
                                                   f_wob=7200.0, m_axial=500.0)))
    run_cut(cfg, out=tmp_path / "cut", progress=False)
    r = mod.one(tmp_path / "cut")
    assert r["on_rock_share"] > 0.05
    assert abs(r["rise_predicted_m"]) > 5e-5
    assert r["rise_measured_m"] == pytest.approx(r["rise_predicted_m"], rel=0.02)


@pytest.mark.parametrize(
    "kw, needle",
    [
        (dict(axial="spring"), "axial"),
        (dict(axial="feed", feed_rate=0.0), "feed_rate"),
        (dict(axial="feed", feed_rate=0.01, k_axial=0.0), "feed_rate"),
        (dict(axial="hookload", m_axial=0.0), "m_axial"),
        (dict(axial="hookload", k_bit_axial=-1.0), "k_bit_axial"),
        (dict(axial="hookload", c_bit_axial=float("nan")), "c_bit_axial"),
    ],
)
def test_bad_axial_inputs_fail_before_the_run(kw, needle):
    with pytest.raises(pd.InputError, match=needle):
        run_cut(CutConfig(rock_width=0.03, rock_height=0.012, cut_length=0.008, **kw), progress=False)


def test_the_engine_refuses_a_hook_that_both_holds_and_feeds():
    sim = pd.Simulation([(0.0, -0.05)], [R], [0], [preset("sandstone-tough")])
    body = sim.add_body(SQUARE, 0.01, dynamic=True)
    with pytest.raises(pd.InputError, match="axial.hook_force"):
        sim.set_body_axial(body, feed_rate=0.01, hook_force=10.0, k_axial=1e5, c_axial=0.0, m_axial=1.0,
                           k_bit_axial=1e7, c_bit_axial=0.0)
    kin = sim.add_body(SQUARE, 0.01, dynamic=False)
    with pytest.raises(pd.InputError, match="body.axial"):
        sim.set_body_axial(kin, feed_rate=0.0, hook_force=10.0, k_axial=0.0, c_axial=0.0, m_axial=1.0,
                           k_bit_axial=1e7, c_bit_axial=0.0)


def test_the_axial_stage_is_in_the_state_and_resumes_bit_for_bit():
    sim, body = _cutter_on_a_disk(50.0, 0.1, 1e7, 2e3)
    sim.run(3000)
    copy = pd.Simulation.from_state_bytes(sim.to_state_bytes(), sim.materials)
    sim.run(3000)
    copy.run(3000)
    assert copy.state_checksum() == sim.state_checksum()
    assert copy.body_state(body) == sim.body_state(body) and "wob" in copy.body_state(body)
