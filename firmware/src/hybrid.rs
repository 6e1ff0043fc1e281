//! The seed 000 hybrid position/force loop (section 5, Fig. 5) behind
//! `pam_hybrid_*`:
//! `HybridConfig::<f32, Dmsp20<f32>, PulleyGeometry<f32>>::seed000(
//! HybridEstimatorConfig::seed000(RigModel::new(ArmConfig::seed000(tip_mass),
//! Dmsp20::new(0.2), PulleyGeometry::seed000(), 0.367)))`, with the sample
//! time and the force set-point schedule given at init. The loop is stored
//! inline in [`PamHybrid`], which the C caller allocates.
//!
//! The force set-point is a two-step time schedule on the loop's own clock
//! (`f1` from time zero, `f2` from `t_switch`), fixed when the loop is
//! built: pam-core keeps the built loop's schedule private, so changing it
//! means a new init (see `firmware/README.md`).

use core::mem::{align_of, size_of};

use pam_core::control::hybrid::{HybridConfig, HybridLoop, Mode};
use pam_core::estimate::estimator::{HybridEstimatorConfig, RigModel};
use pam_core::pipeline::{Loop, Measurements};
use pam_core::plant::muscle::Dmsp20;
use pam_core::plant::rig::PulleyGeometry;
use pam_core::sim::setpoint::Setpoint;

use crate::{
    checked, checked_mut, fault_code, invalidate, safe_state, safe_state_flag, tick_into, usable,
    write_out, Handle, PAM_ERR_BAD_POINTER, PAM_ERR_CONFIG, PAM_ERR_INVALID_ARG,
    PAM_ERR_INVALID_TS, PAM_OK, PAM_SAFE_HOLD_CLOSED,
};

/// `sizeof(PamHybrid)` as the C header spells it (`PAM_HYBRID_SIZE`).
pub const PAM_HYBRID_SIZE: usize = 1024;
/// `_Alignof(PamHybrid)` as the C header spells it (`PAM_HYBRID_ALIGN`).
pub const PAM_HYBRID_ALIGN: usize = 8;

/// [`pam_hybrid_mode`]: the position cascade drives the muscles.
pub const PAM_MODE_POSITION: i32 = 0;
/// [`pam_hybrid_mode`]: the scheduled force PID drives the muscles.
pub const PAM_MODE_FORCE: i32 = 1;

/// Seed 000 section 7's force set-point, [`pam_hybrid_init`]'s schedule:
/// 30 N from the start, 50 N from 5 s (as `HybridConfig::seed000`).
const SEED000_FORCE: (f32, f32, f32) = (30.0, 5.0, 50.0);

/// Bytes reserved for the loop: the size minus the four 32-bit header words.
const STORAGE_BYTES: usize = PAM_HYBRID_SIZE - 16;

/// Written by a successful init ("PAMH").
pub(crate) const MAGIC_INIT: u32 = 0x5041_4D48;

type Hybrid = HybridLoop<f32, Dmsp20<f32>, PulleyGeometry<f32>>;

// As for the cascade: the header hard-codes size and alignment.
const _: () = assert!(size_of::<Hybrid>() <= STORAGE_BYTES);
const _: () = assert!(align_of::<Hybrid>() <= PAM_HYBRID_ALIGN);
const _: () = assert!(size_of::<PamHybrid>() == PAM_HYBRID_SIZE);
const _: () = assert!(align_of::<PamHybrid>() == PAM_HYBRID_ALIGN);
const _: () = assert!(size_of::<PamHybridReport>() == 28);
const _: () = assert!(size_of::<PamHybridOptions>() == 24);

/// Storage for one hybrid loop, allocated by the caller; opaque to C.
/// Zero-filled storage reads as not initialised.
#[repr(C, align(8))]
pub struct PamHybrid {
    /// [`MAGIC_INIT`] once `storage.hybrid` holds a built loop.
    magic: u32,
    /// Pressure references (Pa) of the last tick, for diagnostics.
    last_ref_up: f32,
    last_ref_down: f32,
    _reserved: u32,
    storage: Storage,
}

/// The loop, padded to a fixed size (see the cascade's `Storage`).
#[repr(C)]
union Storage {
    _reserve: [u8; STORAGE_BYTES],
    hybrid: Hybrid,
}

// SAFETY: `repr(C)`, `magic: u32` first; every other field is plain data
// or a union with a byte array, valid for any initialised bytes; only
// `build_into` sets the magic word, in the write that stores the loop.
unsafe impl Handle for PamHybrid {
    const MAGIC: u32 = MAGIC_INIT;
}

