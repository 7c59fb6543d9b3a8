//! Array and dict conversions at the seam. Arrays cross as C-contiguous
//! float64 (N, 2) or (N,) arrays; anything else raises `InputError` naming
//! the argument, its dtype and shape.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pebbledem_core::ContactProps;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::input;

fn describe(obj: &Bound<'_, PyAny>) -> String {
    let dtype = obj.getattr("dtype").map(|d| d.to_string()).unwrap_or_else(|_| obj.get_type().to_string());
    let shape = obj.getattr("shape").map(|s| s.to_string()).unwrap_or_else(|_| "?".into());
    format!("dtype {dtype}, shape {shape}")
}

/// (N, 2) float64 → Vec<[f64; 2]>.
pub fn vec2(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; 2]>> {
    let arr = obj
        .cast::<PyArray2<f64>>()
        .map_err(|_| input(format!("`{name}` must be a float64 array of shape (N, 2); got {}", describe(obj))))?;
    let ro = arr.readonly();
    if ro.shape()[1] != 2 {
        return Err(input(format!("`{name}` must have shape (N, 2); got {:?}", ro.shape())));
    }
    let view = ro.as_array();
    Ok(view.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

/// (N,) float64 → Vec<f64>.
pub fn vec1(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let arr = obj
        .cast::<PyArray1<f64>>()
        .map_err(|_| input(format!("`{name}` must be a float64 array of shape (N,); got {}", describe(obj))))?;
    Ok(arr.readonly().as_array().to_vec())
}

/// (N,) int64 → Vec<i64>.
pub fn vec1_i64(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<i64>> {
    let arr = obj
        .cast::<PyArray1<i64>>()
        .map_err(|_| input(format!("`{name}` must be an int64 array of shape (N,); got {}", describe(obj))))?;
    Ok(arr.readonly().as_array().to_vec())
}

/// (N,) int64 → a narrower integer type, or an error naming the entry and
/// what is `allowed` (the core checks the values' own range).
fn narrowed<T: TryFrom<i64>>(obj: &Bound<'_, PyAny>, name: &str, allowed: &str) -> PyResult<Vec<T>> {
    vec1_i64(obj, name)?
        .iter()
        .enumerate()
        .map(|(k, &x)| T::try_from(x).map_err(|_| input(format!("invalid input `{name}[{k}]` = {x}: {allowed}"))))
        .collect()
}

/// (N,) int64 material ids → u8 (the core checks them against its table).
pub fn ids_u8(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<u8>> {
    narrowed(obj, name, "an id in 0..255")
}

/// (N,) int64 particle indices → usize (the core checks the range).
pub fn indices_usize(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<usize>> {
    narrowed(obj, name, "must be >= 0")
}

/// (M, 2) int64 → pairs of indices.
pub fn pairs_i64(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<(usize, usize)>> {
    let arr = obj
        .cast::<PyArray2<i64>>()
        .map_err(|_| input(format!("`{name}` must be an int64 array of shape (M, 2); got {}", describe(obj))))?;
    let ro = arr.readonly();
    if ro.shape()[1] != 2 {
        return Err(input(format!("`{name}` must have shape (M, 2); got {:?}", ro.shape())));
    }
    let mut out = Vec::with_capacity(ro.shape()[0]);
    for (k, r) in ro.as_array().rows().into_iter().enumerate() {
        if r[0] < 0 || r[1] < 0 {
            return Err(input(format!("`{name}[{k}]` = ({}, {}): indices must be >= 0", r[0], r[1])));
        }
        out.push((r[0] as usize, r[1] as usize));
    }
    Ok(out)
}

/// The keys of a contact-parameter dict, SI units, angles in radians.
pub const PROPS_KEYS: [&str; 16] = ContactProps::KEYS;

fn get_f64(d: &Bound<'_, PyDict>, key: &str, ctx: &str) -> PyResult<f64> {
    match d.get_item(key)? {
        Some(v) => v.extract::<f64>().map_err(|_| input(format!("`{ctx}.{key}` must be a number; got {v}"))),
        None => Err(input(format!("`{ctx}` lacks the key `{key}`"))),
    }
}

/// A dict with [`PROPS_KEYS`] → ContactProps.
pub fn props(d: &Bound<'_, PyDict>, ctx: &str) -> PyResult<ContactProps> {
    let mut x = [0.0; 16];
    for (v, k) in x.iter_mut().zip(PROPS_KEYS) {
        *v = get_f64(d, k, ctx)?;
    }
    Ok(ContactProps::from_array(x))
}

/// A material dict (`name`, `density` and [`PROPS_KEYS`]) → Material.
pub fn material(d: &Bound<'_, PyDict>, ctx: &str) -> PyResult<pebbledem_core::Material> {
    let name: String = match d.get_item("name")? {
        Some(v) => v.extract().map_err(|_| input(format!("`{ctx}.name` must be a string")))?,
        None => ctx.to_string(),
    };
    Ok(pebbledem_core::Material { name, density: get_f64(d, "density", ctx)?, props: props(d, ctx)? })
}

/// ContactProps → dict.
pub fn props_dict<'py>(py: Python<'py>, p: &ContactProps) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in PROPS_KEYS.iter().zip(p.to_array()) {
        d.set_item(k, v)?;
    }
    Ok(d)
}
