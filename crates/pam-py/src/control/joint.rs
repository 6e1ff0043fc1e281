//! Bindings of decentralised joint-space control (`pam_core::control::joint`)
//! as `pam.JointLoop`. One enum over `N = 1..=8` for the configuration and
//! one for the running loop. Conversion and forwarding only.

use nalgebra::{SVector, Vector3};
use numpy::IntoPyArray;
use pam_core::control::joint::{
    AdmittanceLoop, FeedForward, JointLoopConfig, JointSpaceConfig, JointSpaceLoop, LawConfig,
    ScalingReference, ToolPoint, JOINT_RST_CAPACITY,
};
use pam_core::control::pressure::FlatnessConfig;
use pam_core::control::rst::{RstConfig, RstLaw};
use pam_core::linear::poly::Poly;
use pam_core::pipeline::{
    ArmMeasurements, Loop, Measurements, SafeState, Wrench, MAX_FORCE_SENSORS,
};
use pam_core::presets::seed001::seed001_control;
use pam_core::presets::seed003::{seed003_flatness, seed003_observer, SEED003_OBSERVER_FEEDBACK};
use pam_core::sim::setpoint::JointTarget;
use pam_core::task::admittance::AxisImpedance;
use pam_core::task::kinematics::TaskAxes;
use pam_core::task::stage::AdmittanceStage;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::control::cascade::PyPid;
use crate::control::design::PyRstController;
use crate::convert::{values, vector3};
use crate::objects::{kwargs, object_pymethods, Built};
use crate::plant::arm::{angles, arm_dispatch, AnyArm, PyArm};
use crate::{bad, fault_name, KernelError, PA_PER_BAR};

/// A loop configuration of any supported length.
#[derive(Clone, Copy)]
#[allow(clippy::large_enum_variant)]
pub(crate) enum AnyJointConfig {
    J1(JointSpaceConfig<f64, 1>),
    J2(JointSpaceConfig<f64, 2>),
    J3(JointSpaceConfig<f64, 3>),
    J4(JointSpaceConfig<f64, 4>),
    J5(JointSpaceConfig<f64, 5>),
    J6(JointSpaceConfig<f64, 6>),
    J7(JointSpaceConfig<f64, 7>),
    J8(JointSpaceConfig<f64, 8>),
}

/// A running loop of any supported length.
#[allow(clippy::large_enum_variant)]
enum AnyJointLoop {
    J1(JointSpaceLoop<f64, 1>),
    J2(JointSpaceLoop<f64, 2>),
    J3(JointSpaceLoop<f64, 3>),
    J4(JointSpaceLoop<f64, 4>),
    J5(JointSpaceLoop<f64, 5>),
    J6(JointSpaceLoop<f64, 6>),
    J7(JointSpaceLoop<f64, 7>),
    J8(JointSpaceLoop<f64, 8>),
}

/// Runs `$body` with `$l` bound to the enum's payload, whatever its length
/// (`$e` is `AnyJointConfig` or `AnyJointLoop`).
macro_rules! joint_dispatch {
    ($e:ident, $value:expr, $l:ident => $body:expr) => {
        match $value {
            $e::J1($l) => $body,
            $e::J2($l) => $body,
            $e::J3($l) => $body,
            $e::J4($l) => $body,
            $e::J5($l) => $body,
            $e::J6($l) => $body,
            $e::J7($l) => $body,
            $e::J8($l) => $body,
        }
    };
}

fn feedforward_of(name: &str) -> PyResult<FeedForward> {
    match name {
        "none" => Ok(FeedForward::None),
        "gravity" => Ok(FeedForward::Gravity),
        "full" => Ok(FeedForward::Full),
        _ => Err(bad("feedforward", "must be 'none', 'gravity' or 'full'")),
    }
}

fn feedforward_name(f: FeedForward) -> &'static str {
    match f {
        FeedForward::None => "none",
        FeedForward::Gravity => "gravity",
        FeedForward::Full => "full",
    }
}

/// What a `JointLoop` adds to the scaled cascade.
struct Options {
    ts: f64,
    factor: f64,
    feedforward: FeedForward,
    flatness: Option<FlatnessConfig<f64>>,
    /// `K_O` (1/s): one for every joint, or one per joint.
    observer_gain: Option<Vec<f64>>,
    tool: Option<(usize, Vector3<f64>)>,
    co_contraction_bar: f64,
    /// The joints the observer feeds back on (all when absent).
    observer_feedback: Option<Vec<bool>>,
    /// What the muscle joints do while a fault is latched.
    safe_state: SafeState,
}

