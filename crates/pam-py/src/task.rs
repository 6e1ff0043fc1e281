//! Bindings of the task-space blocks (pam-core's `task` module,
//! docs/task-space.md): the admittance filter and PID admittance of one
//! task axis, the tool's task and augmented Jacobians, `J^T w`, the
//! two-link inverse kinematics, force fusion, the tuning rules, the task
//! PID and the Theorem 1 checker. A `Chain` of runtime size is dispatched
//! as `pam.Chain`'s methods are; conversion and forwarding only.

use std::any::Any;

use crate::convert::{entries, floats, number, required, values, vector3, whole};
use crate::dynamics::{dispatch, link_index, output, row_major, AnyChain, PyChain};
use crate::objects::{kwargs, object_pymethods, Built};
use crate::plant::arm::{AnyArm, PyArm};
use crate::{bad, KernelError};
use nalgebra::{Isometry3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayLike1, PyArrayLikeDyn};
use pam_core::control::joint::ToolPoint;
use pam_core::control::pid::{DerivativeOn, PidConfig};
use pam_core::dynamics::{SerialChain, MAX_JOINTS};
use pam_core::pipeline::{ArmCommand, ArmMeasurements, Chain, ControlLoop, Loop};
use pam_core::plant::arm::JointActuator;
use pam_core::presets::seed004::{seed004_fusion, SEED004_NULL_VECTOR, SEED004_SAMPLE_TIME};
use pam_core::sim::setpoint::JointTarget;
use pam_core::task::admittance::{AdmittanceFilter, AxisImpedance};
use pam_core::task::fusion::{ForceFusion, SensorMount};
use pam_core::task::kinematics::{
    augmented_jacobian, joint_torques, null_space_projector, Elbow, TaskAxes, TwoLinkPlanar,
};
use pam_core::task::pid::TaskPid;
use pam_core::task::pid_admittance::{
    AdmittanceGains, DeadTimeProcess, HumanArm, PidAdmittance, PidTuning,
};
use pam_core::task::pid_admittance_stage::{PidAdmittanceLoop, PidAdmittanceStage};
use pam_core::task::pid_stage::TaskPidStage;
use pam_core::task::theorem::{
    check, Condition, Conditions, DiagonalGains, SmallestGains, Workspace, MAX_NODES,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Seed 001 eq. (3) / seed 004 eq. (13) on one task axis:
/// `x / F = 1 / (mass s^2 + damping s + stiffness)`, discretised by the
/// exact zero-order hold at `ts` (docs/task-space.md). Force (N, N m) in,
/// position offset (m, rad) out.
#[pyclass(name = "AdmittanceFilter", module = "pam._pam")]
struct PyAdmittanceFilter {
    inner: AdmittanceFilter<f64, 1>,
    built: Built,
}

object_pymethods!(PyAdmittanceFilter {
    #[new]
    #[pyo3(signature = (*, ts, stiffness, damping, mass = 0.0))]
    fn new(py: Python<'_>, ts: f64, stiffness: f64, damping: f64, mass: f64) -> PyResult<Self> {
        let axis = AxisImpedance {
            mass,
            damping,
            stiffness,
        };
        let inner = AdmittanceFilter::new([axis], ts).map_err(KernelError)?;
        let built = Built::new(kwargs!(py, ts, stiffness, damping, mass))?;
        Ok(Self { inner, built })
    }

    /// One sample: the offset for the force read now (held until the next
    /// sample); a non-finite force returns the last offset.
    fn step(&mut self, force: f64) -> f64 {
        self.inner.step(&[force].into()).x
    }

    /// One sample per force; returns the offsets.
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        forces: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> Bound<'py, PyArray1<f64>> {
        each_force(py, forces, |f| self.inner.step(&[f].into()).x)
    }

    /// Back to rest.
    fn reset(&mut self) {
        self.inner.reset();
    }
});

// --- kinematics, fusion, PID admittance, task PID, Theorem 1 ----------------

/// Runs `$body` with the const `$K` equal to `$n` for each listed size, or
/// returns `Err($err)` for any other: runtime sizes (rows, joints, sensors)
/// to the kernel's const generics.
macro_rules! sized {
    ($n:expr, $K:ident in [$($k:literal),*] else $err:expr => $body:expr) => {
        match $n {
            $( $k => {
                const $K: usize = $k;
                $body
            } )*
            _ => Err($err),
        }
    };
}

/// The six rows of the geometric Jacobian, in its order.
const ROWS: [&str; 6] = ["vx", "vy", "vz", "wx", "wy", "wz"];

/// `axes` (row names in the Jacobian's order) as a `TaskAxes` mask and its
/// row count.
fn axes_mask(axes: &Bound<'_, PyAny>) -> PyResult<([bool; 6], usize)> {
    let wrong = || {
        bad(
            "axes",
            &format!("must name 1 to 6 distinct rows of {ROWS:?} in that order (got {axes})"),
        )
    };
    let names: Vec<String> = axes.extract().map_err(|_| wrong())?;
    let mut mask = [false; 6];
    let mut last: Option<usize> = None;
    for n in &names {
        let i = ROWS.iter().position(|r| r == n).ok_or_else(wrong)?;
        if last.is_some_and(|l| i <= l) {
            return Err(wrong());
        }
        if let Some(m) = mask.get_mut(i) {
            *m = true;
        }
        last = Some(i);
    }
    if names.is_empty() {
        return Err(wrong());
    }
    Ok((mask, names.len()))
}

