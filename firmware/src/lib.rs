//! # pam-firmware
//!
//! The firmware proof of `pam-core`: seed 000 loops, the seed 003 arm's
//! and seed 002's polynomial controllers in `f32` as a `no_std` static
//! library with a C ABI
//! (`include/pam_firmware.h`). A C program
//! (`harness/harness.c`) links it with the system C compiler and checks
//! it; `run.sh` builds and runs both.
//!
//! * [`cascade`]: the cascade position loop (`pam_cascade_*`).
//! * [`hybrid`]: the hybrid position/force loop with its torque and force
//!   estimator (`pam_hybrid_*`).
//! * [`rig`]: a test plant, pam-core's seed 000 rig and its RK4 step
//!   (`pam_rig_*`), so that C can close those loops against it.
//! * [`arm`]: the seed 003 7-axis arm's joint loop: the decentralised
//!   cascade with an optional gravity or inverse-dynamics feed-forward,
//!   flatness-based pressure control or seed 000's PI loops, and the
//!   disturbance observer with the sensorless tool force (`pam_arm7_*`).
//! * [`arm_plant`]: a test plant for it, pam-core's seed 003 arm and its
//!   RK4 step (`pam_arm7_plant_*`).
//! * [`rst`]: the RST pole-placement controller (`pam_rst_*`).
//! * [`rls`]: on-line ARX identification by UD recursive least squares
//!   (`pam_rls_*`).
//! * [`adaptive`]: seed 002's adaptive pole-placement loop
//!   (`pam_adaptive_*`).
//! * [`task`]: seed 004's task-space PID on the EXO-UL7
//!   (`pam_task7_*`).
//!
//! What building and linking this crate proves:
//!
//! * **no_std.** This crate is `#![no_std]` and defines its own
//!   `#[panic_handler]`. If anything in the dependency graph (pam-core,
//!   nalgebra, simba, ...) pulled in `std`, std's panic handler would clash
//!   with this one and the build would fail with "duplicate lang item
//!   `panic_impl`".
//! * **Allocation-free.** There is no `#[global_allocator]`; a dependency
//!   using `alloc` would fail to link ("no global memory allocator found").
//! * **Panic-never.** In the release build the panic handler calls a symbol
//!   that is defined nowhere (see [`panic`]). The handler is reachable only
//!   if some panic path (a bounds check, an `unwrap`, an assertion, a float
//!   `clamp` with possibly unordered bounds, ...) survived optimisation, and
//!   only then does the linker need the symbol. So a C program that links
//!   the release library (`run.sh` links the whole library object, no
//!   `--gc-sections`) proves that no code reachable from the C entry points
//!   can panic.
//!
//! Every object lives inline in a handle the C caller allocates
//! (statically, typically): no heap, no globals.
#![no_std]
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs, clippy::undocumented_unsafe_blocks)]

use pam_core::pipeline::{Actuation, Fault, Loop, Measurements, MusclePair, SafeState};

pub mod adaptive;
pub mod arm;
pub mod arm_plant;
pub mod cascade;
pub mod hybrid;
pub mod rig;
pub mod rls;
pub mod rst;
pub mod task;

// Every handle type has its own magic word, so that a handle passed as
// another type reads as not initialised (firmware/README.md).
const _: () = {
    let words = [
        adaptive::MAGIC_INIT,
        arm::MAGIC_INIT,
        arm_plant::MAGIC_INIT,
        cascade::MAGIC_INIT,
        hybrid::MAGIC_INIT,
        rig::MAGIC_INIT,
        rls::MAGIC_INIT,
        rst::MAGIC_INIT,
        task::MAGIC_INIT,
    ];
    let mut i = 0;
    while i < words.len() {
        let mut j = i + 1;
        while j < words.len() {
            assert!(words[i] != words[j], "two handle types share a magic word");
            j += 1;
        }
        i += 1;
    }
};

