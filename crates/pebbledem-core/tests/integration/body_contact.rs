//! One contact per (disk, body) at the nearest feature of the polygon: a disk
//! at a convex vertex feels what it feels on a face at the same overlap (a
//! corner rounded to radius zero), not the sum of two faces, and the force is
//! continuous as the disk goes round the vertex. Tolerances are stated.

use pebbledem_core::{BodyMotion, Material, MaterialTable, Params, Simulation};

const R: f64 = 0.5e-3;
const A: f64 = 4e-3; // the body is the square [0, A]²

/// A fixed disk at `centre`, and a kinematic square body at rest, frictionless.
fn setup(centre: [f64; 2]) -> Simulation {
    let mats = MaterialTable::new(vec![Material::sandstone()]).unwrap();
    let mut sim = Simulation::new(vec![centre], vec![R], vec![0], mats, Params::default()).unwrap();
    sim.set_fixed(0, true).unwrap();
    let verts = [[0.0, 0.0], [A, 0.0], [A, A], [0.0, A]];
    sim.add_body(&verts, 1.0, [0.0, 0.0], 0.0, BodyMotion::Kinematic).unwrap();
    sim
}

/// The force of the disk on the body after one step (N).
fn force_at(centre: [f64; 2]) -> [f64; 2] {
    let mut sim = setup(centre);
    sim.run(1).unwrap();
    assert_eq!(sim.wall_contacts().len(), 1, "one candidate contact per (disk, body)");
    sim.bodies()[0].contact_force
}

fn kn() -> f64 {
    2.0 * 1.0 * Material::sandstone().props.emod // k_n = 2 t E* of a wall contact, t = 1 m
}

#[test]
fn a_disk_on_a_vertex_feels_one_contact_as_on_a_face() {
    let delta = 2e-6;
    let face = force_at([A + R - delta, 0.5 * A]);
    // On the face: the disk pushes the body in −x by k_n δ (relative 1e-9).
    assert!((face[0] / (-kn() * delta) - 1.0).abs() < 1e-9 && face[1].abs() < 1e-12 * kn() * delta, "{face:?}");
    // On the vertex (A, A), along the bisector, at the same overlap: the same
    // magnitude (one contact), along the bisector; two faces would give 2 k_n δ/√2 each.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let corner = force_at([A + (R - delta) * s, A + (R - delta) * s]);
    let mag = (corner[0].powi(2) + corner[1].powi(2)).sqrt();
    assert!((mag / (kn() * delta) - 1.0).abs() < 1e-6, "{mag} vs {}", kn() * delta);
    assert!((corner[0] - corner[1]).abs() < 1e-9 * mag && corner[0] < 0.0, "along the bisector: {corner:?}");
}

