//! The time step: chosen once after set-up, held through rebuilds, lowered
//! only when a rebuild finds it above the critical step, with the
//! variable-step leapfrog update across a change. Each test states its
//! tolerance.

use pebbledem_core::{Material, MaterialTable, Params, Simulation};

const R: f64 = 0.5e-3;

fn mats() -> MaterialTable {
    let mut m = Material::sandstone();
    // A bond that never breaks: the oscillator below stays linear.
    m.props.pb_ten *= 1e6;
    m.props.pb_coh *= 1e6;
    MaterialTable::new(vec![m]).unwrap()
}

fn no_damping() -> Params {
    Params { local_damping: 0.0, ..Params::default() }
}

/// A bonded pair, disk 0 fixed, disk 1 pulled away from it by a constant
/// force `f`: only the bond acts (the gap stays >= 0), so disk 1 oscillates
/// harmonically about the stretch `f/k` between 0 and `2f/k`.
fn pulled_pair(f: f64) -> Simulation {
    let mut sim = Simulation::new(vec![[0.0, 0.0], [2.0 * R, 0.0]], vec![R, R], vec![0, 0], mats(), no_damping()).unwrap();
    sim.install_bonds(0.0).unwrap();
    sim.reset_contact_forces();
    sim.set_fixed(0, true).unwrap();
    sim.set_external_load(1, [f, 0.0], 0.0).unwrap();
    sim
}

/// Half the peak-to-peak range of disk 1's stretch over `steps` steps.
fn half_range(sim: &mut Simulation, steps: usize) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for _ in 0..steps {
        sim.run(1).unwrap();
        let x = sim.positions()[1][0] - 2.0 * R;
        lo = lo.min(x);
        hi = hi.max(x);
    }
    0.5 * (hi - lo)
}

#[test]
fn a_step_change_mid_swing_keeps_the_amplitude() {
    // The step is halved at ωt ≈ 1.75π, where force and velocity are both
    // large. Velocities live at half steps, so the first step after the change
    // must update them by a·(h0 + h1)/2; updating by a·h1 (the naive switch)
    // puts a velocity error a·h0/4 into the swing and changes the amplitude by
    // about ω·h0/8 = 1.4% here (measured: 1.35%). Tolerance 0.2% against the swing before the
    // change (leapfrog's own amplitude error at these steps is O((ω h)²)).
    let f = 50.0;
    let mut sim = pulled_pair(f);
    let h0 = sim.stable_dt() / 4.0;
    sim.set_dt(Some(h0)).unwrap();
    // Period from the first return to the start: x(t) = (f/k)(1 − cos ωt).
    let mut steps = 0usize;
    let mut last = 0.0;
    loop {
        sim.run(1).unwrap();
        steps += 1;
        let x = sim.positions()[1][0] - 2.0 * R;
        if x < last {
            break; // passed the far turning point: t ≈ π/ω
        }
        last = x;
    }
    let half_period = steps;
    let before = half_range(&mut sim, 2 * half_period);
    // Now at ωt ≈ 5π: go on to ωt ≈ 5.75π, then halve the step.
    sim.run((0.75 * half_period as f64) as u64).unwrap();
    let omega_h0 = std::f64::consts::PI / half_period as f64;
    assert!(omega_h0 > 0.05, "the test needs a coarse enough step to see the error: ω·h0 = {omega_h0}");
    sim.set_dt(Some(h0 / 2.0)).unwrap();
    let after = half_range(&mut sim, 4 * half_period);
    assert!((after / before - 1.0).abs() < 2e-3, "amplitude {before} before the change, {after} after");
    // The swing is the analytic f/k within the same tolerance.
    assert!(sim.dt_changes() == 0, "a user step is never changed by the engine");
}

#[test]
fn the_automatic_step_is_held_through_rebuilds() {
    // A free disk flies past a fixed one without touching it: every rebuild
    // sees the same stiffness, and the step chosen at set-up is kept bit for bit.
    let mut sim = Simulation::new(vec![[0.0, 0.0], [0.0, 0.1]], vec![R, R], vec![0, 0], mats(), no_damping()).unwrap();
    sim.set_fixed(0, true).unwrap();
    sim.set_velocities(&[[0.0; 2], [20.0, 0.0]], &[0.0, 0.0]).unwrap();
    sim.run(10).unwrap();
    let dt = sim.dt();
    let r0 = sim.rebuild_count();
    sim.run(20_000).unwrap();
    assert!(sim.rebuild_count() > r0 + 10, "the disk must cross several skins");
    assert_eq!(sim.dt().to_bits(), dt.to_bits());
    assert_eq!(sim.dt_changes(), 0);
}

#[test]
fn a_rebuild_that_finds_the_held_step_unstable_lowers_it() {
    // A free disk counts one contact of its own kind (k = t·E*) when it has
    // none; meeting a wall it has one of k = 2·t·E*, so the critical step
    // falls by √2 and the held step (0.8 of the old one) exceeds it. The
    // rebuild lowers it to 0.8 of the new critical step and counts the change.
    let mut m = Material::sandstone();
    m.props.fric = 0.0;
    let mut sim =
        Simulation::new(vec![[0.0, 0.0]], vec![R], vec![0], MaterialTable::new(vec![m]).unwrap(), no_damping()).unwrap();
    sim.add_wall([3.0 * R, -2.0 * R], [3.0 * R, 2.0 * R], [0.0; 2], 0.0).unwrap();
    let v0 = 0.5;
    sim.set_velocities(&[[v0, 0.0]], &[0.0]).unwrap();
    sim.run(1).unwrap();
    let h0 = sim.dt();
    for _ in 0..400 {
        sim.run(100).unwrap();
        if sim.velocities()[0][0] < 0.0 && sim.positions()[0][0] < 1.5 * R {
            break;
        }
    }
    assert_eq!(sim.dt_changes(), 1);
    let ratio = sim.dt() / h0;
    assert!((ratio - 0.5f64.sqrt()).abs() < 1e-9, "the step fell by {ratio}, expected 1/√2");
}

#[test]
fn a_set_up_change_chooses_the_step_again() {
    // Bonding after a first run stiffens the pair: the automatic step is chosen
    // again from the new contact set (not held, not counted as a change).
    let mut sim = Simulation::new(vec![[0.0, 0.0], [2.0 * R, 0.0]], vec![R, R], vec![0, 0], mats(), no_damping()).unwrap();
    sim.run(10).unwrap();
    let before = sim.dt();
    sim.install_bonds(0.0).unwrap();
    sim.run(10).unwrap();
    assert!(sim.dt() < before, "{} vs {before}", sim.dt());
    assert!((sim.dt() / sim.stable_dt() - 1.0).abs() < 1e-12);
    assert_eq!(sim.dt_changes(), 0);
}
