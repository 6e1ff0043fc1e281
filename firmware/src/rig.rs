//! A test plant: pam-core's seed 000 rig (`Seed000Rig<f32>`, section 2,
//! eq. 8-12: arm, stops with the load cell, DMSP-20 muscles, MPYE valves,
//! chamber pressures) integrated by pam-core's `rk4_step`, behind
//! `pam_rig_*`. It lets a C harness close the loops of this library
//! against the same physics the host simulator uses, in f32. Firmware
//! does not need it (a linker with `--gc-sections` drops it); it is in
//! the library so that the panic-never check covers it too.
//!
//! The rig configuration lives in [`PamRig`]; the state is the caller's
//! array of six floats, `[theta (rad), omega (rad/s), p_up, p_down
//! (absolute Pa), spool_up, spool_down (-1..1)]` (`pam_core::plant::rig`).

use core::mem::{align_of, size_of};

use pam_core::pipeline::MusclePair;
use pam_core::plant::rig::{RigConfig, RigState};
use pam_core::presets::seed000::Seed000Rig;
use pam_core::sim::integrate::rk4_step;

use crate::{
    checked, checked_mut, invalidate, usable, Handle, PAM_ERR_BAD_POINTER, PAM_ERR_CONFIG,
    PAM_ERR_INVALID_ARG, PAM_OK,
};

/// `sizeof(PamRig)` as the C header spells it (`PAM_RIG_SIZE`).
pub const PAM_RIG_SIZE: usize = 1024;
/// `_Alignof(PamRig)` as the C header spells it (`PAM_RIG_ALIGN`).
pub const PAM_RIG_ALIGN: usize = 8;
/// Floats in a rig state (`PAM_RIG_STATES`).
pub const PAM_RIG_STATES: usize = 6;
/// Most RK4 substeps one [`pam_rig_step`] takes (as pam-core's simulator).
pub const PAM_RIG_MAX_SUBSTEPS: u32 = 10_000;

/// Bytes reserved for the rig: the size minus the two header words.
const STORAGE_BYTES: usize = PAM_RIG_SIZE - 8;

/// Written by a successful [`pam_rig_init`] ("PAMR").
pub(crate) const MAGIC_INIT: u32 = 0x5041_4D52;

type Rig = Seed000Rig<f32>;

const _: () = assert!(size_of::<Rig>() <= STORAGE_BYTES);
const _: () = assert!(align_of::<Rig>() <= PAM_RIG_ALIGN);
const _: () = assert!(size_of::<PamRig>() == PAM_RIG_SIZE);
const _: () = assert!(align_of::<PamRig>() == PAM_RIG_ALIGN);
const _: () = assert!(size_of::<RigState<f32>>() == PAM_RIG_STATES * 4);
const _: () = assert!(size_of::<PamRigReading>() == 16);

/// Storage for one rig, allocated by the caller; opaque to C.
#[repr(C, align(8))]
pub struct PamRig {
    /// [`MAGIC_INIT`] once `storage.rig` holds a built rig.
    magic: u32,
    _reserved: u32,
    storage: Storage,
}

#[repr(C)]
union Storage {
    _reserve: [u8; STORAGE_BYTES],
    rig: Rig,
}

// SAFETY: `repr(C)`, `magic: u32` first; the rest is plain data or a union
// with a byte array; only `pam_rig_init` sets the magic word, in the write
// that stores the rig.
unsafe impl Handle for PamRig {
    const MAGIC: u32 = MAGIC_INIT;
}

impl PamRig {
    fn rig(&self) -> &Rig {
        // SAFETY: handed out by `checked` only, which checks the magic word
        // `pam_rig_init` writes together with a built rig.
        unsafe { &self.storage.rig }
    }
}

/// What the rig's sensors read, noise-free and unquantised (gauge
/// pressures; the load cell of the lower stop).
#[repr(C)]
#[derive(Copy, Clone, Debug)]
pub struct PamRigReading {
    /// Joint angle from the upward vertical (rad).
    pub angle_rad: f32,
    /// Gauge pressure of the upper muscle (Pa).
    pub pressure_up_pa: f32,
    /// Gauge pressure of the lower muscle (Pa).
    pub pressure_down_pa: f32,
    /// Load cell at the lower stop (N, >= 0).
    pub contact_force_n: f32,
}

/// Reads the caller's state.
///
/// # Safety
/// `state` must be non-null, aligned and point to six readable floats.
unsafe fn load(state: *const f32) -> RigState<f32> {
    // SAFETY: by the contract; `[f32; 6]` has the alignment of `f32`.
    RigState::from(unsafe { state.cast::<[f32; PAM_RIG_STATES]>().read() })
}

