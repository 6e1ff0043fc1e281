//! Bindings of the task-space hybrid position/force loop (pam-core's
//! `task::hybrid_stage`, docs/task-space.md): seed 000 eq. (1) on the
//! position axes and a force PID on the others of a torque-driven arm with
//! two or three joints, and the sampled path it follows in `simulate_arm`.
//! Conversion and forwarding only.

use crate::convert::MAX_TICKS;
use crate::convert::{floats, values, vector3};
use crate::dynamics::{link_index, AnyChain, PyChain};
use crate::objects::{kwargs, object_pymethods, Built};
use crate::sim::{central_differences, sample_rows, ArmLoop};
use crate::{bad, KernelError};
use nalgebra::SVector;
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLikeDyn};
use pam_core::control::impedance::Impedance;
use pam_core::control::joint::ToolPoint;
use pam_core::control::pid::PidConfig;
use pam_core::dynamics::SerialChain;
use pam_core::pipeline::{
    ArmCommand, ArmMeasurements, ControlLoop, Loop, Measurements, Wrench, MAX_FORCE_SENSORS,
};
use pam_core::task::hybrid_stage::{HybridTarget, HybridTaskConfig, HybridTaskStage};
use pam_core::task::impedance::{Selection, TaskImpedance};
use pam_core::task::kinematics::TaskAxes;
use pyo3::prelude::*;

/// The loop on `N` joints behind the safety gate (zero torque on a fault).
pub(crate) type HybridTaskLoop<const N: usize> =
    ControlLoop<f64, HybridTaskStage<f64, N>, ArmMeasurements<f64, N>>;

/// The loop of either supported size.
#[allow(clippy::large_enum_variant)]
#[derive(Clone)]
pub(crate) enum AnyHybridTask {
    H2(HybridTaskLoop<2>),
    H3(HybridTaskLoop<3>),
}

/// The position rows of the geometric Jacobian, in its order.
const POSITION_ROWS: [&str; 3] = ["vx", "vy", "vz"];

/// `names` (position rows in the Jacobian's order) as a row mask.
fn position_mask(param: &'static str, names: &[String]) -> PyResult<[bool; 6]> {
    let wrong = || {
        bad(
            param,
            &format!("must name distinct rows of {POSITION_ROWS:?} in that order"),
        )
    };
    let mut mask = [false; 6];
    let mut last = None;
    for n in names {
        let i = POSITION_ROWS
            .iter()
            .position(|r| r == n)
            .ok_or_else(wrong)?;
        if last.is_some_and(|l| i <= l) {
            return Err(wrong());
        }
        if let Some(m) = mask.get_mut(i) {
            *m = true;
        }
        last = Some(i);
    }
    Ok(mask)
}

/// The options of [`PyHybridTaskLoop::new`] after the keyword checks.
struct Options<'a, 'py> {
    ts: f64,
    link: i128,
    point: &'a Bound<'py, PyAny>,
    mask: [bool; 6],
    force_axes: [bool; 6],
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    inertia: Vec<f64>,
    force_kp: f64,
    force_ki: f64,
    site: usize,
}

