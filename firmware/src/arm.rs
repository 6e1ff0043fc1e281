//! The seed 003 7-axis arm's decentralised cascade (Kastner et al.,
//! *Modeling and control of a seven axes hybrid electric/pneumatic robot
//! arm*) behind `pam_arm7_*`: `seed003_control::<f32>(&pose)` with the
//! blocks chosen at init ([`PamArm7Options`]): a feed-forward (none,
//! gravity `g(q_d)`, or the full inverse dynamics with the modelled
//! friction), the muscle joints' pressure control (seed 000's PI loops or
//! seed 003's flatness-based control) and the disturbance torque observer
//! with the sensorless tool force, built by pam-core into a
//! `JointSpaceLoop<f32, 7>` behind its safety gate. Joints 1, 2, 4, 6 and 7
//! are muscle pairs, each running the seed 000 position PID in degrees
//! with its gains scaled to the joint at `pose`, co-contraction and its
//! pressure control to the valves; joints 3 and 5 are motors commanded in
//! N m. The loop is stored inline in [`PamArm7`], which the C caller
//! allocates.
//!
//! The signals cross the ABI as the `#[repr(C)]` structs [`PamArm7Target`],
//! [`PamArm7Reading`] and [`PamArm7Command`], one array of seven per
//! quantity, joint 1 first.

use core::mem::{align_of, size_of};

use nalgebra::{SVector, Vector3};
use pam_core::control::cascade::CascadeConfig;
use pam_core::control::joint::{
    FeedForward, JointSpaceConfig, JointSpaceLoop, ScalingReference, ToolPoint,
};
use pam_core::control::pressure::FlatnessConfig;
use pam_core::pipeline::{
    ArmCommand, ArmMeasurements, ArmReport, Loop, Measurements, Readings, Wrench, MAX_FORCE_SENSORS,
};
use pam_core::presets::seed003::{
    seed003_arm, seed003_flatness, seed003_observer, SEED003_GAIN_FACTOR, SEED003_JOINTS,
    SEED003_OBSERVER_GAIN, SEED003_SAMPLE_TIME, SEED003_TOOL,
};
use pam_core::sim::setpoint::JointTarget;
use pam_core::Real;

use crate::{
    checked, checked_mut, fault_code, invalidate, safe_state, safe_state_flag, usable, write_out,
    Handle, PAM_ERR_BAD_POINTER, PAM_ERR_CONFIG, PAM_ERR_INVALID_ARG, PAM_ERR_INVALID_TS, PAM_OK,
};

/// Joints of the arm (`PAM_ARM7_JOINTS`).
pub const PAM_ARM7_JOINTS: usize = 7;
/// `sizeof(PamArm7)` as the C header spells it (`PAM_ARM7_SIZE`).
pub const PAM_ARM7_SIZE: usize = 16384;
/// `_Alignof(PamArm7)` as the C header spells it (`PAM_ARM7_ALIGN`).
pub const PAM_ARM7_ALIGN: usize = 8;

/// [`pam_arm7_init`], [`PamArm7Options::feedforward`]: no feed-forward,
/// the joint laws alone.
pub const PAM_FEEDFORWARD_NONE: i32 = 0;
/// [`pam_arm7_init`], [`PamArm7Options::feedforward`]: gravity on the
/// reference, `g(q_d)`.
pub const PAM_FEEDFORWARD_GRAVITY: i32 = 1;
/// [`pam_arm7_init`], [`PamArm7Options::feedforward`]: the full inverse
/// dynamics on the reference with the modelled viscous friction,
/// `M(q_d) q_d'' + C(q_d, q_d') q_d' + g(q_d) + d q_d'`.
pub const PAM_FEEDFORWARD_FULL: i32 = 2;

/// [`PamArm7Options::pressure`]: seed 000's two PI pressure loops per
/// muscle joint (what [`pam_arm7_init`] builds).
pub const PAM_PRESSURE_PI: i32 = 0;
/// [`PamArm7Options::pressure`]: seed 003's flatness-based pressure
/// control per muscle joint (`seed003_flatness()`: a 60/s P term on the
/// pressure error, the joint velocity from a 30 Hz state-variable filter of
/// the encoder).
pub const PAM_PRESSURE_FLATNESS: i32 = 1;

