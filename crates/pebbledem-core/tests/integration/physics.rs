//! Physics tests against analytic solutions and conservation laws. Each test
//! states its tolerance.

use pebbledem_core::{BreakMode, Error, Material, MaterialTable, Pair, Params, Simulation, BOND_INTACT};

const R: f64 = 0.5e-3;

fn mats(m: Material) -> MaterialTable {
    MaterialTable::new(vec![m]).unwrap()
}

fn no_damping() -> Params {
    Params { local_damping: 0.0, ..Params::default() }
}

/// Two disks of radius R touching at x = 0 and x = 2R.
fn pair_sim(m: Material, params: Params) -> Simulation {
    Simulation::new(vec![[0.0, 0.0], [2.0 * R, 0.0]], vec![R, R], vec![0, 0], mats(m), params).unwrap()
}

fn with_fine_dt(mut sim: Simulation, div: f64) -> Simulation {
    let dt = sim.stable_dt() / div;
    sim.set_dt(Some(dt)).unwrap();
    sim
}

#[test]
fn restitution_matches_dashpot_ratio() {
    // Tolerance 1% (issue 2). Analytic e = exp(−πβ/sqrt(1−β²)).
    for beta in [0.05, 0.2, 0.5] {
        let mut m = Material::sandstone();
        m.props.damp_n = beta;
        let mut sim =
            Simulation::new(vec![[0.0, 0.0], [2.0 * R + 1e-6, 0.0]], vec![R, R], vec![0, 0], mats(m), no_damping())
                .unwrap();
        sim = with_fine_dt(sim, 100.0);
        let v0 = 0.1;
        sim.set_velocities(&[[v0, 0.0], [-v0, 0.0]], &[0.0, 0.0]).unwrap();
        for _ in 0..200 {
            sim.run(100).unwrap();
            let p = sim.positions();
            if p[1][0] - p[0][0] > 2.0 * R + 2e-6 {
                break;
            }
        }
        let v = sim.velocities();
        let e = (v[1][0] - v[0][0]) / (2.0 * v0);
        let expect = (-std::f64::consts::PI * beta / (1.0 - beta * beta).sqrt()).exp();
        assert!((e / expect - 1.0).abs() < 0.01, "beta {beta}: e = {e}, analytic {expect}");
    }
}

#[test]
fn undamped_collision_conserves_energy_and_momentum() {
    // Unequal disks, head on: final velocities of a 1-D elastic collision
    // within 0.5%; momentum to 1e-12 relative (it is conserved exactly up to
    // rounding). Then an oblique frictionless impact with spin: energy within
    // 0.5%, linear momentum to 1e-12.
    let mats2 = MaterialTable::new(vec![Material::sandstone(), Material::gravel()]).unwrap();
    let (r1, r2) = (0.5e-3, 0.3e-3);
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [r1 + r2 + 1e-6, 0.0]], vec![r1, r2], vec![0, 1], mats2.clone(), no_damping())
            .unwrap();
    sim = with_fine_dt(sim, 50.0);
    sim.set_velocities(&[[0.2, 0.0], [-0.05, 0.0]], &[0.0, 0.0]).unwrap();
    let m = sim.masses().to_vec();
    let p0 = m[0] * 0.2 + m[1] * -0.05;
    let e0 = sim.kinetic_energy();
    sim.run(20_000).unwrap();
    let v = sim.velocities();
    let v1 = ((m[0] - m[1]) * 0.2 + 2.0 * m[1] * -0.05) / (m[0] + m[1]);
    let v2 = ((m[1] - m[0]) * -0.05 + 2.0 * m[0] * 0.2) / (m[0] + m[1]);
    assert!((v[0][0] - v1).abs() < 0.005 * v1.abs().max(0.05), "v1 {} vs {v1}", v[0][0]);
    assert!((v[1][0] - v2).abs() < 0.005 * v2.abs(), "v2 {} vs {v2}", v[1][0]);
    let p1 = m[0] * v[0][0] + m[1] * v[1][0];
    assert!((p1 - p0).abs() < 1e-12 * p0.abs());
    assert!((sim.kinetic_energy() / e0 - 1.0).abs() < 0.005);

    let mut mm = Material::sandstone();
    mm.props.fric = 0.0;
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [2.0 * R + 1e-6, 0.6 * R]], vec![R, R], vec![0, 0], mats(mm), no_damping())
            .unwrap();
    sim = with_fine_dt(sim, 50.0);
    sim.set_velocities(&[[0.1, 0.01], [-0.1, 0.0]], &[30.0, -10.0]).unwrap();
    let e0 = sim.kinetic_energy();
    let mom = |s: &Simulation| {
        let (m, v) = (s.masses(), s.velocities());
        [m[0] * v[0][0] + m[1] * v[1][0], m[0] * v[0][1] + m[1] * v[1][1]]
    };
    let q0 = mom(&sim);
    sim.run(30_000).unwrap();
    let q1 = mom(&sim);
    assert!((q1[0] - q0[0]).abs() < 1e-12 * q0[0].abs().max(1e-9) + 1e-18);
    assert!((q1[1] - q0[1]).abs() < 1e-12 * q0[1].abs().max(1e-9) + 1e-18);
    assert!((sim.kinetic_energy() / e0 - 1.0).abs() < 0.005, "energy ratio {}", sim.kinetic_energy() / e0);
    // They did collide.
    assert!(sim.velocities()[0][0] < 0.0);
}

