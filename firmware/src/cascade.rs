//! The seed 000 cascade position loop (`CascadeConfig::<f32>::seed000()`,
//! Fig. 7) behind `pam_cascade_*`. The loop is stored inline in
//! [`PamCascade`], which the C caller allocates.

use core::mem::{align_of, size_of};

use pam_core::control::cascade::{CascadeConfig, CascadePositionLoop};
use pam_core::pipeline::{Loop, Measurements};

use crate::{
    checked, checked_mut, fault_code, invalidate, safe_state, safe_state_flag, tick_into, usable,
    write_out, Handle, PAM_ERR_BAD_POINTER, PAM_ERR_CONFIG, PAM_ERR_INVALID_ARG,
    PAM_ERR_INVALID_TS, PAM_OK, PAM_SAFE_HOLD_CLOSED,
};

/// `sizeof(PamCascade)` as the C header spells it (`PAM_CASCADE_SIZE`).
pub const PAM_CASCADE_SIZE: usize = 384;
/// `_Alignof(PamCascade)` as the C header spells it (`PAM_CASCADE_ALIGN`).
pub const PAM_CASCADE_ALIGN: usize = 8;

/// Bytes reserved for the loop: the size minus the four 32-bit header words.
const STORAGE_BYTES: usize = PAM_CASCADE_SIZE - 16;

/// Written by a successful [`pam_cascade_init`] ("PAMC").
pub(crate) const MAGIC_INIT: u32 = 0x5041_4D43;

type Cascade = CascadePositionLoop<f32>;

// The C header hard-codes the size and alignment; if pam-core's loop grows
// past the reserve, or the layout drifts, the build fails here rather than
// the C side overrunning its buffer.
const _: () = assert!(size_of::<Cascade>() <= STORAGE_BYTES);
const _: () = assert!(align_of::<Cascade>() <= PAM_CASCADE_ALIGN);
const _: () = assert!(size_of::<PamCascade>() == PAM_CASCADE_SIZE);
const _: () = assert!(align_of::<PamCascade>() == PAM_CASCADE_ALIGN);
const _: () = assert!(size_of::<PamCascadeOptions>() == 8);

/// Storage for one cascade position loop, allocated by the caller.
///
/// Opaque to C (`include/pam_firmware.h` declares it as an aligned byte
/// array of the same size). Zero-initialised storage (a C `static`) reads
/// as "not initialised", so stepping it before [`pam_cascade_init`] returns
/// [`PAM_ERR_NOT_INITIALIZED`](crate::PAM_ERR_NOT_INITIALIZED) instead of running garbage.
#[repr(C, align(8))]
pub struct PamCascade {
    /// [`MAGIC_INIT`] once `storage.cascade` holds a built loop.
    magic: u32,
    /// Pressure references (Pa) of the last tick, for diagnostics.
    last_ref_up: f32,
    last_ref_down: f32,
    _reserved: u32,
    storage: Storage,
}

/// The loop, padded to a fixed size so the C ABI does not change when
/// pam-core's internal layout does.
#[repr(C)]
union Storage {
    _reserve: [u8; STORAGE_BYTES],
    cascade: Cascade,
}

// SAFETY: `repr(C)`, `magic: u32` first; every other field is plain data
// or a union with a byte array, valid for any initialised bytes; only
// `pam_cascade_init` sets the magic word, in the write that stores the loop.
unsafe impl Handle for PamCascade {
    const MAGIC: u32 = MAGIC_INIT;
}

impl PamCascade {
    /// The loop.
    fn cascade(&self) -> &Cascade {
        // SAFETY: a `PamCascade` is only handed out by `checked`, which
        // checks `magic == MAGIC_INIT`; `pam_cascade_init` sets that only in
        // the same write that stores a built loop in `storage.cascade`.
        unsafe { &self.storage.cascade }
    }
    /// The loop, mutably.
    fn cascade_mut(&mut self) -> &mut Cascade {
        // SAFETY: as in `cascade`.
        unsafe { &mut self.storage.cascade }
    }
}

/// How [`pam_cascade_init_options`] builds the loop;
/// [`pam_cascade_options_default`] fills in `CascadeConfig::seed000()`'s.
#[repr(C)]
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PamCascadeOptions {
    /// Sample time (s), finite and positive; seed 000's is 0.002.
    pub ts_s: f32,
    /// What the loop commands while a fault is latched: `PAM_SAFE_*`.
    pub safe_state: i32,
}

