"""The energy budget (docs/theory.md, "Energy budget"): the balance closes over
a UCS test and a cut, conserved energy is conserved, set-up changes are booked
apart, and keeping the budget changes no bit of the run."""

import numpy as np
import pytest

import pebbledem as pd
from pebbledem.cutting import CutConfig, run_cut
from pebbledem.lab import UcsConfig, run_ucs
from pebbledem.materials import preset

TINY_CUT = dict(rock_width=0.03, rock_height=0.012, cut_length=0.012, gravel=0.3, seed=2, threads=2, mass_scaling=100.0,
                q_h=0.4, q_v=0.4)


def _pair(damping: float = 0.0, fric: float = 0.0, speed: float = 2.0):
    """Two sandstone disks 2 mm across, the second flying at the first; a
    step of 40 ns resolves the contact's 2.7 µs (70 steps)."""
    m = preset("sandstone").replace(fric=fric)
    sim = pd.Simulation([(0.0, 0.0), (2.2e-3, 0.0)], [1e-3, 1e-3], [0, 0], [m], local_damping=damping, dt=4e-8)
    sim.set_velocities(np.array([[0.0, 0.0], [-speed, 0.3 * speed]]), np.array([0.0, 0.0]))
    return sim


def test_a_free_collision_conserves_energy_and_the_budget_sees_it():
    # No damping, no friction: kinetic energy goes into the contact's
    # spring and comes back. Nothing does work, nothing dissipates: the
    # budget's closure is the drift of kinetic plus strain energy, which
    # the leapfrog step bounds by (ωΔt)² = (π/70)² ≈ 2e-3 of the energy.
    sim = _pair()
    sim.start_energy()
    e0 = sim.energy()
    mass = 2000.0 * np.pi * 1e-3**2 * 1.0  # ρ π R² t
    assert e0["kinetic0"] == e0["kinetic"] == pytest.approx(0.5 * mass * (2.0**2 + 0.6**2), rel=1e-12)
    assert e0["work_in"] == 0
    peak = 0.0
    for _ in range(1000):
        sim.run(5)
        e = sim.energy()
        peak = max(peak, e["strain"])
    assert peak > 0.3 * e0["kinetic"], "the disks met"
    assert e["work_in"] == 0 and e["dissipated"] == 0
    assert abs(e["closure"]) <= 2e-3 * e0["kinetic"]


def test_friction_and_damping_take_what_the_motion_loses():
    # With friction and local damping the same collision loses energy: the
    # losses are booked, and the books still close (≤ 1e-3 of the energy).
    sim = _pair(damping=0.3, fric=0.5)
    sim.start_energy()
    k0 = sim.energy()["kinetic"]
    sim.run(4000)
    e = sim.energy()
    assert e["damping"] > 0 and e["friction"] > 0
    assert e["kinetic"] < k0
    assert abs(e["closure"]) <= 1e-3 * k0


def test_set_up_changes_are_booked_outside_the_work():
    sim = _pair()
    sim.start_energy()
    sim.run(2530)  # in contact (it meets after 2,500 steps)
    e = sim.energy()
    assert e["strain"] > 0
    sim.reset_contact_forces()
    sim.zero_velocities()
    e2 = sim.energy()
    assert e2["strain"] == 0 and e2["kinetic"] == 0
    assert e2["outside"] == pytest.approx(e["strain"] + e["kinetic"])
    assert abs(e2["closure"]) <= 1e-6 * e["outside"] + abs(e["closure"])


def test_the_budget_closes_over_a_ucs_test_within_one_percent():
    s = run_ucs(UcsConfig(width=0.01, height=0.02), progress=False).summary
    e = s["energy"]
    assert e["unit"] == "J" and 0 < e["steps"] <= s["steps"]
    assert e["work_walls"] > 0 and e["released"] > 0 and e["friction"] > 0 and e["damping"] > 0
    assert e["closure_error"] <= 0.01, e
    assert sum(e["shares"].values()) == pytest.approx(1 - e["closure"] / e["work_in"], abs=1e-9)


def test_the_budget_closes_over_a_small_cut_within_one_percent():
    # local damping and no dashpots (the cut's dissipation before the
    # dashpots): every term is booked to second order in the step
    s = run_cut(CutConfig(**TINY_CUT, local_damping=0.05, rock_damping=None, contact_damping=0.0), progress=False)
    e = s["energy"]
    assert e["work_bodies"] > 0 and e["work_walls"] == 0
    assert e["closure_error"] <= 0.01, e
    assert e["released"] > 0 and e["friction"] > 0 and e["damping"] > 0 and e["dashpots"] == 0


def test_the_budget_names_the_dashpots_of_a_cut_on_the_defaults():
    # The cut's own dissipation (dashpots on the rock and the cutter, no local
    # damping): the dashpots' share is booked with the force of the half-step-
    # old velocity, a first-order error in the step (docs/theory.md, the
    # energy budget), so this mass-scaled cut, whose rock is slow beside the
    # cutter, closes to 1.1%: within 2.5%.
    s = run_cut(CutConfig(**TINY_CUT), progress=False)
    e = s["energy"]
    assert e["dashpots"] > 0 and e["damping"] == 0 and e["softening"] > 0
    assert e["closure_error"] <= 0.025, e


def test_keeping_the_budget_changes_no_bit_and_its_sums_do_not_depend_on_threads_or_kernel(squeeze):
    # A small bonded rock squeezed between walls: the run with the budget
    # ends in the state of the run without, and the budget is the same on
    # one and two threads and with either kernel build.
    def run(energy: bool, threads: int, kernel: str | None = None):
        sim = squeeze(threads=threads)
        if kernel:
            sim.pair_kernel = kernel
        if energy:
            sim.start_energy()
        sim.run(3000)
        return sim.state_checksum(), sim.break_count(), sim.energy()

    plain = run(False, 2)
    kept = run(True, 2)
    assert plain[:2] == kept[:2] and plain[1] > 0
    assert plain[2] is None
    assert run(True, 1)[2] == kept[2]
    assert run(True, 2, "scalar")[2] == kept[2]