/// Bonded pair with both disks driven kinematically (fixed = velocity held).
fn driven_bonded_pair(m: Material, v: [[f64; 2]; 2], w: [f64; 2], pre: f64) -> Simulation {
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [2.0 * R - pre, 0.0]], vec![R, R], vec![0, 0], mats(m), no_damping()).unwrap();
    sim.install_bonds(0.0).unwrap();
    sim.reset_contact_forces();
    sim.set_fixed(0, true).unwrap();
    sim.set_fixed(1, true).unwrap();
    sim.set_velocities(&v, &w).unwrap();
    sim
}

/// Steps the pulled pair one step at a time until its bond breaks; the
/// largest bond tension it carried (N).
fn peak_tension_until_break(sim: &mut Simulation) -> f64 {
    let mut fmax = 0.0f64;
    for _ in 0..4_000_000 {
        sim.run(1).unwrap();
        let p = &sim.pairs()[0];
        if p.bond != BOND_INTACT {
            break;
        }
        fmax = fmax.max(p.bond_fn);
    }
    fmax
}

#[test]
fn tension_break_at_strength_times_area() {
    // Tolerance 0.5%: the largest bond force before the break equals σ̄_c·Ā.
    let m = Material::sandstone();
    let (ten, t) = (m.props.pb_ten, 1.0);
    let mut sim = driven_bonded_pair(m, [[0.0; 2], [1e-3, 0.0]], [0.0; 2], 0.0);
    let area = 2.0 * R * t;
    let fmax = peak_tension_until_break(&mut sim);
    assert_eq!(sim.breaks().len(), 1);
    let b = sim.breaks()[0];
    assert_eq!(b.mode, BreakMode::Tension);
    assert_eq!((b.i, b.j, b.mat_i, b.mat_j), (0, 1, 0, 0));
    assert!((b.pos[0] - R).abs() < 0.01 * R && b.pos[1].abs() < 1e-12);
    assert!((fmax / (ten * area) - 1.0).abs() < 0.005, "{fmax} vs {}", ten * area);
}