pub use adaptive::{PAM_ADAPTIVE_ALIGN, PAM_ADAPTIVE_PARAMS, PAM_ADAPTIVE_SIZE};
pub use arm::{
    PamArm7Options, PAM_ARM7_ALIGN, PAM_ARM7_JOINTS, PAM_ARM7_SIZE, PAM_FEEDFORWARD_FULL,
    PAM_FEEDFORWARD_GRAVITY, PAM_FEEDFORWARD_NONE, PAM_PRESSURE_FLATNESS, PAM_PRESSURE_PI,
};
pub use arm_plant::{
    PAM_ARM7_MAX_SUBSTEPS, PAM_ARM7_PLANT_ALIGN, PAM_ARM7_PLANT_SIZE, PAM_ARM7_STATES,
};
pub use cascade::{PamCascadeOptions, PAM_CASCADE_ALIGN, PAM_CASCADE_SIZE};
pub use hybrid::{
    PamHybridOptions, PAM_HYBRID_ALIGN, PAM_HYBRID_SIZE, PAM_MODE_FORCE, PAM_MODE_POSITION,
};
pub use rig::{PAM_RIG_ALIGN, PAM_RIG_MAX_SUBSTEPS, PAM_RIG_SIZE, PAM_RIG_STATES};
pub use rls::{PAM_RLS_ALIGN, PAM_RLS_MAX_HISTORY, PAM_RLS_MAX_PARAMS, PAM_RLS_SIZE};
pub use rst::{PAM_RST_ALIGN, PAM_RST_CAPACITY, PAM_RST_SIZE};
pub use task::{PamTask7Options, PAM_TASK7_ALIGN, PAM_TASK7_JOINTS, PAM_TASK7_SIZE};

/// Success.
pub const PAM_OK: i32 = 0;
/// A pointer argument was null or not aligned for its type.
pub const PAM_ERR_BAD_POINTER: i32 = -1;
/// The handle was never initialised, or its last init failed.
pub const PAM_ERR_NOT_INITIALIZED: i32 = -2;
/// The sample time is NaN, infinite, zero or negative.
pub const PAM_ERR_INVALID_TS: i32 = -3;
/// pam-core rejected the loop configuration for another reason.
pub const PAM_ERR_CONFIG: i32 = -4;
/// Another argument is NaN, infinite or out of its range.
pub const PAM_ERR_INVALID_ARG: i32 = -5;
/// Holding the safe command: a measurement was NaN or infinite.
pub const PAM_FAULT_NONFINITE_MEASUREMENT: i32 = 1;
/// Holding the safe command: the set-point was NaN or infinite.
pub const PAM_FAULT_NONFINITE_SETPOINT: i32 = 2;
/// Holding the safe command: the controller computed a non-finite command.
pub const PAM_FAULT_NONFINITE_COMMAND: i32 = 3;
/// Holding the safe command: a reading was finite but beyond any sensor's
/// range.
pub const PAM_FAULT_MEASUREMENT_OUT_OF_RANGE: i32 = 4;
/// Holding the safe command: an angle moved more in one tick than a joint
/// at the plausible speed can.
pub const PAM_FAULT_ANGLE_JUMP: i32 = 5;
/// Holding the safe command: the valves sat at a rail while the angle
/// stayed within one encoder quantum (a frozen encoder).
pub const PAM_FAULT_FROZEN_SENSOR: i32 = 6;

/// `safe_state` of the options structs: both valves at their null, 5 V
/// (`SafeState::HoldClosed`; the valves leak, so a loaded arm sags).
pub const PAM_SAFE_HOLD_CLOSED: i32 = 0;
/// `safe_state`: both valves to exhaust, 0 V (`SafeState::Vent`).
pub const PAM_SAFE_VENT: i32 = 1;
/// `safe_state`: the pressure loops keep tracking the last good references
/// while the pressure readings are valid, else hold closed
/// (`SafeState::HoldPressure`, pam-core's default).
pub const PAM_SAFE_HOLD_PRESSURE: i32 = 2;

