//! Sleeping of quiet disks (`Params::sleep`): the thresholds against closed
//! forms, a woken rock against the same rock without sleeping (stated
//! tolerances), and the determinism that every run keeps (threads, pair
//! kernels, how the steps are split into runs, a resume from state bytes).

use pebbledem_core::bench::bonded_packing;
use pebbledem_core::{Material, MaterialTable, PairKernel, Params, Simulation, Sleep};

const R: f64 = 0.5e-3;

fn one_disk(params: Params) -> Simulation {
    let mats = MaterialTable::new(vec![Material::sandstone()]).unwrap();
    Simulation::new(vec![[0.0, 0.0]], vec![R], vec![0], mats, params).unwrap()
}

#[test]
fn a_disk_at_rest_wakes_when_its_force_would_pass_twice_the_speed_within_the_time() {
    // One free disk under gravity g, at rest: the force measure is g·τ
    // (the mass cancels). Below 2·v_s it stays where it is, exactly; above,
    // it falls as it does without sleeping, bit for bit (a moving disk gets
    // the same operations).
    let (g, tau) = (9.81, 1e-4);
    let fall = |sleep: Option<Sleep>| {
        let mut sim = one_disk(Params { gravity: [0.0, -g], local_damping: 0.0, ..Params::default() });
        sim.set_sleep(sleep).unwrap();
        sim.run(500).unwrap();
        (sim.positions()[0], sim.velocities()[0], sim.resting())
    };
    let free = fall(None);
    assert!(free.0[1] < 0.0);
    let woken = fall(Some(Sleep { speed: 0.49 * g * tau, time: tau }));
    assert_eq!(woken.0.map(f64::to_bits), free.0.map(f64::to_bits));
    assert_eq!(woken.1.map(f64::to_bits), free.1.map(f64::to_bits));
    let held = fall(Some(Sleep { speed: 0.51 * g * tau, time: tau }));
    assert_eq!(held.0, [0.0, 0.0]);
    assert_eq!((held.1, held.2), ([0.0, 0.0], 1));
}

#[test]
fn a_coasting_disk_falls_asleep_only_below_the_speed() {
    // No force: above v_s a disk coasts as without sleeping (x = v·t to
    // the bit); below it, it moves one step and stops.
    let vs = 1e-3;
    let coast = |v: f64| {
        let mut sim = one_disk(Params::default());
        sim.set_sleep(Some(Sleep { speed: vs, time: 1e-4 })).unwrap();
        sim.set_velocities(&[[v, 0.0]], &[0.0]).unwrap();
        sim.run(1).unwrap();
        let (x1, dt) = (sim.positions()[0][0], sim.dt());
        sim.run(99).unwrap();
        (x1, sim.positions()[0][0], sim.velocities()[0][0], dt)
    };
    let (_, x, v, dt) = coast(1.5 * vs);
    assert_eq!(v, 1.5 * vs);
    assert!((x / (100.0 * dt * 1.5 * vs) - 1.0).abs() < 1e-12, "{x}");
    let (x1, x, v, dt) = coast(0.5 * vs);
    assert_eq!((x, v), (x1, 0.0));
    assert_eq!(x1, 0.5 * vs * dt);
}

#[test]
fn a_disk_on_a_wall_sleeps_at_the_static_overlap() {
    // The wall contact keeps the disk's chunk gathered at every step. The
    // disk sleeps near the overlap m·g/k_n (k_n = 2·t·E*): the force test
    // leaves at most 2·m·v_s/τ unbalanced at rest (the wall's dashpot force
    // vanishes with the speed), so the overlap is within 2·m·v_s/(τ·k_n)
    // of the static one, here 0.2% of it; the wall still weighs the disk.
    let m = Material::sandstone();
    let kn = 2.0 * m.props.emod;
    let g = 9.81;
    let mut sim = one_disk(Params { gravity: [0.0, -g], ..Params::default() });
    sim.set_positions(&[[0.0, R]]).unwrap();
    sim.add_wall([-2.0 * R, 0.0], [2.0 * R, 0.0], [0.0; 2], 0.5).unwrap();
    sim.set_sleep(Some(Sleep { speed: 1e-6, time: 1e-4 })).unwrap();
    sim.run(20_000).unwrap();
    assert_eq!(sim.resting(), 1, "the disk should be asleep");
    let (mass, nap) = (sim.masses()[0], sim.params().sleep.unwrap());
    let overlap = R - sim.positions()[0][1];
    let expect = mass * g / kn;
    let bound = 2.0 * mass * nap.speed / (nap.time * kn);
    assert!((overlap - expect).abs() <= bound, "{overlap} vs {expect} ± {bound}");
    assert!(bound < 2.1e-3 * expect);
    let weight = sim.walls()[0].force[1];
    assert!((weight + mass * g).abs() <= bound * kn, "{weight} against {}", -mass * g);
}