/// The scaled seed 000 configuration for `arm` at `pose` (a passive joint
/// gets no controller) with `options`. The observer's and the velocity
/// filters' sample time is the loop's; the tool point defaults to the
/// arm's first force site.
fn scaled<const N: usize>(
    arm: &pam_core::plant::arm::Arm<f64, N>,
    pose_deg: &Bound<'_, PyAny>,
    options: &Options,
) -> PyResult<JointSpaceConfig<f64, N>> {
    let pose = angles("pose_deg", pose_deg)?;
    let reference = ScalingReference::seed000().map_err(KernelError)?;
    let mut config = JointSpaceConfig::scaled(arm, &pose, options.ts, &reference, options.factor)
        .map_err(KernelError)?
        .with_feedforward(options.feedforward)
        .with_safe_state(options.safe_state)
        .with_flatness(options.flatness.map(|f| FlatnessConfig {
            ts: options.ts,
            ..f
        }))
        .with_co_contraction(options.co_contraction_bar)
        .map_err(|e| match e {
            pam_core::Error::Inconsistent("mean_pressure_bar") => bad(
                "co_contraction_bar",
                "must be below the muscles' rated pressure (max_pressure_bar of each pair)",
            ),
            e => KernelError(e.renamed(match e.parameter() {
                "mean_pressure_bar" => "co_contraction_bar",
                other => other,
            }))
            .into(),
        })?;
    config.velocity_filter.ts = options.ts;
    if let Some(gains) = &options.observer_gain {
        let mut observer = seed003_observer::<f64, N>();
        observer.gains = match gains.as_slice() {
            [k] => SVector::from_element(*k),
            per_joint if per_joint.len() == N => SVector::from_column_slice(per_joint),
            _ => {
                return Err(bad(
                    "observer_gain",
                    &format!("must be one gain or one per joint ({N})"),
                ))
            }
        };
        observer.differentiator.ts = options.ts;
        let site = arm.sites().iter().flatten().next();
        let tool = match options.tool {
            Some((link, point)) => Some(ToolPoint { link, point }),
            None => site.map(|s| ToolPoint {
                link: s.link,
                point: s.point,
            }),
        };
        config = config.with_observer(Some(observer)).with_tool(tool);
        if let Some(mask) = &options.observer_feedback {
            let mask: [bool; N] = mask.as_slice().try_into().map_err(|_| {
                bad(
                    "observer_feedback",
                    &format!("must hold one flag per joint ({N})"),
                )
            })?;
            config = config.with_observer_feedback(mask);
        }
    } else if options.tool.is_some() {
        return Err(bad("tool", "needs an observer (set observer_gain)"));
    } else if options.observer_feedback.is_some() {
        return Err(bad(
            "observer_feedback",
            "needs an observer (set observer_gain)",
        ));
    }
    Ok(config)
}

/// One tick's readings of an `N`-joint arm from per-joint arrays.
fn readings<const N: usize>(
    angles_deg: &Bound<'_, PyAny>,
    pressure_up_bar: &Bound<'_, PyAny>,
    pressure_down_bar: &Bound<'_, PyAny>,
) -> PyResult<ArmMeasurements<f64, N>> {
    // NaN and infinities pass: the loop's gate judges readings
    let q = values("angles_deg", angles_deg, &[N])?;
    let up = values("pressure_up_bar", pressure_up_bar, &[N])?;
    let down = values("pressure_down_bar", pressure_down_bar, &[N])?;
    let mut joints = [Measurements::zero(); N];
    for (m, ((a, u), d)) in joints.iter_mut().zip(q.iter().zip(&up).zip(&down)) {
        *m = Measurements {
            angle: a.to_radians(),
            pressure_up: u * PA_PER_BAR,
            pressure_down: d * PA_PER_BAR,
            contact_force: 0.0,
        };
    }
    Ok(ArmMeasurements {
        joints,
        wrenches: [Wrench::zeros(); MAX_FORCE_SENSORS],
    })
}

