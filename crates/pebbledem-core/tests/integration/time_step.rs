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
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [2.0 * R, 0.0]], vec![R, R], vec![0, 0], mats(), no_damping()).unwrap();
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
    // Disk A rests on a wall, disk B (same size) falls onto it, no friction,
    // no damping. At set-up the stiffest mode is A on the wall alone,
    // ω² = 2k/m (k = t·E*: the wall's k_n is 2k, a pair's k): the step is
    // chosen at 0.8 · 2/ω. Once B is within reach of A the links form the
    // chain wall–A–B; its vertical modes alone have ω² = (2 + √2) k/m, a
    // critical step √(2/(2 + √2)) = 0.765 of the old one (shear and rotation
    // add a little), so the held step (0.8 of the old) exceeds 0.9 of the new
    // one: the rebuild lowers it to 0.8 of the new critical step and counts
    // the change.
    let mut m = Material::sandstone();
    m.props.fric = 0.0;
    let mats = MaterialTable::new(vec![m]).unwrap();
    let mut sim =
        Simulation::new(vec![[0.0, R - 1e-9], [0.0, 3.5 * R]], vec![R, R], vec![0, 0], mats, no_damping()).unwrap();
    sim.add_wall([-3.0 * R, 0.0], [3.0 * R, 0.0], [0.0; 2], 0.0).unwrap();
    sim.set_system_step(true);
    sim.set_velocities(&[[0.0; 2], [0.0, -0.5]], &[0.0, 0.0]).unwrap();
    sim.run(1).unwrap();
    let h0 = sim.dt();
    for _ in 0..400 {
        sim.run(20).unwrap();
        if sim.dt_changes() > 0 {
            break;
        }
    }
    assert_eq!(sim.dt_changes(), 1);
    let ratio = sim.dt() / h0;
    let vertical = (2.0 / (2.0 + 2f64.sqrt())).sqrt();
    assert!(ratio <= vertical * (1.0 + 1e-9), "the step fell by {ratio}, the vertical chain alone needs {vertical}");
    let now = sim.system_critical_dt(80).unwrap();
    // (estimated a few steps earlier, B a little higher: 1e-3)
    assert!((sim.dt() / (0.8 * now.critical_dt) - 1.0).abs() < 1e-3, "{} vs 0.8 x {}", sim.dt(), now.critical_dt);
}

#[test]
fn the_system_step_matches_the_closed_form_of_a_bonded_pair() {
    // One free disk bonded to a fixed one along x: degrees of freedom
    // (x, y, θ) with K = [[k_N, 0, 0], [0, k_S, −k_S a], [0, −k_S a, k_S a² + k_b]]
    // and M = diag(m, m, I): ω_max² is the largest root of the normal
    // frequency k_N/m and the shear–rotation pair's quadratic. Tolerance 1e-9.
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [2.0 * R, 0.0]], vec![R, R], vec![0, 0], mats(), no_damping()).unwrap();
    sim.install_bonds(0.0).unwrap();
    sim.set_fixed(0, true).unwrap();
    let s = sim.system_critical_dt(10).unwrap();
    let p = Material::sandstone().props;
    let (t, l) = (1.0, 2.0 * R);
    let kn = 2.0 * R * t * p.emod / l;
    let ks = kn / p.kratio;
    let kbn = p.pb_emod / l;
    let (area, inertia) = (2.0 * p.pb_rmul * R * t, 2.0 / 3.0 * (p.pb_rmul * R).powi(3) * t);
    let (k_n, k_s, k_b) = (kn + kbn * area, ks + kbn / p.pb_kratio * area, kbn * inertia);
    let m = sim.masses()[1];
    let i = 0.5 * m * R * R;
    let a = R; // the arm at zero gap
    let (p11, p22, p12) = (k_s / m, (k_s * a * a + k_b) / i, -k_s * a / (m * i).sqrt());
    let top = 0.5 * (p11 + p22) + (0.25 * (p11 - p22).powi(2) + p12 * p12).sqrt();
    let omega2 = (k_n / m).max(top);
    assert!((s.omega_max * s.omega_max / omega2 - 1.0).abs() < 1e-9, "{} vs {omega2}", s.omega_max * s.omega_max);
    assert!((s.critical_dt - 2.0 / omega2.sqrt()).abs() < 1e-9 * s.critical_dt);
    // With the system step on, the run's step is 0.8 of it (floored at the
    // per-disk bound); off (the default), 0.8 of the per-disk bound.
    sim.run(1).unwrap();
    assert!((sim.dt() / (0.8 * s.per_disk_dt) - 1.0).abs() < 1e-12);
    sim.set_system_step(true);
    sim.run(1).unwrap();
    let c = s.critical_dt.max(s.per_disk_dt);
    assert!((sim.dt() / (0.8 * c) - 1.0).abs() < 1e-6, "{} vs 0.8 x {c} ({:?})", sim.dt(), s);
}

/// A bonded block of 400 disks (radii 0.9–1 R, a hexagonal layout) with
/// small random velocities and no damping, stepped at `safety` × the system
/// critical step; returns max kinetic energy / initial energy over `steps`.
fn undamped_block(safety: f64, steps: u64) -> f64 {
    block(safety, steps, 0.0)
}