/// Bytes reserved for the loop: the size minus the two header words.
const STORAGE_BYTES: usize = PAM_ARM7_SIZE - 8;

/// Written by a successful [`pam_arm7_init`] ("PAMA").
pub(crate) const MAGIC_INIT: u32 = 0x5041_4D41;

type Arm7Loop = JointSpaceLoop<f32, PAM_ARM7_JOINTS>;

// The header's joint count is the preset's.
const _: () = assert!(PAM_ARM7_JOINTS == SEED003_JOINTS);
// As for the cascade: the header hard-codes size and alignment.
const _: () = assert!(size_of::<Arm7Loop>() <= STORAGE_BYTES);
const _: () = assert!(align_of::<Arm7Loop>() <= PAM_ARM7_ALIGN);
const _: () = assert!(size_of::<PamArm7>() == PAM_ARM7_SIZE);
const _: () = assert!(align_of::<PamArm7>() == PAM_ARM7_ALIGN);
// The signal structs: 3, 4 x 7 - 1 and 5 arrays of floats, no padding.
const _: () = assert!(size_of::<PamArm7Target>() == 3 * PAM_ARM7_JOINTS * 4);
const _: () = assert!(size_of::<PamArm7Reading>() == (3 * PAM_ARM7_JOINTS + 6) * 4);
const _: () = assert!(size_of::<PamArm7Command>() == 5 * PAM_ARM7_JOINTS * 4);
const _: () = assert!(align_of::<PamArm7Target>() == 4);
const _: () = assert!(align_of::<PamArm7Reading>() == 4);
const _: () = assert!(align_of::<PamArm7Command>() == 4);
// The options: five 4-byte fields, no padding.
const _: () = assert!(size_of::<PamArm7Options>() == 20);
const _: () = assert!(align_of::<PamArm7Options>() == 4);

/// Storage for one arm loop, allocated by the caller; opaque to C.
/// Zero-filled storage reads as not initialised.
#[repr(C, align(8))]
pub struct PamArm7 {
    /// [`MAGIC_INIT`] once `storage.control` holds a built loop.
    magic: u32,
    _reserved: u32,
    storage: Storage,
}

/// The loop, padded to a fixed size (see the cascade's `Storage`).
#[repr(C)]
union Storage {
    _reserve: [u8; STORAGE_BYTES],
    control: Arm7Loop,
}

// SAFETY: `repr(C)`, `magic: u32` first; every other field is plain data
// or a union with a byte array, valid for any initialised bytes; only
// `pam_arm7_init` sets the magic word, in the write that stores the loop.
unsafe impl Handle for PamArm7 {
    const MAGIC: u32 = MAGIC_INIT;
}

impl PamArm7 {
    /// The loop.
    fn control(&self) -> &Arm7Loop {
        // SAFETY: a `PamArm7` is only handed out by `checked`, which checks
        // `magic == MAGIC_INIT`; `pam_arm7_init` sets that only in the same
        // write that stores a built loop in `storage.control`.
        unsafe { &self.storage.control }
    }
    /// The loop, mutably.
    fn control_mut(&mut self) -> &mut Arm7Loop {
        // SAFETY: as in `control`.
        unsafe { &mut self.storage.control }
    }
}

/// What the joints should do this tick (pam-core's `JointTarget`), per
/// joint, joint 1 first.
#[repr(C)]
#[derive(Copy, Clone, Debug)]
pub struct PamArm7Target {
    /// Reference positions (rad).
    pub position_rad: [f32; PAM_ARM7_JOINTS],
    /// Reference velocities (rad/s); only the full feed-forward uses them.
    pub velocity_rad_s: [f32; PAM_ARM7_JOINTS],
    /// Reference accelerations (rad/s^2); only the full feed-forward uses
    /// them.
    pub acceleration_rad_s2: [f32; PAM_ARM7_JOINTS],
}