/// A per-joint rate vector from degrees per second (zero when absent).
fn rates<const N: usize>(
    name: &'static str,
    value: Option<&Bound<'_, PyAny>>,
) -> PyResult<SVector<f64, N>> {
    match value {
        Some(v) => degrees(name, v),
        None => Ok(SVector::zeros()),
    }
}

/// Per-joint values from degrees, NaN kept (the gate judges set-points).
fn degrees<const N: usize>(
    name: &'static str,
    value: &Bound<'_, PyAny>,
) -> PyResult<SVector<f64, N>> {
    Ok(SVector::from_iterator(
        values(name, value, &[N])?.into_iter().map(f64::to_radians),
    ))
}

/// One tick of an `N`-joint loop; the command as a dict of arrays.
fn step<'py, const N: usize>(
    py: Python<'py>,
    control: &mut JointSpaceLoop<f64, N>,
    target: JointTarget<f64, N>,
    meas: &ArmMeasurements<f64, N>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = control.tick(target, meas);
    let d = PyDict::new(py);
    let per_joint = |f: &dyn Fn(usize) -> f64| (0..N).map(f).collect::<Vec<f64>>();
    let j = &out.joints;
    d.set_item(
        "valve_up",
        per_joint(&|k| j.get(k).map_or(f64::NAN, |a| a.valve.up)).into_pyarray(py),
    )?;
    d.set_item(
        "valve_down",
        per_joint(&|k| j.get(k).map_or(f64::NAN, |a| a.valve.down)).into_pyarray(py),
    )?;
    d.set_item(
        "pressure_ref_up_bar",
        per_joint(&|k| {
            j.get(k)
                .map_or(f64::NAN, |a| a.pressure_ref.up / PA_PER_BAR)
        })
        .into_pyarray(py),
    )?;
    d.set_item(
        "pressure_ref_down_bar",
        per_joint(&|k| {
            j.get(k)
                .map_or(f64::NAN, |a| a.pressure_ref.down / PA_PER_BAR)
        })
        .into_pyarray(py),
    )?;
    d.set_item(
        "motor_torque",
        out.motor_torque
            .iter()
            .copied()
            .collect::<Vec<f64>>()
            .into_pyarray(py),
    )?;
    Ok(d)
}

/// Decentralised joint-space control of a `pam.Arm` (docs/arm.md): per
/// joint the seed 000 cascade (a position PID in deg -> bar over
/// co-contraction, eq. 7, and the two PI pressure loops) on a muscle joint,
/// a position PID in deg -> N m on a motor joint, with the gains of the
/// seed 000 rig scaled to each joint's inertia and pressure-to-torque gain
/// at `pose_deg`, times `gain_factor`; plus an optional model-based
/// feed-forward torque from the arm's chain on the reference:
/// `"gravity"` (`g(q_d)`) or `"full"` (`M q_d'' + C q_d' + g`), turned
/// into pressures through each muscle pair's affine torque model. The
/// defaults are seed 003's: 0.5 ms, gain factor 0.5. `safe_state` ("hold_closed",
/// "vent", "hold_pressure") is every muscle joint's while a fault is latched
/// (docs/safety.md); motors go to zero torque.
#[pyclass(name = "JointLoop", module = "pam._pam")]
pub(crate) struct PyJointLoop {
    pub(crate) config: AnyJointConfig,
    inner: AnyJointLoop,
    built: Built,
}

