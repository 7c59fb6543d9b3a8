"""The dissipation of a dynamic cut: contact dashpots against the restitution
of a linear spring-dashpot impact, e = exp(−πβ/√(1−β²)), and the cut's rock
getting its dashpots while its sample and lab tests do not."""

import math

import numpy as np
import pytest

import pebbledem as pd
from pebbledem.cutting import CutConfig
from pebbledem.cutting.run import with_dashpots
from pebbledem.materials import preset
from pebbledem.sample import make_sample

R = 0.2e-3


def _closed_form(beta: float) -> float:
    return math.exp(-math.pi * beta / math.sqrt(1 - beta * beta))


def _fine_step(sim) -> None:
    """A sixteenth of the run's automatic step: the impact resolved in about
    50 steps, where the central differences follow the law (the engine's own
    step resolves it in a handful: docs/validation.md, "Fragment impacts")."""
    sim.run(1)
    sim.set_dt(sim.stable_dt / 16)
    sim.run(1)


@pytest.mark.parametrize("beta", [0.1, 0.3])
def test_disk_disk_restitution_follows_the_dashpot(beta):
    m = preset("sandstone-tough").replace(damp_n=beta, damp_s=beta)
    sim = pd.Simulation([(0.0, 0.0), (2 * R + 1e-7, 0.0)], [R, R], [0, 0], [m], local_damping=0.0)
    _fine_step(sim)
    sim.set_velocities(np.array([[0.5, 0.0], [-0.5, 0.0]]), np.zeros(2))
    for _ in range(20_000):
        sim.run(10)
        p, v = sim.positions(), sim.velocities()
        if p[1, 0] - p[0, 0] > 2 * R + 2e-7 and v[1, 0] >= v[0, 0]:
            break
    e = (v[1, 0] - v[0, 0]) / 1.0
    # within 2% (the explicit step's error at ~50 steps; the impact study)
    assert e == pytest.approx(_closed_form(beta), rel=0.02), (e, _closed_form(beta))


def test_disk_cutter_restitution_follows_the_cutter_dashpot():
    beta = CutConfig().contact_damping
    sim = pd.Simulation([(0.0, R + 1e-7)], [R], [0], [preset("sandstone-tough")], local_damping=0.0)
    body = sim.add_body([(-0.01, 0.0), (0.01, 0.0), (0.0, -0.01)], 1.0, dynamic=False)
    sim.set_body_contact_damping(body, beta)
    _fine_step(sim)
    sim.set_velocities(np.array([[0.0, -1.0]]), np.zeros(1))
    for _ in range(20_000):
        sim.run(10)
        if sim.positions()[0, 1] > R + 2e-7 and sim.velocities()[0, 1] >= 0:
            break
    e = sim.velocities()[0, 1] / 1.0
    assert e == pytest.approx(_closed_form(beta), rel=0.02), (e, _closed_form(beta))


def test_the_cut_rock_gets_dashpots_and_the_sample_keeps_its_materials():
    cfg = CutConfig(rock_width=0.02, rock_height=0.01, cut_length=0.005, gravel=0.3, seed=3, threads=1)
    sample = make_sample(cfg.sample_config())
    damped = with_dashpots(sample, cfg.rock_damping)
    sim = damped.to_simulation()
    for a, b in ((0, 0), (1, 1), (0, 1)):  # matrix, gravel, the interface
        p = sim.pair_params(a, b)
        assert p["damp_n"] == cfg.rock_damping and p["damp_s"] == 0.0, (a, b, p)
    assert all(m.damp_n == 0.0 and m.damp_s == 0.0 for m in sample.materials + [sample.interface])
    # none: the materials' own
    assert with_dashpots(sample, None) is sample


def test_a_stored_cut_from_before_the_dashpots_is_reused_only_by_the_brittle_cut(tmp_path):
    import json

    from pebbledem.cutting import BRITTLE_CUT
    from pebbledem.cutting.cases import _reuse, _stored

    old = CutConfig(**BRITTLE_CUT, seed=2)
    stored = _stored(old)
    del stored["rock_damping"]  # a run stored before the field existed
    (tmp_path / "summary.json").write_text(json.dumps({"config": stored}))
    assert _reuse(tmp_path, old)["config"] == stored
    with pytest.raises(pd.InputError, match="other inputs"):
        _reuse(tmp_path, CutConfig(seed=2))