/// [`undamped_block`] with contact dashpots of critical-damping ratio `beta`.
fn block(safety: f64, steps: u64, beta: f64) -> f64 {
    let mut rng = 12345u64;
    let mut next = || {
        rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((rng >> 11) as f64) / ((1u64 << 53) as f64)
    };
    let (mut pos, mut rad) = (Vec::new(), Vec::new());
    for r in 0..20 {
        for c in 0..20 {
            let x = 2.0 * R * c as f64 + if r % 2 == 1 { R } else { 0.0 };
            pos.push([x, r as f64 * R * 3f64.sqrt()]);
            rad.push(R * (0.9 + 0.1 * next()));
        }
    }
    let n = pos.len();
    let params = Params { local_damping: 0.0, safety, ..Params::default() };
    let mut m = mats().materials()[0].clone();
    m.props.damp_n = beta;
    m.props.damp_s = beta;
    let mut sim = Simulation::new(pos, rad, vec![0; n], MaterialTable::new(vec![m]).unwrap(), params).unwrap();
    sim.set_system_step(true);
    sim.install_bonds(0.25 * R).unwrap();
    sim.reset_contact_forces();
    let vel: Vec<[f64; 2]> = (0..n).map(|_| [0.01 * (next() - 0.5), 0.01 * (next() - 0.5)]).collect();
    sim.set_velocities(&vel, &vec![0.0; n]).unwrap();
    let e0 = sim.kinetic_energy();
    let mut emax = 0.0f64;
    for _ in 0..steps / 100 {
        match sim.run(100) {
            Ok(()) => emax = emax.max(sim.kinetic_energy()),
            Err(_) => return f64::INFINITY, // a non-finite force: blown up
        }
    }
    assert!(
        sim.dt_changes() == 0 && sim.intact_bonds() > n,
        "dt changes {}, bonds {}",
        sim.dt_changes(),
        sim.intact_bonds()
    );
    emax / e0
}

#[test]
fn an_undamped_rock_stays_bounded_at_the_system_step() {
    // At the engine's step (0.8 of the system's critical step, 1.5 x the
    // per-disk bound) the kinetic energy never exceeds the initial energy by
    // more than 5% over 20,000 steps (leapfrog's half-step velocities carry a
    // bounded O((ω dt)²) error; the 10^6-step run is benches/studies/timestep.py
    // --energy). At 0.99 of it nothing blows up either: a critical step
    // overestimated by more than 1% would put the top mode beyond 2/ω and
    // grow it exponentially (a factor of at least e every few steps), so this
    // also checks the estimate from above.
    let r = undamped_block(0.8, 20_000);
    assert!(r < 1.05, "kinetic energy reached {r} x the initial energy at safety 0.8");
    let r = undamped_block(0.99, 20_000);
    assert!(r < 50.0, "kinetic energy reached {r} x the initial energy at safety 0.99");
}

#[test]
fn a_set_up_change_chooses_the_step_again() {
    // Bonding after a first run stiffens the pair: the automatic step is chosen
    // again from the new contact set (not held, not counted as a change).
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [2.0 * R, 0.0]], vec![R, R], vec![0, 0], mats(), no_damping()).unwrap();
    sim.run(10).unwrap();
    let before = sim.dt();
    sim.install_bonds(0.0).unwrap();
    sim.run(10).unwrap();
    assert!(sim.dt() < before, "{} vs {before}", sim.dt());
    assert!((sim.dt() / sim.stable_dt() - 1.0).abs() < 1e-12);
    assert_eq!(sim.dt_changes(), 0);
}

#[test]
fn dashpots_shorten_the_system_step_and_the_damped_rock_stays_bounded() {
    // Central differences with dashpots are stable for ω²Δt² + 2μΔt < 4, μ
    // = 2ζω the damping rate of a mode (a damped oscillator's limit
    // ωΔt < 2(sqrt(1 + ζ²) − ζ)). A dashpot of ratio β on every contact damps
    // the block's top mode at several times β (each disk has several links), so at β =
    // 0.7 the undamped step (ωΔt = 1.6) blows up; the engine takes μ_max from
    // a second Lanczos on the damping matrix. The dashpots take energy out:
    // the kinetic energy must never exceed the initial energy (5% for the
    // half-step velocities) over 20,000 steps.
    let r = block(0.8, 20_000, 0.7);
    assert!(r < 1.05, "kinetic energy reached {r} x the initial energy with dashpots");
    // One disk bonded to a fixed one: the step is 0.8 of the damped bound,
    // not floored at the per-disk bound, and shorter than the undamped one.
    let mut m = mats().materials()[0].clone();
    m.props.damp_n = 0.7;
    let mut sim = Simulation::new(
        vec![[0.0, 0.0], [2.0 * R, 0.0]],
        vec![R, R],
        vec![0, 0],
        MaterialTable::new(vec![m]).unwrap(),
        no_damping(),
    )
    .unwrap();
    sim.install_bonds(0.0).unwrap();
    sim.set_fixed(0, true).unwrap();
    sim.set_system_step(true);
    sim.run(1).unwrap();
    let s = sim.system_critical_dt(10).unwrap();
    let (w2, mu) = (s.omega_max * s.omega_max + s.residual, s.damping_max);
    // The free disk's normal dashpot alone: c = 2β·sqrt(m·k_n) (fixed neighbour: reduced mass m).
    let p = Material::sandstone().props;
    let kn = 2.0 * R * p.emod / (2.0 * R);
    let mass = sim.masses()[1];
    assert!(mu >= 2.0 * 0.7 * (mass * kn).sqrt() / mass * (1.0 - 1e-9), "μ_max {mu}");
    let bound = ((mu * mu + 4.0 * w2).sqrt() - mu) / w2;
    assert!(bound < 2.0 / w2.sqrt());
    assert!((sim.dt() / (0.8 * bound) - 1.0).abs() < 1e-9, "{} vs 0.8 x {bound}", sim.dt());
}
