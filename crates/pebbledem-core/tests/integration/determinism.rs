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

/// The AVX2 and scalar builds of the pair kernel give the same bits on a
/// run with two materials (mixed blocks), a dashpot on the mixed pair,
/// platens that break bonds, on 1 and 2 threads.
#[test]
fn avx2_and_scalar_pair_kernels_are_bit_identical() {
    use pebbledem_core::{Material, MaterialTable, PairKernel, Params, Simulation};
    if !PairKernel::Avx2.available() {
        eprintln!("no AVX2 on this CPU: only the scalar build runs");
        return;
    }
    let base = bonded_packing(1600, 1, 5).unwrap();
    let pos = base.positions().to_vec();
    let radius = base.radii().to_vec();
    let run = |kernel: PairKernel, threads: usize| {
        let mut mats = MaterialTable::new(vec![Material::sandstone(), Material::gravel()]).unwrap();
        let mut mixed = *mats.pair(0, 1);
        mixed.damp_n = 0.2;
        mats.set_pair(0, 1, mixed).unwrap();
        let ids: Vec<u8> = (0..pos.len()).map(|k| u8::from(k % 7 < 2)).collect();
        let params = Params { threads, ..Params::default() };
        let mut sim = Simulation::new(pos.clone(), radius.clone(), ids, mats, params).unwrap();
        sim.install_bonds(0.05 * 0.3e-3).unwrap();
        sim.reset_contact_forces();
        sim.set_pair_kernel(kernel).unwrap();
        let top = sim.positions().iter().zip(sim.radii()).map(|(p, r)| p[1] + r).fold(f64::MIN, f64::max);
        sim.add_wall([-1.0, top], [1.0, top], [0.0, -2.0], 0.3).unwrap();
        sim.add_wall([1.0, 0.0], [-1.0, 0.0], [0.0, 0.0], 0.3).unwrap();
        sim.run(3000).unwrap();
        (sim.state_checksum(), sim.breaks().to_vec(), sim.walls()[0].force)
    };
    let scalar = run(PairKernel::Scalar, 1);
    assert!(!scalar.1.is_empty(), "the platen should break bonds");
    for (kernel, threads) in [(PairKernel::Avx2, 1), (PairKernel::Avx2, 2), (PairKernel::Scalar, 2)] {
        let r = run(kernel, threads);
        assert_eq!(r.0, scalar.0, "{kernel:?} on {threads} threads");
        assert_eq!(r.1, scalar.1);
        assert_eq!(r.2, scalar.2);
    }
}

/// The benchmark's final state, pinned: the same bits on every build
/// measured (AVX2 or scalar pair kernel, native or generic x86-64, 1 or 2
/// threads, this code and the scalar kernel's), and expected on any x86-64 CPU (the
/// engine's checksums agreed between the AMD and Intel machines before). A
/// change to the physics or to the order of its operations changes this
/// number: that change must then say so and update it on purpose.
#[test]
fn the_bench_state_is_pinned() {
    use pebbledem_core::bench::run_with;
    use pebbledem_core::PairKernel;
    for kernel in [PairKernel::Scalar, PairKernel::Avx2].into_iter().filter(|k| k.available()) {
        let r = run_with(1200, 300, 1, 1, kernel).unwrap();
        assert_eq!(r.particles, 1202);
        assert_eq!(format!("{:016x}", r.state_checksum), "65c550fd60d99d07", "{kernel:?}");
    }
}