fn build<const N: usize>(
    model: &SerialChain<f64, N>,
    o: &Options<'_, '_>,
) -> PyResult<HybridTaskLoop<N>> {
    let per_axis = |name: &'static str, v: &[f64]| -> PyResult<[f64; N]> {
        v.try_into()
            .map_err(|_| bad(name, &format!("must have one value per task axis ({N})")))
    };
    let (k, c, m) = (
        per_axis("stiffness", &o.stiffness)?,
        per_axis("damping", &o.damping)?,
        per_axis("inertia", &o.inertia)?,
    );
    let mut axes = [Impedance {
        stiffness: 0.0,
        damping: 0.0,
        inertia: 1.0,
    }; N];
    for (a, ((&k, &c), &m)) in axes.iter_mut().zip(k.iter().zip(&c).zip(&m)) {
        *a = Impedance {
            stiffness: k,
            damping: c,
            inertia: m,
        };
    }
    // Each task row's selection: position unless named in force_axes.
    let mut position = [true; N];
    let flagged = o.mask.iter().zip(o.force_axes.iter()).filter(|(m, _)| **m);
    for (p, (_, &f)) in position.iter_mut().zip(flagged) {
        *p = !f;
    }
    let pid = PidConfig::builder(o.ts)
        .gains(o.force_kp, o.force_ki, 0.0)
        .build()
        .map_err(|e| {
            KernelError(e.renamed(match e.parameter() {
                "kp" => "force_kp",
                "ki" => "force_ki",
                other => other,
            }))
        })?;
    let config = HybridTaskConfig {
        model: *model,
        tool: ToolPoint {
            link: link_index::<N>(o.link)?,
            point: vector3("point", o.point)?,
        },
        axes: TaskAxes::new(o.mask).map_err(KernelError)?,
        impedance: TaskImpedance::new(axes).map_err(KernelError)?,
        selection: Selection { position },
        force: [pid; N],
        site: o.site,
        ts: o.ts,
    };
    let stage = config.build().map_err(KernelError)?;
    Ok(ControlLoop::new(stage, o.ts, ArmCommand::uniform(0.0)).map_err(KernelError)?)
}

/// Hybrid position/force control of a torque-driven arm in task space
/// (seed 000 eq. 1 with Raibert-Craig selection): on each task axis in
/// `axes` (position rows of the tool `point` on `link`, the last by
/// default, negative from the end; `("vx", "vz")` by
/// default: seed 001's plane; as many as the
/// chain `model` has joints: 2 or 3) a target impedance `inertia`,
/// `damping`, `stiffness` (kg, N s/m, N/m); the axes named in
/// `force_axes` instead push with the path's force set-point (N, exerted
/// on the environment) through a PI on the force error (`force_kp`,
/// `force_ki` 1/s) read at sensor `site`. Motor torques out (N m); zero
/// torque once the safety gate latches a fault.
#[pyclass(name = "HybridTaskLoop", module = "pam._pam")]
pub(crate) struct PyHybridTaskLoop {
    pub(crate) inner: AnyHybridTask,
    built: Built,
}

