//! The engine benchmark behind `pebbledem bench`: a dense bonded packing of
//! SPEC's sandstone (radii 0.3–0.5 mm, aspect 1:2) compressed between two
//! platens at 0.05 m/s each. Only the stepping is timed.

use std::time::Instant;

use crate::contact::PairKernel;
use crate::error::{Error, Result};
use crate::material::{Material, MaterialTable};
use crate::packing::{pack, PackParams};
use crate::sim::{Params, Simulation};

/// Bond installation gap used by the benchmark and the default samples, as a
/// fraction of the smallest radius.
pub const BOND_GAP_FACTOR: f64 = 0.05;

/// What one benchmark run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchResult {
    /// Disks.
    pub particles: usize,
    /// Steps timed.
    pub steps: u64,
    /// Worker threads.
    pub threads: usize,
    /// Wall seconds of the stepping only.
    pub seconds: f64,
    /// particles × steps / seconds.
    pub particle_steps_per_s: f64,
    /// State bytes per particle, contacts included.
    pub bytes_per_particle: f64,
    /// Active contacts at the end.
    pub contacts: usize,
    /// Intact bonds at the end.
    pub bonds: usize,
    /// Bonds broken during the run.
    pub breaks: usize,
    /// Hash of the final positions and rotations.
    pub state_checksum: u64,
    /// Seconds spent packing and bonding (not timed in the rate).
    pub setup_seconds: f64,
    /// Time step (s).
    pub dt: f64,
    /// The build of the pair kernel that ran (`"avx2"` or `"scalar"`).
    pub pair_kernel: &'static str,
}

/// Builds the bonded packing of about `n` disks with `threads` threads.
pub fn bonded_packing(n: usize, threads: usize, seed: u64) -> Result<Simulation> {
    let (rmin, rmax) = (0.3e-3, 0.5e-3);
    let porosity = 0.10;
    let area = n as f64 * std::f64::consts::PI * (rmin * rmin + rmin * rmax + rmax * rmax) / 3.0 / (1.0 - porosity);
    let width = (area / 2.0).sqrt();
    let pp = PackParams { width, height: 2.0 * width, rmin, rmax, porosity, seed, threads, ..PackParams::default() };
    let packing = pack(&pp)?;
    let mats = MaterialTable::new(vec![Material::sandstone()])?;
    let count = packing.pos.len();
    let params = Params { threads, ..Params::default() };
    let mut sim = Simulation::new(packing.pos, packing.radius, vec![0; count], mats, params)?;
    sim.install_bonds(BOND_GAP_FACTOR * rmin)?;
    sim.reset_contact_forces();
    Ok(sim)
}

/// Adds the benchmark's two platens, closing at `v` (m/s) each.
pub fn add_platens(sim: &mut Simulation, v: f64) -> Result<()> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (p, r) in sim.positions().iter().zip(sim.radii()) {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d] - r);
            hi[d] = hi[d].max(p[d] + r);
        }
    }
    let w = hi[0] - lo[0];
    sim.add_wall([lo[0] - w, lo[1]], [hi[0] + w, lo[1]], [0.0, v], 0.0)?;
    sim.add_wall([hi[0] + w, hi[1]], [lo[0] - w, hi[1]], [0.0, -v], 0.0)?;
    Ok(())
}

/// Runs the benchmark on about `n` disks (at least 10) for `steps` steps on
/// `threads` threads with the fastest pair kernel of this CPU.
pub fn run(n: usize, steps: u64, threads: usize, seed: u64) -> Result<BenchResult> {
    run_with(n, steps, threads, seed, PairKernel::best())
}

/// [`run`] with the given build of the pair kernel.
pub fn run_with(n: usize, steps: u64, threads: usize, seed: u64, kernel: PairKernel) -> Result<BenchResult> {
    if n < 10 {
        return Err(Error::input("particles", n, "at least 10"));
    }
    crate::sim::params::check_threads(threads)?;
    let t0 = Instant::now();
    let mut sim = bonded_packing(n, threads, seed)?;
    sim.set_pair_kernel(kernel)?;
    add_platens(&mut sim, 0.05)?;
    sim.run(1)?;
    let setup = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    sim.run(steps)?;
    let seconds = t1.elapsed().as_secs_f64();
    Ok(BenchResult {
        particles: sim.len(),
        steps,
        threads,
        seconds,
        particle_steps_per_s: sim.len() as f64 * steps as f64 / seconds,
        bytes_per_particle: sim.bytes_per_particle(),
        contacts: sim.active_contacts(),
        bonds: sim.intact_bonds(),
        breaks: sim.breaks().len(),
        state_checksum: sim.state_checksum(),
        setup_seconds: setup,
        dt: sim.dt(),
        pair_kernel: kernel.name(),
    })
}