/// What the arm's sensors read this tick (pam-core's `ArmMeasurements`).
#[repr(C)]
#[derive(Copy, Clone, Debug)]
pub struct PamArm7Reading {
    /// Encoder angles (rad).
    pub angle_rad: [f32; PAM_ARM7_JOINTS],
    /// Gauge pressures of the muscles pulling toward `-q` (Pa); zero on the
    /// motor joints 3 and 5.
    pub pressure_up_pa: [f32; PAM_ARM7_JOINTS],
    /// Gauge pressures of the muscles pulling toward `+q` (Pa); zero on the
    /// motor joints.
    pub pressure_down_pa: [f32; PAM_ARM7_JOINTS],
    /// The tool's force/torque sensor `[Fx, Fy, Fz, Mx, My, Mz]` (N, N m,
    /// base frame). The loop does not use it (its tool force is
    /// sensorless); the safety gate checks it (finite, every component
    /// within 1e5).
    pub wrench: [f32; 6],
}

/// What the loop commands this tick (pam-core's `ArmCommand`).
#[repr(C)]
#[derive(Copy, Clone, Debug)]
pub struct PamArm7Command {
    /// Valve voltages of the `-q` muscles (V, 0..10, 5 = closed); 0 on
    /// the motor joints (no valves).
    pub valve_up_v: [f32; PAM_ARM7_JOINTS],
    /// Valve voltages of the `+q` muscles (V); 0 on the motor joints.
    pub valve_down_v: [f32; PAM_ARM7_JOINTS],
    /// Torque commands of the motor joints (N m); 0 on the muscle joints.
    pub motor_torque_nm: [f32; PAM_ARM7_JOINTS],
    /// Gauge pressure references of the `-q` muscles (Pa); 0 on the motor
    /// joints.
    pub pressure_ref_up_pa: [f32; PAM_ARM7_JOINTS],
    /// Gauge pressure references of the `+q` muscles (Pa); 0 on the motor
    /// joints.
    pub pressure_ref_down_pa: [f32; PAM_ARM7_JOINTS],
}

/// How [`pam_arm7_init_options`] builds the loop;
/// [`pam_arm7_options_default`] fills in seed 003's.
#[repr(C)]
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PamArm7Options {
    /// Sample time (s), finite and positive; seed 003's is 0.0005. With
    /// flatness or the observer it must leave their 30 Hz state-variable
    /// filters stable and fair (`2 pi 30 Hz ts <= 1`, `ts` up to about
    /// 5.3 ms).
    pub ts_s: f32,
    /// `PAM_FEEDFORWARD_NONE`, `_GRAVITY` or `_FULL`.
    pub feedforward: i32,
    /// `PAM_PRESSURE_PI` or `PAM_PRESSURE_FLATNESS`.
    pub pressure: i32,
    /// The disturbance observer's bandwidth `K_O` on every joint (1/s),
    /// finite and not negative; 0 builds the loop without observer (no
    /// disturbance torques, no tool force).
    pub observer_gain_per_s: f32,
    /// What the muscle joints command while a fault is latched:
    /// `PAM_SAFE_HOLD_CLOSED` (valves at 5 V), `PAM_SAFE_VENT` (0 V,
    /// references 0) or `PAM_SAFE_HOLD_PRESSURE`, which the arm's gate does
    /// not implement yet and holds closed (docs/safety.md); the motors
    /// always go to 0 N m.
    pub safe_state: i32,
}

impl PamArm7Options {
    /// Seed 003's loop: 0.5 ms, the full feed-forward, flatness-based
    /// pressure control, the observer at `SEED003_OBSERVER_GAIN` (20/s).
    fn seed003() -> Self {
        PamArm7Options {
            ts_s: SEED003_SAMPLE_TIME as f32,
            feedforward: PAM_FEEDFORWARD_FULL,
            pressure: PAM_PRESSURE_FLATNESS,
            observer_gain_per_s: SEED003_OBSERVER_GAIN as f32,
            safe_state: default_safe_state(),
        }
    }

