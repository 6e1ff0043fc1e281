//! Bindings of seed 000's interaction control: the Table 1 schedule,
//! eq. (14), and the hybrid, impedance and tip-mass calibration loops.
//! Conversion and forwarding only; SI arrays unless a keyword says `_deg`.

use crate::control::cascade::PyCascadeLoop;
use crate::convert::{exactly, whole};
use crate::estimate::estimator::*;
use crate::{bad, KernelError};
use numpy::{IntoPyArray, PyArray1};
use pam_core::control::cascade::CascadeConfig;
use pam_core::control::hybrid::{HybridConfig, HybridLoop, Mode, FORCE_STEPS};
use pam_core::control::impedance::{Impedance, ImpedanceConfig, ImpedanceLoop};
use pam_core::control::schedule::{schedule_weights, SchedulePoint, SCHEDULE_POINTS};
use pam_core::estimate::tipmass::{CalibrationConfig, CalibrationLoop};
use pam_core::plant::muscle::Dmsp20;
use pam_core::plant::rig::PulleyGeometry;
use pam_core::presets::seed000::TABLE_1;
use pam_core::sim::setpoint::Setpoint;
use pyo3::prelude::*;

/// One row of a force schedule from Python: `(angle_deg, (kp, ki, kd))`.
type ScheduleRow = (f64, (f64, f64, f64));

pub(crate) type HybridLoopF64 = HybridLoop<f64, Dmsp20<f64>, PulleyGeometry<f64>>;
pub(crate) type ImpedanceLoopF64 = ImpedanceLoop<f64, Dmsp20<f64>, PulleyGeometry<f64>>;
pub(crate) type CalibrationLoopF64 = CalibrationLoop<f64, Dmsp20<f64>, PulleyGeometry<f64>>;

fn cascade_or_default(cascade: Option<PyRef<'_, PyCascadeLoop>>) -> CascadeConfig<f64> {
    cascade.map_or_else(CascadeConfig::seed000, |c| c.config)
}

/// Blend weights of the four schedule points for an impact at `angle_deg`
/// (seed 000 Table 1 order unless `angles_deg` is given).
#[pyfunction]
#[pyo3(signature = (angle_deg, angles_deg = None))]
fn schedule_weights_deg<'py>(
    py: Python<'py>,
    angle_deg: f64,
    angles_deg: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let angles_deg = angles_deg
        .map(|a| {
            a.extract::<[f64; SCHEDULE_POINTS]>()
                .map_err(|_| bad("angles_deg", "must be 4 angles in degrees"))
        })
        .transpose()?;
    if !angle_deg.is_finite() {
        return Err(bad("angle_deg", "must be finite (got NaN or infinity)"));
    }
    let angles = angles_deg.unwrap_or(TABLE_1.map(|(a, _)| a));
    if !angles.iter().all(|a| a.is_finite()) {
        return Err(bad("angles_deg", "must be finite (got NaN or infinity)"));
    }
    Ok(schedule_weights(&angles, angle_deg)
        .to_vec()
        .into_pyarray(py))
}

/// Eq. (14): actuator torque (N*m, lifting) of the impedance law.
#[pyfunction]
#[pyo3(signature = (arm_inertia, static_torque, angle_error_deg, velocity_error_deg_s, interaction = 0.0, *,
    stiffness = 3.1, damping = 0.0, inertia = 0.5))]
#[allow(clippy::too_many_arguments)]
fn impedance_torque(
    arm_inertia: f64,
    static_torque: f64,
    angle_error_deg: f64,
    velocity_error_deg_s: f64,
    interaction: f64,
    stiffness: f64,
    damping: f64,
    inertia: f64,
) -> PyResult<f64> {
    let z = Impedance {
        stiffness,
        damping,
        inertia,
    }
    .validated()
    .map_err(|e| {
        KernelError(e.renamed(match e.parameter() {
            "impedance_inertia" => "inertia",
            other => other,
        }))
    })?;
    for (name, v) in [
        ("arm_inertia", arm_inertia),
        ("static_torque", static_torque),
        ("angle_error_deg", angle_error_deg),
        ("velocity_error_deg_s", velocity_error_deg_s),
        ("interaction", interaction),
    ] {
        if !v.is_finite() {
            return Err(bad(name, "must be finite (got NaN or infinity)"));
        }
    }
    Ok(z.actuator_torque(
        arm_inertia,
        static_torque,
        angle_error_deg,
        velocity_error_deg_s,
        interaction,
    ))
}

