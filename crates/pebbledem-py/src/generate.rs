//! Sample generation: the packing, the gravel polygons and the polygon
//! containment test.

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pebbledem_core as core;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::vec2;
use crate::errors::{input, to_py};
use crate::{arr1, arr2};

/// Packs a rectangle by radius expansion; returns (positions, radii, report).
#[pyfunction]
#[pyo3(signature = (width, height, rmin, rmax, porosity=0.10, seed=1, threads=1))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)] // a Python keyword signature and its tuple
pub(crate) fn pack<'py>(
    py: Python<'py>,
    width: f64,
    height: f64,
    rmin: f64,
    rmax: f64,
    porosity: f64,
    seed: u64,
    threads: usize,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
    let pp = core::packing::PackParams { width, height, rmin, rmax, porosity, seed, threads, ..Default::default() };
    pp.validate().map_err(to_py)?;
    let p = py.detach(move || core::packing::pack(&pp)).map_err(to_py)?;
    let d = PyDict::new(py);
    d.set_item("particles", p.report.particles)?;
    d.set_item("porosity", p.report.porosity)?;
    d.set_item("coordination", p.report.coordination)?;
    d.set_item("locked_in_stress_pa", p.report.locked_in_stress)?;
    d.set_item("floaters", p.report.floaters)?;
    d.set_item("packing_steps", p.report.steps)?;
    Ok((arr2(py, &p.pos), arr1(py, p.radius), d))
}

/// Places gravel polygons (paper section 3.1). Returns a (P, 5) array:
/// centre x, centre y, circumradius (m), sides, angle of the first vertex (rad).
#[pyfunction]
#[pyo3(signature = (width, height, fraction, rmin, rmax, sides_min=4, sides_max=8, centre_dist="uniform",
                    radius_dist="uniform", angle_dist="uniform", max_rejections=200_000, seed=1))]
#[allow(clippy::too_many_arguments)] // a Python keyword signature, one argument per parameter
pub(crate) fn place_gravel<'py>(
    py: Python<'py>,
    width: f64,
    height: f64,
    fraction: f64,
    rmin: f64,
    rmax: f64,
    sides_min: u32,
    sides_max: u32,
    centre_dist: &str,
    radius_dist: &str,
    angle_dist: &str,
    max_rejections: u64,
    seed: u64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let dist = |name: &str, v: &str| {
        core::sample::Dist::parse(v)
            .ok_or_else(|| input(format!("invalid input `gravel.{name}` = {v:?}: \"uniform\" or \"normal\"")))
    };
    let gp = core::sample::GravelParams {
        fraction,
        rmin,
        rmax,
        sides_min,
        sides_max,
        centre_dist: dist("centre_dist", centre_dist)?,
        radius_dist: dist("radius_dist", radius_dist)?,
        angle_dist: dist("angle_dist", angle_dist)?,
        max_rejections,
    };
    let polys = py.detach(move || core::sample::place_polygons(width, height, &gp, seed)).map_err(to_py)?;
    let flat: Vec<f64> =
        polys.iter().flat_map(|p| [p.centre[0], p.centre[1], p.radius, p.sides as f64, p.angle]).collect();
    Ok(numpy::ndarray::Array2::from_shape_vec((polys.len(), 5), flat).expect("shape").into_pyarray(py))
}

/// Index of the polygon (rows of `place_gravel`) containing each position, −1 for none.
#[pyfunction]
pub(crate) fn containing_polygon<'py>(
    py: Python<'py>,
    positions: &Bound<'_, PyAny>,
    polygons: &Bound<'_, PyAny>,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let pos = vec2(positions, "positions")?;
    let arr = polygons
        .cast::<PyArray2<f64>>()
        .map_err(|_| input("`polygons` must be a float64 array of shape (P, 5)"))?
        .readonly();
    let view = arr.as_array();
    if view.ncols() != 5 {
        return Err(input(format!("`polygons` must have shape (P, 5); got {:?}", view.shape())));
    }
    let mut polys = Vec::with_capacity(view.nrows());
    for (k, r) in view.rows().into_iter().enumerate() {
        if !(r[2] > 0.0) || r[3] < 3.0 || r[3].fract() != 0.0 || !r.iter().all(|v| v.is_finite()) {
            return Err(input(format!("`polygons[{k}]` = {r}: radius > 0, sides an integer >= 3, all finite")));
        }
        polys.push(core::sample::Polygon { centre: [r[0], r[1]], radius: r[2], sides: r[3] as u32, angle: r[4] });
    }
    let inside = py.detach(move || core::sample::containing_polygon(&pos, &polys));
    Ok(arr1(py, inside.iter().map(|o| o.map_or(-1, |k| k as i64)).collect()))
}