#[test]
fn the_force_is_continuous_round_a_vertex() {
    // The centre goes along the face x = A up to the vertex's level, round the
    // vertex on an arc, then along the face y = A, always R − δ from the
    // polygon: the magnitude stays k_n δ and the direction turns smoothly.
    let delta = 2e-6;
    let d = R - delta;
    let mut path = Vec::new();
    for k in 0..20 {
        path.push([A + d, A - 1e-4 + 1e-4 * k as f64 / 20.0]);
    }
    for k in 0..=90 {
        let phi = (k as f64).to_radians();
        path.push([A + d * phi.cos(), A + d * phi.sin()]);
    }
    for k in 1..20 {
        path.push([A - 1e-4 * k as f64 / 20.0, A + d]);
    }
    let mut last_angle: Option<f64> = None;
    for c in path {
        let f = force_at(c);
        let mag = (f[0].powi(2) + f[1].powi(2)).sqrt();
        assert!((mag / (kn() * delta) - 1.0).abs() < 1e-6, "at {c:?}: {mag}");
        let angle = f[1].atan2(f[0]);
        if let Some(a) = last_angle {
            // Steps of at most a degree of arc, or none along a face (the
            // difference taken on the circle: the angle is near ±π here).
            let step = (angle - a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
            assert!(step.abs() < 1.0001f64.to_radians(), "jump {step} rad at {c:?}");
        }
        last_angle = Some(angle);
    }
}

#[test]
fn a_disk_whose_centre_crossed_a_face_is_pushed_out_not_pulled_through() {
    // Centre 0.2 R inside the face x = A: the nearest feature is that face and
    // the force pushes the disk out (+x on the disk, −x on the body) by
    // k_n (R + 0.2 R).
    let f = force_at([A - 0.2 * R, 0.5 * A]);
    assert!((f[0] / (-kn() * 1.2 * R) - 1.0).abs() < 1e-9, "{f:?}");
}

#[test]
fn body_work_is_force_times_displacement() {
    // A kinematic body moving at v into a fixed disk: the work it does on the
    // rock is Σ −F·Δx, here Σ k_n δ_n v Δt over the steps of contact, which
    // the trapezoid of the linear force ramp gives in closed form to O(Δt).
    let v = 0.01;
    let mats = MaterialTable::new(vec![Material::sandstone()]).unwrap();
    let mut sim = Simulation::new(vec![[A + R + 1e-7, 0.5 * A]], vec![R], vec![0], mats, Params::default()).unwrap();
    sim.set_fixed(0, true).unwrap();
    let verts = [[0.0, 0.0], [A, 0.0], [A, A], [0.0, A]];
    let b = sim.add_body(&verts, 1.0, [v, 0.0], 0.0, BodyMotion::Kinematic).unwrap();
    // Every disk is fixed, so any step is stable: choose one that resolves the ramp.
    sim.set_dt(Some(1e-8)).unwrap();
    let steps = 2000u64;
    sim.run(steps).unwrap();
    let travel = sim.bodies()[b].disp[0];
    let pen = travel - 1e-7;
    assert!(pen > 0.0);
    let expect = 0.5 * kn() * pen * pen;
    let w = sim.bodies()[b].work;
    assert!((w / expect - 1.0).abs() < 0.01, "work {w} vs ½ k_n δ² = {expect}");
}

#[test]
fn vertical_inertia_is_its_own_parameter() {
    // A dynamic body with no contact, pressed down by a weight on bit W: its
    // vertical velocity after time T is −W T / m_v, whatever its mass (which
    // the drive chain would pull). Central differences are exact here.
    use pebbledem_core::drive::Impact;
    let mats = MaterialTable::new(vec![Material::sandstone()]).unwrap();
    let mut sim = Simulation::new(vec![[1.0, 1.0]], vec![R], vec![0], mats, Params::default()).unwrap();
    sim.set_fixed(0, true).unwrap();
    let verts = [[0.0, 0.0], [A, 0.0], [A, A], [0.0, A]];
    let b = sim.add_body(&verts, 0.4, [0.0, 0.0], 0.0, BodyMotion::Dynamic).unwrap();
    sim.set_body_impact(b, Impact { q_h: 0.0, q_v: 0.0, freq: 0.0, f_wob: 100.0 }).unwrap();
    sim.set_body_vertical_mass(b, 50.0).unwrap();
    sim.set_dt(Some(1e-6)).unwrap();
    sim.run(1000).unwrap();
    let vy = sim.bodies()[b].vel[1];
    assert!((vy / (-100.0 * 1e-3 / 50.0) - 1.0).abs() < 1e-9, "{vy}");
    assert_eq!(sim.bodies()[b].vel[0], 0.0);
    assert!(sim.set_body_vertical_mass(b, 0.0).unwrap_err().to_string().contains("body.vertical_mass"));
}

#[test]
fn a_cutter_dashpot_sets_the_restitution_of_a_bounce() {
    // A free disk thrown at a body face bounces back with e = exp(−πβ/√(1−β²))
    // (linear spring-dashpot, the disk's mass against a rigid face); 2%.
    for beta in [0.1, 0.3] {
        let mats = MaterialTable::new(vec![Material::sandstone()]).unwrap();
        let mut sim = Simulation::new(
            vec![[A + R + 1e-6, 0.5 * A]],
            vec![R],
            vec![0],
            mats,
            Params { local_damping: 0.0, ..Params::default() },
        )
        .unwrap();
        let verts = [[0.0, 0.0], [A, 0.0], [A, A], [0.0, A]];
        let b = sim.add_body(&verts, 1.0, [0.0, 0.0], 0.0, BodyMotion::Kinematic).unwrap();
        sim.set_body_contact_damping(b, beta).unwrap();
        let dt = sim.stable_dt() / 50.0;
        sim.set_dt(Some(dt)).unwrap();
        sim.set_velocities(&[[-0.1, 0.0]], &[0.0]).unwrap();
        for _ in 0..200 {
            sim.run(100).unwrap();
            if sim.velocities()[0][0] > 0.0 && sim.wall_contacts().iter().all(|c| c.lin_fn == 0.0) {
                break;
            }
        }
        let e = sim.velocities()[0][0] / 0.1;
        let expect = (-std::f64::consts::PI * beta / (1.0 - beta * beta).sqrt()).exp();
        assert!((e / expect - 1.0).abs() < 0.02, "beta {beta}: e {e} vs {expect}");
    }
}

#[test]
fn a_body_of_two_parts_sums_their_forces_and_moves_them_together() {
    // Two squares, far apart, one body; a fixed disk pressed into the right
    // face of each at overlaps δ and 2δ. The body's force is the sum of the
    // two faces' (3 k_n δ in −x, to 1e-9), each part's walls carry their own,
    // and under a net force the two squares move by the same displacement.
    let delta = 2e-6;
    let off = 10.0 * A;
    let mats = MaterialTable::new(vec![Material::sandstone()]).unwrap();
    let centres = vec![[A + R - delta, 0.5 * A], [off + A + R - 2.0 * delta, 0.5 * A]];
    let mut sim = Simulation::new(centres, vec![R, R], vec![0, 0], mats, Params::default()).unwrap();
    sim.set_fixed(0, true).unwrap();
    sim.set_fixed(1, true).unwrap();
    let sq = |x: f64| [[x, 0.0], [x + A, 0.0], [x + A, A], [x, A]];
    let (p0, p1) = (sq(0.0), sq(off));
    let b = sim.add_body_parts(&[&p0, &p1], 1.0, [0.0, 0.0], 0.0, BodyMotion::Dynamic).unwrap();
    assert_eq!(sim.bodies()[b].walls, (0..8).collect::<Vec<_>>(), "the parts' walls in order");
    sim.set_dt(Some(1e-8)).unwrap();
    sim.run(1).unwrap();
    let f = sim.bodies()[b].contact_force;
    assert!((f[0] / (-3.0 * kn() * delta) - 1.0).abs() < 1e-9 && f[1].abs() < 1e-9 * kn() * delta, "{f:?}");
    assert_eq!(sim.bodies()[b].parts, vec![4, 4]);
    // Each part's contacts are held on its first wall.
    let part = |k: usize| -> f64 { sim.walls()[4 * k].force[0] };
    assert!(
        (part(0) / (-kn() * delta) - 1.0).abs() < 1e-9 && (part(1) / (-2.0 * kn() * delta) - 1.0).abs() < 1e-9,
        "{} {} {:?}",
        part(0),
        part(1),
        sim.walls().iter().map(|w| w.force).collect::<Vec<_>>()
    );
    sim.run(100).unwrap();
    let segs = sim.walls();
    let moved = |w: usize, x0: f64| segs[w].a[0] - x0;
    assert!(moved(0, 0.0) < 0.0, "pushed back");
    // The same displacement (to the rounding of positions 40 mm apart).
    assert!((moved(0, 0.0) - moved(4, off)).abs() < 1e-15 * off * 100.0, "the parts move together");
    assert!(sim
        .add_body_parts(&[], 1.0, [0.0, 0.0], 0.0, BodyMotion::Dynamic)
        .unwrap_err()
        .to_string()
        .contains("body.parts"));
}
