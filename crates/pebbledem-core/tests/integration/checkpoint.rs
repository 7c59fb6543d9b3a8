//! Checkpoints: a run resumed from its state bytes is bit-identical to an
//! uninterrupted one; corrupted states are refused, never a panic.

use pebbledem_core::bench::bonded_packing;
use pebbledem_core::drive::DriveParams;
use pebbledem_core::{BodyMotion, Simulation, Stribeck};

fn cutting_setup() -> Simulation {
    let mut sim = bonded_packing(1500, 2, 11).unwrap();
    let top = sim.positions().iter().zip(sim.radii()).map(|(p, r)| p[1] + r).fold(f64::MIN, f64::max);
    let x0 = sim.positions().iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    let verts =
        [[x0 - 3.6e-3, top - 1e-3], [x0 - 0.6e-3, top - 1e-3], [x0 - 0.6e-3, top + 4e-3], [x0 - 3.6e-3, top + 4e-3]];
    let b = sim.add_body(&verts, 0.4, [0.0, 0.0], 0.5, BodyMotion::Dynamic).unwrap();
    let chain = DriveParams { v_t: 1.0, k_hp: 0.01 * 1e9, c_hp: 5e4, m_eq: 0.4 / 0.005, k_hb: 1e9, c_hb: 5e4 / 0.001 };
    sim.set_body_drive(b, chain).unwrap();
    sim.set_body_impact(b, pebbledem_core::drive::Impact { q_h: 0.4, q_v: 0.4, freq: 200.0, f_wob: 2000.0 }).unwrap();
    sim.set_body_stribeck(b, Stribeck { mu_s: 0.82, mu_d: 0.574, v_r: 0.2 }).unwrap();
    sim.add_wall([-1.0, 0.0], [1.0, 0.0], [0.0, 0.0], 0.3).unwrap();
    // A domain, and a chip shot out of it mid-run: the escape is state too.
    sim.set_domain(Some([x0 - 0.02, -0.01, 1.0, top + 0.02])).unwrap();
    let mut v = sim.velocities().to_vec();
    let chip = (0..v.len()).max_by(|&a, &b| sim.positions()[a][1].total_cmp(&sim.positions()[b][1])).unwrap();
    v[chip] = [0.0, 400.0];
    let w = sim.angular_velocities().to_vec();
    sim.set_velocities(&v, &w).unwrap();
    sim
}

#[test]
fn resume_is_bit_identical() {
    let mut a = cutting_setup();
    let mut b = cutting_setup();
    a.run(6000).unwrap();
    b.run(2500).unwrap();
    let bytes = b.to_state_bytes();
    let mut c = Simulation::from_state_bytes(&bytes).unwrap();
    drop(b);
    c.run(3500).unwrap();
    assert_eq!(a.state_checksum(), c.state_checksum());
    assert_eq!(a.breaks(), c.breaks());
    assert!(!a.breaks().is_empty());
    assert_eq!(a.step_count(), c.step_count());
    assert_eq!(a.time().to_bits(), c.time().to_bits());
    let (ba, bc) = (&a.bodies()[0], &c.bodies()[0]);
    assert_eq!(ba.disp, bc.disp);
    assert_eq!(ba.vel, bc.vel);
    assert_eq!(ba.drive.as_ref().unwrap().z, bc.drive.as_ref().unwrap().z);
    assert_eq!(a.escaped(), c.escaped());
    assert_eq!(a.escaped().len(), 1, "the chip left the domain");
    // A state of a state is the same state.
    assert_eq!(Simulation::from_state_bytes(&c.to_state_bytes()).unwrap().to_state_bytes(), c.to_state_bytes());
}

#[test]
fn corrupted_states_are_refused() {
    let mut s = cutting_setup();
    s.run(100).unwrap();
    let bytes = s.to_state_bytes();
    let mut tried = 0;
    // Every truncation point (sampled) and byte flips all give an error.
    for cut in (0..bytes.len()).step_by(bytes.len() / 500 + 1) {
        assert!(Simulation::from_state_bytes(&bytes[..cut]).is_err());
        tried += 1;
    }
    let mut x = 0x1234_5678_u64;
    for _ in 0..500 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let mut b = bytes.clone();
        let k = (x as usize) % b.len();
        b[k] ^= 1 << (x % 8);
        assert!(Simulation::from_state_bytes(&b).is_err(), "flip at {k}");
        tried += 1;
    }
    assert!(Simulation::from_state_bytes(b"not a state at all").is_err());
    assert!(tried > 900);
}

/// FNV-1a, as the state trailer uses it.
fn fnv(b: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &x in b {
        h ^= x as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[test]
fn another_state_format_is_refused_by_name() {
    let sim = cutting_setup();
    let mut bytes = sim.to_state_bytes();
    // Format 1 (before the domain section), with a valid trailer: the version
    // is read and refused by name, not misread as format 2.
    bytes[8..12].copy_from_slice(&1u32.to_le_bytes());
    let n = bytes.len();
    let h = fnv(&bytes[..n - 8]);
    bytes[n - 8..].copy_from_slice(&h.to_le_bytes());
    let e = Simulation::from_state_bytes(&bytes).unwrap_err().to_string();
    assert!(e.contains("checkpoint.format_version") && e.contains('1'), "{e}");
}

#[test]
fn every_state_group_round_trips_byte_for_byte() {
    // Encoding what was decoded gives the same bytes: each group writes back
    // exactly what it read (particles, pairs, walls, bodies with drives,
    // break log, clock, domain).
    let mut sim = cutting_setup();
    sim.run(400).unwrap();
    let a = sim.to_state_bytes();
    let b = Simulation::from_state_bytes(&a).unwrap().to_state_bytes();
    assert_eq!(a, b);
}