/// The tool: a point (link frame, m, the origin by default) on `link`
/// (negative from the end).
fn tool_of<const N: usize>(
    link: i128,
    point: Option<&Bound<'_, PyAny>>,
) -> PyResult<ToolPoint<f64>> {
    Ok(ToolPoint {
        link: link_index::<N>(link)?,
        point: match point {
            Some(p) => vector3("point", p)?,
            None => Vector3::zeros(),
        },
    })
}

/// One finite `N`-vector.
fn vector_of<const N: usize>(
    name: &'static str,
    v: &Bound<'_, PyAny>,
) -> PyResult<SVector<f64, N>> {
    Ok(SVector::from_column_slice(&floats(name, v, &[N])?))
}

/// What `kinematics` returns.
#[derive(Copy, Clone)]
enum Kinematics {
    Task,
    Projector,
    Augmented,
}

/// Seed 004 eq. (3)-(4)'s `b`: `N - M` vectors of `N`.
fn redundancy<const M: usize, const N: usize>(
    b: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<SVector<f64, N>>> {
    let extra = N.checked_sub(M).ok_or_else(|| {
        bad(
            "axes",
            &format!("must name at most {N} rows for a chain of {N} joints (got {M})"),
        )
    })?;
    let flat = match (b, extra) {
        (None, 0) => Vec::new(),
        (Some(b), _) => floats("b", b, &[extra, N])?,
        (None, _) => {
            return Err(bad(
                "b",
                &format!(
                    "must have shape ({extra}, {N}): one vector per redundant degree of freedom"
                ),
            ))
        }
    };
    Ok(flat.chunks(N).map(SVector::from_column_slice).collect())
}

/// A square Jacobian of the tool's task: seed 004 eq. (3)-(4) (`J_1` itself
/// when the task has as many rows as the chain has joints).
fn square<const M: usize, const N: usize>(
    c: &SerialChain<f64, N>,
    q: &SVector<f64, N>,
    axes: &TaskAxes<M>,
    tool: &ToolPoint<f64>,
    b: &[SVector<f64, N>],
) -> Result<SMatrix<f64, N, N>, pam_core::Error> {
    augmented_jacobian(&axes.jacobian(c, q, tool)?, b)
}

#[allow(clippy::too_many_arguments)]
fn kinematics<'py, const M: usize, const N: usize>(
    py: Python<'py>,
    c: &SerialChain<f64, N>,
    q: &Bound<'py, PyAny>,
    mask: [bool; 6],
    link: i128,
    point: Option<&Bound<'py, PyAny>>,
    b: Option<&Bound<'py, PyAny>>,
    what: Kinematics,
) -> PyResult<Bound<'py, PyAny>> {
    let axes = TaskAxes::<M>::new(mask).map_err(KernelError)?;
    let (q, tool) = (vector_of::<N>("q", q)?, tool_of::<N>(link, point)?);
    let j1 = axes.jacobian(c, &q, &tool).map_err(KernelError)?;
    let (shape, data) = match what {
        Kinematics::Task => ([M, N], row_major(&j1)),
        Kinematics::Projector => (
            [N, N],
            row_major(&null_space_projector(&j1).map_err(KernelError)?),
        ),
        Kinematics::Augmented => (
            [N, N],
            row_major(&augmented_jacobian(&j1, &redundancy::<M, N>(b)?).map_err(KernelError)?),
        ),
    };
    Ok(output(py, None, &shape, data)?.into_any())
}

/// `kinematics` for a chain of any size and a task of any row count.
#[allow(clippy::too_many_arguments)]
fn kinematics_any<'py>(
    py: Python<'py>,
    chain: &PyChain,
    q: &Bound<'py, PyAny>,
    axes: &Bound<'py, PyAny>,
    link: i128,
    point: Option<&Bound<'py, PyAny>>,
    b: Option<&Bound<'py, PyAny>>,
    what: Kinematics,
) -> PyResult<Bound<'py, PyAny>> {
    let (mask, m) = axes_mask(axes)?;
    dispatch!(&chain.inner, c => sized!(m, M in [1, 2, 3, 4, 5, 6] else bad("axes", "must name 1 to 6 rows")
        => kinematics::<M, _>(py, c, q, mask, link, point, b, what)))
}

/// The task Jacobian `J_1` (M, N): the rows `axes` (names from `vx, vy, vz,
/// wx, wy, wz`, in that order) of the tool point's geometric Jacobian
/// (seed 004 section II).
#[pyfunction]
#[pyo3(signature = (chain, q, *, axes, link = -1, point = None),
    text_signature = "(chain, q, *, axes, link=-1, point=None)")]
fn task_jacobian<'py>(
    py: Python<'py>,
    chain: PyRef<'py, PyChain>,
    q: &Bound<'py, PyAny>,
    axes: &Bound<'py, PyAny>,
    link: i128,
    point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    kinematics_any(py, &chain, q, axes, link, point, None, Kinematics::Task)
}

/// Seed 004 eq. (4): `P = 1 - J_1^T (J_1 J_1^T)^-1 J_1` (N, N) of the task
/// Jacobian; a singular pose is a PamError naming `jacobian`.
#[pyfunction]
#[pyo3(signature = (chain, q, *, axes, link = -1, point = None),
    text_signature = "(chain, q, *, axes, link=-1, point=None)")]
#[pyo3(name = "null_space_projector")]
fn null_space_projector_of<'py>(
    py: Python<'py>,
    chain: PyRef<'py, PyChain>,
    q: &Bound<'py, PyAny>,
    axes: &Bound<'py, PyAny>,
    link: i128,
    point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    kinematics_any(
        py,
        &chain,
        q,
        axes,
        link,
        point,
        None,
        Kinematics::Projector,
    )
}