#[test]
fn a_bond_with_a_strength_of_its_own_breaks_there() {
    // Tolerance 0.5%: with a spread, the pulled bond breaks at its own
    // σ̄_c·f·Ā, f the tensile factor drawn for the pair under the seed.
    let mut m = Material::sandstone();
    m.props.pb_ten_cv = 0.3;
    m.props.pb_coh_cv = 0.2;
    let ten = m.props.pb_ten;
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [2.0 * R, 0.0]], vec![R, R], vec![0, 0], mats(m), no_damping()).unwrap();
    // The first seed whose draw for this pair is well away from 1.
    let seed = (0..)
        .find(|&s| {
            let p = Pair { strength: pebbledem_core::draw_strength(s, 1, 0.3, 0.2), ..Pair::new(0, 1) };
            (p.ten_factor() - 1.0).abs() > 0.15
        })
        .unwrap();
    sim.set_bond_seed(seed);
    sim.install_bonds(0.0).unwrap();
    sim.reset_contact_forces();
    sim.set_fixed(0, true).unwrap();
    sim.set_fixed(1, true).unwrap();
    sim.set_velocities(&[[0.0; 2], [1e-3, 0.0]], &[0.0; 2]).unwrap();
    let p = sim.pairs()[0];
    let f = p.ten_factor();
    assert_eq!(p.strength, pebbledem_core::draw_strength(seed, 1, 0.3, 0.2));
    let fmax = peak_tension_until_break(&mut sim);
    assert_eq!(sim.breaks().len(), 1);
    assert!((fmax / (f * ten * 2.0 * R) - 1.0).abs() < 0.005, "{fmax} vs {}", f * ten * 2.0 * R);
}

#[test]
fn shear_break_follows_mohr_coulomb() {
    // Tolerance 0.5%: under compression σ < 0 the bond breaks in shear when
    // τ̄ = c̄ − σ·tan φ̄.
    let m = Material::sandstone();
    let (coh, tanfa) = (m.props.pb_coh, m.props.pb_fa.tan());
    let area = 2.0 * R;
    // First compress (normal approach), then shear at constant speed.
    let mut sim = driven_bonded_pair(m, [[0.0; 2], [-2e-3, 0.0]], [0.0; 2], 0.0);
    sim.run(200).unwrap();
    sim.set_velocities(&[[0.0; 2], [0.0, 2e-3]], &[0.0; 2]).unwrap();
    let mut last = (0.0, 0.0);
    for _ in 0..2_000_000 {
        sim.run(1).unwrap();
        let p = &sim.pairs()[0];
        if p.bond != BOND_INTACT {
            break;
        }
        last = (p.bond_fn, p.bond_fs);
    }
    assert_eq!(sim.breaks().len(), 1);
    assert_eq!(sim.breaks()[0].mode, BreakMode::Shear);
    let sigma = last.0 / area;
    assert!(sigma < 0.0, "bond was not in compression");
    let strength = coh - sigma * tanfa;
    let tau = last.1.abs() / area;
    assert!((tau / strength - 1.0).abs() < 0.005, "tau {tau} vs strength {strength}");
    assert!(strength > coh * 1.01, "compression should raise the strength");
}

#[test]
fn bending_break_when_moment_term_reaches_strength() {
    // Tolerance 0.5%: pure bending (opposite spins) breaks in tension when
    // β̄·|M̄|·R̄/Ī = σ̄_c.
    let m = Material::sandstone();
    let ten = m.props.pb_ten;
    let (rb, inertia) = (R, 2.0 / 3.0 * R * R * R);
    let mut sim = driven_bonded_pair(m, [[0.0; 2]; 2], [-0.05, 0.05], 0.0);
    let mut mmax = 0.0f64;
    for _ in 0..2_000_000 {
        sim.run(1).unwrap();
        let p = &sim.pairs()[0];
        if p.bond != BOND_INTACT {
            break;
        }
        mmax = mmax.max(p.bond_m.abs());
    }
    assert_eq!(sim.breaks().len(), 1);
    assert_eq!(sim.breaks()[0].mode, BreakMode::Tension);
    let expect = ten * inertia / rb;
    assert!((mmax / expect - 1.0).abs() < 0.005, "{mmax} vs {expect}");
}

fn cluster(order_reversed: bool) -> Simulation {
    // A small bonded cluster under gravity and a moving wall.
    let mut pos = Vec::new();
    let mut rad = Vec::new();
    for k in 0..6 {
        for l in 0..4 {
            let r = R * (0.8 + 0.04 * ((k * 7 + l * 3) % 5) as f64);
            pos.push([2.0 * R * k as f64 + if l % 2 == 1 { R } else { 0.0 }, 1.75 * R * l as f64 + R]);
            rad.push(r);
        }
    }
    let n = pos.len();
    let mut mat: Vec<u8> = (0..n).map(|k| (k % 3 == 0) as u8).collect();
    if order_reversed {
        pos.reverse();
        rad.reverse();
        mat.reverse();
    }
    let mats = MaterialTable::new(vec![Material::sandstone(), Material::gravel()]).unwrap();
    let params = Params { gravity: [0.0, -9.81e4], local_damping: 0.1, ..Params::default() };
    let mut sim = Simulation::new(pos, rad, mat, mats, params).unwrap();
    sim.install_bonds(0.2 * R).unwrap();
    sim.add_wall([-5.0 * R, 0.2 * R], [20.0 * R, 0.2 * R], [0.0, 0.3], 0.3).unwrap();
    sim.set_dt(Some(2e-8)).unwrap();
    sim
}