/// The [`SafeState`] of a `PAM_SAFE_*` flag, `None` for an unknown one.
fn safe_state(flag: i32) -> Option<SafeState> {
    match flag {
        PAM_SAFE_HOLD_CLOSED => Some(SafeState::HoldClosed),
        PAM_SAFE_VENT => Some(SafeState::Vent),
        PAM_SAFE_HOLD_PRESSURE => Some(SafeState::HoldPressure),
        _ => None,
    }
}

/// The `PAM_SAFE_*` flag of a [`SafeState`] (the options' defaults are
/// pam-core's presets').
fn safe_state_flag(state: SafeState) -> i32 {
    match state {
        SafeState::HoldClosed => PAM_SAFE_HOLD_CLOSED,
        SafeState::Vent => PAM_SAFE_VENT,
        SafeState::HoldPressure => PAM_SAFE_HOLD_PRESSURE,
    }
}

/// The fault code of a latched [`Fault`], `PAM_OK` when there is none.
fn fault_code(fault: Option<Fault>) -> i32 {
    match fault {
        None => PAM_OK,
        Some(Fault::NonFiniteMeasurement) => PAM_FAULT_NONFINITE_MEASUREMENT,
        Some(Fault::NonFiniteSetpoint) => PAM_FAULT_NONFINITE_SETPOINT,
        Some(Fault::NonFiniteCommand) => PAM_FAULT_NONFINITE_COMMAND,
        Some(Fault::MeasurementOutOfRange) => PAM_FAULT_MEASUREMENT_OUT_OF_RANGE,
        Some(Fault::AngleJump) => PAM_FAULT_ANGLE_JUMP,
        Some(Fault::FrozenSensor) => PAM_FAULT_FROZEN_SENSOR,
    }
}

/// The fault one sample of a scalar loop (the RST and the adaptive loop)
/// latches, as the safety gate orders it: a NaN or infinite measurement
/// first, then the reference.
fn sample_fault(reference: f32, measurement: f32) -> Option<Fault> {
    if !measurement.is_finite() {
        Some(Fault::NonFiniteMeasurement)
    } else if !reference.is_finite() {
        Some(Fault::NonFiniteSetpoint)
    } else {
        None
    }
}

/// Writes `value` to `out` (an options struct's defaults): [`PAM_OK`], or
/// [`PAM_ERR_BAD_POINTER`] for a null or misaligned `out`, with nothing
/// written.
///
/// # Safety
/// `out` must be null or point to a writable `T`.
unsafe fn write_out<T>(out: *mut T, value: T) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: non-null, aligned, writable by the contract; a raw write.
    unsafe { out.write(value) };
    PAM_OK
}

/// A handle of a scalar sampled law (the RST controller, the adaptive
/// loop): one reference and one measurement in, one command out, a latched
/// fault code and the command held while it is latched. Its C entries
/// step, preset, reset and read the fault through [`scalar_step`],
/// [`scalar_preset`], [`scalar_reset`] and [`scalar_fault`].
trait ScalarLaw: Handle {
    /// The latched `PAM_FAULT_*` code (`PAM_OK` while running).
    fn fault_mut(&mut self) -> &mut i32;
    fn fault(&self) -> i32;
    /// The command while a fault is latched.
    fn safe_command(&self) -> f32;
    /// The law's own sample (no fault latched).
    fn step_law(&mut self, reference: f32, measurement: f32) -> f32;
    /// The law's bumpless preset to the command `u`.
    fn preset_law(&mut self, u: f32) -> Result<(), pam_core::Error>;
    /// The law's reset (histories cleared).
    fn reset_law(&mut self);
}

/// One sample of `h`: latches [`sample_fault`]'s fault, writes the law's
/// command (or the safe command while a fault is latched) to `command`,
/// returns the latched fault or a negative code for a bad pointer.
///
/// # Safety
/// `h` must be null or point to a handle that is zero-filled or was passed
/// to its init function; `command` null or writable; nothing else may
/// access `*h` during the call.
unsafe fn scalar_step<H: ScalarLaw>(h: *mut H, r: f32, y: f32, command: *mut f32) -> i32 {
    if !usable(command) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let h = match unsafe { checked_mut(h) } {
        Ok(h) => h,
        Err(code) => return code,
    };
    if h.fault() == PAM_OK {
        *h.fault_mut() = fault_code(sample_fault(r, y));
    }
    let u = if h.fault() == PAM_OK {
        h.step_law(r, y)
    } else {
        h.safe_command()
    };
    // SAFETY: non-null, aligned, writable by the contract; a raw write.
    unsafe { command.write(u) };
    h.fault()
}

