//! The engine benchmark behind `pebbledem bench`.

use pebbledem_core as core;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::to_py;

/// Runs the engine benchmark; returns a dict (see `pebbledem bench`).
/// `pair_kernel` ("avx2" or "scalar") picks the build of the pair kernel;
/// default the fastest this CPU runs.
#[pyfunction]
#[pyo3(signature = (particles, steps, threads=1, seed=1, pair_kernel=None))]
#[pyo3(name = "bench")]
pub(crate) fn run_bench<'py>(
    py: Python<'py>,
    particles: usize,
    steps: u64,
    threads: usize,
    seed: u64,
    pair_kernel: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let kernel = match pair_kernel {
        Some(name) => core::PairKernel::from_name(name).map_err(to_py)?,
        None => core::PairKernel::best(),
    };
    let r = py.detach(move || core::bench::run_with(particles, steps, threads, seed, kernel)).map_err(to_py)?;
    let d = PyDict::new(py);
    d.set_item("particles", r.particles)?;
    d.set_item("steps", r.steps)?;
    d.set_item("threads", r.threads)?;
    d.set_item("seconds", r.seconds)?;
    d.set_item("particle_steps_per_s", r.particle_steps_per_s)?;
    d.set_item("bytes_per_particle", r.bytes_per_particle)?;
    d.set_item("contacts", r.contacts)?;
    d.set_item("bonds", r.bonds)?;
    d.set_item("breaks", r.breaks)?;
    d.set_item("state_checksum", format!("{:016x}", r.state_checksum))?;
    d.set_item("setup_seconds", r.setup_seconds)?;
    d.set_item("dt", r.dt)?;
    d.set_item("pair_kernel", r.pair_kernel)?;
    Ok(d)
}
