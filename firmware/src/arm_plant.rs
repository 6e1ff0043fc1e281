//! A test plant: pam-core's seed 003 7-axis arm (`seed003_arm::<f32>()`:
//! the serial chain under gravity, muscle pairs with valves, chambers and
//! Maxwell-slip hysteresis on joints 1, 2, 4, 6, 7, torque-controlled
//! motors on 3 and 5, bearing friction, limit stops) integrated by
//! pam-core's `rk4_step`, behind `pam_arm7_plant_*`. It lets a C harness
//! close the `pam_arm7_*` loop against the physics the host simulator
//! uses, in f32, with an external wrench at the tool if the harness sets
//! one. Firmware does not need it (a linker with `--gc-sections`
//! drops it); it is in the library so that the panic-never check covers
//! it too.
//!
//! The arm (its configuration, the wrench applied at the tool and its
//! muscles' committed hysteresis) lives in [`PamArm7Plant`]; the state is the caller's array of 42 floats, the
//! 6 x 7 `ArmState` column-major: per joint `[q (rad), q' (rad/s), p_up,
//! p_down (absolute Pa), spool_up, spool_down (-1..1)]` on a muscle joint,
//! `[q, q', tau_m (N m), 0, 0, 0]` on a motor joint
//! (`pam_core::plant::arm`).

use core::mem::{align_of, size_of};

use nalgebra::SVector;
use pam_core::pipeline::{Actuation, ArmCommand, MusclePair, Wrench};
use pam_core::plant::arm::{Arm, ArmState, JointActuator};
use pam_core::presets::seed003::seed003_arm;
use pam_core::sim::integrate::rk4_step;

use crate::arm::{PamArm7Command, PamArm7Reading, PAM_ARM7_JOINTS};
use crate::{
    checked, checked_mut, invalidate, usable, Handle, PAM_ERR_BAD_POINTER, PAM_ERR_CONFIG,
    PAM_ERR_INVALID_ARG, PAM_OK, PAM_RIG_MAX_SUBSTEPS,
};

/// `sizeof(PamArm7Plant)` as the C header spells it (`PAM_ARM7_PLANT_SIZE`).
pub const PAM_ARM7_PLANT_SIZE: usize = 8192;
/// `_Alignof(PamArm7Plant)` as the C header spells it (`PAM_ARM7_PLANT_ALIGN`).
pub const PAM_ARM7_PLANT_ALIGN: usize = 8;
/// Floats in an arm state, 6 per joint (`PAM_ARM7_STATES`).
pub const PAM_ARM7_STATES: usize = 6 * PAM_ARM7_JOINTS;
/// Most RK4 substeps one [`pam_arm7_plant_step`] takes (as the rig's).
pub const PAM_ARM7_MAX_SUBSTEPS: u32 = PAM_RIG_MAX_SUBSTEPS;

/// Bytes reserved for the arm: the size minus the two header words.
const STORAGE_BYTES: usize = PAM_ARM7_PLANT_SIZE - 8;

/// Written by a successful [`pam_arm7_plant_init`] ("PAMP").
pub(crate) const MAGIC_INIT: u32 = 0x5041_4D50;

type Arm7 = Arm<f32, PAM_ARM7_JOINTS>;
/// The caller's state array: the columns of the `ArmState`.
type Columns = [[f32; 6]; PAM_ARM7_JOINTS];

const _: () = assert!(size_of::<Arm7>() <= STORAGE_BYTES);
const _: () = assert!(align_of::<Arm7>() <= PAM_ARM7_PLANT_ALIGN);
const _: () = assert!(size_of::<PamArm7Plant>() == PAM_ARM7_PLANT_SIZE);
const _: () = assert!(align_of::<PamArm7Plant>() == PAM_ARM7_PLANT_ALIGN);
const _: () = assert!(size_of::<ArmState<f32, PAM_ARM7_JOINTS>>() == PAM_ARM7_STATES * 4);
const _: () = assert!(size_of::<Columns>() == PAM_ARM7_STATES * 4);
const _: () = assert!(align_of::<Columns>() == 4);

/// Storage for one arm plant, allocated by the caller; opaque to C.
#[repr(C, align(8))]
pub struct PamArm7Plant {
    /// [`MAGIC_INIT`] once `storage.arm` holds a built arm.
    magic: u32,
    _reserved: u32,
    storage: Storage,
}

