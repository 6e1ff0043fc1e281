//! Bindings of seed 003's flatness-based pressure control of a muscle pair
//! (`pam_core::control::pressure`) as `pam.FlatnessPressure`, on a muscle
//! joint of a `pam.Arm` (that pair is the controller's model). Degrees and
//! bar (gauge) as `pam.JointLoop`; converted here, the kernel sees SI.

use crate::control::PyActuation;
use crate::objects::{kwargs, object_pymethods, Built};
use crate::plant::arm::PyArm;
use crate::plant::muscle_pair::arm_muscle;
use crate::plant::rig::pulley_pair_entries;
use crate::{KernelError, PA_PER_BAR};
use pam_core::control::pressure::{FlatnessConfig, FlatnessPressure};
use pam_core::pipeline::{Measurements, MusclePair};
use pam_core::plant::arm::ArmMuscle;
use pam_core::plant::muscle::Dmsp20;
use pam_core::plant::rig::PulleyGeometry;
use pyo3::prelude::*;
use pyo3::types::PyDict;

type Flatness = FlatnessPressure<f64, Dmsp20<f64>, PulleyGeometry<f64>>;

/// Flatness-based pressure control of one muscle pair (seed 003 section
/// 1): `m'_d = (V v + k p V') / (k R T)`, `v = p_ref' + K_p (p_ref - p)`,
/// per muscle, then the valve's flow law inverted at the measured pressure.
/// `p_ref'` is the backward difference of the references through a
/// first-order low-pass (`reference_filter` s), zero at the first step.
///
/// The model is muscle joint `joint` of `arm` as configured (its
/// hysteresis plays no part). Inputs are checked: a non-finite one raises
/// `PamError` naming it (the block has no safety gate of its own).
#[pyclass(name = "FlatnessPressure", module = "pam._pam")]
pub(crate) struct PyFlatnessPressure {
    inner: Flatness,
    model: ArmMuscle<f64>,
    built: Built,
}

/// The checked readings and references in SI.
struct Inputs {
    reference: MusclePair<f64>,
    meas: Measurements<f64>,
    velocity: f64,
}

fn finite(name: &'static str, x: f64) -> PyResult<f64> {
    Ok(pam_core::error::finite(name, x).map_err(KernelError)?)
}

fn inputs(
    pressure_ref_up_bar: f64,
    pressure_ref_down_bar: f64,
    angle_deg: f64,
    pressure_up_bar: f64,
    pressure_down_bar: f64,
    velocity_deg_s: f64,
) -> PyResult<Inputs> {
    Ok(Inputs {
        reference: MusclePair {
            up: finite("pressure_ref_up_bar", pressure_ref_up_bar)? * PA_PER_BAR,
            down: finite("pressure_ref_down_bar", pressure_ref_down_bar)? * PA_PER_BAR,
        },
        meas: Measurements {
            angle: finite("angle_deg", angle_deg)?.to_radians(),
            pressure_up: finite("pressure_up_bar", pressure_up_bar)? * PA_PER_BAR,
            pressure_down: finite("pressure_down_bar", pressure_down_bar)? * PA_PER_BAR,
            contact_force: 0.0,
        },
        velocity: finite("velocity_deg_s", velocity_deg_s)?.to_radians(),
    })
}

