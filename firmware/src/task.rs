//! Seed 004's task-space PID (Yu, Rosen, Li, *PID admittance control for
//! an upper limb exoskeleton*, section IV, eq. 17-19, 25; eq. 3-4) on the
//! EXO-UL7 behind `pam_task7_*`: pam-core's `TaskPidStage<f32, 7>` (the
//! tool's six task rows plus one augmented row, `u = J^T u_x`, optional
//! gravity compensation `g^_x = J^-T g^(q)`) in a `ControlLoop` behind its
//! safety gate, stored inline in [`PamTask7`], which the C caller
//! allocates.
//!
//! The chain and tool come from [`task_chain`] alone: seed 004's EXO-UL7
//! (`presets::seed004`, the wearer's arm included) with its handle (force
//! site 0, the grip on link 7) as the tool. The readings and the command
//! are the arm's ABI structs ([`PamArm7Reading`], [`PamArm7Command`]):
//! pressures zero, valves 0 V, the torques in `motor_torque_nm`.

use core::mem::{align_of, size_of};

use nalgebra::SVector;
use pam_core::control::joint::ToolPoint;
use pam_core::control::pid::{DerivativeOn, PidConfig};
use pam_core::dynamics::SerialChain;
use pam_core::pipeline::{ArmCommand, ArmMeasurements, ControlLoop, Loop};
use pam_core::presets::seed004::seed004_arm;
use pam_core::task::kinematics::{tool_pose, TaskAxes};
use pam_core::task::pid_stage::TaskPidStage;

use crate::arm::{PamArm7Command, PamArm7Reading};
use crate::{
    checked, checked_mut, fault_code, invalidate, usable, Handle, PAM_ERR_BAD_POINTER,
    PAM_ERR_CONFIG, PAM_ERR_INVALID_ARG, PAM_ERR_INVALID_TS, PAM_OK,
};

/// Joints of the chain (`PAM_TASK7_JOINTS`).
pub const PAM_TASK7_JOINTS: usize = 7;
/// `sizeof(PamTask7)` as the C header spells it (`PAM_TASK7_SIZE`).
pub const PAM_TASK7_SIZE: usize = 4096;
/// `_Alignof(PamTask7)` as the C header spells it (`PAM_TASK7_ALIGN`).
pub const PAM_TASK7_ALIGN: usize = 8;

/// Bytes reserved for the loop: the size minus the two header words.
const STORAGE_BYTES: usize = PAM_TASK7_SIZE - 8;

/// Written by a successful [`pam_task7_init`] ("PAMT").
pub(crate) const MAGIC_INIT: u32 = 0x5041_4D54;

type Task7Loop =
    ControlLoop<f32, TaskPidStage<f32, PAM_TASK7_JOINTS>, ArmMeasurements<f32, PAM_TASK7_JOINTS>>;

// As for the cascade: the header hard-codes size and alignment.
const _: () = assert!(size_of::<Task7Loop>() <= STORAGE_BYTES);
const _: () = assert!(align_of::<Task7Loop>() <= PAM_TASK7_ALIGN);
const _: () = assert!(size_of::<PamTask7>() == PAM_TASK7_SIZE);
const _: () = assert!(align_of::<PamTask7>() == PAM_TASK7_ALIGN);
// The target: seven floats; the options: 38 four-byte fields, no padding.
const _: () = assert!(size_of::<PamTask7Target>() == 7 * 4);
const _: () = assert!(size_of::<PamTask7Options>() == 38 * 4);
const _: () = assert!(align_of::<PamTask7Options>() == 4);

/// The chain the loop controls and its tool: the one place that names
/// them. Seed 004's EXO-UL7 and its handle, taken from the preset's arm
/// (`seed004_arm`'s site 0), so that the tool is where the plant's handle
/// sensor is.
fn task_chain() -> Result<(SerialChain<f32, PAM_TASK7_JOINTS>, ToolPoint<f32>), pam_core::Error> {
    let arm = seed004_arm::<f32>()?;
    let handle = arm
        .sites()
        .first()
        .copied()
        .flatten()
        .ok_or(pam_core::Error::OutOfRange("site"))?;
    let tool = ToolPoint {
        link: handle.link,
        point: handle.point,
    };
    Ok((*arm.chain(), tool))
}

