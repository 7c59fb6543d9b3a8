"""Rolling resistance (docs/theory.md, "Rolling resistance"): a disk rolling
on a flat decelerates at (2/3)·μ_r·g and stops where the moment limit says,
the rolling moment's losses are booked (the energy budget closes), rolling
resistance off is the plain contact bit for bit, and a bad coefficient is
refused naming the field."""

import numpy as np
import pytest

import pebbledem as pd
from pebbledem.materials import load_toml, preset

R, G, V0 = 1e-3, 9.81, 0.05


def _rolling_disk(mu_r: float):
    m = preset("sandstone").replace(rr_fric=mu_r)
    sim = pd.Simulation([(0.0, R)], [R], [0], [m], local_damping=0.0, gravity=(0.0, -G))
    sim.add_wall((-1.0, 0.0), (1.0, 0.0), friction=0.65)
    sim.run(2000)
    sim.zero_velocities()
    sim.run(1)
    sim.start_energy()
    sim.set_velocities(np.array([[V0, 0.0]]), np.array([-V0 / R]))
    return sim


def test_a_rolling_disk_stops_after_three_v0_squared_over_four_mu_r_g_and_the_budget_closes():
    mu_r = 0.1
    sim = _rolling_disk(mu_r)
    x0 = sim.positions()[0, 0]
    while sim.velocities()[0, 0] > 0:
        sim.run(50)
    s = sim.positions()[0, 0] - x0
    assert s == pytest.approx(3 * V0**2 / (4 * mu_r * G), rel=0.01)
    e = sim.energy()
    # The kinetic energy went into rolling friction (no sliding: the cap of
    # the shear spring is never reached), and the budget closes.
    mass = preset("sandstone").density * np.pi * R**2 * 1.0  # thickness 1 m
    kinetic0 = 0.5 * mass * V0**2 * 1.5  # translation and spin (I = m R²/2)
    assert e["friction"] == pytest.approx(kinetic0, rel=0.02)
    assert e["closure_error"] < 1e-3


def test_no_rolling_resistance_keeps_the_bits():
    plain = pd.Simulation([(0.0, R)], [R], [0], [preset("sandstone")], local_damping=0.0, gravity=(0.0, -G))
    zero = pd.Simulation([(0.0, R)], [R], [0], [preset("sandstone").replace(rr_fric=0.0)], local_damping=0.0,
                         gravity=(0.0, -G))
    for sim in (plain, zero):
        sim.add_wall((-1.0, 0.0), (1.0, 0.0), friction=0.65)
        sim.set_velocities(np.array([[V0, 0.0]]), np.array([-V0 / R]))
        sim.run(5000)
    assert np.array_equal(plain.positions(), zero.positions())
    assert np.array_equal(plain.angular_velocities(), zero.angular_velocities())


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf")])
def test_a_bad_rolling_coefficient_is_refused_naming_the_field(tmp_path, bad):
    f = tmp_path / "m.toml"
    f.write_text(f'[rock]\nbase = "sandstone"\nrr_fric = {bad}\n')
    with pytest.raises(pd.InputError, match="rr_fric"):
        load_toml(f)
    with pytest.raises(pd.InputError, match="rr_fric"):
        pd.Simulation([(0.0, 0.0)], [R], [0], [preset("sandstone").replace(rr_fric=bad)])


def test_the_rolling_spring_shortens_the_per_disk_step_as_its_stiffness_says():
    """One disk on a wall: the rotational bound sqrt(I/Σk_rot) with
    Σk_rot = k_s R² (the shear spring's arm) becomes sqrt(I/(2 k_s R²)) with
    the rolling spring k_r = k_s R² (R̄ = R on a wall): the step falls by √2
    where rotation binds (κ* = 1.5 here)."""
    steps = []
    for mu_r in (0.0, 0.1):
        m = preset("sandstone").replace(rr_fric=mu_r)
        sim = pd.Simulation([(0.0, R)], [R], [0], [m], critical_step="per-disk")
        sim.add_wall((-1.0, 0.0), (1.0, 0.0), friction=0.65)
        sim.run(1)
        steps.append(sim.stable_dt)
    assert steps[1] / steps[0] == pytest.approx(2**-0.5, rel=1e-9)