impl PamHybrid {
    /// The loop.
    fn hybrid(&self) -> &Hybrid {
        // SAFETY: a `PamHybrid` is only handed out by `checked`, which
        // checks `magic == MAGIC_INIT`; `build_into` sets that only in the
        // same write that stores a built loop in `storage.hybrid`.
        unsafe { &self.storage.hybrid }
    }
    /// The loop, mutably.
    fn hybrid_mut(&mut self) -> &mut Hybrid {
        // SAFETY: as in `hybrid`.
        unsafe { &mut self.storage.hybrid }
    }
}

/// What the loop estimated in its last tick (`pam_core::pipeline::Report`
/// plus the mode). Torques in N*m in the lifting sense, forces in N
/// (positive pushing toward the lower stop).
#[repr(C)]
#[derive(Copy, Clone, Debug)]
pub struct PamHybridReport {
    /// `tau_pres`, eq. (4).
    pub torque_pressure_nm: f32,
    /// `tau_newt`, eq. (5).
    pub torque_newton_nm: f32,
    /// The hybrid torque estimate the loop uses.
    pub torque_estimate_nm: f32,
    /// Tip force estimate, eq. (6).
    pub force_estimate_n: f32,
    /// Force reference tracked; NaN in position mode.
    pub force_reference_n: f32,
    /// 1 while the contact observer says contact, else 0.
    pub contact: i32,
    /// [`PAM_MODE_POSITION`] or [`PAM_MODE_FORCE`].
    pub mode: i32,
}

/// How [`pam_hybrid_init_options`] builds the loop;
/// [`pam_hybrid_options_default`] fills in seed 000's.
#[repr(C)]
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PamHybridOptions {
    /// Sample time (s), finite and positive, up to about 15.9 ms (the
    /// estimator's differentiator); seed 000's is 0.002.
    pub ts_s: f32,
    /// The tip mass the estimator assumes (kg), finite and `>= 0`.
    pub tip_mass_kg: f32,
    /// The force set-point (N) from time zero, finite.
    pub force_1_n: f32,
    /// When `force_2_n` takes over (s, loop clock), `>= 0`; `INFINITY`
    /// keeps `force_1_n`.
    pub t_switch_s: f32,
    /// The force set-point (N) from `t_switch_s`, finite.
    pub force_2_n: f32,
    /// What the loop commands while a fault is latched: `PAM_SAFE_*`.
    pub safe_state: i32,
}

impl PamHybridOptions {
    /// Seed 000: 2 ms, 3 kg at the tip (the seed 000 rig's presets), 30 N
    /// then 50 N from 5 s, `CascadeConfig::seed000()`'s safe state (hold
    /// pressure).
    fn seed000() -> Self {
        let (f1, t, f2) = SEED000_FORCE;
        let c = pam_core::control::cascade::CascadeConfig::<f32>::seed000();
        PamHybridOptions {
            ts_s: c.ts,
            tip_mass_kg: 3.0,
            force_1_n: f1,
            t_switch_s: t,
            force_2_n: f2,
            safe_state: safe_state_flag(c.safe_state),
        }
    }
}

/// The configured loop, or the code to return.
fn build(o: &PamHybridOptions) -> Result<Hybrid, i32> {
    let ts = o.ts_s;
    if !(ts.is_finite() && ts > 0.0) {
        return Err(PAM_ERR_INVALID_TS);
    }
    let hold = safe_state(o.safe_state).ok_or(PAM_ERR_INVALID_ARG)?;
    let config = || -> Result<Hybrid, pam_core::Error> {
        let model = RigModel::seed000(o.tip_mass_kg)?;
        let mut c = HybridConfig::seed000(HybridEstimatorConfig::seed000(model))?;
        c.cascade.safe_state = hold;
        // One sample time everywhere (build() checks they agree).
        c.cascade.ts = ts;
        c.estimator.differentiator.ts = ts;
        c.force.ts = ts;
        let first = Setpoint::new(o.force_1_n, ts)?;
        pam_core::error::finite("force_setpoint", o.force_2_n)?;
        c.force_setpoint = if o.t_switch_s == f32::INFINITY {
            first
        } else {
            first.then_at(o.t_switch_s, o.force_2_n)?
        };
        c.build()
    };
    config().map_err(|_| PAM_ERR_CONFIG)
}