/// Storage for one task-space loop, allocated by the caller; opaque to C.
/// Zero-filled storage reads as not initialised.
#[repr(C, align(8))]
pub struct PamTask7 {
    /// [`MAGIC_INIT`] once `storage.control` holds a built loop.
    magic: u32,
    _reserved: u32,
    storage: Storage,
}

/// The loop, padded to a fixed size (see the cascade's `Storage`).
#[repr(C)]
union Storage {
    _reserve: [u8; STORAGE_BYTES],
    control: Task7Loop,
}

// SAFETY: `repr(C)`, `magic: u32` first; every other field is plain data
// or a union with a byte array, valid for any initialised bytes; only
// `pam_task7_init` sets the magic word, in the write that stores the loop.
unsafe impl Handle for PamTask7 {
    const MAGIC: u32 = MAGIC_INIT;
}

impl PamTask7 {
    /// The loop.
    fn control(&self) -> &Task7Loop {
        // SAFETY: a `PamTask7` is only handed out by `checked`, which checks
        // `magic == MAGIC_INIT`; `pam_task7_init` sets that only in the same
        // write that stores a built loop in `storage.control`.
        unsafe { &self.storage.control }
    }
    /// The loop, mutably.
    fn control_mut(&mut self) -> &mut Task7Loop {
        // SAFETY: as in `control`.
        unsafe { &mut self.storage.control }
    }
}

/// The task-space reference: the tool's position and orientation (base
/// frame) and the augmented coordinate's reference (seed 004: zero).
#[repr(C)]
#[derive(Copy, Clone, Debug)]
pub struct PamTask7Target {
    /// Tool position `x, y, z` (m).
    pub position_m: [f32; 3],
    /// Tool orientation as a rotation vector (rad, axis times angle).
    pub rotation_rad: [f32; 3],
    /// The augmented coordinate `x_a` (`x_a' = h' q'`, rad times the units
    /// of `b`).
    pub augmented: f32,
}

impl From<&PamTask7Target> for SVector<f32, PAM_TASK7_JOINTS> {
    fn from(t: &PamTask7Target) -> Self {
        let [x, y, z] = t.position_m;
        let [rx, ry, rz] = t.rotation_rad;
        SVector::from([x, y, z, rx, ry, rz, t.augmented])
    }
}

/// How [`pam_task7_init`] builds the loop. Rows in [`PamTask7Target`]'s
/// order: `x, y, z` (N/m, N/(m s), N s/m), the three rotation rows (N m per
/// rad, ...), the augmented row.
#[repr(C)]
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PamTask7Options {
    /// Sample time (s), finite and positive.
    pub ts_s: f32,
    /// Proportional gains `K_p` per row, finite and not negative.
    pub kp: [f32; PAM_TASK7_JOINTS],
    /// Integral gains `K_i` per row.
    pub ki: [f32; PAM_TASK7_JOINTS],
    /// Derivative gains `K_d` per row, acting on the measurement (eq. 19).
    pub kd: [f32; PAM_TASK7_JOINTS],
    /// The derivative's filter time constant (s), not negative; 0: none.
    pub derivative_filter_s: f32,
    /// The null-space vector `b` of eq. (4) (one per joint; seed 004's
    /// preset: J3, the elbow's swivel, `SEED004_NULL_VECTOR`).
    pub null_vector: [f32; PAM_TASK7_JOINTS],
    /// Each joint's torque limit (N m), finite and positive (the EXO-UL7's
    /// motors: 60, 60, 60, 30, 10, 10, 10, `SEED004_TORQUE_LIMIT`).
    pub torque_limit_nm: [f32; PAM_TASK7_JOINTS],
    /// 1: eq. (25)'s gravity compensation from the chain's model; 0: none.
    pub gravity: i32,
}