/// The hybrid position/force loop of seed 000 section 5 (Fig. 5).
#[pyclass(name = "HybridLoop", module = "pam._pam")]
pub(crate) struct PyHybridLoop {
    pub(crate) config: HybridConfig<f64, Dmsp20<f64>, PulleyGeometry<f64>>,
    inner: HybridLoopF64,
}

impl PyHybridLoop {
    pub(crate) fn build(&self) -> Result<HybridLoopF64, pam_core::Error> {
        self.config.build()
    }
}

loop_pymethods!(PyHybridLoop {
    #[new]
    #[pyo3(signature = (*, estimator = None, cascade = None, force_setpoint = vec![(0.0, 30.0), (5.0, 50.0)],
        force_slope = 100.0, force_schedule = None, force_derivative_filter = 0.05, retract_margin_deg = 1.0))]
    fn new(
        estimator: Option<PyHybridEstimator>,
        cascade: Option<PyRef<'_, PyCascadeLoop>>,
        force_setpoint: Vec<(f64, f64)>,
        force_slope: f64,
        force_schedule: Option<Bound<'_, PyAny>>,
        force_derivative_filter: f64,
        retract_margin_deg: f64,
    ) -> PyResult<Self> {
        let force_schedule = force_schedule
            .map(|rows| {
                rows.extract::<Vec<ScheduleRow>>()
                    .map_err(|_| bad("force_schedule", "must have 4 rows (angle_deg, (kp, ki, kd))"))
            })
            .transpose()?;
        let cascade = cascade_or_default(cascade);
        let mut config =
            HybridConfig::seed000(estimator_or_default(estimator)?).map_err(KernelError)?;
        config.cascade = cascade;
        config.force.ts = cascade.ts;
        config.force.derivative_filter = force_derivative_filter;
        config.force.output_limit = cascade.mean_pressure_bar;
        if let Some(rows) = force_schedule {
            if rows.len() != SCHEDULE_POINTS {
                return Err(bad(
                    "force_schedule",
                    "must have 4 rows (angle_deg, (kp, ki, kd))",
                ));
            }
            for (point, (deg, gains)) in config.force.points.iter_mut().zip(rows) {
                *point = SchedulePoint {
                    angle: deg.to_radians(),
                    gains,
                };
            }
        }
        config.force_setpoint = force_schedule_setpoint(&force_setpoint, cascade.ts)?;
        config.force_slope = force_slope;
        config.retract_margin = retract_margin_deg.to_radians();
        let inner = config.build().map_err(|e| {
            KernelError(e.renamed(match e.parameter() {
                "retract_margin" => "retract_margin_deg",
                other => other,
            }))
        })?;
        Ok(Self { config, inner })
    }

    /// Replaces the force set-point schedule, `(time s, force N)` pairs as
    /// in the constructor; its clock starts at the next tick, and the force
    /// reference moves to it at `force_slope`. Later `simulate` runs use it
    /// too.
    fn set_force_setpoint(&mut self, force_setpoint: Vec<(f64, f64)>) -> PyResult<()> {
        let schedule = force_schedule_setpoint(&force_setpoint, self.config.cascade.ts)?;
        self.inner
            .set_force_setpoint(schedule)
            .map_err(|e| KernelError(e.renamed("force_setpoint")))?;
        self.config.force_setpoint = schedule;
        Ok(())
    }

    /// `"position"` or `"force"`: the controller in charge.
    #[getter]
    fn mode(&self) -> &'static str {
        match self.inner.supervisor().mode() {
            Mode::Position => "position",
            Mode::Force => "force",
        }
    }
});

/// The force set-point schedule from `(time s, force N)` pairs; the first
/// pair's force holds from time zero.
fn force_schedule_setpoint(steps: &[(f64, f64)], ts: f64) -> PyResult<Setpoint<f64, FORCE_STEPS>> {
    let rename = |e: pam_core::Error| KernelError(e.renamed("force_setpoint"));
    let Some(&(_, first)) = steps.first() else {
        return Err(bad(
            "force_setpoint",
            "needs at least one (time, force) pair",
        ));
    };
    if steps.len() > FORCE_STEPS {
        return Err(bad("force_setpoint", "holds at most 4 (time, force) pairs"));
    }
    let mut s = Setpoint::new(first, ts).map_err(rename)?;
    for &(time, force) in steps {
        s = s.then_at(time, force).map_err(rename)?;
    }
    Ok(s)
}