    /// What [`pam_arm7_init`] builds: the decentralised cascade with
    /// feed-forward `feedforward`, the PI pressure loops, no observer.
    fn cascade(feedforward: i32, ts_s: f32) -> Self {
        PamArm7Options {
            ts_s,
            feedforward,
            pressure: PAM_PRESSURE_PI,
            observer_gain_per_s: 0.0,
            safe_state: default_safe_state(),
        }
    }
}

/// pam-core's: the seed 000 cascade's, which `JointSpaceConfig::scaled`
/// gives every muscle joint (hold pressure; closed on the arm).
fn default_safe_state() -> i32 {
    safe_state_flag(CascadeConfig::<f32>::seed000().safe_state)
}

impl From<&PamArm7Target> for JointTarget<f32, PAM_ARM7_JOINTS> {
    fn from(t: &PamArm7Target) -> Self {
        JointTarget {
            position: SVector::from(t.position_rad),
            velocity: SVector::from(t.velocity_rad_s),
            acceleration: SVector::from(t.acceleration_rad_s2),
        }
    }
}

impl From<&PamArm7Reading> for ArmMeasurements<f32, PAM_ARM7_JOINTS> {
    /// The tool's sensor is the arm's force/torque site 0; the other sites
    /// read zero (the seed 003 arm has none), the joints' load cells too.
    fn from(r: &PamArm7Reading) -> Self {
        let mut joints = [Measurements {
            angle: 0.0,
            pressure_up: 0.0,
            pressure_down: 0.0,
            contact_force: 0.0,
        }; PAM_ARM7_JOINTS];
        for (m, ((&angle, &up), &down)) in joints.iter_mut().zip(
            r.angle_rad
                .iter()
                .zip(&r.pressure_up_pa)
                .zip(&r.pressure_down_pa),
        ) {
            m.angle = angle;
            m.pressure_up = up;
            m.pressure_down = down;
        }
        let mut wrenches = [Wrench::zeros(); MAX_FORCE_SENSORS];
        if let Some(tool) = wrenches.first_mut() {
            *tool = Wrench::from(r.wrench);
        }
        ArmMeasurements { joints, wrenches }
    }
}

impl From<&ArmCommand<f32, PAM_ARM7_JOINTS>> for PamArm7Command {
    fn from(c: &ArmCommand<f32, PAM_ARM7_JOINTS>) -> Self {
        let mut out = PamArm7Command {
            valve_up_v: [0.0; PAM_ARM7_JOINTS],
            valve_down_v: [0.0; PAM_ARM7_JOINTS],
            motor_torque_nm: c.motor_torque.into(),
            pressure_ref_up_pa: [0.0; PAM_ARM7_JOINTS],
            pressure_ref_down_pa: [0.0; PAM_ARM7_JOINTS],
        };
        for (a, (((vu, vd), ru), rd)) in c.joints.iter().zip(
            out.valve_up_v
                .iter_mut()
                .zip(out.valve_down_v.iter_mut())
                .zip(out.pressure_ref_up_pa.iter_mut())
                .zip(out.pressure_ref_down_pa.iter_mut()),
        ) {
            *vu = a.valve.up;
            *vd = a.valve.down;
            *ru = a.pressure_ref.up;
            *rd = a.pressure_ref.down;
        }
        out
    }
}

/// The feed-forward of a `PAM_FEEDFORWARD_*` flag.
fn feedforward(flag: i32) -> Option<FeedForward> {
    match flag {
        PAM_FEEDFORWARD_NONE => Some(FeedForward::None),
        PAM_FEEDFORWARD_GRAVITY => Some(FeedForward::Gravity),
        PAM_FEEDFORWARD_FULL => Some(FeedForward::Full),
        _ => None,
    }
}

/// The flatness configuration of a `PAM_PRESSURE_*` flag at `ts`: `None`
/// for the PI loops, `seed003_flatness()` with `ts` in place of its 0.5 ms
/// for flatness; the outer `None` for an unknown flag.
fn flatness(flag: i32, ts: f32) -> Option<Option<FlatnessConfig<f32>>> {
    match flag {
        PAM_PRESSURE_PI => Some(None),
        PAM_PRESSURE_FLATNESS => Some(Some(FlatnessConfig {
            ts,
            ..seed003_flatness::<f32>()
        })),
        _ => None,
    }
}