#[repr(C)]
union Storage {
    _reserve: [u8; STORAGE_BYTES],
    arm: Arm7,
}

// SAFETY: `repr(C)`, `magic: u32` first; the rest is plain data or a union
// with a byte array; only `pam_arm7_plant_init` sets the magic word, in the
// write that stores the arm.
unsafe impl Handle for PamArm7Plant {
    const MAGIC: u32 = MAGIC_INIT;
}

impl PamArm7Plant {
    fn arm(&self) -> &Arm7 {
        // SAFETY: handed out by `checked` only, which checks the magic word
        // `pam_arm7_plant_init` writes together with a built arm.
        unsafe { &self.storage.arm }
    }
    fn arm_mut(&mut self) -> &mut Arm7 {
        // SAFETY: as in `arm`.
        unsafe { &mut self.storage.arm }
    }
}

/// Reads the caller's state.
///
/// # Safety
/// `state` must be non-null, aligned and point to 42 readable floats.
unsafe fn load(state: *const f32) -> ArmState<f32, PAM_ARM7_JOINTS> {
    // SAFETY: by the contract; `[[f32; 6]; 7]` has the alignment of `f32`.
    ArmState::from(unsafe { state.cast::<Columns>().read() })
}

/// Writes `x` into the caller's state.
///
/// # Safety
/// `state` must be non-null, aligned and point to 42 writable floats.
unsafe fn store(state: *mut f32, x: ArmState<f32, PAM_ARM7_JOINTS>) {
    let columns: Columns = x.into();
    // SAFETY: by the contract; a raw write.
    unsafe { state.cast::<Columns>().write(columns) };
}

/// Builds the seed 003 arm (`seed003_arm::<f32>()`, no external wrench,
/// the muscles' hysteresis unloaded at `q = 0`) into `*out`. A new init
/// removes a wrench [`pam_arm7_plant_set_wrench`] applied.
///
/// Returns [`PAM_OK`], [`PAM_ERR_BAD_POINTER`], or [`PAM_ERR_CONFIG`] if
/// pam-core refuses the preset (it does not), with `*out` marked not
/// initialised.
///
/// # Safety
/// `out` must be null or point to writable memory of `PAM_ARM7_PLANT_SIZE`
/// bytes that nothing else accesses during the call.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_plant_init(out: *mut PamArm7Plant) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    match seed003_arm::<f32>() {
        Ok(arm) => {
            // SAFETY: non-null, aligned, writable by the contract; one
            // write stores magic and arm, without reading the old bytes.
            unsafe {
                out.write(PamArm7Plant {
                    magic: MAGIC_INIT,
                    _reserved: 0,
                    storage: Storage { arm },
                })
            };
            PAM_OK
        }
        Err(_) => {
            // SAFETY: as above.
            unsafe { invalidate(out) };
            PAM_ERR_CONFIG
        }
    }
}