object_pymethods!(PyJointLoop {
    #[new]
    #[pyo3(signature = (arm, *, pose_deg, ts = 0.0005, feedforward = "none", gain_factor = 0.5,
        pressure = "pi", flatness_gain = 60.0, observer_gain = None, tool = None,
        co_contraction_bar = 3.0, observer_feedback = None, safe_state = "hold_pressure"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        arm: &Bound<'_, PyArm>,
        pose_deg: &Bound<'_, PyAny>,
        ts: f64,
        feedforward: &str,
        gain_factor: f64,
        pressure: &str,
        flatness_gain: f64,
        observer_gain: Option<Bound<'_, PyAny>>,
        tool: Option<(i128, Bound<'_, PyAny>)>,
        co_contraction_bar: f64,
        observer_feedback: Option<Vec<bool>>,
        safe_state: &str,
    ) -> PyResult<Self> {
        let built = Built::new(kwargs!(
            py,
            arm,
            pose_deg,
            ts,
            feedforward,
            gain_factor,
            pressure,
            flatness_gain,
            observer_gain,
            tool,
            co_contraction_bar,
            observer_feedback,
            safe_state,
        ))?;
        let safe_state = crate::convert::safe_state(safe_state)?;
        let arm = arm.borrow();
        let observer_gain = match observer_gain {
            None => None,
            Some(g) => Some(match g.extract::<f64>() {
                Ok(k) => vec![k],
                Err(_) => g.extract::<Vec<f64>>().map_err(|_| {
                    bad("observer_gain", "must be a number or one number per joint")
                })?,
            }),
        };
        let flatness = match pressure {
            "pi" => None,
            "flatness" => Some(FlatnessConfig {
                gain: flatness_gain,
                ..seed003_flatness()
            }),
            _ => return Err(bad("pressure", "must be 'pi' or 'flatness'")),
        };
        let tool = match tool {
            Some((link, point)) => {
                let dof = arm_dispatch!(&arm.inner, a => a.joints().len());
                let link = usize::try_from(link)
                    .ok()
                    .filter(|l| *l < dof)
                    .ok_or_else(|| bad("tool", &format!("link must be 0 to {}", dof - 1)))?;
                Some((link, vector3("tool", &point)?))
            }
            None => None,
        };
        let options = Options {
            ts,
            factor: gain_factor,
            feedforward: feedforward_of(feedforward)?,
            flatness,
            observer_gain,
            tool,
            co_contraction_bar,
            observer_feedback,
            safe_state,
        };
        let config = match &arm.inner {
            AnyArm::A1(a) => AnyJointConfig::J1(scaled(a, pose_deg, &options)?),
            AnyArm::A2(a) => AnyJointConfig::J2(scaled(a, pose_deg, &options)?),
            AnyArm::A3(a) => AnyJointConfig::J3(scaled(a, pose_deg, &options)?),
            AnyArm::A4(a) => AnyJointConfig::J4(scaled(a, pose_deg, &options)?),
            AnyArm::A5(a) => AnyJointConfig::J5(scaled(a, pose_deg, &options)?),
            AnyArm::A6(a) => AnyJointConfig::J6(scaled(a, pose_deg, &options)?),
            AnyArm::A7(a) => AnyJointConfig::J7(scaled(a, pose_deg, &options)?),
            AnyArm::A8(a) => AnyJointConfig::J8(scaled(a, pose_deg, &options)?),
        };
        let inner = match &config {
            AnyJointConfig::J1(c) => AnyJointLoop::J1(c.build().map_err(KernelError)?),
            AnyJointConfig::J2(c) => AnyJointLoop::J2(c.build().map_err(KernelError)?),
            AnyJointConfig::J3(c) => AnyJointLoop::J3(c.build().map_err(KernelError)?),
            AnyJointConfig::J4(c) => AnyJointLoop::J4(c.build().map_err(KernelError)?),
            AnyJointConfig::J5(c) => AnyJointLoop::J5(c.build().map_err(KernelError)?),
            AnyJointConfig::J6(c) => AnyJointLoop::J6(c.build().map_err(KernelError)?),
            AnyJointConfig::J7(c) => AnyJointLoop::J7(c.build().map_err(KernelError)?),
            AnyJointConfig::J8(c) => AnyJointLoop::J8(c.build().map_err(KernelError)?),
        };
        Ok(Self {
            config,
            inner,
            built,
        })
    }

    /// Sample time (s).
    #[getter]
    pub(crate) fn ts(&self) -> f64 {
        joint_dispatch!(AnyJointConfig, &self.config, c => c.ts)
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        joint_dispatch!(AnyJointConfig, &self.config, c => c.joints.len())
    }

    /// `"none"`, `"gravity"` or `"full"`.
    #[getter]
    fn feedforward(&self) -> &'static str {
        joint_dispatch!(AnyJointConfig, &self.config, c => feedforward_name(c.feedforward))
    }

    /// The position PID gains `(kp, ki, kd)` per joint: bar/deg on a muscle
    /// joint, N m/deg on a motor joint (`nan` for an RST law).
    fn gains(&self) -> Vec<(f64, f64, f64)> {
        joint_dispatch!(AnyJointConfig, &self.config, c => c
            .joints
            .iter()
            .map(|j| match j {
                JointLoopConfig::Muscle { law, .. }
                | JointLoopConfig::Motor { law }
                | JointLoopConfig::Cylinder { law, .. } => match law {
                    LawConfig::Pid(p) => (p.kp(), p.ki(), p.kd()),
                    LawConfig::Rst(_) => (f64::NAN, f64::NAN, f64::NAN),
                },
                JointLoopConfig::Passive => (f64::NAN, f64::NAN, f64::NAN),
            })
            .collect())
    }

    /// The latched fault, or None.
    #[getter]
    fn fault(&self) -> Option<&'static str> {
        joint_dispatch!(AnyJointLoop, &self.inner, l => l.fault().map(fault_name))
    }

    /// `"pi"` (seed 000's PI pressure loops) or `"flatness"` (seed 003's
    /// flatness-based pressure control).
    #[getter]
    fn pressure(&self) -> &'static str {
        let flat = joint_dispatch!(AnyJointConfig, &self.config, c => c.joints.iter().any(|j| {
            matches!(j, JointLoopConfig::Muscle { flatness: Some(_), .. })
        }));
        if flat {
            "flatness"
        } else {
            "pi"
        }
    }

    /// The disturbance observer's bandwidth `K_O` per joint (1/s), or
    /// None without.
    #[getter]
    fn observer_gain(&self) -> Option<Vec<f64>> {
        joint_dispatch!(AnyJointConfig, &self.config, c => c.observer.map(|o| o.gains.iter().copied().collect()))
    }

    /// The joints whose command takes the observer's estimate back, or
    /// None without an observer.
    #[getter]
    fn observer_feedback(&self) -> Option<Vec<bool>> {
        joint_dispatch!(AnyJointConfig, &self.config, c => c.observer.map(|_| c.observer_feedback.to_vec()))
    }

    /// The tool point `(link, (x, y, z))` whose force the observer's
    /// estimate is read as, or None.
    #[getter]
    fn tool(&self) -> Option<(usize, (f64, f64, f64))> {
        joint_dispatch!(AnyJointConfig, &self.config, c => c.tool.map(|t| (t.link, (t.point.x, t.point.y, t.point.z))))
    }

    /// The last tick's model-based torques: `feedforward_torque` and
    /// `disturbance_torque` (N m per joint) and `tool_force` (N, base
    /// frame); NaN where the loop has none.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let (tau, dis, force): (Vec<f64>, Vec<f64>, Vec<f64>) = joint_dispatch!(AnyJointLoop, &self.inner, l => {
            let r = l.report();
            (
                r.feedforward_torque.iter().copied().collect(),
                r.disturbance_torque.iter().copied().collect(),
                r.tool_force.iter().copied().collect(),
            )
        });
        d.set_item("feedforward_torque", tau.into_pyarray(py))?;
        d.set_item("disturbance_torque", dis.into_pyarray(py))?;
        d.set_item("tool_force", force.into_pyarray(py))?;
        Ok(d)
    }

    /// One tick: the target angles (deg; velocities in deg/s and
    /// accelerations in deg/s^2 for the full feed-forward, zero when
    /// absent), the measured angles (deg) and gauge pressures (bar; any
    /// value on a motor joint) per joint in; the command as a dict of
    /// arrays: `valve_up`, `valve_down` (V), `pressure_ref_up_bar`,
    /// `pressure_ref_down_bar`, `motor_torque` (N m).
    #[pyo3(signature = (target_deg, angles_deg, pressure_up_bar, pressure_down_bar, *, velocity_deg_s = None, acceleration_deg_s2 = None))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        target_deg: &Bound<'py, PyAny>,
        angles_deg: &Bound<'py, PyAny>,
        pressure_up_bar: &Bound<'py, PyAny>,
        pressure_down_bar: &Bound<'py, PyAny>,
        velocity_deg_s: Option<&Bound<'py, PyAny>>,
        acceleration_deg_s2: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        joint_dispatch!(AnyJointLoop, &mut self.inner, l => {
            let target = JointTarget {
                position: degrees("target_deg", target_deg)?,
                velocity: rates("velocity_deg_s", velocity_deg_s)?,
                acceleration: rates("acceleration_deg_s2", acceleration_deg_s2)?,
            };
            let meas = readings(angles_deg, pressure_up_bar, pressure_down_bar)?;
            step(py, l, target, &meas)
        })
    }

    /// Clears the state and any latched fault.
    fn reset(&mut self) {
        joint_dispatch!(AnyJointLoop, &mut self.inner, l => l.reset())
    }
});