/// The configured loop, or the code to return.
///
/// `seed003_control(&pose)` fixes the sample time at
/// `SEED003_SAMPLE_TIME`; this is its construction with `ts` in its place:
/// the seed 003 arm, the seed 000 gains scaled to each joint at `pose`
/// (`JointSpaceConfig::scaled` with `ScalingReference::seed000()`), times
/// `SEED003_GAIN_FACTOR`; then the options' feed-forward, pressure control
/// (`seed003_flatness()` at `ts`) and observer (`seed003_observer()` at
/// `ts` with `K_O` on every joint), and the tool point `SEED003_TOOL` on
/// link 7. At `ts = 0.5 ms` and `K_O = SEED003_OBSERVER_GAIN` it is
/// `seed003_control(&pose)` with the presets' blocks.
fn build(pose: &[f32; PAM_ARM7_JOINTS], options: &PamArm7Options) -> Result<Arm7Loop, i32> {
    let ts = options.ts_s;
    if !(ts.is_finite() && ts > 0.0) {
        return Err(PAM_ERR_INVALID_TS);
    }
    let ff = feedforward(options.feedforward).ok_or(PAM_ERR_INVALID_ARG)?;
    let hold = safe_state(options.safe_state).ok_or(PAM_ERR_INVALID_ARG)?;
    let flat = flatness(options.pressure, ts).ok_or(PAM_ERR_INVALID_ARG)?;
    let k_o = options.observer_gain_per_s;
    // NaN fails the comparison.
    if !(k_o.is_finite() && k_o >= 0.0) {
        return Err(PAM_ERR_INVALID_ARG);
    }
    let observer = (k_o > 0.0).then(|| {
        let mut o = seed003_observer::<f32, PAM_ARM7_JOINTS>();
        o.gains = SVector::from_element(k_o);
        o.differentiator.ts = ts;
        o
    });
    let arm = seed003_arm::<f32>().map_err(|_| PAM_ERR_CONFIG)?;
    // Finite and inside each joint's travel (the muscles' force fit and the
    // gain scaling hold there); NaN fails both comparisons.
    let inside = arm
        .joints()
        .iter()
        .zip(pose)
        .all(|(j, &q)| q >= j.limits.min && q <= j.limits.max);
    if !inside {
        return Err(PAM_ERR_INVALID_ARG);
    }
    let tool = ToolPoint {
        link: SEED003_JOINTS - 1,
        point: Vector3::from(SEED003_TOOL).map(f32::lit),
    };
    let config = || -> Result<Arm7Loop, pam_core::Error> {
        JointSpaceConfig::scaled(
            &arm,
            &SVector::from(*pose),
            ts,
            &ScalingReference::seed000()?,
            f32::lit(SEED003_GAIN_FACTOR),
        )?
        .with_feedforward(ff)
        .with_flatness(flat)
        .with_observer(observer)
        .with_tool(Some(tool))
        .with_safe_state(hold)
        .build()
    };
    config().map_err(|_| PAM_ERR_CONFIG)
}