/// Seed 004 eq. (3)-(4): `J = [J_1; (P b)^T]` (N, N), `b` of shape
/// `(N - M, N)` (None when the task has N rows).
#[pyfunction]
#[pyo3(signature = (chain, q, *, axes, b = None, link = -1, point = None),
    text_signature = "(chain, q, *, axes, b=None, link=-1, point=None)")]
#[allow(clippy::too_many_arguments)]
#[pyo3(name = "augmented_jacobian")]
fn augmented_jacobian_of<'py>(
    py: Python<'py>,
    chain: PyRef<'py, PyChain>,
    q: &Bound<'py, PyAny>,
    axes: &Bound<'py, PyAny>,
    b: Option<&Bound<'py, PyAny>>,
    link: i128,
    point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    kinematics_any(py, &chain, q, axes, link, point, b, Kinematics::Augmented)
}

fn torques<'py, const N: usize>(
    py: Python<'py>,
    c: &SerialChain<f64, N>,
    q: &Bound<'py, PyAny>,
    wrench: &Bound<'py, PyAny>,
    link: i128,
    point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (q, tool) = (vector_of::<N>("q", q)?, tool_of::<N>(link, point)?);
    let w = vector_of::<6>("wrench", wrench)?;
    let tau = joint_torques(c, &q, &tool, &w).map_err(KernelError)?;
    Ok(output(py, None, &[N], tau.as_slice().to_vec())?.into_any())
}

/// `tau = J^T w` (N,): the joint torques (N m) of a wrench `w = [force (N),
/// moment (N m)]` (base-frame axes) the environment puts on the tool point
/// (seed 001 Fig. 10; seed 004 eq. 2, 18).
#[pyfunction]
#[pyo3(signature = (chain, q, wrench, *, link = -1, point = None),
    text_signature = "(chain, q, wrench, *, link=-1, point=None)")]
#[pyo3(name = "joint_torques")]
fn joint_torques_of<'py>(
    py: Python<'py>,
    chain: PyRef<'py, PyChain>,
    q: &Bound<'py, PyAny>,
    wrench: &Bound<'py, PyAny>,
    link: i128,
    point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    dispatch!(&chain.inner, c => torques(py, c, q, wrench, link, point))
}

/// Closed-form inverse kinematics of a planar two-link chain (seed 001
/// section 5; Siciliano et al., sec. 2.12.1): joint angles (rad, in
/// `(-pi, pi]`) putting the tool `point` (on `link`, its frame, m; off the
/// second axis) at `target` (base frame, m), on the `elbow` branch (`"positive"`, `"negative"`, or `"nearest"` to `current`).
#[pyfunction]
#[pyo3(signature = (chain, target, *, point, elbow = "positive", current = None, link = -1),
    text_signature = "(chain, target, *, point, elbow='positive', current=None, link=-1)")]
fn two_link_ik<'py>(
    py: Python<'py>,
    chain: PyRef<'py, PyChain>,
    target: &Bound<'py, PyAny>,
    point: &Bound<'py, PyAny>,
    elbow: &str,
    current: Option<&Bound<'py, PyAny>>,
    link: i128,
) -> PyResult<Bound<'py, PyAny>> {
    let AnyChain::C2(c) = &chain.inner else {
        let n = dispatch!(&chain.inner, c => c.joints().len());
        return Err(bad("chain", &format!("must have 2 joints (got {n})")));
    };
    let arm = TwoLinkPlanar::new(c, &tool_of::<2>(link, Some(point))?).map_err(KernelError)?;
    let target = vector3("target", target)?;
    let q = match (elbow, current) {
        ("positive", None) => arm.inverse(&target, Elbow::Positive),
        ("negative", None) => arm.inverse(&target, Elbow::Negative),
        ("nearest", Some(now)) => arm.inverse_nearest(&target, &vector_of::<2>("current", now)?),
        ("nearest", None) => return Err(bad("current", "is required by elbow='nearest'")),
        ("positive" | "negative", Some(_)) => {
            return Err(bad("current", "is only used by elbow='nearest'"))
        }
        _ => {
            return Err(bad(
                "elbow",
                &format!("must be 'positive', 'negative' or 'nearest' (got {elbow:?})"),
            ))
        }
    }
    .map_err(KernelError)?;
    Ok(output(py, None, &[2], q.as_slice().to_vec())?.into_any())
}

const SENSOR_KEYS: [&str; 6] = [
    "link",
    "xyz",
    "rpy",
    "force_weight",
    "moment_weight",
    "transfer",
];

fn mount_of<const N: usize>(value: &Bound<'_, PyAny>, index: usize) -> PyResult<SensorMount<f64>> {
    let d = entries("sensors", value, &SENSOR_KEYS)?;
    let link: i128 = required(&d, "link", index)?
        .extract()
        .map_err(|_| bad("sensors", "'link' must be an integer"))?;
    let link = link_index::<N>(link).map_err(|_| {
        bad(
            "sensors",
            &format!("'link' {link} is not a link of the chain"),
        )
    })?;
    let vector = |key: &'static str| -> PyResult<Vector3<f64>> {
        match d.get_item(key)? {
            Some(v) => vector3(key, &v),
            None => Ok(Vector3::zeros()),
        }
    };
    let weight = |key: &'static str| -> PyResult<f64> {
        match d.get_item(key)? {
            Some(v) => number(key, &v),
            None => Ok(1.0),
        }
    };
    let (t, r) = (vector("xyz")?, vector("rpy")?);
    Ok(SensorMount {
        link,
        // URDF order, as a chain's joint origin: R = Rz(yaw) Ry(pitch) Rx(roll).
        placement: Isometry3::from_parts(
            Translation3::from(t),
            UnitQuaternion::from_euler_angles(r.x, r.y, r.z),
        ),
        force_weight: weight("force_weight")?,
        moment_weight: weight("moment_weight")?,
        transfer: match d.get_item("transfer")? {
            Some(v) => v
                .extract()
                .map_err(|_| bad("transfer", "must be True or False"))?,
            None => true,
        },
    })
}