/// Registers `pam.JointLoop`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyJointLoop>()?;
    m.add_class::<PyAdmittanceLoop>()?;
    m.add(
        "SEED003_OBSERVER_FEEDBACK",
        SEED003_OBSERVER_FEEDBACK.to_vec(),
    )?;
    Ok(())
}

/// A joint law object (`pam.RstController` or `pam.Pid`) as a joint loop's
/// law, `laws[index]`.
fn law_of(value: &Bound<'_, PyAny>, index: usize) -> PyResult<LawConfig<f64>> {
    if let Ok(p) = value.cast::<PyPid>() {
        return Ok(LawConfig::Pid(*p.borrow().inner.config()));
    }
    let r = value.cast::<PyRstController>().map_err(|_| {
        bad(
            "laws",
            &format!("entry {index} must be a pam.RstController or a pam.Pid"),
        )
    })?;
    let config = *r.borrow().inner.config();
    let law = config.law();
    let poly = |p: &Poly<f64, { crate::linear::N }>| {
        Poly::<f64, JOINT_RST_CAPACITY>::from_slice(p.coeffs()).map_err(|_| {
            bad(
                "laws",
                &format!("entry {index}: an RST law of at most {JOINT_RST_CAPACITY} coefficients"),
            )
        })
    };
    let joint = RstLaw::new(
        poly(law.f())?,
        poly(law.g())?,
        poly(law.h())?,
        law.integrator(),
    )
    .map_err(|e| KernelError(e.renamed("laws")))?;
    let (lo, hi) = config.limits();
    Ok(LawConfig::Rst(
        RstConfig::builder(config.ts(), joint)
            .limits(lo, hi)
            .build()
            .map_err(|e| KernelError(e.renamed("laws")))?,
    ))
}