/// Builds the loop of `options` for `pose` (see [`build`]) into `*out`.
///
/// # Safety
/// `out` as for [`pam_arm7_init`]; `pose_rad` must be null or point to
/// seven readable floats.
unsafe fn init(
    out: *mut PamArm7,
    pose_rad: *const [f32; PAM_ARM7_JOINTS],
    options: Result<PamArm7Options, i32>,
) -> i32 {
    let built = match options {
        Ok(options) if usable(pose_rad) => {
            // SAFETY: non-null, aligned, seven readable floats by the
            // contract.
            build(unsafe { &pose_rad.read() }, &options)
        }
        Ok(_) => Err(PAM_ERR_BAD_POINTER),
        Err(code) => Err(code),
    };
    match built {
        Ok(control) => {
            // SAFETY: the caller checked `out` non-null and aligned; by the
            // contract it points to writable memory of the right size.
            // `write` neither reads nor drops the old contents. Magic and
            // loop are stored in one write.
            unsafe {
                out.write(PamArm7 {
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

/// Builds the seed 003 arm's decentralised cascade, its gains scaled to
/// each joint at `pose_rad` (seven angles, rad), with the feed-forward
/// `feedforward` ([`PAM_FEEDFORWARD_NONE`], [`PAM_FEEDFORWARD_GRAVITY`] or
/// [`PAM_FEEDFORWARD_FULL`]), seed 000's PI pressure loops and no observer,
/// at sample time `ts_s` (s; seed 003 runs at 0.0005), into `*out`:
/// [`pam_arm7_init_options`] with `{ts_s, feedforward, PAM_PRESSURE_PI, 0,
/// PAM_SAFE_HOLD_PRESSURE}` (pam-core's safe state, which holds closed here).
///
/// Returns [`PAM_OK`]; [`PAM_ERR_BAD_POINTER`] for a null or misaligned
/// `out` or `pose_rad`; [`PAM_ERR_INVALID_TS`] unless `ts_s` is finite and
/// positive; [`PAM_ERR_INVALID_ARG`] for an unknown feed-forward flag or a
/// pose angle that is not finite or outside its joint's travel (muscle
/// joints 1, 2, 4, 6, 7: about +/-38, 46, 49, 43, 43 deg; motors +/-170
/// deg); [`PAM_ERR_CONFIG`] if pam-core refuses the configuration. On
/// failure `*out` is marked not initialised (if `out` is usable).
///
/// # Safety
/// `out` must be null or point to writable memory of `PAM_ARM7_SIZE`
/// bytes that nothing else accesses during the call (its previous contents
/// do not matter); `pose_rad` must be null or point to seven readable
/// floats.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_init(
    out: *mut PamArm7,
    pose_rad: *const [f32; PAM_ARM7_JOINTS],
    feedforward: i32,
    ts_s: f32,
) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    let options = PamArm7Options::cascade(feedforward, ts_s);
    // SAFETY: `out` is usable; the rest is forwarded from the contract.
    unsafe { init(out, pose_rad, Ok(options)) }
}

/// Builds the seed 003 arm's joint loop as `*options` says, its gains
/// scaled to each joint at `pose_rad` (seven angles, rad), into `*out`:
/// the feed-forward, the muscle joints' pressure control (PI loops or
/// flatness) and the disturbance observer with the sensorless tool force
/// at `SEED003_TOOL` (the flange centre, 0.07 m out on link 7).
/// [`pam_arm7_options_default`] fills in seed 003's loop.
///
/// Returns [`PAM_OK`]; [`PAM_ERR_BAD_POINTER`] for a null or misaligned
/// `out`, `pose_rad` or `options`; [`PAM_ERR_INVALID_TS`] unless `ts_s` is
/// finite and positive; [`PAM_ERR_INVALID_ARG`] for an unknown feed-forward
/// or pressure flag, an observer gain that is NaN, infinite or negative, or
/// a pose angle as for [`pam_arm7_init`]; [`PAM_ERR_CONFIG`] if pam-core
/// refuses the configuration (a sample time too long for the flatness
/// controllers' or the observer's velocity filters). On failure `*out` is
/// marked not initialised (if `out` is usable).
///
/// # Safety
/// `out` and `pose_rad` as for [`pam_arm7_init`]; `options` must be null
/// or point to a readable `PamArm7Options`.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_init_options(
    out: *mut PamArm7,
    pose_rad: *const [f32; PAM_ARM7_JOINTS],
    options: *const PamArm7Options,
) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    let options = if usable(options) {
        // SAFETY: non-null, aligned, readable by the contract; a copy.
        Ok(unsafe { options.read() })
    } else {
        Err(PAM_ERR_BAD_POINTER)
    };
    // SAFETY: `out` is usable; the rest is forwarded from the contract.
    unsafe { init(out, pose_rad, options) }
}

/// Seed 003's loop into `*out`: `ts_s` 0.0005, [`PAM_FEEDFORWARD_FULL`],
/// [`PAM_PRESSURE_FLATNESS`], `observer_gain_per_s` 20
/// (`SEED003_OBSERVER_GAIN`). Returns [`PAM_OK`] or
/// [`PAM_ERR_BAD_POINTER`], with nothing written.
///
/// # Safety
/// `out` must be null or point to a writable `PamArm7Options`.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_options_default(out: *mut PamArm7Options) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { write_out(out, PamArm7Options::seed003()) }
}

/// One tick: the joint targets and the arm's readings in, the command out
/// through `out`.
///
/// Returns [`PAM_OK`]; or a positive `PAM_FAULT_*` code when the loop is
/// holding its safe command (every muscle joint's valves at 5 V, closed,
/// with references at the mean pressure; every motor at 0 N m), latched
/// by a NaN or infinite target, reading or command, or a reading beyond
/// any sensor's range, of any joint, until [`pam_arm7_reset`]; or a
/// negative code, with nothing written and the loop not advanced, for a
/// bad pointer or an uninitialised `a`.
///
/// # Safety
/// `a` must be null or point to a `PamArm7` that is zero-filled or was
/// passed to [`pam_arm7_init`]; `target` and `reading` must be null or
/// point to a readable `PamArm7Target` and `PamArm7Reading`, `out` to a
/// writable `PamArm7Command` (it may overlap the inputs: they are read
/// before it is written). Nothing else may access `*a` during the call.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_step(
    a: *mut PamArm7,
    target: *const PamArm7Target,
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

/// Bumpless start: presets every joint's law so that, with the loop's
/// feed-forward for `target` at the angles of `reading`, its first output
/// at zero error is `hold[k]`: the pressure difference `dP` (Pa; `P_up =
/// P0 - dP`, `P_down = P0 + dP`) on a muscle joint, the torque (N m) on a
/// motor joint (`pam_arm7_plant_equilibrium` gives both for a rest state).
/// Call it after init or reset, before the first tick.
///
/// Returns [`PAM_OK`]; [`PAM_ERR_INVALID_ARG`] when an input is NaN or
/// infinite or a reading lies beyond any sensor's range (nothing changed),
/// or when pam-core's preset fails anyway (a non-finite feed-forward from
/// finite inputs): then the joint laws and pressure loops are cleared as
/// by a reset, so that no joint is left half-preset, but a latched fault
/// stays; or a negative code for a bad pointer or an uninitialised `a`,
/// with nothing changed.
///
/// # Safety
/// `a` as for [`pam_arm7_step`]; `target` and `reading` as there; `hold`
/// must be null or point to seven readable floats.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_preset(
    a: *mut PamArm7,
    target: *const PamArm7Target,
    reading: *const PamArm7Reading,
    hold: *const [f32; PAM_ARM7_JOINTS],
) -> i32 {
    if !usable(target) || !usable(reading) || !usable(hold) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let a = match unsafe { checked_mut(a) } {
        Ok(a) => a,
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, readable by the contract; copies.
    let (target, reading, hold) = unsafe { (target.read(), reading.read(), hold.read()) };
    let target = JointTarget::from(&target);
    let meas = ArmMeasurements::from(&reading);
    let hold = SVector::from(hold);
    let valid = target.position.iter().all(|x| x.is_finite())
        && target.velocity.iter().all(|x| x.is_finite())
        && target.acceleration.iter().all(|x| x.is_finite())
        && hold.iter().all(|x| x.is_finite())
        && meas.within(&ArmMeasurements::<f32, PAM_ARM7_JOINTS>::plausible_limits());
    if !valid {
        return PAM_ERR_INVALID_ARG;
    }
    let control = a.control_mut();
    match control.preset(&target, &meas, &hold) {
        Ok(()) => PAM_OK,
        Err(_) => {
            // pam-core presets joint by joint; clear what it did.
            pam_core::pipeline::Stage::reset(control.stages_mut());
            PAM_ERR_INVALID_ARG
        }
    }
}

/// Clears the loop's state (every joint's law and pressure PIs) and any
/// latched fault; the configuration stays. The preset is cleared too: call
/// [`pam_arm7_preset`] again. Returns [`PAM_OK`] or a negative code.
///
/// # Safety
/// `a` as for [`pam_arm7_step`].
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_reset(a: *mut PamArm7) -> i32 {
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
/// As for [`pam_arm7_step`], except that `*a` is only read.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_fault(a: *const PamArm7) -> i32 {
    // SAFETY: forwarded from this function's contract.
    match unsafe { checked(a) } {
        Ok(a) => fault_code(a.control().fault()),
        Err(code) => code,
    }
}

/// One quantity of the last tick's report (pam-core's `ArmReport`) into
/// `*out`: `PAM_OK`, or a negative code with nothing written.
///
/// # Safety
/// As for [`pam_arm7_fault`]; `out` must be null or point to `K` writable
/// floats.
unsafe fn report_into<const K: usize>(
    a: *const PamArm7,
    out: *mut [f32; K],
    quantity: fn(&ArmReport<f32, PAM_ARM7_JOINTS>) -> [f32; K],
) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let value = match unsafe { checked(a) } {
        Ok(a) => quantity(&a.control().report()),
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, `K` writable floats by the contract.
    unsafe { out.write(value) };
    PAM_OK
}

/// The feed-forward torques (N m, `+q`) the last tick computed, per joint,
/// into `torque_nm` (pam-core's `ArmReport`). All NaN without
/// feed-forward, before the first tick, after [`pam_arm7_reset`] and while
/// a fault is latched. Returns [`PAM_OK`] or a negative code, with nothing
/// written.
///
/// # Safety
/// As for [`pam_arm7_fault`]; `torque_nm` must be null or point to seven
/// writable floats.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_feedforward(
    a: *const PamArm7,
    torque_nm: *mut [f32; PAM_ARM7_JOINTS],
) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { report_into(a, torque_nm, |r| r.feedforward_torque.into()) }
}