object_pymethods!(PyHybridTaskLoop {
    #[new]
    #[pyo3(signature = (model, *, ts, point, stiffness, damping, inertia, link = None,
        axes = None, force_axes = None,
        force_kp = 0.0, force_ki = 0.0, site = 0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        model: &Bound<'_, PyChain>,
        ts: f64,
        point: &Bound<'_, PyAny>,
        stiffness: Vec<f64>,
        damping: Vec<f64>,
        inertia: Vec<f64>,
        link: Option<i128>,
        axes: Option<Vec<String>>,
        force_axes: Option<Vec<String>>,
        force_kp: f64,
        force_ki: f64,
        site: i128,
    ) -> PyResult<Self> {
        let built = Built::new(kwargs!(
            py, model, ts, point, stiffness, damping, inertia, link, axes, force_axes, force_kp,
            force_ki, site,
        ))?;
        let axes = axes.unwrap_or_else(|| vec!["vx".into(), "vz".into()]);
        let mask = position_mask("axes", &axes)?;
        let force = position_mask("force_axes", &force_axes.unwrap_or_default())?;
        if force.iter().zip(mask.iter()).any(|(f, m)| *f && !*m) {
            return Err(bad("force_axes", "must be rows of `axes`"));
        }
        let site = crate::convert::whole("site", site, 0, MAX_FORCE_SENSORS - 1)?;
        let options = Options {
            ts,
            link: link.unwrap_or(-1),
            point,
            mask,
            force_axes: force,
            stiffness,
            damping,
            inertia,
            force_kp,
            force_ki,
            site,
        };
        let model = model.borrow();
        let inner = match (&model.inner, axes.len()) {
            (AnyChain::C2(c), 2) => AnyHybridTask::H2(build(c, &options)?),
            (AnyChain::C3(c), 3) => AnyHybridTask::H3(build(c, &options)?),
            (AnyChain::C2(_) | AnyChain::C3(_), _) => {
                return Err(bad("axes", "must name as many rows as the model has joints"))
            }
            _ => return Err(bad("model", "must have 2 or 3 joints")),
        };
        Ok(Self { inner, built })
    }

    /// Sample time (s).
    #[getter]
    fn ts(&self) -> f64 {
        match &self.inner {
            AnyHybridTask::H2(l) => l.sample_time(),
            AnyHybridTask::H3(l) => l.sample_time(),
        }
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        match &self.inner {
            AnyHybridTask::H2(_) => 2,
            AnyHybridTask::H3(_) => 3,
        }
    }

    /// One tick: the task position demand (m; per task axis), the
    /// measured joint angles (rad) and, optionally, the demand's rate
    /// (m/s), the force to exert (N, read on the force axes) and the
    /// wrench the environment puts on the tool (N, N m, base frame, six
    /// numbers, at the loop's `site`); the motor torques (N m). Through the
    /// safety gate: a non-finite input latches a fault (zero torque).
    #[pyo3(signature = (position, angles, *, velocity = None, force = None, wrench = None))]
    fn step(
        &mut self,
        position: &Bound<'_, PyAny>,
        angles: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        force: Option<&Bound<'_, PyAny>>,
        wrench: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<f64>> {
        fn tick<const N: usize>(
            l: &mut HybridTaskLoop<N>,
            position: &Bound<'_, PyAny>,
            angles: &Bound<'_, PyAny>,
            velocity: Option<&Bound<'_, PyAny>>,
            force: Option<&Bound<'_, PyAny>>,
            wrench: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<Vec<f64>> {
            // values, not floats: NaN goes to the gate as a sensor's would
            let axis = |name: &'static str, v: Option<&Bound<'_, PyAny>>| -> PyResult<SVector<f64, N>> {
                Ok(match v {
                    Some(v) => SVector::from_column_slice(&values(name, v, &[N])?),
                    None => SVector::zeros(),
                })
            };
            let target = HybridTarget {
                position: axis("position", Some(position))?,
                velocity: axis("velocity", velocity)?,
                force: axis("force", force)?,
            };
            let mut meas = ArmMeasurements {
                joints: [Measurements::zero(); N],
                wrenches: [Wrench::zeros(); MAX_FORCE_SENSORS],
            };
            for (m, a) in meas.joints.iter_mut().zip(values("angles", angles, &[N])?) {
                m.angle = a;
            }
            if let Some(w) = wrench {
                let site = l.stages().config().site;
                if let Some(slot) = meas.wrenches.get_mut(site) {
                    *slot = Wrench::from_column_slice(&values("wrench", w, &[6])?);
                }
            }
            Ok(l.tick(target, &meas).motor_torque.as_slice().to_vec())
        }
        match &mut self.inner {
            AnyHybridTask::H2(l) => tick(l, position, angles, velocity, force, wrench),
            AnyHybridTask::H3(l) => tick(l, position, angles, velocity, force, wrench),
        }
    }

    /// The latched fault's name, None while running.
    #[getter]
    fn fault(&self) -> Option<&'static str> {
        match &self.inner {
            AnyHybridTask::H2(l) => l.fault(),
            AnyHybridTask::H3(l) => l.fault(),
        }
        .map(crate::fault_name)
    }

    /// Clears the state and any latched fault.
    fn reset(&mut self) {
        match &mut self.inner {
            AnyHybridTask::H2(l) => l.reset(),
            AnyHybridTask::H3(l) => l.reset(),
        }
    }

    /// The tool's task coordinates (m) at joint angles `q` (rad).
    fn task_position(&self, q: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        fn at<const N: usize>(l: &HybridTaskLoop<N>, q: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
            let q = SVector::<f64, N>::from_column_slice(&floats("q", q, &[N])?);
            let x = l.stages().task_position(&q).map_err(KernelError)?;
            Ok(x.as_slice().to_vec())
        }
        match &self.inner {
            AnyHybridTask::H2(l) => at(l, q),
            AnyHybridTask::H3(l) => at(l, q),
        }
    }
});

