//! Quick benchmark driver: `cargo run --release --example quickbench -- N STEPS THREADS`.
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).map_or(9000, |s| s.parse().unwrap());
    let steps: u64 = a.get(2).map_or(2000, |s| s.parse().unwrap());
    let threads: usize = a.get(3).map_or(1, |s| s.parse().unwrap());
    let r = pebbledem_core::bench::run(n, steps, threads, 1).unwrap();
    println!("{r:?}");
}