fn fuse<'py, const K: usize, const N: usize>(
    py: Python<'py>,
    c: &SerialChain<f64, N>,
    q: &Bound<'py, PyAny>,
    readings: &Bound<'py, PyAny>,
    sensors: &[Bound<'py, PyAny>],
) -> PyResult<Bound<'py, PyAny>> {
    let q = vector_of::<N>("q", q)?;
    let flat = floats("readings", readings, &[K, 6])?;
    let mounts = sensors
        .iter()
        .enumerate()
        .map(|(i, s)| mount_of::<N>(s, i))
        .collect::<PyResult<Vec<_>>>()?;
    let mounts: [SensorMount<f64>; K] = mounts
        .try_into()
        .map_err(|_| bad("sensors", "has the wrong length"))?;
    let fusion = ForceFusion::new(mounts).map_err(KernelError)?;
    let rows: [SVector<f64, 6>; K] = core::array::from_fn(|k| {
        flat.get(6 * k..6 * k + 6)
            .map(SVector::from_column_slice)
            .unwrap_or_else(SVector::zeros)
    });
    let w = fusion.fuse(c, &q, &rows).map_err(KernelError)?;
    Ok(output(py, None, &[6], w.as_slice().to_vec())?.into_any())
}

/// Seed 004 section III: the readings `[F_i, Gamma_i]` (K, 6; N, N m, each
/// in its sensor's frame) of 1 to 4 sensors fused into one base-frame
/// wrench `[f_0, tau_0]` (6,). `sensors`: one dict per sensor with `link`,
/// `xyz`/`rpy` (its frame in the link's frame, m and rad, URDF order),
/// `force_weight`, `moment_weight` (1 by default) and `transfer` (add the
/// lever-arm moment `r_i x f_i`, True by default).
#[pyfunction]
#[pyo3(signature = (chain, q, readings, *, sensors))]
fn fuse_wrenches<'py>(
    py: Python<'py>,
    chain: PyRef<'py, PyChain>,
    q: &Bound<'py, PyAny>,
    readings: &Bound<'py, PyAny>,
    sensors: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let sensors: Vec<Bound<'py, PyAny>> = sensors
        .try_iter()
        .map_err(|_| bad("sensors", "must be a sequence of dicts"))?
        .collect::<PyResult<_>>()?;
    let k = sensors.len();
    dispatch!(&chain.inner, c => sized!(k, K in [1, 2, 3, 4]
        else bad("sensors", &format!("must hold 1 to 4 sensors (got {k})"))
        => fuse::<K, _>(py, c, q, readings, &sensors)))
}

/// Seed 004 section III's tuning rules: the ideal-form PID `kc`, `ti` (s),
/// `td` (s) of `rule` and eq. (15)'s admittance gains `proportional = kc`,
/// `integral = kc / ti`, `derivative = kc td`. `"seed004"` (eq. 16) and
/// `"reference16"` take the human arm's `gain`, `time_constant` (s) and
/// `damping_ratio`; `"ziegler_nichols"` and `"cohen_coon"` a dead-time
/// process's `gain`, `time_constant` and `dead_time` (s).
#[pyfunction]
#[pyo3(signature = (rule, *, gain, time_constant, damping_ratio = None, dead_time = None))]
fn admittance_tuning<'py>(
    py: Python<'py>,
    rule: &str,
    gain: f64,
    time_constant: f64,
    damping_ratio: Option<f64>,
    dead_time: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let arm = |rule: &str| -> PyResult<HumanArm<f64>> {
        if dead_time.is_some() {
            return Err(bad("dead_time", &format!("is not used by rule {rule:?}")));
        }
        Ok(HumanArm {
            gain,
            time_constant,
            damping_ratio: damping_ratio
                .ok_or_else(|| bad("damping_ratio", &format!("is required by rule {rule:?}")))?,
        })
    };
    let process = |rule: &str| -> PyResult<DeadTimeProcess<f64>> {
        if damping_ratio.is_some() {
            return Err(bad(
                "damping_ratio",
                &format!("is not used by rule {rule:?}"),
            ));
        }
        Ok(DeadTimeProcess {
            gain,
            time_constant,
            dead_time: dead_time
                .ok_or_else(|| bad("dead_time", &format!("is required by rule {rule:?}")))?,
        })
    };
    let tuning = match rule {
        "seed004" => PidTuning::Seed004(arm(rule)?),
        "reference16" => PidTuning::Reference16(arm(rule)?),
        "ziegler_nichols" => PidTuning::ZieglerNichols(process(rule)?),
        "cohen_coon" => PidTuning::CohenCoon(process(rule)?),
        _ => {
            return Err(bad(
                "rule",
                &format!(
                    "must be 'seed004', 'reference16', 'ziegler_nichols' or 'cohen_coon' (got {rule:?})"
                ),
            ))
        }
    };
    let ideal = tuning.gains().map_err(KernelError)?;
    let gains = ideal.admittance().map_err(KernelError)?;
    let d = PyDict::new(py);
    d.set_item("kc", ideal.kc)?;
    d.set_item("ti", ideal.ti)?;
    d.set_item("td", ideal.td)?;
    d.set_item("proportional", gains.proportional)?;
    d.set_item("integral", gains.integral)?;
    d.set_item("derivative", gains.derivative)?;
    Ok(d)
}