/// Seed 001's impedance controller (Richardson et al., *Impedance control
/// for a pneumatic robot-based around pole-placement joint space
/// controllers*, Fig. 10; docs/task-space.md): the planned hand position
/// `x_p` (base frame, m) plus one admittance filter per task axis, x and z
/// of the arm's plane (eq. 3, `mass`, `damping`, `stiffness` per axis, the
/// force of the sensor at site 0), through the closed-form inverse
/// kinematics to one law per joint (`laws`: `pam.RstController` or
/// `pam.Pid`, rad in, `U_des` V out, at the loop's 10 ms), Fig. 5's
/// linearising element and the pressure regulators of each cylinder; with
/// `force_feedforward` the measured force, resolved to the joints, is
/// balanced open loop (`-J^T F`). For a two-cylinder arm (`Arm.seed001()`).
#[pyclass(name = "AdmittanceLoop", module = "pam._pam")]
pub(crate) struct PyAdmittanceLoop {
    pub(crate) config: JointSpaceConfig<f64, 2>,
    pub(crate) front: AdmittanceStage<f64>,
    inner: AdmittanceLoop<f64>,
    built: Built,
}

impl PyAdmittanceLoop {
    /// A fresh loop of this configuration.
    pub(crate) fn build(&self) -> PyResult<AdmittanceLoop<f64>> {
        Ok(self
            .config
            .build_admittance(self.front)
            .map_err(KernelError)?)
    }
}

