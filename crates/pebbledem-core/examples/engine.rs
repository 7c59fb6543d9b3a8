//! The engine benchmark as a plain binary, for profilers (`perf record`,
//! `valgrind --tool=callgrind`) that want symbols the Python extension
//! strips: `cargo run --release --example engine -- [particles] [steps]
//! [threads] [avx2|scalar]`.

use pebbledem_core::bench::run_with;
use pebbledem_core::PairKernel;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |k: usize, d: &str| args.get(k).cloned().unwrap_or_else(|| d.to_string());
    let n: usize = arg(1, "9000").parse().expect("particles: an integer");
    let steps: u64 = arg(2, "3000").parse().expect("steps: an integer");
    let threads: usize = arg(3, "1").parse().expect("threads: an integer");
    let kernel = match args.get(4) {
        Some(name) => PairKernel::from_name(name).unwrap_or_else(|e| panic!("{e}")),
        None => PairKernel::best(),
    };
    let r = run_with(n, steps, threads, 1, kernel).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "{{\"particles\": {}, \"steps\": {}, \"threads\": {}, \"pair_kernel\": \"{}\", \"particle_steps_per_s\": {:.0}, \"state_checksum\": \"{:016x}\"}}",
        r.particles, r.steps, r.threads, r.pair_kernel, r.particle_steps_per_s, r.state_checksum
    );
}