/// Bumpless start of `h` at the command `u`; a latched fault stays.
/// [`PAM_OK`], [`PAM_ERR_INVALID_ARG`] for a NaN or infinite `u` (nothing
/// changed), or a negative code for a bad or uninitialised `h`.
///
/// # Safety
/// As for [`scalar_step`].
unsafe fn scalar_preset<H: ScalarLaw>(h: *mut H, u: f32) -> i32 {
    // SAFETY: forwarded from this function's contract.
    let h = match unsafe { checked_mut(h) } {
        Ok(h) => h,
        Err(code) => return code,
    };
    match h.preset_law(u) {
        Ok(()) => PAM_OK,
        Err(_) => PAM_ERR_INVALID_ARG,
    }
}

/// Resets `h`'s law and clears its latched fault.
///
/// # Safety
/// As for [`scalar_step`].
unsafe fn scalar_reset<H: ScalarLaw>(h: *mut H) -> i32 {
    // SAFETY: forwarded from this function's contract.
    let h = match unsafe { checked_mut(h) } {
        Ok(h) => h,
        Err(code) => return code,
    };
    h.reset_law();
    *h.fault_mut() = PAM_OK;
    PAM_OK
}

/// `h`'s latched fault, or a negative code for a bad or uninitialised `h`.
///
/// # Safety
/// As for [`scalar_step`], except that `*h` is only read.
unsafe fn scalar_fault<H: ScalarLaw>(h: *const H) -> i32 {
    // SAFETY: forwarded from this function's contract.
    match unsafe { checked(h) } {
        Ok(h) => h.fault(),
        Err(code) => code,
    }
}

/// The `len` floats at `p` (a C array), or the code to return: a null or
/// misaligned `p` is [`PAM_ERR_BAD_POINTER`], a length of 0 or above `max`
/// [`PAM_ERR_INVALID_ARG`].
///
/// # Safety
/// `p`, if non-null and aligned, must point to `len` readable floats that
/// nothing mutates while the slice lives.
unsafe fn c_array<'a>(p: *const f32, len: usize, max: usize) -> Result<&'a [f32], i32> {
    if !usable(p) {
        return Err(PAM_ERR_BAD_POINTER);
    }
    if len == 0 || len > max {
        return Err(PAM_ERR_INVALID_ARG);
    }
    // SAFETY: non-null and aligned (checked), `len` readable floats by the
    // contract; `len <= max` keeps the size far below `isize::MAX`.
    Ok(unsafe { core::slice::from_raw_parts(p, len) })
}

/// One tick of `control`: writes the valve commands (V) through
/// `valve_up_v` and `valve_down_v` and returns the fault code with the
/// pressure references the tick commanded (Pa).
///
/// # Safety
/// Both pointers must be [`usable`] and point to writable `float`s; they
/// may alias each other (raw writes, no `&mut`).
unsafe fn tick_into<
    L: Loop<f32, Setpoint = f32, Measurements = Measurements<f32>, Command = Actuation<f32>>,
>(
    control: &mut L,
    setpoint_rad: f32,
    meas: &Measurements<f32>,
    valve_up_v: *mut f32,
    valve_down_v: *mut f32,
) -> (i32, MusclePair<f32>) {
    let out = control.tick(setpoint_rad, meas);
    // SAFETY: forwarded from this function's contract.
    unsafe {
        valve_up_v.write(out.valve.up);
        valve_down_v.write(out.valve.down);
    }
    (fault_code(control.fault()), out.pressure_ref)
}