/// Seed 004 eq. (14)-(15) on one task axis: `x_d' = proportional f +
/// integral int f + derivative f'`, summed into the reference `x_d` (m) by
/// backward Euler at `ts` (s); force (N) in. Gains in m/(N s), m/(N s^2),
/// m/N; `derivative_filter` (s, 0 for none).
#[pyclass(name = "PidAdmittance", module = "pam._pam")]
struct PyPidAdmittance {
    inner: PidAdmittance<f64, 1>,
    built: Built,
}

object_pymethods!(PyPidAdmittance {
    #[new]
    #[pyo3(signature = (*, ts, proportional, integral = 0.0, derivative = 0.0, derivative_filter = 0.0))]
    fn new(
        py: Python<'_>,
        ts: f64,
        proportional: f64,
        integral: f64,
        derivative: f64,
        derivative_filter: f64,
    ) -> PyResult<Self> {
        let gains = AdmittanceGains {
            proportional,
            integral,
            derivative,
        };
        let inner = PidAdmittance::new([gains], derivative_filter, ts).map_err(KernelError)?;
        let built = Built::new(kwargs!(py, ts, proportional, integral, derivative, derivative_filter))?;
        Ok(Self { inner, built })
    }

    /// One sample: the reference for the force read now; a non-finite
    /// force holds it.
    fn step(&mut self, force: f64) -> f64 {
        self.inner.step(&[force].into()).x
    }

    /// One sample per force; returns the references.
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        forces: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> Bound<'py, PyArray1<f64>> {
        each_force(py, forces, |f| self.inner.step(&[f].into()).x)
    }

    /// The current reference `x_d` (m).
    #[getter]
    fn position(&self) -> f64 {
        self.inner.position().x
    }

    /// Back to rest, the reference at zero.
    fn reset(&mut self) {
        self.inner.reset();
    }
});

/// A task PID of any axis count.
#[derive(Clone)]
enum AnyTaskPid {
    P1(TaskPid<f64, 1>),
    P2(TaskPid<f64, 2>),
    P3(TaskPid<f64, 3>),
    P4(TaskPid<f64, 4>),
    P5(TaskPid<f64, 5>),
    P6(TaskPid<f64, 6>),
    P7(TaskPid<f64, 7>),
    P8(TaskPid<f64, 8>),
}

macro_rules! task_pid {
    ($pid:expr, $p:ident => $body:expr) => {
        match $pid {
            AnyTaskPid::P1($p) => $body,
            AnyTaskPid::P2($p) => $body,
            AnyTaskPid::P3($p) => $body,
            AnyTaskPid::P4($p) => $body,
            AnyTaskPid::P5($p) => $body,
            AnyTaskPid::P6($p) => $body,
            AnyTaskPid::P7($p) => $body,
            AnyTaskPid::P8($p) => $body,
        }
    };
}

fn task_pid_of<const M: usize>(configs: Vec<PidConfig<f64>>) -> PyResult<TaskPid<f64, M>> {
    let axes: [PidConfig<f64>; M] = configs
        .try_into()
        .map_err(|_| bad("kp", "has the wrong length"))?;
    Ok(TaskPid::new(axes).map_err(KernelError)?)
}

fn task_update<'py, const M: usize, const N: usize>(
    py: Python<'py>,
    p: &mut TaskPid<f64, M>,
    desired: &[f64],
    measured: &[f64],
    added: &[f64],
    jacobian: &[f64],
) -> PyResult<Bound<'py, PyAny>> {
    let v = |x: &[f64]| SVector::<f64, M>::from_iterator(x.iter().copied());
    let j = SMatrix::<f64, M, N>::from_row_slice(jacobian);
    let u = p.update(&v(desired), &v(measured), &v(added), &j);
    Ok(output(py, None, &[N], u.as_slice().to_vec())?.into_any())
}

/// Seed 004 eq. (17)-(19), (25): one PID per task axis (derivative on the
/// measurement, eq. 19), `u_x = PID(x_d, x) + added` and `u = J^T u_x`.
/// `kp`, `ki`, `kd` (N/m, N/(m s), N s/m): one per axis, 1 to 8 axes (an
/// augmented task, eq. 3, has as many as the chain has joints).
#[pyclass(name = "TaskSpacePid", module = "pam._pam")]
struct PyTaskSpacePid {
    inner: AnyTaskPid,
    built: Built,
}