#[test]
fn swapping_particle_order_changes_nothing() {
    // Relabelling every particle (i ↔ n−1−i) swaps A and B in every pair; the
    // trajectories agree to 1e-9 relative (only summation order differs).
    let mut a = cluster(false);
    let mut b = cluster(true);
    a.run(4000).unwrap();
    b.run(4000).unwrap();
    let n = a.len();
    let span = 12.0 * R;
    for k in 0..n {
        let (pa, pb) = (a.positions()[k], b.positions()[n - 1 - k]);
        assert!((pa[0] - pb[0]).abs() < 1e-9 * span && (pa[1] - pb[1]).abs() < 1e-9 * span, "particle {k}");
        assert!((a.rotations()[k] - b.rotations()[n - 1 - k]).abs() < 1e-9);
    }
    assert_eq!(a.breaks().len(), b.breaks().len());
    assert!(!a.breaks().is_empty(), "the test should break some bonds");
}

#[test]
fn cantilever_chain_deflects_as_beam_theory() {
    // Euler–Bernoulli: δ = P·L³/(3·Ē·Ī), L from the clamped disk's centre to
    // the loaded one's. Discretisation and shear add < 0.1%; tolerance 1%.
    let n = 16;
    let mut m = Material::sandstone();
    m.props.pb_ten = 1e12;
    m.props.pb_coh = 1e12;
    let pos: Vec<[f64; 2]> = (0..n).map(|k| [2.0 * R * k as f64, 0.0]).collect();
    let mut sim = Simulation::new(
        pos,
        vec![R; n],
        vec![0; n],
        mats(m.clone()),
        Params { local_damping: 0.7, ..Params::default() },
    )
    .unwrap();
    assert_eq!(sim.install_bonds(1e-9).unwrap(), n - 1);
    sim.set_fixed(0, true).unwrap();
    let l = 2.0 * R * (n - 1) as f64;
    let ei = m.props.pb_emod * 2.0 / 3.0 * R * R * R;
    let p = 1e-3 * 3.0 * ei / (l * l); // tip deflection 1e-3·L: small rotations
    sim.set_external_load(n - 1, [0.0, -p], 0.0).unwrap();
    let mut last = 0.0;
    for _ in 0..400 {
        sim.run(2000).unwrap();
        let d = sim.positions()[n - 1][1];
        if (d - last).abs() < 1e-7 * d.abs() {
            break;
        }
        last = d;
    }
    let delta = -sim.positions()[n - 1][1];
    let expect = p * l.powi(3) / (3.0 * ei);
    assert!((delta / expect - 1.0).abs() < 0.01, "δ = {delta}, beam theory {expect}");
}

#[test]
fn disk_on_wall_settles_at_mg_over_kn() {
    // Overlap m·g/k_n with k_n = 2·t·E* (wall contact); tolerance 0.1%.
    let m = Material::sandstone();
    let kn = 2.0 * m.props.emod;
    let g = 9.81;
    let mut sim =
        Simulation::new(vec![[0.0, R]], vec![R], vec![0], mats(m), Params { gravity: [0.0, -g], ..Params::default() })
            .unwrap();
    sim.add_wall([-2.0 * R, 0.0], [2.0 * R, 0.0], [0.0; 2], 0.5).unwrap();
    sim.run(20_000).unwrap();
    let overlap = R - sim.positions()[0][1];
    let expect = sim.masses()[0] * g / kn;
    assert!((overlap / expect - 1.0).abs() < 1e-3, "{overlap} vs {expect}");
    // The wall measures the disk's weight.
    assert!((sim.walls()[0].force[1] / -(sim.masses()[0] * g) - 1.0).abs() < 1e-3);
}