/// A bonded packing with its bottom millimetre fixed and its top disks
/// struck downwards at 1 m/s: a wave through the rock, damped (α = 0.7).
fn struck_rock(threads: usize, kernel: PairKernel, sleep: Option<Sleep>) -> Simulation {
    let mut sim = bonded_packing(1600, threads, 7).unwrap();
    sim.set_pair_kernel(kernel).unwrap();
    let pos = sim.positions().to_vec();
    let ymin = pos.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    let ymax = pos.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
    let base: Vec<usize> = (0..pos.len()).filter(|&k| pos[k][1] < ymin + 1e-3).collect();
    sim.set_fixed_many(&base, true).unwrap();
    let v: Vec<[f64; 2]> = pos.iter().map(|p| if p[1] > ymax - 1e-3 { [0.0, -1.0] } else { [0.0, 0.0] }).collect();
    sim.set_velocities(&v, &vec![0.0; pos.len()]).unwrap();
    sim.set_sleep(sleep).unwrap();
    sim
}

const NAP: Sleep = Sleep { speed: 1e-4, time: 2e-5 };

#[test]
fn sleeping_keeps_every_determinism_of_a_run() {
    // The same bits on 1 and 2 threads, with the AVX2 or scalar kernel,
    // run in one go or in two runs, and resumed from state bytes.
    let steps = 6000;
    let whole = |threads, kernel| {
        let mut sim = struck_rock(threads, kernel, Some(NAP));
        sim.run(steps).unwrap();
        sim
    };
    let reference = whole(1, PairKernel::Scalar);
    let want = reference.state_checksum();
    assert!(reference.resting() > 0, "the rock should be partly asleep");
    let mut kernels = vec![PairKernel::Scalar];
    if PairKernel::Avx2.available() {
        kernels.push(PairKernel::Avx2);
    }
    for &kernel in &kernels {
        for threads in [1, 2] {
            assert_eq!(whole(threads, kernel).state_checksum(), want, "{kernel:?} on {threads} threads");
        }
        let mut split = struck_rock(2, kernel, Some(NAP));
        split.run(2345).unwrap();
        let resumed = Simulation::from_state_bytes(&split.to_state_bytes()).unwrap();
        for mut sim in [split, resumed] {
            sim.run(steps - 2345).unwrap();
            assert_eq!(sim.state_checksum(), want, "{kernel:?} split or resumed");
        }
    }
    // Sleeping changed the run (a test that could not fail otherwise).
    let mut awake = struck_rock(1, PairKernel::Scalar, None);
    awake.run(steps).unwrap();
    assert_ne!(awake.state_checksum(), want);
}

#[test]
fn a_struck_rock_moves_as_without_sleeping_within_the_tolerance() {
    // v_s = 1e-6 of the strike speed, τ = 20 µs. The disks' displacements
    // from the start agree with the run without sleeping to 1% of the
    // largest displacement after 3,000, 6,000 and 9,000 steps, and the
    // kinetic energies to 1% of the energy the strike gave. (Measured: 0.4-
    // 0.7%; a relative change of 1e-15 in the strike speed alone moves them
    // by 0.01-0.09%, local damping's sign(0) = 0 amplifying any difference;
    // at v_s = 1e-4, 1.9-2.8%: docs/theory.md.)
    let fine = Sleep { speed: 1e-6, time: 2e-5 };
    let (mut off, mut on) = (struck_rock(2, PairKernel::best(), None), struck_rock(2, PairKernel::best(), Some(fine)));
    let start = off.positions().to_vec();
    let ke0 = off.kinetic_energy();
    let mut resting = Vec::new();
    for _ in 0..3 {
        off.run(3000).unwrap();
        on.run(3000).unwrap();
        let disp = |s: &Simulation| -> Vec<[f64; 2]> {
            s.positions().iter().zip(&start).map(|(p, q)| [p[0] - q[0], p[1] - q[1]]).collect()
        };
        let (a, b) = (disp(&off), disp(&on));
        let big = a.iter().map(|d| d[0].hypot(d[1])).fold(0.0, f64::max);
        let err = a.iter().zip(&b).map(|(d, e)| (d[0] - e[0]).hypot(d[1] - e[1])).fold(0.0, f64::max);
        assert!(err < 0.01 * big, "displacement error {err:e} of {big:e}");
        let (ka, kb) = (off.kinetic_energy(), on.kinetic_energy());
        assert!((ka - kb).abs() < 0.01 * ke0, "kinetic energy {kb:e} against {ka:e} (of {ke0:e})");
        resting.push(on.resting());
    }
    // The quiet part of the rock slept (else this tested nothing).
    assert!(resting.iter().any(|&r| r > 100), "{resting:?}");
}