object_pymethods!(PyFlatnessPressure {
    #[new]
    #[pyo3(signature = (arm, joint, *, gain = 60.0, reference_filter = 0.002, ts = 0.0005))]
    fn new(
        py: Python<'_>,
        arm: &Bound<'_, PyArm>,
        joint: i128,
        gain: f64,
        reference_filter: f64,
        ts: f64,
    ) -> PyResult<Self> {
        let built = Built::new(kwargs!(py, arm, joint, gain, reference_filter, ts))?;
        let model = arm_muscle(&arm.borrow(), joint)?;
        let config = FlatnessConfig {
            ts,
            gain,
            reference_filter,
        };
        let inner = FlatnessPressure::new(config, model).map_err(|e| {
            KernelError(e.renamed(match e.parameter() {
                "flatness_gain" => "gain",
                other => other,
            }))
        })?;
        Ok(Self {
            inner,
            model,
            built,
        })
    }

    /// Sample time (s).
    #[getter]
    fn ts(&self) -> f64 {
        self.inner.config().ts
    }

    /// The P gain `K_p` on the pressure error (1/s).
    #[getter]
    fn gain(&self) -> f64 {
        self.inner.config().gain
    }

    /// Time constant of the reference derivative's low-pass (s).
    #[getter]
    fn reference_filter(&self) -> f64 {
        self.inner.config().reference_filter
    }

    /// The controller's model, SI (absolute Pa, rad, m, m^3), for
    /// references and logs: the pulley, the muscle, the air, the valve.
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.model.config();
        let f = self.inner.config();
        let entries: [(&str, f64); 3] = [
            ("ts", f.ts),
            ("gain", f.gain),
            ("reference_filter", f.reference_filter),
        ];
        let d = PyDict::new(py);
        for (k, v) in
            entries
                .into_iter()
                .chain(pulley_pair_entries(&c.geometry, &c.pneumatics, &c.valve))
        {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// The mass flows `(up, down)` (kg/s) into the chambers that make their
    /// gauge pressures follow the references (bar) with derivatives
    /// `rate_*_bar_s` (bar/s), at the measured angle (deg), gauge
    /// pressures (bar) and joint velocity (deg/s). Stateless.
    #[pyo3(signature = (pressure_ref_up_bar, pressure_ref_down_bar, angle_deg, pressure_up_bar,
        pressure_down_bar, velocity_deg_s = 0.0, *, rate_up_bar_s = 0.0, rate_down_bar_s = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn desired_flow(
        &self,
        pressure_ref_up_bar: f64,
        pressure_ref_down_bar: f64,
        angle_deg: f64,
        pressure_up_bar: f64,
        pressure_down_bar: f64,
        velocity_deg_s: f64,
        rate_up_bar_s: f64,
        rate_down_bar_s: f64,
    ) -> PyResult<(f64, f64)> {
        let x = inputs(
            pressure_ref_up_bar,
            pressure_ref_down_bar,
            angle_deg,
            pressure_up_bar,
            pressure_down_bar,
            velocity_deg_s,
        )?;
        let rate = MusclePair {
            up: finite("rate_up_bar_s", rate_up_bar_s)? * PA_PER_BAR,
            down: finite("rate_down_bar_s", rate_down_bar_s)? * PA_PER_BAR,
        };
        let flow = self
            .inner
            .desired_flow(x.reference, rate, &x.meas, x.velocity);
        Ok((flow.up, flow.down))
    }

    /// One sample: the references and readings (bar, deg, deg/s) in, the
    /// valve commands out (the references echoed); advances the reference
    /// filter.
    #[pyo3(signature = (pressure_ref_up_bar, pressure_ref_down_bar, angle_deg, pressure_up_bar,
        pressure_down_bar, velocity_deg_s = 0.0))]
    fn step(
        &mut self,
        pressure_ref_up_bar: f64,
        pressure_ref_down_bar: f64,
        angle_deg: f64,
        pressure_up_bar: f64,
        pressure_down_bar: f64,
        velocity_deg_s: f64,
    ) -> PyResult<PyActuation> {
        let x = inputs(
            pressure_ref_up_bar,
            pressure_ref_down_bar,
            angle_deg,
            pressure_up_bar,
            pressure_down_bar,
            velocity_deg_s,
        )?;
        Ok(PyActuation {
            inner: self.inner.step(x.reference, &x.meas, x.velocity),
        })
    }

    /// Clears the reference filter (the next step's reference derivative
    /// is zero).
    fn reset(&mut self) {
        self.inner.reset();
    }
});

/// Registers `pam.FlatnessPressure`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFlatnessPressure>()?;
    Ok(())
}