impl PamCascadeOptions {
    /// `CascadeConfig::seed000()`: 2 ms, its safe state (hold pressure).
    fn seed000() -> Self {
        let c = CascadeConfig::<f32>::seed000();
        PamCascadeOptions {
            ts_s: c.ts,
            safe_state: safe_state_flag(c.safe_state),
        }
    }
}

/// Builds the loop of `options` into `*out`, or marks it not initialised.
///
/// # Safety
/// `out` must be usable and point to writable memory of
/// `PAM_CASCADE_SIZE` bytes that nothing else accesses during the call.
unsafe fn init(out: *mut PamCascade, options: Result<PamCascadeOptions, i32>) -> i32 {
    let built = options.and_then(|o| {
        if !(o.ts_s.is_finite() && o.ts_s > 0.0) {
            return Err(PAM_ERR_INVALID_TS);
        }
        let mut config = CascadeConfig::<f32>::seed000();
        config.ts = o.ts_s;
        config.safe_state = safe_state(o.safe_state).ok_or(PAM_ERR_INVALID_ARG)?;
        let p0 = config.mean_pressure_bar * 1.0e5;
        config.build().map(|c| (c, p0)).map_err(|_| PAM_ERR_CONFIG)
    });
    match built {
        Ok((cascade, p0)) => {
            // SAFETY: `out` is usable and, by the contract, points to
            // writable memory of the right size. `write` neither reads nor
            // drops the old (possibly uninitialised) contents. Magic and
            // loop are stored in one write.
            unsafe {
                out.write(PamCascade {
                    magic: MAGIC_INIT,
                    last_ref_up: p0,
                    last_ref_down: p0,
                    _reserved: 0,
                    storage: Storage { cascade },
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

/// Builds the seed 000 cascade position loop (`CascadeConfig::seed000()`)
/// with sample time `ts_s` (s) into `*out`, holding closed while faulted:
/// [`pam_cascade_init_options`] with `{ts_s, PAM_SAFE_HOLD_CLOSED}` (the
/// hold this function has always documented).
///
/// Returns [`PAM_OK`], [`PAM_ERR_BAD_POINTER`] for a null or misaligned
/// `out`, [`PAM_ERR_INVALID_TS`] unless `ts_s` is finite and positive, or
/// [`PAM_ERR_CONFIG`]. On failure `*out` is marked not initialised (if the
/// pointer is usable), so a later step reports that instead of running.
///
/// # Safety
/// `out` must be null or point to writable memory of `PAM_CASCADE_SIZE`
/// bytes that nothing else accesses during the call. Its previous contents
/// do not matter.
#[no_mangle]
pub unsafe extern "C" fn pam_cascade_init(out: *mut PamCascade, ts_s: f32) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    let options = PamCascadeOptions {
        ts_s,
        safe_state: PAM_SAFE_HOLD_CLOSED,
    };
    // SAFETY: `out` is usable; the rest is forwarded from the contract.
    unsafe { init(out, Ok(options)) }
}

/// Builds the seed 000 cascade position loop as `*options` says: its
/// sample time and its safe state, what the loop commands while a fault
/// is latched ([`PAM_SAFE_HOLD_CLOSED`], [`PAM_SAFE_VENT`](crate::PAM_SAFE_VENT) or
/// [`PAM_SAFE_HOLD_PRESSURE`](crate::PAM_SAFE_HOLD_PRESSURE), docs/safety.md).
///
/// Returns as [`pam_cascade_init`]; [`PAM_ERR_BAD_POINTER`] also for a
/// null or misaligned `options`, [`PAM_ERR_INVALID_ARG`] for an unknown
/// safe state.
///
/// # Safety
/// `out` as for [`pam_cascade_init`]; `options` must be null or point to a
/// readable `PamCascadeOptions`.
#[no_mangle]
pub unsafe extern "C" fn pam_cascade_init_options(
    out: *mut PamCascade,
    options: *const PamCascadeOptions,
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
    unsafe { init(out, options) }
}

/// `CascadeConfig::seed000()`'s options into `*out`: `ts_s` 0.002,
/// [`PAM_SAFE_HOLD_PRESSURE`](crate::PAM_SAFE_HOLD_PRESSURE) (pam-core's
/// default safe state). Returns
/// [`PAM_OK`] or [`PAM_ERR_BAD_POINTER`], with nothing written.
///
/// # Safety
/// `out` must be null or point to a writable `PamCascadeOptions`.
#[no_mangle]
pub unsafe extern "C" fn pam_cascade_options_default(out: *mut PamCascadeOptions) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { write_out(out, PamCascadeOptions::seed000()) }
}

/// One tick of the loop: set-point and joint angle (rad), gauge pressures
/// of the upper and lower muscle (Pa) in; valve command voltages (V, 0..10,
/// 5 = closed) out through `valve_up_v` and `valve_down_v`.
///
/// Returns [`PAM_OK`]; or a positive `PAM_FAULT_*` code when the loop is
/// holding its safe state (both valves at 5 V with [`pam_cascade_init`]),
/// latched by a NaN or infinite input or command until [`pam_cascade_reset`]; or a negative
/// code, with nothing written and the loop not advanced, for a bad pointer
/// or an uninitialised `c`.
///
/// # Safety
/// `c` must be null or point to a `PamCascade` that is zero-filled or was
/// passed to [`pam_cascade_init`]; `valve_up_v` and `valve_down_v` must be
/// null or point to writable `float`s. Nothing else may access `*c` during
/// the call.
#[no_mangle]
pub unsafe extern "C" fn pam_cascade_step(
    c: *mut PamCascade,
    setpoint_rad: f32,
    angle_rad: f32,
    pressure_up_pa: f32,
    pressure_down_pa: f32,
    valve_up_v: *mut f32,
    valve_down_v: *mut f32,
) -> i32 {
    // Check every pointer before touching the loop, so a bad output
    // pointer does not silently advance the controller.
    if !usable(valve_up_v) || !usable(valve_down_v) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let c = match unsafe { checked_mut(c) } {
        Ok(c) => c,
        Err(code) => return code,
    };
    let meas = Measurements {
        angle: angle_rad,
        pressure_up: pressure_up_pa,
        pressure_down: pressure_down_pa,
        // The cascade position loop does not use the load cell.
        contact_force: 0.0,
    };
    // SAFETY: both pointers are usable (checked above) and by the contract
    // point to writable floats.
    let (code, refs) = unsafe {
        tick_into(
            c.cascade_mut(),
            setpoint_rad,
            &meas,
            valve_up_v,
            valve_down_v,
        )
    };
    c.last_ref_up = refs.up;
    c.last_ref_down = refs.down;
    code
}

/// Clears the loop's state (integrators, filters) and any latched fault;
/// the configuration stays. Returns [`PAM_OK`] or a negative code.
///
/// # Safety
/// As for [`pam_cascade_step`].
#[no_mangle]
pub unsafe extern "C" fn pam_cascade_reset(c: *mut PamCascade) -> i32 {
    // SAFETY: forwarded from this function's contract.
    let c = match unsafe { checked_mut(c) } {
        Ok(c) => c,
        Err(code) => return code,
    };
    c.cascade_mut().reset();
    PAM_OK
}

/// The latched fault: [`PAM_OK`] when the loop is running, a positive
/// `PAM_FAULT_*` code when it holds its safe command, a negative code for
/// a bad pointer or an uninitialised `c`.
///
/// # Safety
/// As for [`pam_cascade_step`], except that `*c` is only read.
#[no_mangle]
pub unsafe extern "C" fn pam_cascade_fault(c: *const PamCascade) -> i32 {
    // SAFETY: forwarded from this function's contract.
    match unsafe { checked(c) } {
        Ok(c) => fault_code(c.cascade().fault()),
        Err(code) => code,
    }
}

/// The gauge pressure references (Pa) the pressure loops tracked in the
/// last tick (the mean pressure after init). Returns [`PAM_OK`] or a
/// negative code, with nothing written.
///
/// # Safety
/// As for [`pam_cascade_step`], with `up_pa` and `down_pa` in place of the
/// valve outputs; `*c` is only read.
#[no_mangle]
pub unsafe extern "C" fn pam_cascade_pressure_refs(
    c: *const PamCascade,
    up_pa: *mut f32,
    down_pa: *mut f32,
) -> i32 {
    if !usable(up_pa) || !usable(down_pa) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let (up, down) = match unsafe { checked(c) } {
        Ok(c) => (c.last_ref_up, c.last_ref_down),
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, writable by the contract; raw writes.
    unsafe {
        up_pa.write(up);
        down_pa.write(down);
    }
    PAM_OK
}

/// `sizeof(PamCascade)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_cascade_size() -> usize {
    size_of::<PamCascade>()
}

/// `_Alignof(PamCascade)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_cascade_align() -> usize {
    align_of::<PamCascade>()
}
