//! `pebbledem._core`: the thin PyO3 binding of `pebbledem-core`. It converts
//! arrays and errors and releases the GIL while stepping; all physics lives
//! in the core, all workflow in the Python package.
//!
//! Files by what they wrap: `simulation` (the `Simulation` class), `generate`
//! (packing, gravel polygons, containment), `bench` (the engine benchmark),
//! `schema` (`PARAM_SCHEMA`), `convert` (arrays and dicts at the seam),
//! `errors` (the core's errors as Python exceptions).

// Checks such as `!(x > 0.0)` are meant: NaN fails them (as in the core).
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod bench;
mod convert;
mod errors;
mod generate;
mod schema;
mod simulation;

use numpy::{IntoPyArray, PyArray1, PyArray2};
use pebbledem_core as core;
use pyo3::prelude::*;

pub(crate) fn arr2<'py>(py: Python<'py>, v: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flat_map(|p| [p[0], p[1]]).collect();
    numpy::ndarray::Array2::from_shape_vec((v.len(), 2), flat).expect("shape").into_pyarray(py)
}

pub(crate) fn arr1<'py, T: numpy::Element + Copy>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_vec(py, v)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<simulation::Simulation>()?;
    m.add_function(wrap_pyfunction!(bench::run_bench, m)?)?;
    m.add_function(wrap_pyfunction!(generate::pack, m)?)?;
    m.add_function(wrap_pyfunction!(generate::place_gravel, m)?)?;
    m.add_function(wrap_pyfunction!(generate::containing_polygon, m)?)?;
    m.add("PebbledemError", py.get_type::<errors::PebbledemError>())?;
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add("TimeStepError", py.get_type::<errors::TimeStepError>())?;
    m.add("NonFiniteError", py.get_type::<errors::NonFiniteError>())?;
    m.add("__version__", core::VERSION)?;
    m.add("BOND_GAP_FACTOR", core::bench::BOND_GAP_FACTOR)?;
    m.add("PROPS_KEYS", convert::PROPS_KEYS.to_vec())?;
    m.add("MIN_PARTICLES_PER_THREAD", core::sim::MIN_PARTICLES_PER_THREAD)?;
    m.add("PARAM_SCHEMA", schema::param_schema(py)?)?;
    Ok(())
}