object_pymethods!(PyTaskSpacePid {
    #[new]
    #[pyo3(signature = (*, ts, kp, ki, kd, derivative_filter = 0.0))]
    fn new(
        py: Python<'_>,
        ts: f64,
        kp: Vec<f64>,
        ki: Vec<f64>,
        kd: Vec<f64>,
        derivative_filter: f64,
    ) -> PyResult<Self> {
        let m = kp.len();
        for (name, gains) in [("ki", &ki), ("kd", &kd)] {
            if gains.len() != m {
                return Err(bad(name, &format!("must have one gain per axis, as kp ({m})")));
            }
        }
        let configs = kp
            .iter()
            .zip(ki.iter().zip(kd.iter()))
            .map(|(&p, (&i, &d))| {
                PidConfig::builder(ts)
                    .gains(p, i, d)
                    .derivative_filter(derivative_filter)
                    .derivative_on(DerivativeOn::Measurement)
                    .build()
                    .map_err(|e| PyErr::from(KernelError(e)))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let wrong = || bad("kp", &format!("must hold 1 to {MAX_JOINTS} gains (got {m})"));
        let inner = match m {
            1 => AnyTaskPid::P1(task_pid_of(configs)?),
            2 => AnyTaskPid::P2(task_pid_of(configs)?),
            3 => AnyTaskPid::P3(task_pid_of(configs)?),
            4 => AnyTaskPid::P4(task_pid_of(configs)?),
            5 => AnyTaskPid::P5(task_pid_of(configs)?),
            6 => AnyTaskPid::P6(task_pid_of(configs)?),
            7 => AnyTaskPid::P7(task_pid_of(configs)?),
            8 => AnyTaskPid::P8(task_pid_of(configs)?),
            _ => return Err(wrong()),
        };
        let built = Built::new(kwargs!(py, ts, kp, ki, kd, derivative_filter))?;
        Ok(Self { inner, built })
    }

    /// One sample: the joint torques `u = J^T u_x` (N,) for the desired and
    /// measured task positions (M,), the task Jacobian (M, N) and the
    /// task-space terms `added` (M,; eq. 17's `f`, eq. 25's `g^_x`; zero by
    /// default). A non-finite position holds its axis.
    #[pyo3(signature = (desired, measured, jacobian, added = None))]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        desired: &Bound<'py, PyAny>,
        measured: &Bound<'py, PyAny>,
        jacobian: &Bound<'py, PyAny>,
        added: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let m = self.axes();
        let desired = values("desired", desired, &[m])?;
        let measured = values("measured", measured, &[m])?;
        let added = match added {
            Some(a) => floats("added", a, &[m])?,
            None => vec![0.0; m],
        };
        let jac = jacobian
            .extract::<PyArrayLikeDyn<'_, f64, AllowTypeChange>>()
            .map_err(|_| bad("jacobian", "must be an array of numbers"))?;
        let n = match jac.as_array().shape() {
            [r, n] if *r == m => *n,
            s => return Err(bad("jacobian", &format!("must have shape ({m}, N) (got {s:?})"))),
        };
        let j = floats("jacobian", jacobian, &[m, n])?;
        let wrong = bad("jacobian", &format!("must have 1 to {MAX_JOINTS} columns (got {n})"));
        task_pid!(&mut self.inner, p => sized!(n, N in [1, 2, 3, 4, 5, 6, 7, 8] else wrong
            => task_update::<_, N>(py, p, &desired, &measured, &added, &j)))
    }

    /// The last task-space command `u_x` (M,).
    #[getter]
    fn task_command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        task_pid!(&self.inner, p => p.task_command().as_slice().to_vec()).into_pyarray(py)
    }

    /// Number of task axes.
    #[getter]
    fn axes(&self) -> usize {
        task_pid!(&self.inner, p => p.axes().len())
    }

    /// Clears every axis.
    fn reset(&mut self) {
        task_pid!(&mut self.inner, p => p.reset());
    }
});

/// `{"kp": f(kp), "ki": f(ki), "kd": f(kd)}` of eq. (21)'s three conditions.
fn per_gain<'py, V: IntoPyObject<'py>>(
    py: Python<'py>,
    c: &Conditions<f64>,
    f: impl Fn(&Condition<f64>) -> V,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kp", f(&c.kp))?;
    d.set_item("ki", f(&c.ki))?;
    d.set_item("kd", f(&c.kd))?;
    Ok(d)
}

fn conditions_dict<'py>(
    py: Python<'py>,
    c: &Conditions<f64>,
    s: &SmallestGains<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("k_g", c.k_g)?;
    d.set_item("beta", c.beta)?;
    d.set_item("bounds", per_gain(py, c, |k| k.bound)?)?;
    d.set_item("margins", per_gain(py, c, |k| k.margin)?)?;
    d.set_item("holds", per_gain(py, c, Condition::holds)?)?;
    d.set_item("hold", c.hold())?;
    let smallest = PyDict::new(py);
    smallest.set_item("kp", s.kp)?;
    smallest.set_item("ki_max", s.ki_max)?;
    smallest.set_item("kd", s.kd)?;
    d.set_item("smallest", smallest)?;
    Ok(d)
}

/// The arguments of `check_theorem1` besides the chains.
struct TheoremRequest<'a, 'py> {
    kp: &'a Bound<'py, PyAny>,
    ki: &'a Bound<'py, PyAny>,
    kd: &'a Bound<'py, PyAny>,
    lower: &'a Bound<'py, PyAny>,
    upper: &'a Bound<'py, PyAny>,
    samples: usize,
    mask: [bool; 6],
    b: Option<&'a Bound<'py, PyAny>>,
    link: i128,
    point: Option<&'a Bound<'py, PyAny>>,
}

fn theorem<'py, const M: usize, const N: usize>(
    py: Python<'py>,
    c: &SerialChain<f64, N>,
    model: Option<&AnyChain>,
    r: &TheoremRequest<'_, 'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let axes = TaskAxes::<M>::new(r.mask).map_err(KernelError)?;
    let tool = tool_of::<N>(r.link, r.point)?;
    let b = redundancy::<M, N>(r.b)?;
    let gains = DiagonalGains {
        kp: vector_of::<N>("kp", r.kp)?,
        ki: vector_of::<N>("ki", r.ki)?,
        kd: vector_of::<N>("kd", r.kd)?,
    };
    let workspace = Workspace {
        lower: vector_of::<N>("lower", r.lower)?,
        upper: vector_of::<N>("upper", r.upper)?,
        samples: r.samples,
    };
    let model: Option<&SerialChain<f64, N>> = match model {
        None => None,
        Some(m) => Some(
            dispatch!(m, m => (m as &dyn Any).downcast_ref::<SerialChain<f64, N>>())
                .ok_or_else(|| bad("model", &format!("must be a chain of {N} joints, as chain")))?,
        ),
    };
    let found = py
        .detach(|| {
            check(
                c,
                |q| square(c, q, &axes, &tool, &b),
                &workspace,
                &gains,
                model,
            )
        })
        .map_err(KernelError)?;
    let d = PyDict::new(py);
    d.set_item("inertia_min", found.inertia_min)?;
    d.set_item("inertia_max", found.inertia_max)?;
    d.set_item("plain", conditions_dict(py, &found.plain, &found.smallest)?)?;
    match &found.compensated {
        Some((cond, small)) => d.set_item("compensated", conditions_dict(py, cond, small)?)?,
        None => d.set_item("compensated", py.None())?,
    }
    Ok(d)
}

