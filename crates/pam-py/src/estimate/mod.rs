//! Bindings of the estimators and identification (kernel `estimate`).

use pyo3::prelude::*;

pub(crate) mod estimator;
mod identify;
mod observer;
mod torque_model;

/// Registers the estimator and identification classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    estimator::register(m)?;
    identify::register(m)?;
    observer::register(m)?;
    torque_model::register(m)?;
    Ok(())
}
