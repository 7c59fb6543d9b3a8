//! The domain box: a disk that leaves it is deleted from the mechanics.

use pebbledem_core::{Material, MaterialTable, Params, Simulation};

const R: f64 = 0.5e-3;

#[test]
fn a_disk_that_leaves_the_domain_is_deleted_with_its_bonds() {
    // Two bonded disks; the second is moved outside the box. At the next
    // rebuild it is taken out: its bond is deleted (not logged as a break),
    // the first disk feels no force from it again, and it cannot be freed.
    let mats = MaterialTable::new(vec![Material::sandstone()]).unwrap();
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [2.0 * R, 0.0]], vec![R, R], vec![0, 0], mats, Params::default()).unwrap();
    assert_eq!(sim.install_bonds(1e-6).unwrap(), 1);
    sim.set_domain(Some([-2.0 * R, -2.0 * R, 4.0 * R, 2.0 * R])).unwrap();
    sim.set_positions(&[[0.0, 0.0], [2.0 * R, 3.0 * R]]).unwrap(); // stretched bond, disk 1 outside
    sim.run(200).unwrap();
    assert_eq!(sim.escaped(), &[1]);
    assert_eq!(sim.intact_bonds(), 0, "the removed disk's bond is deleted");
    assert!(sim.breaks().is_empty(), "a deletion is not a break");
    assert!(sim.pairs().iter().all(|p| p.j != 1 && p.i != 1), "no pair touches the removed disk");
    // Disk 0 was pulled for at most the steps before the rebuild, then feels nothing.
    let v0 = sim.velocities()[0];
    sim.run(500).unwrap();
    assert_eq!(sim.velocities()[0], v0, "no force on disk 0 after the deletion");
    assert_eq!(sim.forces()[0], [0.0, 0.0]);
    let e = sim.set_fixed(1, false).unwrap_err().to_string();
    assert!(e.contains("left the domain"), "{e}");
}