/// True when `p` may be dereferenced as far as we can check: not null and
/// aligned for `T`. Anything beyond that (the pointee is live memory of the
/// right size) is the caller's contract.
fn usable<T>(p: *const T) -> bool {
    !p.is_null() && p.is_aligned()
}

/// A handle the C caller allocates: a `#[repr(C)]` struct whose first
/// field is a `u32` that reads [`Handle::MAGIC`] exactly when the rest
/// holds a built object.
///
/// # Safety
/// Implementors must be `#[repr(C)]` with a `u32` magic word at offset 0,
/// valid for any initialised bytes while the magic word is not `MAGIC`
/// (plain data and byte-array unions), and set the magic word to `MAGIC`
/// only in the same write that stores a built object.
unsafe trait Handle {
    /// The magic word of an initialised handle (distinct per type, so a
    /// handle of one kind passed where another is expected is refused).
    const MAGIC: u32;
}

/// The initialised handle behind `h`, or the error code to return.
///
/// # Safety
/// `h`, if it is non-null and aligned, must point to readable memory of
/// `size_of::<H>()` bytes that is either zero-filled or was passed to the
/// handle's init function (and not written to since by anything else),
/// and nothing may mutate it while the returned reference is live.
unsafe fn checked<'a, H: Handle>(h: *const H) -> Result<&'a H, i32> {
    if !usable(h) {
        return Err(PAM_ERR_BAD_POINTER);
    }
    // SAFETY: `h` is non-null and aligned (so is its first field, a u32 at
    // offset 0, by the `Handle` contract), and points to readable memory
    // by this function's contract. Only the magic word is read, without a
    // reference to the possibly not-yet-built rest.
    let magic = unsafe { h.cast::<u32>().read() };
    if magic != H::MAGIC {
        return Err(PAM_ERR_NOT_INITIALIZED);
    }
    // SAFETY: the magic word says the handle holds a built object (Handle
    // contract); no one mutates it while the reference lives.
    Ok(unsafe { &*h })
}

/// [`checked`], mutably.
///
/// # Safety
/// As for [`checked`], and no other reference to `*h` may be live.
unsafe fn checked_mut<'a, H: Handle>(h: *mut H) -> Result<&'a mut H, i32> {
    // SAFETY: forwarded from this function's contract.
    unsafe { checked(h) }?;
    // SAFETY: `checked` found `h` non-null, aligned and initialised; the
    // contract makes this the only live reference.
    Ok(unsafe { &mut *h })
}

/// Marks the handle behind `out` as not initialised (after a failed init).
///
/// # Safety
/// `out` must be non-null, aligned and point to writable memory of
/// `size_of::<H>()` bytes that nothing else accesses during the call.
unsafe fn invalidate<H: Handle>(out: *mut H) {
    // SAFETY: by the contract and the `Handle` layout (a u32 at offset 0);
    // only the magic word is written, through a raw pointer (no reference
    // to the possibly uninitialised struct).
    unsafe { out.cast::<u32>().write(0) };
}

/// Release build: the panic-never check.
///
/// `pam_firmware_panic_is_reachable` is declared here and defined nowhere.
/// With fat LTO and `opt-level = 3`, every panic the optimiser can prove
/// impossible is deleted together with its call of this handler. If one
/// survives, the handler is reachable from an exported function, and the
/// linker fails with
/// "undefined reference to `pam_firmware_panic_is_reachable`". The C
/// harness link is therefore a static proof that the C entry points never
/// panic. (A real firmware would reset the MCU here; this crate refuses to
/// need one.)
#[cfg(not(debug_assertions))]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    extern "C" {
        fn pam_firmware_panic_is_reachable() -> !;
    }
    // SAFETY: never executed: any build in which this call is reachable
    // fails to link, because the symbol does not exist.
    unsafe { pam_firmware_panic_is_reachable() }
}

/// Debug build: without optimisation, bounds and overflow checks are not
/// removed, so the panic-never trick would always fail to link. Park the
/// core instead, which a watchdog would then reset.
#[cfg(debug_assertions)]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
