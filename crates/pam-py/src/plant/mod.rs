//! Bindings of the plant models (kernel `plant`): the seed 000 rig and its
//! parts, the N-joint arm, and the plants of seeds 001 and 002.

use pyo3::prelude::*;

pub(crate) mod arm;
mod caldwell;
pub(crate) mod muscle_pair;
mod papers;
pub(crate) mod rig;
mod valve;

pub(crate) use rig::PyRig;

/// Registers the plant classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    rig::register(m)?;
    arm::register(m)?;
    papers::register(m)?;
    caldwell::register(m)?;
    valve::register(m)?;
    muscle_pair::register(m)?;
    Ok(())
}
