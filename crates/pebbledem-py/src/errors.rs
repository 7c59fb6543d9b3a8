//! The one place where core errors become named Python exceptions.

use pebbledem_core::Error;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::PyErr;

create_exception!(pebbledem._core, PebbledemError, PyException, "Base class of every pebbledem error.");
create_exception!(
    pebbledem._core,
    InputError,
    PebbledemError,
    "An input is outside its allowed range; nothing was run."
);
create_exception!(pebbledem._core, TimeStepError, InputError, "A user time step is above the stable one.");
create_exception!(
    _core,
    NonFiniteError,
    PebbledemError,
    "A non-finite value appeared; the run stopped at the last good step."
);

/// Converts a core error into its Python exception.
pub fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::InvalidInput { .. } => InputError::new_err(msg),
        Error::UnstableTimeStep { .. } => TimeStepError::new_err(msg),
        Error::NonFinite { .. } => NonFiniteError::new_err(msg),
    }
}

/// An input error raised by the binding itself (shapes, dtypes, keys).
pub fn input(msg: impl Into<String>) -> PyErr {
    InputError::new_err(msg.into())
}