/// Builds the seed 000 rig (`RigConfig::seed000(tip_mass_kg)`) with its
/// lower stop moved to `lower_stop_rad` into `*out` (seed 000's collision
/// tests put it at 61.5 deg; pam-core's default is 65 deg).
///
/// Returns [`PAM_OK`], [`PAM_ERR_BAD_POINTER`], or [`PAM_ERR_CONFIG`] for
/// a negative or non-finite tip mass or a stop not below 360 deg and
/// beyond the 5 deg upper stop, with `*out` marked not initialised.
///
/// # Safety
/// `out` must be null or point to writable memory of `PAM_RIG_SIZE` bytes
/// that nothing else accesses during the call.
#[no_mangle]
pub unsafe extern "C" fn pam_rig_init(
    out: *mut PamRig,
    tip_mass_kg: f32,
    lower_stop_rad: f32,
) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    let built = RigConfig::seed000(tip_mass_kg).and_then(|mut c| {
        c.stops.lower = lower_stop_rad;
        Rig::new(c)
    });
    match built {
        Ok(rig) => {
            // SAFETY: non-null, aligned, writable by the contract; one
            // write stores magic and rig, without reading the old bytes.
            unsafe {
                out.write(PamRig {
                    magic: MAGIC_INIT,
                    _reserved: 0,
                    storage: Storage { rig },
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

/// The state at rest at `angle_rad` with the muscles at `mean_pressure_pa
/// -/+ dP` gauge (eq. 7) and `dP` balancing gravity, into `state` (six
/// floats), and `dP` (Pa) into `*dp_pa`: what `pam_hybrid_preset` and
/// the cascade start from.
///
/// Returns [`PAM_OK`]; [`PAM_ERR_INVALID_ARG`] (nothing written) when the
/// angle is outside the stops, the mean pressure is not positive, or no
/// such `dP` exists; or a negative code for a bad pointer or `rig`.
///
/// # Safety
/// `rig` must be null or point to a `PamRig` that is zero-filled or was
/// passed to [`pam_rig_init`]; `state` must be null or point to six
/// writable floats, `dp_pa` to one. Nothing else may write them during
/// the call.
#[no_mangle]
pub unsafe extern "C" fn pam_rig_equilibrium(
    rig: *const PamRig,
    angle_rad: f32,
    mean_pressure_pa: f32,
    state: *mut f32,
    dp_pa: *mut f32,
) -> i32 {
    if !usable(state) || !usable(dp_pa) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let rig = match unsafe { checked(rig) } {
        Ok(r) => r.rig(),
        Err(code) => return code,
    };
    match rig.equilibrium(angle_rad, mean_pressure_pa) {
        Ok((x, dp)) => {
            // SAFETY: non-null, aligned, six writable floats by the
            // contract; raw writes.
            unsafe {
                state.cast::<[f32; PAM_RIG_STATES]>().write(x.into());
                dp_pa.write(dp);
            }
            PAM_OK
        }
        Err(_) => PAM_ERR_INVALID_ARG,
    }
}

/// Advances `state` by `dt_s` seconds in `substeps` equal RK4 steps with
/// the valve voltages held (zero-order hold, as a control tick holds
/// them). pam-core's simulator steps the plant at 0.1 ms: 20 substeps of
/// a 2 ms tick.
///
/// Returns [`PAM_OK`]; [`PAM_ERR_INVALID_ARG`] (state untouched) unless
/// `dt_s` is finite and positive, `substeps` is within
/// 1..=[`PAM_RIG_MAX_SUBSTEPS`] and both voltages are finite; or a
/// negative code for a bad pointer or `rig`. A non-finite state stays
/// non-finite; it is not an error here.
///
/// # Safety
/// `rig` as for [`pam_rig_equilibrium`]; `state` must be null or point to
/// six readable and writable floats that nothing else accesses during the
/// call.
#[no_mangle]
pub unsafe extern "C" fn pam_rig_step(
    rig: *mut PamRig,
    state: *mut f32,
    valve_up_v: f32,
    valve_down_v: f32,
    dt_s: f32,
    substeps: u32,
) -> i32 {
    if !usable(state) {
        return PAM_ERR_BAD_POINTER;
    }
    // Mutable access: the plant may grow state of its own (hysteresis).
    // SAFETY: forwarded from this function's contract.
    let rig = match unsafe { checked_mut(rig) } {
        Ok(r) => r.rig(),
        Err(code) => return code,
    };
    let valid = dt_s.is_finite()
        && dt_s > 0.0
        && (1..=PAM_RIG_MAX_SUBSTEPS).contains(&substeps)
        && valve_up_v.is_finite()
        && valve_down_v.is_finite();
    if !valid {
        return PAM_ERR_INVALID_ARG;
    }
    let valves = MusclePair {
        up: valve_up_v,
        down: valve_down_v,
    };
    let h = dt_s / substeps as f32;
    // SAFETY: non-null, aligned, six readable floats by the contract.
    let mut x = unsafe { load(state) };
    for _ in 0..substeps {
        x = rk4_step(rig, &x, &valves, h);
    }
    // SAFETY: as above, writable; a raw write.
    unsafe { state.cast::<[f32; PAM_RIG_STATES]>().write(x.into()) };
    PAM_OK
}

/// The rig's sensor readings in `state` into `*out`. Returns [`PAM_OK`]
/// or a negative code, with nothing written.
///
/// # Safety
/// `rig` as for [`pam_rig_equilibrium`]; `state` must be null or point to
/// six readable floats, `out` to a writable `PamRigReading`.
#[no_mangle]
pub unsafe extern "C" fn pam_rig_read(
    rig: *const PamRig,
    state: *const f32,
    out: *mut PamRigReading,
) -> i32 {
    if !usable(state) || !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let rig = match unsafe { checked(rig) } {
        Ok(r) => r.rig(),
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, six readable floats by the contract.
    let m = rig.true_measurements(&unsafe { load(state) });
    // SAFETY: non-null, aligned, writable by the contract; a raw write.
    unsafe {
        out.write(PamRigReading {
            angle_rad: m.angle,
            pressure_up_pa: m.pressure_up,
            pressure_down_pa: m.pressure_down,
            contact_force_n: m.contact_force,
        })
    };
    PAM_OK
}

/// `sizeof(PamRig)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_rig_size() -> usize {
    size_of::<PamRig>()
}

/// `_Alignof(PamRig)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_rig_align() -> usize {
    align_of::<PamRig>()
}
