//! Quick benchmark driver for development:
//! `cargo run --release --example quickbench -- N STEPS THREADS [CACHE]`.
//!
//! With a CACHE path the bonded packing (with its platens) is saved there on
//! the first run and loaded on later runs, so large-N experiments skip the
//! packing.
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).map_or(9000, |s| s.parse().unwrap());
    let steps: u64 = a.get(2).map_or(2000, |s| s.parse().unwrap());
    let threads: usize = a.get(3).map_or(1, |s| s.parse().unwrap());
    let Some(cache) = a.get(4) else {
        let r = pebbledem_core::bench::run(n, steps, threads, 1).unwrap();
        println!("{r:?}");
        return;
    };
    let mut sim = match std::fs::read(cache) {
        Ok(bytes) => pebbledem_core::sim::Simulation::from_state_bytes(&bytes).unwrap(),
        Err(_) => {
            let mut sim = pebbledem_core::bench::bonded_packing(n, threads, 1).unwrap();
            pebbledem_core::bench::add_platens(&mut sim, 0.05).unwrap();
            std::fs::write(cache, sim.to_state_bytes()).unwrap();
            sim
        }
    };
    sim.set_threads(threads).unwrap();
    sim.run(1).unwrap();
    let t = Instant::now();
    sim.run(steps).unwrap();
    let s = t.elapsed().as_secs_f64();
    println!(
        "{{\"particles\": {}, \"threads\": {threads}, \"seconds\": {s:.3}, \"mps\": {:.2}, \"checksum\": {}}}",
        sim.len(),
        sim.len() as f64 * steps as f64 / s / 1e6,
        sim.state_checksum()
    );
}