/// Builds into `out`, or marks it not initialised.
///
/// # Safety
/// As for [`pam_hybrid_init`].
unsafe fn build_into(out: *mut PamHybrid, built: Result<Hybrid, i32>, p0: f32) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    match built {
        Ok(hybrid) => {
            // SAFETY: `out` is non-null and aligned, and by the contract
            // points to writable memory of the right size. `write` neither
            // reads nor drops the old contents. Magic and loop are stored
            // in one write.
            unsafe {
                out.write(PamHybrid {
                    magic: MAGIC_INIT,
                    last_ref_up: p0,
                    last_ref_down: p0,
                    _reserved: 0,
                    storage: Storage { hybrid },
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

/// Mean pressure `P0` of the seed 000 cascade (Pa), the references right
/// after init.
fn mean_pressure_pa() -> f32 {
    pam_core::control::cascade::CascadeConfig::<f32>::seed000().mean_pressure_bar * 1.0e5
}

/// Builds the seed 000 hybrid loop with sample time `ts_s` (s) and the
/// estimator believing in `tip_mass_kg` (kg) at the tip, with seed 000's
/// force set-point (30 N, 50 N from 5 s), into `*out`, holding closed
/// while faulted: [`pam_hybrid_init_options`] with
/// `{ts_s, tip_mass_kg, 30, 5, 50, PAM_SAFE_HOLD_CLOSED}`.
///
/// Returns [`PAM_OK`], [`PAM_ERR_BAD_POINTER`], [`PAM_ERR_INVALID_TS`]
/// unless `ts_s` is finite and positive, or [`PAM_ERR_CONFIG`] (a negative
/// or non-finite tip mass, a sample time the estimator's differentiator
/// cannot run at, above about 15.9 ms). On failure `*out` is marked not
/// initialised (if the pointer is usable).
///
/// # Safety
/// `out` must be null or point to writable memory of `PAM_HYBRID_SIZE`
/// bytes that nothing else accesses during the call. Its previous contents
/// do not matter.
#[no_mangle]
pub unsafe extern "C" fn pam_hybrid_init(out: *mut PamHybrid, ts_s: f32, tip_mass_kg: f32) -> i32 {
    let (f1, t, f2) = SEED000_FORCE;
    // SAFETY: forwarded from this function's contract.
    unsafe { pam_hybrid_init_force(out, ts_s, tip_mass_kg, f1, t, f2) }
}

/// As [`pam_hybrid_init`], with the force set-point `f1_n` (N) from time
/// zero and `f2_n` from `t_switch_s` (s, on the loop's clock: ticks since
/// init or reset). `t_switch_s = INFINITY` gives the constant `f1_n`.
/// The force reference moves toward the set-point at 100 N/s at most.
///
/// Returns as [`pam_hybrid_init`]; [`PAM_ERR_CONFIG`] also for a
/// non-finite force or a NaN or negative switch time.
///
/// # Safety
/// As for [`pam_hybrid_init`].
#[no_mangle]
pub unsafe extern "C" fn pam_hybrid_init_force(
    out: *mut PamHybrid,
    ts_s: f32,
    tip_mass_kg: f32,
    f1_n: f32,
    t_switch_s: f32,
    f2_n: f32,
) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    let options = PamHybridOptions {
        ts_s,
        tip_mass_kg,
        force_1_n: f1_n,
        t_switch_s,
        force_2_n: f2_n,
        safe_state: PAM_SAFE_HOLD_CLOSED,
    };
    // SAFETY: forwarded from this function's contract.
    unsafe { build_into(out, build(&options), mean_pressure_pa()) }
}

/// Builds the seed 000 hybrid loop as `*options` says: the sample time,
/// the tip mass, the two-step force set-point and the safe state, what the
/// loop commands while a fault is latched (`PAM_SAFE_*`, docs/safety.md).
///
/// Returns as [`pam_hybrid_init_force`]; [`PAM_ERR_BAD_POINTER`] also for
/// a null or misaligned `options`, [`PAM_ERR_INVALID_ARG`] for an unknown
/// safe state.
///
/// # Safety
/// `out` as for [`pam_hybrid_init`]; `options` must be null or point to a
/// readable `PamHybridOptions`.
#[no_mangle]
pub unsafe extern "C" fn pam_hybrid_init_options(
    out: *mut PamHybrid,
    options: *const PamHybridOptions,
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
    // SAFETY: forwarded from this function's contract.
    unsafe { build_into(out, built, mean_pressure_pa()) }
}

/// Seed 000's options into `*out`: `ts_s` 0.002, `tip_mass_kg` 3, 30 N,
/// 50 N from 5 s, [`PAM_SAFE_HOLD_PRESSURE`](crate::PAM_SAFE_HOLD_PRESSURE)
/// (pam-core's default safe state). Returns [`PAM_OK`] or
/// [`PAM_ERR_BAD_POINTER`], with nothing written.
///
/// # Safety
/// `out` must be null or point to a writable `PamHybridOptions`.
#[no_mangle]
pub unsafe extern "C" fn pam_hybrid_options_default(out: *mut PamHybridOptions) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { write_out(out, PamHybridOptions::seed000()) }
}

/// Bumpless start: the position PID outputs the pressure difference
/// `dp_pa` (Pa, `P_down - P_up` over two, eq. 7) for zero error, e.g. the
/// one that holds the arm at rest where it starts. Call it after init or
/// reset, before the first tick.
///
/// Returns [`PAM_OK`], [`PAM_ERR_INVALID_ARG`] for a non-finite `dp_pa`
/// (nothing changed), or a negative code for a bad or uninitialised `h`.
///
/// # Safety
/// `h` must be null or point to a `PamHybrid` that is zero-filled or was
/// passed to an init function; nothing else may access `*h` during the
/// call.
#[no_mangle]
pub unsafe extern "C" fn pam_hybrid_preset(h: *mut PamHybrid, dp_pa: f32) -> i32 {
    // SAFETY: forwarded from this function's contract.
    let h = match unsafe { checked_mut(h) } {
        Ok(h) => h,
        Err(code) => return code,
    };
    if !dp_pa.is_finite() {
        return PAM_ERR_INVALID_ARG;
    }
    match h.hybrid_mut().preset_pressure_difference(dp_pa) {
        Ok(()) => PAM_OK,
        Err(_) => PAM_ERR_INVALID_ARG,
    }
}

/// Replaces the force set-point with a constant `force_n` (N) from the
/// next tick; the force reference moves to it at 100 N/s, as at an impact.
///
/// Returns [`PAM_OK`], [`PAM_ERR_INVALID_ARG`] for a non-finite force
/// (nothing changed), or a negative code for a bad or uninitialised `h`.
///
/// # Safety
/// As for [`pam_hybrid_preset`].
#[no_mangle]
pub unsafe extern "C" fn pam_hybrid_set_force(h: *mut PamHybrid, force_n: f32) -> i32 {
    // SAFETY: forwarded from this function's contract.
    let h = match unsafe { checked_mut(h) } {
        Ok(h) => h,
        Err(code) => return code,
    };
    let hybrid = h.hybrid_mut();
    let schedule = match Setpoint::new(force_n, Loop::sample_time(hybrid)) {
        Ok(s) => s,
        Err(_) => return PAM_ERR_INVALID_ARG,
    };
    match hybrid.set_force_setpoint(schedule) {
        Ok(()) => PAM_OK,
        Err(_) => PAM_ERR_INVALID_ARG,
    }
}

/// One tick: angle set-point and joint angle (rad), gauge pressures of the
/// upper and lower muscle (Pa) and the load cell (N) in; valve command
/// voltages (V, 0..10, 5 = closed) out. The loop estimates the contact
/// force itself (eq. 4-6); the load cell reading only has to be finite.
///
/// Returns [`PAM_OK`]; or a positive `PAM_FAULT_*` code when the loop is
/// holding its safe state (both valves at 5 V with the init functions but
/// [`pam_hybrid_init_options`]), latched by a NaN or
/// infinite input or command until [`pam_hybrid_reset`]; or a negative
/// code, with nothing written and the loop not advanced, for a bad pointer
/// or an uninitialised `h`.
///
/// # Safety
/// `h` as for [`pam_hybrid_preset`]; `valve_up_v` and `valve_down_v` must
/// be null or point to writable `float`s.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn pam_hybrid_step(
    h: *mut PamHybrid,
    angle_setpoint_rad: f32,
    angle_rad: f32,
    pressure_up_pa: f32,
    pressure_down_pa: f32,
    contact_force_n: f32,
    valve_up_v: *mut f32,
    valve_down_v: *mut f32,
) -> i32 {
    if !usable(valve_up_v) || !usable(valve_down_v) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let h = match unsafe { checked_mut(h) } {
        Ok(h) => h,
        Err(code) => return code,
    };
    let meas = Measurements {
        angle: angle_rad,
        pressure_up: pressure_up_pa,
        pressure_down: pressure_down_pa,
        contact_force: contact_force_n,
    };
    // SAFETY: both pointers are usable (checked above) and by the contract
    // point to writable floats.
    let (code, refs) = unsafe {
        tick_into(
            h.hybrid_mut(),
            angle_setpoint_rad,
            &meas,
            valve_up_v,
            valve_down_v,
        )
    };
    h.last_ref_up = refs.up;
    h.last_ref_down = refs.down;
    code
}

/// Clears the loop's state (controllers, estimator, the force schedule's
/// clock, position mode) and any latched fault; the configuration stays.
/// The preset is cleared too: call [`pam_hybrid_preset`] again.
/// Returns [`PAM_OK`] or a negative code.
///
/// # Safety
/// As for [`pam_hybrid_preset`].
#[no_mangle]
pub unsafe extern "C" fn pam_hybrid_reset(h: *mut PamHybrid) -> i32 {
    // SAFETY: forwarded from this function's contract.
    let h = match unsafe { checked_mut(h) } {
        Ok(h) => h,
        Err(code) => return code,
    };
    h.hybrid_mut().reset();
    PAM_OK
}

/// The latched fault: [`PAM_OK`], a positive `PAM_FAULT_*` code, or a
/// negative code for a bad pointer or an uninitialised `h`.
///
/// # Safety
/// As for [`pam_hybrid_preset`], except that `*h` is only read.
#[no_mangle]
pub unsafe extern "C" fn pam_hybrid_fault(h: *const PamHybrid) -> i32 {
    // SAFETY: forwarded from this function's contract.
    match unsafe { checked(h) } {
        Ok(h) => fault_code(h.hybrid().fault()),
        Err(code) => code,
    }
}

/// The controller in charge: [`PAM_MODE_POSITION`] (0) or
/// [`PAM_MODE_FORCE`] (1), or a negative code.
///
/// # Safety
/// As for [`pam_hybrid_fault`].
#[no_mangle]
pub unsafe extern "C" fn pam_hybrid_mode(h: *const PamHybrid) -> i32 {
    // SAFETY: forwarded from this function's contract.
    match unsafe { checked(h) } {
        Ok(h) => mode_code(h.hybrid().supervisor().mode()),
        Err(code) => code,
    }
}

fn mode_code(mode: Mode) -> i32 {
    match mode {
        Mode::Position => PAM_MODE_POSITION,
        Mode::Force => PAM_MODE_FORCE,
    }
}

/// The estimates of the last tick into `*out` (NaN estimates before the
/// first tick; `force_reference_n` is NaN in position mode). Returns
/// [`PAM_OK`] or a negative code, with nothing written.
///
/// # Safety
/// As for [`pam_hybrid_fault`]; `out` must be null or point to a writable
/// `PamHybridReport`.
#[no_mangle]
pub unsafe extern "C" fn pam_hybrid_report(h: *const PamHybrid, out: *mut PamHybridReport) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let report = match unsafe { checked(h) } {
        Ok(h) => {
            let l = h.hybrid();
            let r = l.report();
            PamHybridReport {
                torque_pressure_nm: r.torque_pressure,
                torque_newton_nm: r.torque_newton,
                torque_estimate_nm: r.torque_estimate,
                force_estimate_n: r.force_estimate,
                force_reference_n: r.force_reference,
                contact: i32::from(r.contact),
                mode: mode_code(l.supervisor().mode()),
            }
        }
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, writable by the contract; a raw write.
    unsafe { out.write(report) };
    PAM_OK
}

/// The gauge pressure references (Pa) of the last tick (3 bar after
/// init). Returns [`PAM_OK`] or a negative code, with nothing written.
///
/// # Safety
/// As for [`pam_hybrid_fault`]; `up_pa` and `down_pa` must be null or
/// point to writable `float`s.
#[no_mangle]
pub unsafe extern "C" fn pam_hybrid_pressure_refs(
    h: *const PamHybrid,
    up_pa: *mut f32,
    down_pa: *mut f32,
) -> i32 {
    if !usable(up_pa) || !usable(down_pa) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let (up, down) = match unsafe { checked(h) } {
        Ok(h) => (h.last_ref_up, h.last_ref_down),
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, writable by the contract; raw writes.
    unsafe {
        up_pa.write(up);
        down_pa.write(down);
    }
    PAM_OK
}

/// `sizeof(PamHybrid)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_hybrid_size() -> usize {
    size_of::<PamHybrid>()
}

/// `_Alignof(PamHybrid)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_hybrid_align() -> usize {
    align_of::<PamHybrid>()
}