/// Seed 004 Theorem 1 (eq. 21) and Remark 2: the gains `kp`, `ki`, `kd`
/// (N,; diagonal, positive) checked on a grid of `samples` nodes per joint
/// between `lower` and `upper` (rad) for the square task Jacobian of
/// `axes`/`b` (as `augmented_jacobian`). Returns `inertia_min`/`_max` (the
/// eigenvalue bounds of `M_x`), `plain` (eq. 21 with `k_g` of `g_x`:
/// `k_g`, `beta`, `bounds`, `margins` and `holds` per gain, `hold`, the
/// `smallest` gains) and `compensated`, the same for Remark 2 with the
/// gravity model `model` (its `bounds["ki"]` Remark 2's bound), or None.
#[pyfunction]
#[pyo3(signature = (chain, *, kp, ki, kd, lower, upper, axes, samples = 5, b = None, link = -1,
    point = None, model = None),
    text_signature = "(chain, *, kp, ki, kd, lower, upper, axes, samples=5, b=None, link=-1, point=None, model=None)")]
#[allow(clippy::too_many_arguments)]
fn check_theorem1<'py>(
    py: Python<'py>,
    chain: PyRef<'py, PyChain>,
    kp: &Bound<'py, PyAny>,
    ki: &Bound<'py, PyAny>,
    kd: &Bound<'py, PyAny>,
    lower: &Bound<'py, PyAny>,
    upper: &Bound<'py, PyAny>,
    axes: &Bound<'py, PyAny>,
    samples: i128,
    b: Option<&Bound<'py, PyAny>>,
    link: i128,
    point: Option<&Bound<'py, PyAny>>,
    model: Option<PyRef<'py, PyChain>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (mask, m) = axes_mask(axes)?;
    let request = TheoremRequest {
        kp,
        ki,
        kd,
        lower,
        upper,
        samples: whole("samples", samples, 1usize, MAX_NODES)?,
        mask,
        b,
        link,
        point,
    };
    let model = model.as_ref().map(|m| &m.inner);
    dispatch!(&chain.inner, c => sized!(m, M in [1, 2, 3, 4, 5, 6] else bad("axes", "must name 1 to 6 rows")
        => theorem::<M, _>(py, c, model, &request)))
}

/// Registers the task-space classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyAdmittanceFilter>()?;
    m.add_class::<PyPidAdmittance>()?;
    m.add_class::<PyTaskSpacePid>()?;
    m.add_class::<PyPidAdmittanceLoop>()?;
    m.add_function(wrap_pyfunction!(task_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(null_space_projector_of, m)?)?;
    m.add_function(wrap_pyfunction!(augmented_jacobian_of, m)?)?;
    m.add_function(wrap_pyfunction!(joint_torques_of, m)?)?;
    m.add_function(wrap_pyfunction!(two_link_ik, m)?)?;
    m.add_function(wrap_pyfunction!(fuse_wrenches, m)?)?;
    m.add_function(wrap_pyfunction!(admittance_tuning, m)?)?;
    m.add_function(wrap_pyfunction!(check_theorem1, m)?)?;
    Ok(())
}

/// `step` applied to each force in turn (one axis, one sample each).
fn each_force<'py>(
    py: Python<'py>,
    forces: PyArrayLike1<'py, f64, AllowTypeChange>,
    step: impl FnMut(f64) -> f64,
) -> Bound<'py, PyArray1<f64>> {
    forces
        .as_array()
        .iter()
        .copied()
        .map(step)
        .collect::<Vec<_>>()
        .into_pyarray(py)
}

/// Seed 004's loop on a 7-joint arm with three force sites (`pam.Arm.seed004()`):
/// the sensors fused, a PID admittance per task row and the task-space
/// PID (`pam_core::task::pid_admittance_stage`, docs/task-space.md,
/// "Seed 004"). The tool is site 0; the task rows are the tool's position
/// and orientation, plus one augmented row (`b`).
#[pyclass(name = "PidAdmittanceLoop", module = "pam._pam")]
pub(crate) struct PyPidAdmittanceLoop {
    pub(crate) inner: PidAdmittanceLoop<f64, 7>,
    built: Built,
}

/// The six admittance rows: one `(B_a, D_a, M_a)` for all, or one per row.
fn admittance_rows(value: &Bound<'_, PyAny>) -> PyResult<[AdmittanceGains<f64>; 6]> {
    let rows = match floats("admittance", value, &[3]) {
        Ok(one) => vec![one; 6],
        Err(_) => {
            let all = floats("admittance", value, &[6, 3]).map_err(|_| {
                bad(
                    "admittance",
                    "must be (B_a, D_a, M_a) or one such triple per task row (6, 3), finite",
                )
            })?;
            all.chunks(3).map(<[f64]>::to_vec).collect()
        }
    };
    let mut out = [AdmittanceGains {
        proportional: 0.0,
        integral: 0.0,
        derivative: 0.0,
    }; 6];
    for (o, r) in out.iter_mut().zip(rows) {
        if let [p, i, d] = r[..] {
            *o = AdmittanceGains {
                proportional: p,
                integral: i,
                derivative: d,
            };
        }
    }
    Ok(out)
}