/// The state at rest at `pose_rad` (seven angles, rad) with every muscle
/// joint at `mean_pressure_pa -/+ dP` gauge (seed 000 eq. 7) and every
/// motor at the torque that, with them, holds the arm against gravity and
/// the applied wrench (`Arm::equilibrium`), into `state` (42 floats, column-major); and per
/// joint the value `pam_arm7_preset` needs to start there bumplessly into
/// `hold`: `dP` (Pa) on a muscle joint, the motor's torque state (N m) on
/// a motor joint. Also unloads the muscles' hysteresis at the pose (as the
/// simulator does at the start of a run), so that the state is a rest
/// state.
///
/// Returns [`PAM_OK`]; [`PAM_ERR_INVALID_ARG`] (nothing written, the
/// hysteresis untouched) when a pose angle is not finite or outside its
/// joint's travel, the mean pressure is not positive, or a muscle pair or
/// motor cannot hold its joint there; or a negative code for a bad pointer
/// or `plant`.
///
/// # Safety
/// `plant` must be null or point to a `PamArm7Plant` that is zero-filled or
/// was passed to [`pam_arm7_plant_init`], that nothing else accesses during
/// the call; `pose_rad` must be null or point to seven readable floats,
/// `state` to 42 writable floats and `hold` to seven.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_plant_equilibrium(
    plant: *mut PamArm7Plant,
    pose_rad: *const [f32; PAM_ARM7_JOINTS],
    mean_pressure_pa: f32,
    state: *mut f32,
    hold: *mut [f32; PAM_ARM7_JOINTS],
) -> i32 {
    if !usable(pose_rad) || !usable(state) || !usable(hold) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let arm = match unsafe { checked_mut(plant) } {
        Ok(p) => p.arm_mut(),
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, seven readable floats by the contract.
    let q = SVector::from(unsafe { pose_rad.read() });
    let (x, dp) = match arm.equilibrium(&q, mean_pressure_pa) {
        Ok(rest) => rest,
        Err(_) => return PAM_ERR_INVALID_ARG,
    };
    arm.relax_hysteresis(&q);
    let mut h = [0.0f32; PAM_ARM7_JOINTS];
    for ((out, j), (&d, col)) in h
        .iter_mut()
        .zip(arm.joints())
        .zip(dp.iter().zip(x.column_iter()))
    {
        *out = match j.actuator {
            JointActuator::Muscle(_) | JointActuator::Cylinder(_) => d,
            JointActuator::Motor(_) => col.get(2).copied().unwrap_or(0.0),
            JointActuator::Passive => 0.0,
        };
    }
    // SAFETY: non-null, aligned, writable by the contract; raw writes.
    unsafe {
        store(state, x);
        hold.write(h);
    }
    PAM_OK
}

/// Applies `wrench` (`[Fx, Fy, Fz, Mx, My, Mz]`, N and N m, base frame)
/// to the arm at its tool, the force/torque sensor site on link 7 at
/// `SEED003_TOOL` (the flange centre, 0.07 m out), from the next
/// [`pam_arm7_plant_step`] on, until the next call (all zeros removes it).
/// [`pam_arm7_plant_read`] reports it as the sensor's reading, and
/// [`pam_arm7_plant_equilibrium`] holds the arm against it.
///
/// Returns [`PAM_OK`]; [`PAM_ERR_INVALID_ARG`] (nothing changed) for a NaN
/// or infinite component; or a negative code for a bad pointer or
/// `plant`.
///
/// # Safety
/// `plant` as for [`pam_arm7_plant_equilibrium`]; `wrench` must be null or
/// point to six readable floats.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_plant_set_wrench(
    plant: *mut PamArm7Plant,
    wrench: *const [f32; 6],
) -> i32 {
    if !usable(wrench) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let arm = match unsafe { checked_mut(plant) } {
        Ok(p) => p.arm_mut(),
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, six readable floats by the contract.
    let w = Wrench::from(unsafe { wrench.read() });
    // Site 0 is the tool (`seed003_arm`); pam-core refuses non-finite
    // components without changing anything.
    match arm.set_external_wrench(0, w) {
        Ok(()) => PAM_OK,
        Err(_) => PAM_ERR_INVALID_ARG,
    }
}

/// The plant input of a command: the valve voltages and the motor torques
/// (the references are carried along; the plant ignores them). `None`
/// unless every valve voltage and motor torque is finite.
fn plant_input(c: &PamArm7Command) -> Option<ArmCommand<f32, PAM_ARM7_JOINTS>> {
    let finite = |a: &[f32; PAM_ARM7_JOINTS]| a.iter().all(|x| x.is_finite());
    if !(finite(&c.valve_up_v) && finite(&c.valve_down_v) && finite(&c.motor_torque_nm)) {
        return None;
    }
    let mut joints = [Actuation {
        valve: MusclePair { up: 0.0, down: 0.0 },
        pressure_ref: MusclePair { up: 0.0, down: 0.0 },
    }; PAM_ARM7_JOINTS];
    for (a, (((&vu, &vd), &ru), &rd)) in joints.iter_mut().zip(
        c.valve_up_v
            .iter()
            .zip(&c.valve_down_v)
            .zip(&c.pressure_ref_up_pa)
            .zip(&c.pressure_ref_down_pa),
    ) {
        *a = Actuation {
            valve: MusclePair { up: vu, down: vd },
            pressure_ref: MusclePair { up: ru, down: rd },
        };
    }
    Some(ArmCommand {
        joints,
        motor_torque: SVector::from(c.motor_torque_nm),
    })
}

/// Advances `state` by `dt_s` seconds in `substeps` equal RK4 steps with
/// `*command` held (zero-order hold, as a control tick holds it),
/// committing the muscles' hysteresis after each step, as pam-core's
/// simulator does (0.1 ms steps: 5 substeps of seed 003's 0.5 ms tick).
/// The plant obeys the valve voltages of the muscle joints and the torque
/// commands of the motor joints.
///
/// Returns [`PAM_OK`]; [`PAM_ERR_INVALID_ARG`] (state and plant untouched)
/// unless `dt_s` is finite and positive, `substeps` is within
/// 1..=[`PAM_ARM7_MAX_SUBSTEPS`] and every valve voltage and motor torque
/// of `*command` is finite; or a negative code for a bad pointer or
/// `plant`. A non-finite state stays non-finite; it is not an error here.
///
/// # Safety
/// `plant` as for [`pam_arm7_plant_equilibrium`]; `state` must be null or
/// point to 42 readable and writable floats that nothing else accesses
/// during the call, `command` to a readable `PamArm7Command`.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_plant_step(
    plant: *mut PamArm7Plant,
    state: *mut f32,
    command: *const PamArm7Command,
    dt_s: f32,
    substeps: u32,
) -> i32 {
    if !usable(state) || !usable(command) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let arm = match unsafe { checked_mut(plant) } {
        Ok(p) => p.arm_mut(),
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, readable by the contract; a copy.
    let input = match plant_input(&unsafe { command.read() }) {
        Some(input) => input,
        None => return PAM_ERR_INVALID_ARG,
    };
    if !(dt_s.is_finite() && dt_s > 0.0 && (1..=PAM_ARM7_MAX_SUBSTEPS).contains(&substeps)) {
        return PAM_ERR_INVALID_ARG;
    }
    let h = dt_s / substeps as f32;
    // SAFETY: non-null, aligned, 42 readable floats by the contract.
    let mut x = unsafe { load(state) };
    for _ in 0..substeps {
        x = rk4_step(&*arm, &x, &input, h);
        arm.advance_hysteresis(&x);
    }
    // SAFETY: as above, writable.
    unsafe { store(state, x) };
    PAM_OK
}

/// The arm's sensor readings in `state` into `*out`: the true angles, the
/// gauge pressures (zero on the motor joints), noise-free and unquantised,
/// and the tool's wrench (the one [`pam_arm7_plant_set_wrench`] applies,
/// zero without). Returns
/// [`PAM_OK`] or a negative code, with nothing written.
///
/// # Safety
/// `plant` must be null or point to a `PamArm7Plant` that is zero-filled or
/// was passed to [`pam_arm7_plant_init`]; `state` must be null or point to
/// 42 readable floats, `out` to a writable `PamArm7Reading`.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_plant_read(
    plant: *const PamArm7Plant,
    state: *const f32,
    out: *mut PamArm7Reading,
) -> i32 {
    if !usable(state) || !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let arm = match unsafe { checked(plant) } {
        Ok(p) => p.arm(),
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, 42 readable floats by the contract.
    let m = arm.true_readings(&unsafe { load(state) });
    let mut r = PamArm7Reading {
        angle_rad: [0.0; PAM_ARM7_JOINTS],
        pressure_up_pa: [0.0; PAM_ARM7_JOINTS],
        pressure_down_pa: [0.0; PAM_ARM7_JOINTS],
        wrench: [0.0; 6],
    };
    for (j, ((a, u), d)) in m.joints.iter().zip(
        r.angle_rad
            .iter_mut()
            .zip(r.pressure_up_pa.iter_mut())
            .zip(r.pressure_down_pa.iter_mut()),
    ) {
        *a = j.angle;
        *u = j.pressure_up;
        *d = j.pressure_down;
    }
    if let Some(tool) = m.wrenches.first() {
        r.wrench = (*tool).into();
    }
    // SAFETY: non-null, aligned, writable by the contract; a raw write.
    unsafe { out.write(r) };
    PAM_OK
}

/// `sizeof(PamArm7Plant)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_arm7_plant_size() -> usize {
    size_of::<PamArm7Plant>()
}

/// `_Alignof(PamArm7Plant)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_arm7_plant_align() -> usize {
    align_of::<PamArm7Plant>()
}