object_pymethods!(PyAdmittanceLoop {
    #[new]
    #[pyo3(signature = (arm, laws, *, stiffness = (50.0, 50.0), damping = (50.0, 50.0), mass = (0.0, 0.0),
        force_feedforward = true),
        text_signature = "(arm, laws, *, stiffness=(50.0, 50.0), damping=(50.0, 50.0), mass=(0.0, 0.0), \
        force_feedforward=True)")]
    fn new(
        py: Python<'_>,
        arm: &Bound<'_, PyArm>,
        laws: &Bound<'_, PyAny>,
        stiffness: (f64, f64),
        damping: (f64, f64),
        mass: (f64, f64),
        force_feedforward: bool,
    ) -> PyResult<Self> {
        let rows: Vec<Bound<'_, PyAny>> = laws
            .try_iter()
            .map_err(|_| bad("laws", "must be a sequence of two laws"))?
            .collect::<PyResult<_>>()?;
        let built = Built::new(kwargs!(py, arm, laws = &rows, stiffness, damping, mass, force_feedforward))?;
        let AnyArm::A2(a) = &arm.borrow().inner else {
            return Err(bad("arm", "must have two joints"));
        };
        let parsed: [LawConfig<f64>; 2] = match rows.as_slice() {
            [l0, l1] => [law_of(l0, 0)?, law_of(l1, 1)?],
            _ => return Err(bad("laws", &format!("must hold one law per joint (2, got {})", rows.len()))),
        };
        let config = seed001_control(a, parsed, force_feedforward).map_err(|e| match e {
            pam_core::Error::Inconsistent("joints") => bad("arm", "must have a cylinder on every joint"),
            pam_core::Error::Inconsistent("sites") => bad("arm", "needs a force sensor at site 0"),
            e => KernelError(e).into(),
        })?;
        let (k, c, m) = (
            [stiffness.0, stiffness.1],
            [damping.0, damping.1],
            [mass.0, mass.1],
        );
        let impedances = [0, 1].map(|i| AxisImpedance {
            mass: m[i],
            damping: c[i],
            stiffness: k[i],
        });
        let Some(Some(site)) = a.sites().first().copied() else {
            return Err(bad("arm", "needs a force sensor at site 0"));
        };
        let tool = ToolPoint {
            link: site.link,
            point: site.point,
        };
        let axes = TaskAxes::new([true, false, true, false, false, false]).map_err(KernelError)?;
        let front = AdmittanceStage::new(a.chain(), &tool, axes, impedances, 0, config.ts)
            .map_err(|e| {
                KernelError(e.renamed(match e.parameter() {
                    "link" | "kind" | "axis" | "placement" => "arm",
                    other => other,
                }))
            })?;
        let inner = config.build_admittance(front).map_err(|e| match e {
            pam_core::Error::Inconsistent("joint_ts") => bad("laws", "must run at the loop's 10 ms"),
            e => KernelError(e.renamed(match e.parameter() {
                "ts" => "laws",
                other => other,
            }))
            .into(),
        })?;
        Ok(Self {
            config,
            front,
            inner,
            built,
        })
    }

    /// Sample time (s).
    #[getter]
    pub(crate) fn ts(&self) -> f64 {
        self.config.ts
    }

    /// Whether the measured force is balanced open loop.
    #[getter]
    fn force_feedforward(&self) -> bool {
        self.config.force_feedforward.is_some()
    }

    /// The latched fault, or None.
    #[getter]
    fn fault(&self) -> Option<&'static str> {
        self.inner.fault().map(fault_name)
    }

    /// One tick: the planned hand position (m, base frame), the measured
    /// angles (deg) and the force the sensor reads (N, base frame) in; the
    /// command as a dict of arrays: `valve_up`, `valve_down` (the two
    /// regulators' voltages, V), `pressure_ref_up_bar`,
    /// `pressure_ref_down_bar` (their set-points, gauge bar).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        planned: &Bound<'py, PyAny>,
        angles_deg: &Bound<'py, PyAny>,
        force: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let planned = Vector3::from_row_slice(&values("planned", planned, &[3])?);
        let f = values("force", force, &[3])?;
        let zeros = [0.0; 2];
        let zeros = zeros.into_pyobject(py)?;
        let mut meas = readings::<2>(angles_deg, &zeros, &zeros)?;
        if let Some(w) = meas.wrenches.first_mut() {
            *w = Wrench::new(f[0], f[1], f[2], 0.0, 0.0, 0.0);
        }
        let out = self.inner.tick(planned, &meas);
        let d = PyDict::new(py);
        let bar = |p: f64| p / PA_PER_BAR;
        d.set_item("valve_up", out.joints.map(|a| a.valve.up).to_vec().into_pyarray(py))?;
        d.set_item("valve_down", out.joints.map(|a| a.valve.down).to_vec().into_pyarray(py))?;
        d.set_item(
            "pressure_ref_up_bar",
            out.joints.map(|a| bar(a.pressure_ref.up)).to_vec().into_pyarray(py),
        )?;
        d.set_item(
            "pressure_ref_down_bar",
            out.joints.map(|a| bar(a.pressure_ref.down)).to_vec().into_pyarray(py),
        )?;
        Ok(d)
    }

    /// Clears the state and any latched fault.
    fn reset(&mut self) {
        self.inner.reset()
    }
});