object_pymethods!(PyPidAdmittanceLoop {
    #[new]
    #[pyo3(signature = (arm, *, admittance, kp, ki, kd, ts = SEED004_SAMPLE_TIME, derivative_filter = 0.0,
        gravity = true, force_weights = vec![1.0, 1.0, 1.0], moment_weights = vec![1.0, 0.0, 0.0], b = None),
        text_signature = "(arm, *, admittance, kp, ki, kd, ts=0.001, derivative_filter=0.0, gravity=True, \
            force_weights=(1.0, 1.0, 1.0), moment_weights=(1.0, 0.0, 0.0), b=None)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        arm: &Bound<'_, PyArm>,
        admittance: &Bound<'_, PyAny>,
        kp: Vec<f64>,
        ki: Vec<f64>,
        kd: Vec<f64>,
        ts: f64,
        derivative_filter: f64,
        gravity: bool,
        force_weights: Vec<f64>,
        moment_weights: Vec<f64>,
        b: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let built = Built::new(kwargs!(py, arm, admittance, kp, ki, kd, ts, derivative_filter,
            gravity, force_weights, moment_weights, b))?;
        let arm = arm.borrow();
        let AnyArm::A7(arm) = &arm.inner else {
            return Err(bad("arm", "must have 7 joints (seed 004's EXO-UL7: pam.Arm.seed004())"));
        };
        let tool = match arm.sites().first().copied().flatten() {
            Some(s) => ToolPoint { link: s.link, point: s.point },
            None => return Err(bad("arm", "must have a force site 0 (the tool)")),
        };
        let three = |name: &'static str, v: &[f64]| -> PyResult<[f64; 3]> {
            let a: [f64; 3] = v.try_into().map_err(|_| bad(name, "must have one weight per sensor (3)"))?;
            if a.iter().all(|x| x.is_finite()) { Ok(a) } else { Err(bad(name, "must be finite")) }
        };
        let fusion = seed004_fusion(arm.sites(), three("force_weights", &force_weights)?,
            three("moment_weights", &moment_weights)?)
            .map_err(|e| KernelError(e.renamed(match e.parameter() { "site" => "arm", p => p })))?;
        let b: SVector<f64, 7> = match b {
            Some(v) => {
                let a: [f64; 7] = v.try_into().map_err(|_| bad("b", "must have one number per joint (7)"))?;
                SVector::from(a)
            }
            None => SVector::from(SEED004_NULL_VECTOR),
        };
        let mut pids = [PidConfig::builder(ts).build().map_err(KernelError)?; 7];
        for (name, gains) in [("kp", &kp), ("ki", &ki), ("kd", &kd)] {
            if gains.len() != 7 {
                return Err(bad(name, "must have one gain per task row: 6 (position, orientation) and the augmented one"));
            }
        }
        for (pid, ((&p, &i), &d)) in pids.iter_mut().zip(kp.iter().zip(&ki).zip(&kd)) {
            *pid = PidConfig::builder(ts)
                .gains(p, i, d)
                .derivative_filter(derivative_filter)
                .derivative_on(DerivativeOn::Measurement)
                .build()
                .map_err(KernelError)?;
        }
        let axes = TaskAxes::new([true; 6]).map_err(KernelError)?;
        let front = PidAdmittanceStage::new(*arm.chain(), tool, axes, fusion, admittance_rows(admittance)?,
            derivative_filter, ts).map_err(KernelError)?;
        let limits = SVector::<f64, 7>::from_iterator(arm.joints().iter().map(|j| match j.actuator {
            JointActuator::Motor(m) => m.config().torque_limit,
            _ => f64::INFINITY,
        }));
        let mut back = TaskPidStage::new(*arm.chain(), tool, axes, &[b], pids, gravity).map_err(KernelError)?;
        if limits.iter().all(|l| l.is_finite()) {
            back = back.with_torque_limits(limits).map_err(KernelError)?;
        }
        let inner = ControlLoop::new(Chain::new(front, back), ts, ArmCommand::uniform(0.0)).map_err(KernelError)?;
        Ok(Self { inner, built })
    }

    /// Sample time (s).
    #[getter]
    fn ts(&self) -> f64 {
        Loop::sample_time(&self.inner)
    }

    /// The latched fault, or None.
    #[getter]
    fn fault(&self) -> Option<&'static str> {
        Loop::fault(&self.inner).map(crate::fault_name)
    }

    /// Clears the state and any latched fault.
    fn reset(&mut self) {
        Loop::reset(&mut self.inner);
    }

    /// The fused wrench of the last tick `(fx, fy, fz, mx, my, mz)` (N, N m, base frame).
    fn fused_wrench(&self) -> Vec<f64> {
        self.inner.stages().first().fused().iter().copied().collect()
    }
});

/// Seed 004's loop holds its start with the gravity compensation (eq. 25)
/// at the reference: nothing to preset (without it the integrators start
/// from zero and the arm sags until they catch up).
impl crate::sim::ArmLoop<7> for PidAdmittanceLoop<f64, 7> {
    fn preset_at(
        &mut self,
        _setpoint: &JointTarget<f64, 7>,
        _meas: &ArmMeasurements<f64, 7>,
        _hold: &SVector<f64, 7>,
    ) -> Result<(), pam_core::Error> {
        Ok(())
    }
    fn still(&self, meas: &ArmMeasurements<f64, 7>) -> JointTarget<f64, 7> {
        JointTarget {
            position: meas.angles(),
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        }
    }
}
