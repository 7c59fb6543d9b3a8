//! Index distance of contacts in a saved state (dev tool for the memory layout):
//! `cargo run --release --example pairdist -- STATE.bin` (a state written by `quickbench ... CACHE`).
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let sim = pebbledem_core::sim::Simulation::from_state_bytes(&std::fs::read(&a[1]).unwrap()).unwrap();
    let mut d: Vec<u32> = sim.pairs().iter().map(|p| p.j - p.i).collect();
    d.sort();
    let n = d.len();
    for q in [0.5, 0.9, 0.95, 0.99, 0.999] {
        println!("q{q}: {}", d[(q * n as f64) as usize]);
    }
    println!("pairs {n} particles {}", sim.len());
}
