//! Row shapes of the gather's adjacency in a saved state (dev tool for the
//! layout of `Contacts::adj`):
//! `cargo run --release --example rowlen -- STATE.bin` (a state written by
//! `quickbench ... CACHE`). Prints the real entries a particle, the shapes
//! (entries as j, as i) of the 512-particle tickets, and the entries a
//! particle after padding, for one row length per block of particles and
//! for the split rows, at several block sizes.
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let sim = pebbledem_core::sim::Simulation::from_state_bytes(&std::fs::read(&a[1]).unwrap()).unwrap();
    let n = sim.len();
    let (mut as_i, mut as_j) = (vec![0usize; n], vec![0usize; n]);
    for p in sim.pairs() {
        assert!(p.i < p.j);
        as_i[p.i as usize] += 1;
        as_j[p.j as usize] += 1;
    }
    let real: usize = as_i.iter().sum::<usize>() * 2;
    println!("particles {n} entries/particle {:.3}", real as f64 / n as f64);
    let most = |v: &[usize], r: std::ops::Range<usize>| r.map(|k| v[k]).max().unwrap();
    let mut shapes = std::collections::BTreeMap::new();
    for c in (0..n).step_by(512) {
        let r = c..(c + 512).min(n);
        *shapes.entry((most(&as_j, r.clone()), most(&as_i, r))).or_insert(0) += 1;
    }
    println!("tickets by shape (as j, as i): {shapes:?}");
    for b in [512usize, 256, 128, 64, 32, 16] {
        let (mut one, mut split) = (0usize, 0usize);
        for c in (0..n).step_by(b) {
            let r = c..(c + b).min(n);
            let both = r.clone().map(|k| as_i[k] + as_j[k]).max().unwrap();
            one += both * r.len();
            split += (most(&as_j, r.clone()) + most(&as_i, r.clone())) * r.len();
        }
        println!("block {b}: one row {:.3}  split {:.3}", one as f64 / n as f64, split as f64 / n as f64);
    }
}