/// The impedance loop of seed 000 section 6 (eq. 13-15).
#[pyclass(name = "ImpedanceLoop", module = "pam._pam")]
pub(crate) struct PyImpedanceLoop {
    pub(crate) config: ImpedanceConfig<f64, Dmsp20<f64>, PulleyGeometry<f64>>,
    inner: ImpedanceLoopF64,
}

impl PyImpedanceLoop {
    pub(crate) fn build(&self) -> Result<ImpedanceLoopF64, pam_core::Error> {
        self.config.build()
    }
}

loop_pymethods!(PyImpedanceLoop {
    #[new]
    #[pyo3(signature = (*, estimator = None, cascade = None, stiffness = 3.1, damping = 0.0, inertia = 0.5,
        torque_gains = vec![0.12, 0.6, 0.0024], torque_derivative_filter = 0.01, interaction_feedback = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        estimator: Option<PyHybridEstimator>,
        cascade: Option<PyRef<'_, PyCascadeLoop>>,
        stiffness: f64,
        damping: f64,
        inertia: f64,
        torque_gains: Vec<f64>,
        torque_derivative_filter: f64,
        interaction_feedback: bool,
    ) -> PyResult<Self> {
        let mut config = ImpedanceConfig::seed000(estimator_or_default(estimator)?);
        config.cascade = cascade_or_default(cascade);
        config.impedance = Impedance {
            stiffness,
            damping,
            inertia,
        };
        let [kp, ki, kd] = exactly("torque_gains", torque_gains)?;
        config.torque_gains = (kp, ki, kd);
        config.torque_derivative_filter = torque_derivative_filter;
        config.interaction_feedback = interaction_feedback;
        let inner = config.build().map_err(|e| {
            KernelError(e.renamed(match e.parameter() {
                "impedance_inertia" => "inertia",
                other => other,
            }))
        })?;
        Ok(Self { config, inner })
    }
});

/// The tip-mass calibration loop: the position cascade making free
/// movements while the static balance of eq. (15) is fitted.
#[pyclass(name = "CalibrationLoop", module = "pam._pam")]
pub(crate) struct PyCalibrationLoop {
    pub(crate) config: CalibrationConfig<f64, Dmsp20<f64>, PulleyGeometry<f64>>,
}

impl PyCalibrationLoop {
    pub(crate) fn build(&self) -> Result<CalibrationLoopF64, pam_core::Error> {
        self.config.build()
    }
}

#[pymethods]
impl PyCalibrationLoop {
    #[new]
    #[pyo3(signature = (*, model = None, cascade = None, settle_time = 0.75, rest_velocity_deg_s = 0.5,
        min_samples = 250))]
    fn new(
        model: Option<PyRigModel>,
        cascade: Option<PyRef<'_, PyCascadeLoop>>,
        settle_time: f64,
        rest_velocity_deg_s: f64,
        min_samples: i128,
    ) -> PyResult<Self> {
        let min_samples = whole("min_samples", min_samples, 0, u32::MAX)?;
        let model = match model {
            Some(m) => m.inner,
            None => default_model()?,
        };
        let mut config = CalibrationConfig::seed000(model);
        config.cascade = cascade_or_default(cascade);
        config.differentiator.ts = config.cascade.ts;
        config.settle_time = settle_time;
        config.rest_velocity = rest_velocity_deg_s.to_radians();
        config.min_samples = min_samples;
        config.build().map_err(|e| {
            KernelError(e.renamed(match e.parameter() {
                "rest_velocity" => "rest_velocity_deg_s",
                other => other,
            }))
        })?;
        Ok(Self { config })
    }

    /// Sample time (s).
    #[getter]
    fn ts(&self) -> f64 {
        self.config.cascade.ts
    }
}

/// Registers this module's functions and classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyHybridLoop>()?;
    m.add_class::<PyImpedanceLoop>()?;
    m.add_class::<PyCalibrationLoop>()?;
    m.add_function(wrap_pyfunction!(schedule_weights_deg, m)?)?;
    m.add_function(wrap_pyfunction!(impedance_torque, m)?)?;
    m.add(
        "TABLE_1",
        TABLE_1
            .iter()
            .map(|&(deg, gains)| (deg, gains))
            .collect::<Vec<_>>(),
    )?;
    m.add(
        "CALIBRATION_PLAN",
        (
            pam_core::presets::seed000::PLAN_START_DEG,
            pam_core::presets::seed000::PLAN_SLOPE_DEG_S,
            pam_core::presets::seed000::PLAN_STEPS_DEG.to_vec(),
            pam_core::presets::seed000::PLAN_DURATION,
        ),
    )?;
    Ok(())
}
