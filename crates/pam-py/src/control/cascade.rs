//! Bindings of the PID and seed 000's cascade position loop (Fig. 7).

use crate::convert::*;
use crate::objects::{kwargs, object_pymethods, Built};
use crate::{bad, KernelError};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayLike1};
use pam_core::control::cascade::{CascadeConfig, CascadePositionLoop};
use pam_core::control::pid::{AntiWindup, Pid, PidConfig};
use pam_core::pipeline::MeasurementLimits;
use pyo3::prelude::*;

/// A discrete PID (see pam-core's `pid` module for the exact update).
#[pyclass(name = "Pid", module = "pam._pam")]
pub(crate) struct PyPid {
    pub(crate) inner: Pid<f64>,
    built: Built,
}

object_pymethods!(PyPid {
    #[new]
    #[pyo3(signature = (*, ts, kp, ki = 0.0, kd = 0.0, derivative_filter = 0.0, derivative_on = "measurement",
        out_min = f64::NEG_INFINITY, out_max = f64::INFINITY, anti_windup = "clamping", tracking_gain = 1.0),
        text_signature = "(*, ts, kp, ki=0.0, kd=0.0, derivative_filter=0.0, derivative_on=\"measurement\", \
        out_min=-math.inf, out_max=math.inf, anti_windup=\"clamping\", tracking_gain=1.0)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        ts: f64,
        kp: f64,
        ki: f64,
        kd: f64,
        derivative_filter: f64,
        derivative_on: &str,
        out_min: f64,
        out_max: f64,
        anti_windup: &str,
        tracking_gain: f64,
    ) -> PyResult<Self> {
        pam_core::error::positive("tracking_gain", tracking_gain).map_err(KernelError)?;
        let scheme = match anti_windup {
            "clamping" => AntiWindup::Clamping,
            "back_calculation" => AntiWindup::BackCalculation { tracking_gain },
            _ => {
                return Err(bad(
                    "anti_windup",
                    "must be 'clamping' or 'back_calculation'",
                ))
            }
        };
        let cfg = PidConfig::builder(ts)
            .gains(kp, ki, kd)
            .derivative_filter(derivative_filter)
            .derivative_on(crate::convert::derivative_on(
                "derivative_on",
                derivative_on,
            )?)
            .limits(out_min, out_max)
            .anti_windup(scheme)
            .build()
            .map_err(KernelError)?;
        let built = Built::new(kwargs!(
            py,
            ts,
            kp,
            ki,
            kd,
            derivative_filter,
            derivative_on,
            out_min,
            out_max,
            anti_windup,
            tracking_gain,
        ))?;
        Ok(Self {
            inner: Pid::new(cfg),
            built,
        })
    }

    /// One update; returns the limited output.
    fn update(&mut self, setpoint: f64, measurement: f64) -> f64 {
        self.inner.update(setpoint, measurement)
    }

    /// Updates over two equal-length sequences; returns the outputs.
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        setpoints: PyArrayLike1<'py, f64, AllowTypeChange>,
        measurements: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (r, y) = (setpoints.as_array(), measurements.as_array());
        if r.len() != y.len() {
            return Err(bad(
                "measurements",
                "must have as many entries as setpoints",
            ));
        }
        Ok(r.iter()
            .zip(y.iter())
            .map(|(&r, &y)| self.inner.update(r, y))
            .collect::<Vec<_>>()
            .into_pyarray(py))
    }

    /// Bumpless transfer: the next output for an unchanged error is `output`.
    fn set_output(&mut self, output: f64) -> PyResult<()> {
        Ok(self.inner.set_output(output).map_err(KernelError)?)
    }

    /// Bumpless retune of any of the three gains (`config()` gives the
    /// new ones).
    #[pyo3(signature = (*, kp = None, ki = None, kd = None))]
    fn retune(
        &mut self,
        py: Python<'_>,
        kp: Option<f64>,
        ki: Option<f64>,
        kd: Option<f64>,
    ) -> PyResult<()> {
        let c = *self.inner.config();
        let (lo, hi) = c.limits();
        let cfg = PidConfig::builder(c.ts())
            .gains(
                kp.unwrap_or(c.kp()),
                ki.unwrap_or(c.ki()),
                kd.unwrap_or(c.kd()),
            )
            .derivative_filter(c.derivative_filter())
            .derivative_on(c.derivative_on())
            .limits(lo, hi)
            .anti_windup(c.anti_windup())
            .build()
            .map_err(KernelError)?;
        self.inner.retune(cfg);
        for (key, value) in [("kp", cfg.kp()), ("ki", cfg.ki()), ("kd", cfg.kd())] {
            self.built.set(py, key, value)?;
        }
        Ok(())
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    #[getter]
    fn output(&self) -> f64 {
        self.inner.output()
    }

    #[getter]
    fn integral(&self) -> f64 {
        self.inner.state().integral
    }
});

