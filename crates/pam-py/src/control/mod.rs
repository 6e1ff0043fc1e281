//! Bindings of the controllers (kernel `control`): the PID and the seed 000
//! loops, the RST and adaptive pole-placement controllers.

use pam_core::pipeline::{Actuation, MusclePair};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::PA_PER_BAR;

pub(crate) mod cascade;
pub(crate) mod design;
pub(crate) mod hybrid_task;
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
    /// A command as a loop's `step` returns it (volts; bar, gauge).
    #[new]
    fn new(
        valve_up: f64,
        valve_down: f64,
        pressure_ref_up_bar: f64,
        pressure_ref_down_bar: f64,
    ) -> Self {
        Self {
            inner: Actuation {
                valve: MusclePair {
                    up: valve_up,
                    down: valve_down,
                },
                pressure_ref: MusclePair {
                    up: pressure_ref_up_bar * PA_PER_BAR,
                    down: pressure_ref_down_bar * PA_PER_BAR,
                },
            },
        }
    }

    /// Pickling and `copy.deepcopy`: the four values.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let a = slf.get();
        let values = (
            a.valve_up(),
            a.valve_down(),
            a.pressure_ref_up_bar(),
            a.pressure_ref_down_bar(),
        );
        PyTuple::new(
            slf.py(),
            [
                slf.get_type().into_any(),
                values.into_pyobject(slf.py())?.into_any(),
            ],
        )
    }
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
    hybrid_task::register(m)?;
    interaction::register(m)?;
    joint::register(m)?;
    pressure::register(m)?;
    Ok(())
}
