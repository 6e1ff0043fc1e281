//! Bindings of the controllers (kernel `control`): the PID and the seed 000
//! loops, the RST and adaptive pole-placement controllers.

use pam_core::pipeline::Actuation;
use pyo3::prelude::*;

use crate::PA_PER_BAR;

pub(crate) mod cascade;
pub(crate) mod design;
pub(crate) mod interaction;
pub(crate) mod joint;
pub(crate) mod pressure;

/// What one loop tick commands.
#[pyclass(name = "Actuation", module = "pam._pam", frozen)]
pub(crate) struct PyActuation {
    pub(crate) inner: Actuation<f64>,
}

#[pymethods]
impl PyActuation {
    /// Upper valve command (V).
    #[getter]
    fn valve_up(&self) -> f64 {
        self.inner.valve.up
    }
    /// Lower valve command (V).
    #[getter]
    fn valve_down(&self) -> f64 {
        self.inner.valve.down
    }
    /// Upper pressure reference (bar, gauge).
    #[getter]
    fn pressure_ref_up_bar(&self) -> f64 {
        self.inner.pressure_ref.up / PA_PER_BAR
    }
    /// Lower pressure reference (bar, gauge).
    #[getter]
    fn pressure_ref_down_bar(&self) -> f64 {
        self.inner.pressure_ref.down / PA_PER_BAR
    }
    fn __repr__(&self) -> String {
        format!(
            "Actuation(valve_up={:.4}, valve_down={:.4}, pressure_ref_up_bar={:.4}, pressure_ref_down_bar={:.4})",
            self.valve_up(),
            self.valve_down(),
            self.pressure_ref_up_bar(),
            self.pressure_ref_down_bar()
        )
    }
}

/// Registers the controller classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyActuation>()?;
    cascade::register(m)?;
    design::register(m)?;
    interaction::register(m)?;
    joint::register(m)?;
    pressure::register(m)?;
    Ok(())
}