/// The configured loop, or the code to return. Its safe command: every
/// torque zero (valves 0 V).
fn build(o: &PamTask7Options) -> Result<Task7Loop, i32> {
    let ts = o.ts_s;
    if !(ts.is_finite() && ts > 0.0) {
        return Err(PAM_ERR_INVALID_TS);
    }
    let gravity = match o.gravity {
        0 => false,
        1 => true,
        _ => return Err(PAM_ERR_INVALID_ARG),
    };
    let config = || -> Result<Task7Loop, pam_core::Error> {
        let (chain, tool) = task_chain()?;
        let mut pid = [PidConfig::builder(ts).build()?; PAM_TASK7_JOINTS];
        for (p, ((&kp, &ki), &kd)) in pid.iter_mut().zip(o.kp.iter().zip(&o.ki).zip(&o.kd)) {
            *p = PidConfig::builder(ts)
                .gains(kp, ki, kd)
                .derivative_filter(o.derivative_filter_s)
                .derivative_on(DerivativeOn::Measurement)
                .build()?;
        }
        let stage = TaskPidStage::new(
            chain,
            tool,
            TaskAxes::new([true; 6])?,
            &[SVector::from(o.null_vector)],
            pid,
            gravity,
        )?
        .with_torque_limits(SVector::from(o.torque_limit_nm))?;
        ControlLoop::new(stage, ts, ArmCommand::uniform(0.0))
    };
    config().map_err(|_| PAM_ERR_CONFIG)
}

/// Builds the task-space loop of `*options` into `*out`.
///
/// Returns [`PAM_OK`]; [`PAM_ERR_BAD_POINTER`] for a null or misaligned
/// `out` or `options`; [`PAM_ERR_INVALID_TS`] unless `ts_s` is finite and
/// positive; [`PAM_ERR_INVALID_ARG`] for a `gravity` flag other than 0 or
/// 1; [`PAM_ERR_CONFIG`] when pam-core refuses the rest (a gain or filter
/// that is negative or not finite, a torque limit not finite and positive,
/// a non-finite `b`). On failure `*out` is marked not initialised (if `out`
/// is usable).
///
/// # Safety
/// `out` must be null or point to writable memory of `PAM_TASK7_SIZE`
/// bytes that nothing else accesses during the call (its previous contents
/// do not matter); `options` must be null or point to a readable
/// `PamTask7Options`.
#[no_mangle]
pub unsafe extern "C" fn pam_task7_init(
    out: *mut PamTask7,
    options: *const PamTask7Options,
) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    let built = if usable(options) {
        // SAFETY: non-null, aligned, readable by the contract; a copy.
        build(&unsafe { options.read() })
    } else {
        Err(PAM_ERR_BAD_POINTER)
    };
    match built {
        Ok(control) => {
            // SAFETY: `out` is usable; by the contract it points to
            // writable memory of the right size. `write` neither reads nor
            // drops the old contents. Magic and loop are stored in one write.
            unsafe {
                out.write(PamTask7 {
                    magic: MAGIC_INIT,
                    _reserved: 0,
                    storage: Storage { control },
                });
            }
            PAM_OK
        }
        Err(code) => {
            // SAFETY: as above.
            unsafe { invalidate(out) };
            code
        }
    }
}

