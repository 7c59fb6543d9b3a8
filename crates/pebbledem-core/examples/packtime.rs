//! Times the packer: `cargo run --release --example packtime -- N THREADS`.
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: f64 = a.get(1).map_or(9000.0, |s| s.parse().unwrap());
    let threads: usize = a.get(2).map_or(2, |s| s.parse().unwrap());
    let area = n * std::f64::consts::PI * (0.09e-6 + 0.15e-6 + 0.25e-6) / 3.0 / 0.9;
    let w = (area / 2.0).sqrt();
    let pp = pebbledem_core::packing::PackParams { width: w, height: 2.0 * w, threads, ..Default::default() };
    let t = std::time::Instant::now();
    let p = pebbledem_core::packing::pack(&pp).unwrap();
    println!("{:?} in {:?}", p.report, t.elapsed());
}