#[test]
fn unstable_time_step_is_refused() {
    let sim = pair_sim(Material::sandstone(), Params::default());
    let stable = sim.stable_dt();
    let params = Params { dt: Some(stable * 1.5), ..Params::default() };
    let err =
        Simulation::new(vec![[0.0, 0.0], [2.0 * R, 0.0]], vec![R, R], vec![0, 0], mats(Material::sandstone()), params)
            .unwrap_err();
    match err {
        Error::UnstableTimeStep { dt, stable: s } => {
            assert_eq!(dt, stable * 1.5);
            assert!((s - stable).abs() < 1e-15);
        }
        e => panic!("wrong error {e}"),
    }
    assert!(err.to_string().contains("stable time step"));
    // Bonds raise the stiffness: a step fine before bonding is refused after.
    let mut sim = pair_sim(Material::sandstone(), Params::default());
    let before = sim.stable_dt();
    sim.set_dt(Some(before * 0.95)).unwrap();
    assert!(sim.install_bonds(0.0).is_err());
}

#[test]
fn nan_stops_the_run_naming_step_particle_quantity() {
    // Two coincident centres give an undefined normal: the run stops at step
    // 0, naming particle 0 and the force, with positions untouched.
    let mut sim = Simulation::new(
        vec![[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]],
        vec![R; 3],
        vec![0; 3],
        mats(Material::sandstone()),
        Params::default(),
    )
    .unwrap();
    let before = sim.positions().to_vec();
    match sim.run(10).unwrap_err() {
        Error::NonFinite { step, particle, quantity } => {
            assert_eq!((step, particle, quantity), (0, 1, "force"));
        }
        e => panic!("wrong error {e}"),
    }
    assert_eq!(sim.positions(), &before[..]);
}

#[test]
fn chip_leaving_the_domain_flies_free_then_is_taken_out() {
    // A disk shot off a resting row flies in a straight line (exact to 1e-9
    // of its travel) until it leaves the domain; at the next rebuild it is
    // fixed at rest, after which the resting row triggers no rebuild at all.
    let n = 6;
    let mut pos: Vec<[f64; 2]> = (0..n).map(|k| [2.0 * R * k as f64, 0.0]).collect();
    pos.push([0.0, 10.0 * R]);
    let mut sim =
        Simulation::new(pos.clone(), vec![R; n + 1], vec![0; n + 1], mats(Material::sandstone()), no_damping())
            .unwrap();
    sim.install_bonds(0.0).unwrap();
    let mut v = vec![[0.0; 2]; n + 1];
    v[n] = [0.0, 50.0];
    sim.set_velocities(&v, &vec![0.0; n + 1]).unwrap();
    assert!(sim.set_domain(Some([-2.0 * R, -2.0 * R, 12.0 * R, 8.0 * R])).is_err(), "the chip starts outside");
    let top = 40.0 * R;
    sim.set_domain(Some([-2.0 * R, -2.0 * R, 12.0 * R, top])).unwrap();
    let t_out = (top - 10.0 * R) / 50.0;
    let steps = (0.5 * t_out / sim.dt()) as u64;
    sim.run(steps).unwrap();
    let y = sim.positions()[n][1];
    let exact = 10.0 * R + 50.0 * sim.time();
    assert!((y - exact).abs() < 1e-9 * (exact - 10.0 * R), "free flight {y} vs {exact}");
    assert!(sim.escaped().is_empty());
    sim.run(steps * 3).unwrap();
    assert_eq!(sim.escaped(), &[n as u32]);
    assert!(sim.fixed()[n] && sim.velocities()[n] == [0.0, 0.0]);
    let (rb, at) = (sim.rebuild_count(), sim.positions()[n]);
    sim.run(20_000).unwrap();
    assert_eq!(sim.rebuild_count(), rb, "nothing moves: no rebuild");
    assert_eq!(sim.positions()[n], at);
    for k in 0..n {
        assert_eq!(sim.positions()[k], pos[k], "the row stays at rest");
    }
}

