//! Errors of the engine. Every variant names the offending input or quantity so
//! that a user can find it; the Python binding maps each variant to a named
//! exception in one place (`pebbledem-py/src/errors.rs`).

use thiserror::Error;

/// Everything that can go wrong in the core.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A user input is outside its allowed range (refused before any work).
    #[error("invalid input `{field}` = {value}: {allowed}")]
    InvalidInput {
        /// Name of the field (e.g. `radii[12]`, `materials[0].density`).
        field: String,
        /// The offending value, printed.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A user time step is above the stable time step.
    #[error("time step {dt:e} s is above the stable time step {stable:e} s (safety factor included); use a smaller dt or leave it automatic")]
    UnstableTimeStep {
        /// The requested time step (s).
        dt: f64,
        /// The largest stable time step (s).
        stable: f64,
    },
    /// A non-finite number appeared in the state; the state is left as it was
    /// before the failing step.
    #[error("non-finite {quantity} of particle {particle} at step {step}; the state is left at the last good step")]
    NonFinite {
        /// Step counter at which it was found.
        step: u64,
        /// Particle index.
        particle: usize,
        /// Quantity (`force`, `moment`, ...).
        quantity: &'static str,
    },
}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::InvalidInput`].
    pub fn input(field: impl Into<String>, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        Error::InvalidInput { field: field.into(), value: value.to_string(), allowed: allowed.into() }
    }
}

/// Checks that `v` is finite and strictly positive.
pub(crate) fn check_positive(field: impl Into<String>, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::input(field, v, "a finite number > 0"))
    }
}

/// Checks that `v` is finite and non-negative.
pub(crate) fn check_non_negative(field: impl Into<String>, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::input(field, v, "a finite number >= 0"))
    }
}

/// Checks that `v` is finite.
pub(crate) fn check_finite(field: impl Into<String>, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::input(field, v, "a finite number"))
    }
}

/// Checks that `v` lies in the closed range [lo, hi].
pub(crate) fn check_range(field: impl Into<String>, v: f64, lo: f64, hi: f64) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(Error::input(field, v, format!("a number in [{lo}, {hi}]")))
    }
}