/// The loop's model-based law needs no integrator preset: eq. (1) holds
/// gravity from the first tick, and the force PIs start at zero.
impl<const N: usize> ArmLoop<N> for HybridTaskLoop<N> {
    fn preset_at(
        &mut self,
        _setpoint: &HybridTarget<f64, N>,
        _meas: &ArmMeasurements<f64, N>,
        _hold: &SVector<f64, N>,
    ) -> Result<(), pam_core::Error> {
        Ok(())
    }
    fn still(&self, meas: &ArmMeasurements<f64, N>) -> HybridTarget<f64, N> {
        let angles = meas.angles();
        HybridTarget {
            // a built stage's tool is on the chain; NaN would fault the gate
            position: self
                .stages()
                .task_position(&angles)
                .unwrap_or_else(|_| SVector::from_element(f64::NAN)),
            velocity: SVector::zeros(),
            force: SVector::zeros(),
        }
    }
}

/// A task-space path sampled every `ts` seconds for `simulate_arm`: per
/// tick the task position (m), its rate (m/s; central differences of the
/// positions when absent) and the force to exert (N; zero when absent),
/// each `(n, M)` for `M` task axes. After the last row the last position
/// holds at rest.
#[pyclass(name = "TaskPath", module = "pam._pam")]
pub(crate) struct PyTaskPath {
    pub(crate) ts: f64,
    pub(crate) axes: usize,
    /// Row-major `(n, M)` each.
    position: Vec<f64>,
    velocity: Vec<f64>,
    force: Vec<f64>,
    built: Built,
}

impl PyTaskPath {
    /// The samples as hybrid targets of `N` axes.
    pub(crate) fn hybrid_targets<const N: usize>(&self) -> PyResult<Vec<HybridTarget<f64, N>>> {
        if self.axes != N {
            return Err(bad(
                "trajectory",
                &format!("has {} task axes, the loop {N}", self.axes),
            ));
        }
        let row = |v: &[f64], k: usize| {
            SVector::<f64, N>::from_iterator(v.iter().skip(k * N).take(N).copied())
        };
        Ok((0..self.position.len() / N)
            .map(|k| HybridTarget {
                position: row(&self.position, k),
                velocity: row(&self.velocity, k),
                force: row(&self.force, k),
            })
            .collect())
    }
}

object_pymethods!(PyTaskPath {
    #[new]
    #[pyo3(signature = (position, *, ts, velocity = None, force = None))]
    fn new(
        py: Python<'_>,
        position: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        ts: f64,
        velocity: Option<PyArrayLikeDyn<'_, f64, AllowTypeChange>>,
        force: Option<PyArrayLikeDyn<'_, f64, AllowTypeChange>>,
    ) -> PyResult<Self> {
        pam_core::error::positive("ts", ts).map_err(KernelError)?;
        let (n, axes) = match position.as_array().shape() {
            [n, m] if (1..=MAX_TICKS).contains(n) && (1..=6).contains(m) => (*n, *m),
            s => {
                return Err(bad(
                    "position",
                    &format!("must have shape (n, M), 1 <= n <= {MAX_TICKS}, 1 <= M <= 6 (got {s:?})"),
                ))
            }
        };
        let p = sample_rows("position", &position, n, axes)?;
        let v = match &velocity {
            Some(v) => sample_rows("velocity", v, n, axes)?,
            None => central_differences(&p, n, axes, ts),
        };
        let f = match &force {
            Some(f) => sample_rows("force", f, n, axes)?,
            None => vec![0.0; n * axes],
        };
        let built = Built::new(kwargs!(
            py,
            position = position.as_array().to_owned().into_pyarray(py),
            ts,
            velocity = velocity.map(|v| v.as_array().to_owned().into_pyarray(py)),
            force = force.map(|f| f.as_array().to_owned().into_pyarray(py)),
        ))?;
        Ok(Self {
            ts,
            axes,
            position: p,
            velocity: v,
            force: f,
            built,
        })
    }

    /// Number of task axes.
    #[getter]
    fn axes(&self) -> usize {
        self.axes
    }

    /// Number of samples.
    fn __len__(&self) -> usize {
        self.position.len() / self.axes
    }
});

/// Registers the classes.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyHybridTaskLoop>()?;
    m.add_class::<PyTaskPath>()
}