#[test]
fn bad_inputs_are_refused_with_names() {
    let m = || mats(Material::sandstone());
    let e = Simulation::new(vec![[0.0, 0.0]], vec![-1.0], vec![0], m(), Params::default()).unwrap_err();
    assert!(e.to_string().contains("radii[0]"), "{e}");
    let e = Simulation::new(vec![[f64::NAN, 0.0]], vec![1.0], vec![0], m(), Params::default()).unwrap_err();
    assert!(e.to_string().contains("positions[0][0]"), "{e}");
    let e = Simulation::new(vec![[0.0, 0.0]], vec![1.0], vec![3], m(), Params::default()).unwrap_err();
    assert!(e.to_string().contains("material_ids[0]"), "{e}");
    let e = Simulation::new(vec![[0.0, 0.0]], vec![1.0, 2.0], vec![0], m(), Params::default()).unwrap_err();
    assert!(e.to_string().contains("radii"), "{e}");
    let mut sim = Simulation::new(vec![[0.0, 0.0]], vec![1.0], vec![0], m(), Params::default()).unwrap();
    let e = sim.add_wall([1.0, 1.0], [1.0, 1.0], [0.0; 2], 0.0).unwrap_err();
    assert!(e.to_string().contains("walls[0].length"), "{e}");
    assert!(sim.walls().is_empty(), "nothing half-built");
    let mut bad = Material::sandstone();
    bad.props.kratio = 0.0;
    let e = MaterialTable::new(vec![bad]).unwrap_err();
    assert!(e.to_string().contains("materials[0].kratio"), "{e}");
}

mod bodies {
    use pebbledem_core::bench::bonded_packing;
    use pebbledem_core::drive::{DriveParams, Impact};
    use pebbledem_core::BodyMotion;

    fn block() -> pebbledem_core::Simulation {
        let mut sim = bonded_packing(1200, 2, 5).unwrap();
        // Clamp the bottom row.
        let ymin = sim.positions().iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
        let base: Vec<usize> = (0..sim.len()).filter(|&k| sim.positions()[k][1] < ymin + 1e-3).collect();
        for k in base {
            sim.set_fixed(k, true).unwrap();
        }
        sim
    }

    fn top_and_span(sim: &pebbledem_core::Simulation) -> (f64, f64, f64) {
        let top = sim.positions().iter().zip(sim.radii()).map(|(p, r)| p[1] + r).fold(f64::MIN, f64::max);
        let x0 = sim.positions().iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        let x1 = sim.positions().iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
        (top, x0, x1)
    }

    #[test]
    fn pushed_cutter_feels_the_sum_of_its_contacts() {
        // Newton's third law across the body: the body's force equals minus
        // the sum of the forces its faces put on the disks (to rounding).
        let mut sim = block();
        let (top, x0, _) = top_and_span(&sim);
        let verts = [
            [x0 - 3.6e-3, top - 1e-3],
            [x0 - 0.6e-3, top - 1e-3],
            [x0 - 0.6e-3, top + 4e-3],
            [x0 - 3.6e-3, top + 4e-3],
        ];
        let b = sim.add_body(&verts, 0.4, [1.0, 0.0], 0.5, BodyMotion::Kinematic).unwrap();
        sim.run(8000).unwrap();
        let body = &sim.bodies()[b];
        let walls = &body.walls;
        let mut on_disks = [0.0; 2];
        for c in sim.wall_contacts() {
            if walls.contains(&(c.w as usize)) {
                on_disks[0] += c.f[0];
                on_disks[1] += c.f[1];
            }
        }
        let f = body.contact_force;
        assert!(f[0] < -1.0, "the rock resists the cut: {f:?}");
        assert!((f[0] + on_disks[0]).abs() < 1e-9 * f[0].abs() && (f[1] + on_disks[1]).abs() < 1e-9 * f[0].abs());
        assert!((body.disp[0] - 8000.0 * sim.dt()).abs() < 1e-12, "kinematic body moves at its speed");
        assert!(!sim.breaks().is_empty(), "cutting breaks bonds");
    }

