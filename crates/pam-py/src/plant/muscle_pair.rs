//! Bindings of a muscle joint's affine torque model and the torque-to-
//! pressure allocation (`pam_core::plant::actuator`, seed 003 section 1):
//! `Q = A p_down - B p_up + C`. Degrees and bar (gauge) as `pam.Arm`: `A`
//! and `B` in N m/bar, `C` in N m; converted here, the kernel sees SI.

use crate::convert::floats;
use crate::plant::arm::{AnyArm, PyArm};
use crate::{bad, KernelError, PA_PER_BAR};
use pam_core::error::{finite, in_range, positive};
use pam_core::plant::actuator::allocate;
use pam_core::plant::arm::{ArmJoint, ArmMuscle, JointActuator};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The muscle pair of joint `joint` of `arm` (its model as configured,
/// hysteresis state as committed); `PamError("joint")` for an index out of
/// range or a joint that is not a muscle joint.
pub(crate) fn arm_muscle(arm: &PyArm, joint: i128) -> PyResult<ArmMuscle<f64>> {
    let joints: &[ArmJoint<f64>] = match &arm.inner {
        AnyArm::A1(a) => a.joints(),
        AnyArm::A2(a) => a.joints(),
        AnyArm::A3(a) => a.joints(),
        AnyArm::A4(a) => a.joints(),
        AnyArm::A5(a) => a.joints(),
        AnyArm::A6(a) => a.joints(),
        AnyArm::A7(a) => a.joints(),
        AnyArm::A8(a) => a.joints(),
    };
    let n = joints.len();
    let j = usize::try_from(joint)
        .ok()
        .and_then(|i| joints.get(i))
        .ok_or_else(|| {
            bad(
                "joint",
                &format!("must be a joint index from 0 to {} (got {joint})", n - 1),
            )
        })?;
    match &j.actuator {
        JointActuator::Muscle(m) => Ok(*m),
        JointActuator::Motor(_) => Err(bad(
            "joint",
            &format!("{joint} is a motor joint, not a muscle joint"),
        )),
        JointActuator::Cylinder(_) => Err(bad(
            "joint",
            &format!("{joint} is a cylinder joint, not a muscle joint"),
        )),
        JointActuator::Passive => Err(bad(
            "joint",
            &format!("{joint} is a passive joint, not a muscle joint"),
        )),
    }
}

/// `(A, B, C)` of muscle joint `joint` of `arm` at `angle_deg`: its
/// torque `Q = A p_down - B p_up + C` (N m, gauge bar; A, B in N m/bar)
/// from the muscle model, valid while both muscles pull; no hysteresis.
#[pyfunction]
fn muscle_torque_coefficients(
    arm: PyRef<'_, PyArm>,
    joint: i128,
    angle_deg: f64,
) -> PyResult<(f64, f64, f64)> {
    let m = arm_muscle(&arm, joint)?;
    let angle = finite("angle_deg", angle_deg)
        .map_err(KernelError)?
        .to_radians();
    let (a, b, c) = m.torque_coefficients(angle);
    Ok((a * PA_PER_BAR, b * PA_PER_BAR, c))
}

/// The pressure references (gauge bar) for torque `torque` (N m) from the
/// affine model `coefficients = (A, B, C)` (N m/bar, N m/bar, N m) with
/// co-contraction `mean_bar` (the mean of the two pressures), both within
/// `0..max_bar`: the requested mean when the pressures fit, else the
/// nearest mean that fits, else (beyond the pair's authority) the limits
/// that give the most torque toward the demand. A dict: `pressure_up_bar`,
/// `pressure_down_bar`, `torque` (what they give by the model, N m) and
/// `mean_bar`.
#[pyfunction]
fn allocate_torque<'py>(
    py: Python<'py>,
    coefficients: &Bound<'py, PyAny>,
    torque: f64,
    mean_bar: f64,
    max_bar: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let k = floats("coefficients", coefficients, &[3])?;
    let (a, b) = (k[0] / PA_PER_BAR, k[1] / PA_PER_BAR);
    // normal (not denormal) per Pa, so that the model's inverse is finite
    if !(a > 0.0 && b > 0.0 && a.is_normal() && b.is_normal()) {
        return Err(bad(
            "coefficients",
            "must have A > 0 and B > 0 (each muscle's torque grows with its pressure)",
        ));
    }
    finite("torque", torque).map_err(KernelError)?;
    positive("max_bar", max_bar).map_err(KernelError)?;
    in_range("mean_bar", mean_bar, 0.0, max_bar).map_err(KernelError)?;
    let x = allocate(
        (a, b, k[2]),
        torque,
        mean_bar * PA_PER_BAR,
        max_bar * PA_PER_BAR,
    );
    let results = [x.pressures.up, x.pressures.down, x.torque, x.mean];
    if !results.iter().all(|v| v.is_finite()) {
        return Err(bad(
            "coefficients",
            "give no finite allocation for this torque (the model's scale overflows)",
        ));
    }
    let d = PyDict::new(py);
    d.set_item("pressure_up_bar", x.pressures.up / PA_PER_BAR)?;
    d.set_item("pressure_down_bar", x.pressures.down / PA_PER_BAR)?;
    d.set_item("torque", x.torque)?;
    d.set_item("mean_bar", x.mean / PA_PER_BAR)?;
    Ok(d)
}

/// Registers the torque-model functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(muscle_torque_coefficients, m)?)?;
    m.add_function(wrap_pyfunction!(allocate_torque, m)?)?;
    Ok(())
}
