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

#[test]
fn each_group_of_disks_leaves_only_its_own_box() {
    // Two groups of one disk each, side by side, each with its own box. Both
    // disks move into the other's box: each is outside its own box, so both
    // are taken out, though the union of the boxes holds them.
    let mats = MaterialTable::new(vec![Material::sandstone()]).unwrap();
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [10.0 * R, 0.0]], vec![R, R], vec![0, 0], mats, Params::default()).unwrap();
    let boxes = [[-4.0 * R, -4.0 * R, 4.0 * R, 4.0 * R], [6.0 * R, -4.0 * R, 14.0 * R, 4.0 * R]];
    sim.set_domains(&boxes, &[0, 1]).unwrap();
    assert_eq!(sim.domains(), vec![(boxes[0], 0), (boxes[1], 1)]);
    assert_eq!(sim.domain(), None, "two boxes are not one");
    sim.run(50).unwrap();
    assert!(sim.escaped().is_empty());
    sim.set_positions(&[[10.0 * R, 0.0], [0.0, 0.0]]).unwrap();
    sim.run(50).unwrap();
    assert_eq!(sim.escaped(), &[0, 1]);
    // Only disk 1 outside its box: only it goes.
    let mats = MaterialTable::new(vec![Material::sandstone()]).unwrap();
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [10.0 * R, 0.0]], vec![R, R], vec![0, 0], mats, Params::default()).unwrap();
    sim.set_domains(&boxes, &[0, 1]).unwrap();
    sim.set_positions(&[[2.0 * R, 0.0], [5.0 * R, 0.0]]).unwrap();
    sim.run(50).unwrap();
    assert_eq!(sim.escaped(), &[1]);
    // The boxes survive a checkpoint.
    let back = Simulation::from_state_bytes(&sim.to_state_bytes()).unwrap();
    assert_eq!(back.domains(), sim.domains());
    assert_eq!(back.escaped(), sim.escaped());
}

#[test]
fn bad_domain_groups_are_refused_by_name() {
    let mats = MaterialTable::new(vec![Material::sandstone()]).unwrap();
    let mut sim =
        Simulation::new(vec![[0.0, 0.0], [10.0 * R, 0.0]], vec![R, R], vec![0, 0], mats, Params::default()).unwrap();
    let b = [-4.0 * R, -4.0 * R, 14.0 * R, 4.0 * R];
    for (starts, boxes) in
        [(vec![1usize], vec![b]), (vec![0, 0], vec![b, b]), (vec![0, 2], vec![b, b]), (vec![0], vec![b, b])]
    {
        let e = sim.set_domains(&boxes, &starts).unwrap_err().to_string();
        assert!(e.contains("domain.starts"), "{e}");
    }
    // Disk 1 outside the first box, which is its group's.
    let e = sim.set_domains(&[[-4.0 * R, -4.0 * R, 4.0 * R, 4.0 * R]], &[0]).unwrap_err().to_string();
    assert!(e.contains("free particle 1"), "{e}");
}