    #[test]
    fn weighted_cutter_settles_on_the_rock_with_reaction_equal_to_wob() {
        // Static equilibrium of a dynamic body: the rock's vertical reaction
        // balances the weight on bit within 1% once settled (damped bed).
        let mut sim = block();
        let (top, x0, x1) = top_and_span(&sim);
        let xm = 0.5 * (x0 + x1);
        let verts =
            [[xm - 3e-3, top + 1e-5], [xm + 3e-3, top + 1e-5], [xm + 3e-3, top + 3e-3], [xm - 3e-3, top + 3e-3]];
        let b = sim.add_body(&verts, 0.05, [0.0, 0.0], 0.5, BodyMotion::Dynamic).unwrap();
        let wob = 2000.0;
        sim.set_body_impact(b, Impact { q_h: 0.0, q_v: 0.0, freq: 0.0, f_wob: wob }).unwrap();
        // The drive chain with v_t = 0 holds x.
        // Table 3's springs and dampers (k_hb 1e9, c_hp 5e4, α 0.005, β 0.01, γ 0.001).
        let chain =
            DriveParams { v_t: 0.0, k_hp: 0.01 * 1e9, c_hp: 5e4, m_eq: 0.05 / 0.005, k_hb: 1e9, c_hb: 5e4 / 0.001 };
        sim.set_body_drive(b, chain).unwrap();
        let mut fy = 0.0;
        for _ in 0..40 {
            sim.run(1000).unwrap();
            fy = sim.bodies()[b].contact_force[1];
        }
        assert!((fy / wob - 1.0).abs() < 0.01, "reaction {fy} vs WOB {wob}");
    }
}

#[test]
fn wall_servo_holds_its_target_force() {
    // A fixed disk under a servo-controlled wall: the servo must settle at the
    // target force F, i.e. at the overlap F/k_n with k_n = 2·t·E* (wall
    // contact). Tolerance 1e-6 on the force, 1e-6 on the overlap; then a new
    // target moves it to the new overlap, and the servo state survives a
    // save and restore bit for bit.
    let m = Material::sandstone();
    let kn = 2.0 * m.props.emod;
    let mut sim = Simulation::new(vec![[0.0, 0.0]], vec![R], vec![0], mats(m), Params::default()).unwrap();
    sim.set_fixed(0, true).unwrap();
    let w = sim.add_wall([2.0 * R, 1.01 * R], [-2.0 * R, 1.01 * R], [0.0; 2], 0.0).unwrap();
    let dt = sim.stable_dt();
    let gain = 0.5 / (kn * dt);
    for target in [2.0e3, 5.0e3] {
        sim.set_wall_servo(w, [0.0, 2.0], target, gain, 0.01).unwrap();
        sim.run(20_000).unwrap();
        let overlap = R - sim.walls()[w].a[1];
        assert!((overlap / (target / kn) - 1.0).abs() < 1e-6, "overlap {overlap} vs {}", target / kn);
        assert!((sim.walls()[w].force[1] / target - 1.0).abs() < 1e-6);
        let (mean, n, _) = sim.take_wall_servo_mean(w).unwrap();
        assert_eq!(n, 20_000);
        assert!(mean > 0.0 && mean.is_finite());
    }
    let mut copy = Simulation::from_state_bytes(&sim.to_state_bytes()).unwrap();
    sim.set_wall_servo_target(w, 3.0e3).unwrap();
    copy.set_wall_servo_target(w, 3.0e3).unwrap();
    sim.run(500).unwrap();
    copy.run(500).unwrap();
    assert_eq!(sim.walls()[w].a, copy.walls()[w].a);
    assert!(sim.set_wall_servo(w, [0.0, 0.0], 1.0, gain, 0.01).is_err());
    assert!(sim.set_wall_servo(w, [0.0, 1.0], -1.0, gain, 0.01).is_err());
    assert!(sim.set_wall_servo_target(w + 1, 1.0).is_err());
    sim.clear_wall_servo(w);
    assert!(sim.take_wall_servo_mean(w).is_err());
}