/// One tick: the task-space reference and the arm's readings in, the
/// joint torques out through `out` (`motor_torque_nm`; valves and
/// references zero).
///
/// Returns [`PAM_OK`], also while the loop holds its last command at a
/// singular pose ([`pam_task7_holding`]); a positive `PAM_FAULT_*` code
/// while it holds its safe command (every torque zero), latched by a NaN
/// or infinite reference, reading or command, a reading beyond any
/// sensor's range or an angle jump, until [`pam_task7_reset`]; or a
/// negative code, with nothing written and the loop not advanced, for a
/// bad pointer or an uninitialised `a`.
///
/// # Safety
/// `a` must be null or point to a `PamTask7` that is zero-filled or was
/// passed to [`pam_task7_init`]; `target` and `reading` must be null or
/// point to a readable `PamTask7Target` and `PamArm7Reading`, `out` to a
/// writable `PamArm7Command` (it may overlap the inputs: they are read
/// before it is written). Nothing else may access `*a` during the call.
#[no_mangle]
pub unsafe extern "C" fn pam_task7_step(
    a: *mut PamTask7,
    target: *const PamTask7Target,
    reading: *const PamArm7Reading,
    out: *mut PamArm7Command,
) -> i32 {
    // Every pointer before the loop, so a bad one does not advance it.
    if !usable(target) || !usable(reading) || !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let a = match unsafe { checked_mut(a) } {
        Ok(a) => a,
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, readable by the contract; copied out by
    // value before anything is written.
    let (target, reading) = unsafe { (target.read(), reading.read()) };
    let control = a.control_mut();
    let command = control.tick((&target).into(), &(&reading).into());
    // SAFETY: non-null, aligned, writable by the contract; a raw write.
    unsafe { out.write((&command).into()) };
    fault_code(control.fault())
}

/// Clears the loop's state (the PIDs, the last command, the velocity's
/// last angles) and any latched fault; the configuration stays. Returns
/// [`PAM_OK`] or a negative code.
///
/// # Safety
/// `a` as for [`pam_task7_step`].
#[no_mangle]
pub unsafe extern "C" fn pam_task7_reset(a: *mut PamTask7) -> i32 {
    // SAFETY: forwarded from this function's contract.
    let a = match unsafe { checked_mut(a) } {
        Ok(a) => a,
        Err(code) => return code,
    };
    a.control_mut().reset();
    PAM_OK
}

/// The latched fault: [`PAM_OK`], a positive `PAM_FAULT_*` code, or a
/// negative code for a bad pointer or an uninitialised `a`.
///
/// # Safety
/// As for [`pam_task7_step`], except that `*a` is only read.
#[no_mangle]
pub unsafe extern "C" fn pam_task7_fault(a: *const PamTask7) -> i32 {
    // SAFETY: forwarded from this function's contract.
    match unsafe { checked(a) } {
        Ok(a) => fault_code(a.control().fault()),
        Err(code) => code,
    }
}

/// 1 when the last tick held the command before it (a numerically
/// singular Jacobian, or a non-finite torque), 0 when it computed its
/// own; a negative code for a bad pointer or an uninitialised `a`.
///
/// # Safety
/// As for [`pam_task7_fault`].
#[no_mangle]
pub unsafe extern "C" fn pam_task7_holding(a: *const PamTask7) -> i32 {
    // SAFETY: forwarded from this function's contract.
    match unsafe { checked(a) } {
        Ok(a) => i32::from(a.control().stages().holding()),
        Err(code) => code,
    }
}

/// The tool's pose at the angles `angle_rad` as a [`PamTask7Target`]
/// (position, rotation vector, augmented coordinate 0): the reference that
/// holds the tool where it is. Returns [`PAM_OK`];
/// [`PAM_ERR_BAD_POINTER`]; [`PAM_ERR_INVALID_ARG`] for a non-finite
/// angle, with nothing written.
///
/// # Safety
/// `angle_rad` must be null or point to seven readable floats, `out` to a
/// writable `PamTask7Target`.
#[no_mangle]
pub unsafe extern "C" fn pam_task7_tool_pose(
    angle_rad: *const [f32; PAM_TASK7_JOINTS],
    out: *mut PamTask7Target,
) -> i32 {
    if !usable(angle_rad) || !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: non-null, aligned, readable by the contract; a copy.
    let q = SVector::from(unsafe { angle_rad.read() });
    if !q.iter().all(|x| x.is_finite()) {
        return PAM_ERR_INVALID_ARG;
    }
    let pose = match task_chain().and_then(|(chain, tool)| tool_pose(&chain, &q, &tool)) {
        Ok(pose) => pose,
        Err(_) => return PAM_ERR_INVALID_ARG,
    };
    let rotation = pose.rotation.scaled_axis();
    let target = PamTask7Target {
        position_m: pose.translation.vector.into(),
        rotation_rad: rotation.into(),
        augmented: 0.0,
    };
    if !(target.position_m.iter().chain(&target.rotation_rad)).all(|x| x.is_finite()) {
        return PAM_ERR_INVALID_ARG;
    }
    // SAFETY: non-null, aligned, writable by the contract; a raw write.
    unsafe { out.write(target) };
    PAM_OK
}

/// `sizeof(PamTask7)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_task7_size() -> usize {
    size_of::<PamTask7>()
}

/// `_Alignof(PamTask7)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_task7_align() -> usize {
    align_of::<PamTask7>()
}
