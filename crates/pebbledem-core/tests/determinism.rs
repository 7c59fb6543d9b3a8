//! Bit-identical results on 1 and 2 threads, including the break log.

use pebbledem_core::bench::bonded_packing;

#[test]
fn one_and_two_threads_are_bit_identical() {
    let run = |threads: usize| {
        let mut sim = bonded_packing(1600, threads, 7).unwrap();
        let top = sim.positions().iter().zip(sim.radii()).map(|(p, r)| p[1] + r).fold(f64::MIN, f64::max);
        sim.add_wall([-1.0, top], [1.0, top], [0.0, -2.0], 0.3).unwrap();
        sim.add_wall([1.0, 0.0], [-1.0, 0.0], [0.0, 0.0], 0.3).unwrap();
        sim.run(3000).unwrap();
        (sim.state_checksum(), sim.breaks().to_vec(), sim.walls()[0].force)
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.0, b.0);
    assert_eq!(a.1, b.1);
    assert_eq!(a.2, b.2);
    assert!(!a.1.is_empty(), "the platen should break bonds");
}