/// A disk of radius R resting on a flat wall under gravity, with rolling
/// resistance μ_r and no local damping.
fn disk_on_a_flat(mu_r: f64) -> Simulation {
    let mut m = Material::sandstone();
    m.props.rr_fric = mu_r;
    let params = Params { gravity: [0.0, -9.81], ..no_damping() };
    let mut sim = Simulation::new(vec![[0.0, R]], vec![R], vec![0], mats(m), params).unwrap();
    sim.add_wall([-1.0, 0.0], [1.0, 0.0], [0.0, 0.0], 0.65).unwrap();
    sim.run(2000).unwrap();
    sim.zero_velocities();
    sim
}

#[test]
fn a_rolling_disk_stops_where_the_moment_limit_says() {
    // Tolerance 1%: rolling without slip against the moment μ_r·R·m·g, a disk
    // (I = m R²/2) decelerates at (2/3)·μ_r·g and stops after
    // s = 3·v0²/(4·μ_r·g); the moment never exceeds its limit; without
    // rolling resistance it keeps rolling.
    let (v0, g) = (0.05, 9.81);
    for mu_r in [0.05, 0.2] {
        let mut sim = disk_on_a_flat(mu_r);
        let x0 = sim.positions()[0][0];
        sim.set_velocities(&[[v0, 0.0]], &[-v0 / R]).unwrap();
        let mut steps = 0;
        while sim.velocities()[0][0] > 0.0 && steps < 5_000_000 {
            sim.run(20).unwrap();
            steps += 20;
            let c = sim.wall_contacts()[0];
            assert!(c.mr.abs() <= mu_r * R * c.lin_fn * (1.0 + 1e-12), "moment {} above its limit", c.mr);
        }
        let s = sim.positions()[0][0] - x0;
        let want = 3.0 * v0 * v0 / (4.0 * mu_r * g);
        assert!((s / want - 1.0).abs() < 0.01, "mu_r {mu_r}: stopped after {s} m against {want} m");
        // Rolled, did not slide: ω·R ≈ −v all the way (checked at the end).
        let w = sim.angular_velocities()[0];
        assert!((w * R).abs() < 1e-3 * v0, "still spinning at {w} rad/s");
    }
    let mut free = disk_on_a_flat(0.0);
    free.set_velocities(&[[v0, 0.0]], &[-v0 / R]).unwrap();
    free.run(100_000).unwrap();
    assert!((free.velocities()[0][0] / v0 - 1.0).abs() < 1e-3, "no rolling resistance: it keeps rolling");
}

#[test]
fn a_spun_pair_carries_a_rolling_moment_up_to_its_limit_and_books_it() {
    // Two unbonded disks pressed together, one turned against the other:
    // the rolling moment M_r (in the pair's `bond_m`) grows elastically with
    // k_r = k_s R̄² and stops at μ_r·R̄·F_n; the energy budget closes to
    // 1e-5 of the work with the rolling slip booked as friction.
    let mu_r = 0.1;
    let mut m = Material::sandstone();
    m.props.rr_fric = mu_r;
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [2.0 * R - 1e-6, 0.0]], vec![R, R], vec![0, 0], mats(m), no_damping())
            .unwrap();
    sim.set_fixed(0, true).unwrap();
    sim.set_fixed(1, true).unwrap();
    // (one step first, so that the contact's force, and its strain energy, exist when the budget starts)
    sim.run(1).unwrap();
    sim.start_energy();
    sim.set_velocities(&[[0.0; 2], [0.0; 2]], &[0.0, 0.5]).unwrap();
    let rbar = R / 2.0;
    let mut peak = 0.0f64;
    for _ in 0..2000 {
        sim.run(50).unwrap();
        let p = sim.pairs()[0];
        assert!(p.bond_m.abs() <= mu_r * rbar * p.lin_fn * (1.0 + 1e-12));
        peak = peak.max(p.bond_m.abs());
    }
    let p = sim.pairs()[0];
    assert!((peak / (mu_r * rbar * p.lin_fn) - 1.0).abs() < 1e-9, "the moment reaches its cap");
    let b = sim.energy().unwrap();
    assert!(b.ledger.friction > 0.0);
    assert!(b.closure_error() < 1e-5, "closure {}", b.closure_error());
}