/// The disturbance observer's estimate after the last tick (N m, `+q`),
/// per joint, into `torque_nm`: `Q_dis = M q''^ + h(q, q'^) + d q'^ - Q`,
/// what the joint needed beyond its actuator's nominal torque `Q` (the
/// muscle pair's affine model at the measured angle and pressures, the
/// motor's last command); the loop subtracts it from the feed-forward.
/// All NaN without observer, before the first tick, after
/// [`pam_arm7_reset`] and while a fault is latched. Returns [`PAM_OK`] or a
/// negative code, with nothing written.
///
/// # Safety
/// As for [`pam_arm7_feedforward`].
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_disturbance(
    a: *const PamArm7,
    torque_nm: *mut [f32; PAM_ARM7_JOINTS],
) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { report_into(a, torque_nm, |r| r.disturbance_torque.into()) }
}

/// The sensorless force at the tool after the last tick (N, base frame,
/// `[Fx, Fy, Fz]`), into `force_n`: the force at `SEED003_TOOL` on link 7
/// whose joint torques `J^T f` best explain the observer's disturbance
/// estimate (damped least squares on the translational Jacobian): the
/// external force acting on the tool (what the tool pushes on feels `-f`).
/// The muscles' hysteresis, which the controller's model lacks, puts it
/// off by a few N. The force/torque sensor's reading plays no part. All NaN without observer, before the first tick,
/// after [`pam_arm7_reset`] and while a fault is latched. Returns
/// [`PAM_OK`] or a negative code, with nothing written.
///
/// # Safety
/// As for [`pam_arm7_fault`]; `force_n` must be null or point to three
/// writable floats.
#[no_mangle]
pub unsafe extern "C" fn pam_arm7_tool_force(a: *const PamArm7, force_n: *mut [f32; 3]) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { report_into(a, force_n, |r| r.tool_force.into()) }
}

/// `sizeof(PamArm7)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_arm7_size() -> usize {
    size_of::<PamArm7>()
}

/// `_Alignof(PamArm7)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_arm7_align() -> usize {
    align_of::<PamArm7>()
}
