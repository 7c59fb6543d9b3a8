//! `PARAM_SCHEMA`: the core's declaration of every run parameter, for Python.

use pebbledem_core as core;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `PARAM_SCHEMA`: every run parameter of `core::schema` as a dict (key,
/// group, field, flag, kind, choices, default, optional, unit, lo, lo_closed,
/// hi, hi_closed, allowed, doc); `pebbledem.params` builds on it.
pub(crate) fn param_schema(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    use core::schema::{Kind, Value};
    let out = PyList::empty(py);
    for s in core::schema::SPECS {
        let d = PyDict::new(py);
        d.set_item("key", s.key)?;
        d.set_item("group", s.group)?;
        d.set_item("field", s.field)?;
        d.set_item("flag", if s.flag.is_empty() { s.key.replace('_', "-") } else { s.flag.to_string() })?;
        let (kind, choices): (&str, Vec<&str>) = match s.kind {
            Kind::Float => ("float", vec![]),
            Kind::Int => ("int", vec![]),
            Kind::Choice(words) => ("choice", words.to_vec()),
            Kind::Vec2 => ("vec2", vec![]),
        };
        d.set_item("kind", kind)?;
        d.set_item("choices", choices)?;
        match s.default {
            Value::Float(v) => d.set_item("default", v)?,
            Value::Int(v) => d.set_item("default", v)?,
            Value::Text(w) => d.set_item("default", w)?,
            Value::Vec2(v) => d.set_item("default", (v[0], v[1]))?,
            Value::Unset => d.set_item("default", py.None())?,
        }
        d.set_item("required", s.default == Value::Unset && !s.optional)?;
        d.set_item("optional", s.optional)?;
        d.set_item("unit", s.unit)?;
        d.set_item("lo", s.range.lo)?;
        d.set_item("lo_closed", s.range.lo_closed)?;
        d.set_item("hi", s.range.hi)?;
        d.set_item("hi_closed", s.range.hi_closed)?;
        d.set_item("allowed", s.allowed())?;
        d.set_item("doc", s.doc)?;
        out.append(d)?;
    }
    Ok(out)
}