/// The seed 000 cascade position loop (Fig. 7), for stepping from Python.
#[pyclass(name = "CascadeLoop", module = "pam._pam")]
pub(crate) struct PyCascadeLoop {
    pub(crate) config: CascadeConfig<f64>,
    inner: CascadePositionLoop<f64>,
    built: Built,
}

loop_pymethods!(PyCascadeLoop {
    #[new]
    #[pyo3(signature = (*, ts = 0.002, position_gains = vec![0.21, 1.2, 0.04], position_derivative_filter = 0.01,
        position_derivative_on = "error", pressure_gains = vec![4.0, 4.0], mean_pressure_bar = 3.0,
        max_pressure_bar = 6.0, null_voltage = 5.0, max_joint_speed = pam_core::pipeline::MAX_JOINT_SPEED,
        frozen_time = pam_core::pipeline::FROZEN_TIME, safe_state = "hold_pressure"),
        text_signature = "(*, ts=0.002, position_gains=(0.21, 1.2, 0.04), position_derivative_filter=0.01, \
        position_derivative_on=\"error\", pressure_gains=(4.0, 4.0), mean_pressure_bar=3.0, \
        max_pressure_bar=6.0, null_voltage=5.0, max_joint_speed=20.0, frozen_time=0.25, \
        safe_state=\"hold_pressure\")")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        ts: f64,
        position_gains: Vec<f64>,
        position_derivative_filter: f64,
        position_derivative_on: &str,
        pressure_gains: Vec<f64>,
        mean_pressure_bar: f64,
        max_pressure_bar: f64,
        null_voltage: f64,
        max_joint_speed: f64,
        frozen_time: f64,
        safe_state: &str,
    ) -> PyResult<Self> {
        let built = Built::new(kwargs!(
            py,
            ts,
            position_gains,
            position_derivative_filter,
            position_derivative_on,
            pressure_gains,
            mean_pressure_bar,
            max_pressure_bar,
            null_voltage,
            max_joint_speed,
            frozen_time,
            safe_state,
        ))?;
        let [kp, ki, kd] = exactly("position_gains", position_gains)?;
        let [pressure_kp, pressure_ki] = exactly("pressure_gains", pressure_gains)?;
        let config = CascadeConfig {
            ts,
            position_gains: (kp, ki, kd),
            position_derivative_filter,
            position_derivative_on: derivative_on(
                "position_derivative_on",
                position_derivative_on,
            )?,
            pressure_gains: (pressure_kp, pressure_ki),
            mean_pressure_bar,
            max_pressure_bar,
            null_voltage,
            limits: MeasurementLimits {
                speed: max_joint_speed,
                frozen_time,
                ..MeasurementLimits::plausible()
            },
            safe_state: crate::convert::safe_state(safe_state)?,
        };
        let inner = config.build().map_err(KernelError)?;
        Ok(Self {
            config,
            inner,
            built,
        })
    }
});

/// Registers this module's functions and classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPid>()?;
    m.add_class::<PyCascadeLoop>()?;
    Ok(())
}
