//! On-line ARX identification behind `pam_rls_*`: pam-core's
//! `ArxRls<f32, 12, 16>`, the regressor of `A(q^-1) y = B(q^-1) u + d`
//! (Caldwell et al., *Control of pneumatic muscle actuators*, eq. 11)
//! feeding recursive least squares in Bierman's UD form with a constant
//! forgetting factor or seed 002's variable one. The estimator is stored
//! inline in [`PamRls`], which the C caller allocates.

use core::mem::{align_of, size_of};

use pam_core::estimate::identify::{
    ArxModel, ArxRls, ArxStructure, Forgetting, RlsConfig, RlsOutcome,
};

use crate::{
    c_array, checked, checked_mut, fault_code, invalidate, usable, write_out, Handle,
    PAM_ERR_BAD_POINTER, PAM_ERR_INVALID_ARG, PAM_OK,
};
use nalgebra::SVector;
use pam_core::pipeline::Fault;

/// Parameters the estimator holds (`na + nb + offset`, `PAM_RLS_MAX_PARAMS`).
pub const PAM_RLS_MAX_PARAMS: usize = 12;
/// Past samples the regressor holds (`max(na, delay + nb - 1)`,
/// `PAM_RLS_MAX_HISTORY`).
pub const PAM_RLS_MAX_HISTORY: usize = 16;
/// `sizeof(PamRls)` as the C header spells it (`PAM_RLS_SIZE`).
pub const PAM_RLS_SIZE: usize = 2048;
/// `_Alignof(PamRls)` as the C header spells it (`PAM_RLS_ALIGN`).
pub const PAM_RLS_ALIGN: usize = 8;

/// [`PamRlsReport::outcome`]: the regressor is still filling (after init,
/// reset or a non-finite sample); the estimate did not move.
pub const PAM_RLS_FILLING: i32 = 0;
/// [`PamRlsReport::outcome`]: the estimate was updated.
pub const PAM_RLS_UPDATED: i32 = 1;
/// [`PamRlsReport::outcome`]: the regressor was (near) zero; nothing
/// changed.
pub const PAM_RLS_FROZEN: i32 = 2;
/// [`PamRlsReport::outcome`]: a non-finite sample, or an update that would
/// not have stayed finite and positive definite; nothing changed.
pub const PAM_RLS_REJECTED: i32 = 3;

/// Bytes reserved for the estimator: the size minus the four header words.
const STORAGE_BYTES: usize = PAM_RLS_SIZE - 16;

/// Written by a successful init ("PAMI").
pub(crate) const MAGIC_INIT: u32 = 0x5041_4D49;

type Estimator = ArxRls<f32, PAM_RLS_MAX_PARAMS, PAM_RLS_MAX_HISTORY>;

// As for the cascade: the header hard-codes size and alignment.
const _: () = assert!(size_of::<Estimator>() <= STORAGE_BYTES);
const _: () = assert!(align_of::<Estimator>() <= PAM_RLS_ALIGN);
const _: () = assert!(size_of::<PamRls>() == PAM_RLS_SIZE);
const _: () = assert!(align_of::<PamRls>() == PAM_RLS_ALIGN);
// Six and five 4-byte fields, no padding.
const _: () = assert!(size_of::<PamRlsOptions>() == 24);
const _: () = assert!(align_of::<PamRlsOptions>() == 4);
const _: () = assert!(size_of::<PamRlsReport>() == 20);

/// Storage for one estimator, allocated by the caller; opaque to C.
/// Zero-filled storage reads as not initialised.
#[repr(C, align(8))]
pub struct PamRls {
    /// [`MAGIC_INIT`] once `storage.rls` holds a built estimator.
    magic: u32,
    /// `PAM_RLS_*` of the last update.
    outcome: i32,
    /// Its a-priori prediction error (NaN when it had none).
    error: f32,
    _reserved: u32,
    storage: Storage,
}

/// The estimator, padded to a fixed size (see the cascade's `Storage`).
#[repr(C)]
union Storage {
    _reserve: [u8; STORAGE_BYTES],
    rls: Estimator,
}

// SAFETY: `repr(C)`, `magic: u32` first; every other field is plain data
// or a union with a byte array, valid for any initialised bytes; only
// `pam_rls_init` sets the magic word, in the write that stores the estimator.
unsafe impl Handle for PamRls {
    const MAGIC: u32 = MAGIC_INIT;
}

impl PamRls {
    /// The estimator.
    fn rls(&self) -> &Estimator {
        // SAFETY: a `PamRls` is only handed out by `checked`, which checks
        // `magic == MAGIC_INIT`; `pam_rls_init` sets that only in the same
        // write that stores a built estimator in `storage.rls`.
        unsafe { &self.storage.rls }
    }
    /// The estimator, mutably.
    fn rls_mut(&mut self) -> &mut Estimator {
        // SAFETY: as in `rls`.
        unsafe { &mut self.storage.rls }
    }
}

/// The ARX structure and the estimator's settings for [`pam_rls_init`];
/// [`pam_rls_options_default`] fills in seed 002's.
#[repr(C)]
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PamRlsOptions {
    /// Output lags `a1..a_na`, `>= 0`.
    pub na: i32,
    /// Input coefficients `b0..b_{nb-1}`, `>= 1`.
    pub nb: i32,
    /// Samples from `u` to `b0`'s term, `>= 0` (0: direct feed-through).
    pub delay: i32,
    /// 1: estimate the offset `d` too; 0: no offset.
    pub offset: i32,
    /// A constant forgetting factor `0 < lambda <= 1`, or 0 for seed 002's
    /// variable one (`Forgetting::seed002()`: 0.95 after an a-priori error
    /// above 0.01, 0.99999 below it, smoothed by 0.95).
    pub forgetting: f32,
    /// The initial covariance `P(0) = p0 I`, finite and `> 0`.
    pub p0: f32,
}

impl PamRlsOptions {
    /// Seed 002's estimator: `ArxStructure::SEED002` (`na = nb = 3`, delay
    /// 3, offset), variable forgetting, `p0 = 1e6` (`RlsConfig::builder`'s).
    fn seed002() -> Self {
        let s = ArxStructure::SEED002;
        // Orders of a few samples: the casts are exact.
        PamRlsOptions {
            na: s.na() as i32,
            nb: s.nb() as i32,
            delay: s.delay() as i32,
            offset: i32::from(s.offset()),
            forgetting: 0.0,
            p0: 1.0e6,
        }
    }
}

/// What the last update did, and the estimator's state.
#[repr(C)]
#[derive(Copy, Clone, Debug)]
pub struct PamRlsReport {
    /// `PAM_RLS_FILLING`, `_UPDATED`, `_FROZEN` or `_REJECTED`.
    pub outcome: i32,
    /// `na + nb + offset`, the length of the parameter vector.
    pub n_params: i32,
    /// The last update's a-priori prediction error `y - phi^T theta` (the
    /// output's unit); NaN when it had none (filling, rejected).
    pub error: f32,
    /// The forgetting factor of the last update.
    pub lambda: f32,
    /// `trace P`.
    pub trace: f32,
}

/// The estimator of `options` starting at `theta0`, or the code to return.
fn build(options: &PamRlsOptions, theta0: &[f32]) -> Result<Estimator, i32> {
    let order = |x: i32| usize::try_from(x).map_err(|_| PAM_ERR_INVALID_ARG);
    let offset = match options.offset {
        0 => false,
        1 => true,
        _ => return Err(PAM_ERR_INVALID_ARG),
    };
    let config = || -> Result<Estimator, pam_core::Error> {
        let s = ArxStructure::new(
            order(options.na).map_err(|_| pam_core::Error::OutOfRange("na"))?,
            order(options.nb).map_err(|_| pam_core::Error::OutOfRange("nb"))?,
            order(options.delay).map_err(|_| pam_core::Error::OutOfRange("delay"))?,
            offset,
        )?;
        if theta0.len() != s.n_params() {
            return Err(pam_core::Error::BufferLength("theta0"));
        }
        let mut theta = SVector::<f32, PAM_RLS_MAX_PARAMS>::zeros();
        theta.iter_mut().zip(theta0).for_each(|(t, &x)| *t = x);
        let model = ArxModel::new(s, &theta)?;
        let forgetting = if options.forgetting == 0.0 {
            Forgetting::seed002()
        } else {
            Forgetting::Constant(options.forgetting)
        };
        let rls = RlsConfig::builder(s.n_params())
            .p0(options.p0)
            .forgetting(forgetting)
            .build()?;
        ArxRls::new(rls, &model)
    };
    // Every refusal is an argument out of its range: an order beyond the
    // capacities, theta0's length or a non-finite entry, p0, lambda.
    config().map_err(|_| PAM_ERR_INVALID_ARG)
}

/// Seed 002's estimator options into `*out`: `na = nb = 3`, `delay = 3`,
/// `offset = 1`, `forgetting = 0` (seed 002's variable factor), `p0 =
/// 1e6`. Returns [`PAM_OK`] or [`PAM_ERR_BAD_POINTER`], with nothing
/// written.
///
/// # Safety
/// `out` must be null or point to a writable `PamRlsOptions`.
#[no_mangle]
pub unsafe extern "C" fn pam_rls_options_default(out: *mut PamRlsOptions) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { write_out(out, PamRlsOptions::seed002()) }
}

/// Builds the estimator of `*options` starting at the parameters `theta0`
/// (`[a1..a_na, b0..b_{nb-1}, d]`, `theta0_len = na + nb + offset` of
/// them) with `P(0) = p0 I`, into `*out`.
///
/// Returns [`PAM_OK`]; [`PAM_ERR_BAD_POINTER`] for a null or misaligned
/// `out`, `options` or `theta0`; [`PAM_ERR_INVALID_ARG`] for a negative
/// order, `nb = 0`, an offset flag other than 0 or 1, more than
/// `PAM_RLS_MAX_PARAMS` parameters or a history `max(na, delay + nb - 1)`
/// above `PAM_RLS_MAX_HISTORY`, a `theta0_len` that is not `na + nb +
/// offset`, a NaN or infinite `theta0` entry, `p0` not finite and positive,
/// a forgetting factor outside `0..=1` (or NaN). On failure `*out` is
/// marked not initialised (if `out` is usable).
///
/// # Safety
/// `out` must be null or point to writable memory of `PAM_RLS_SIZE` bytes
/// that nothing else accesses during the call (its previous contents do
/// not matter); `options` null or a readable `PamRlsOptions`; `theta0`
/// null or `theta0_len` readable floats.
#[no_mangle]
pub unsafe extern "C" fn pam_rls_init(
    out: *mut PamRls,
    options: *const PamRlsOptions,
    theta0: *const f32,
    theta0_len: usize,
) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    let built = if usable(options) {
        // SAFETY: non-null, aligned, readable by the contract; a copy.
        let options = unsafe { options.read() };
        // SAFETY: `theta0` as `c_array` needs it, by the contract.
        unsafe { c_array(theta0, theta0_len, PAM_RLS_MAX_PARAMS) }
            .and_then(|theta0| build(&options, theta0))
    } else {
        Err(PAM_ERR_BAD_POINTER)
    };
    match built {
        Ok(rls) => {
            // SAFETY: `out` is usable and by the contract points to
            // writable memory of the right size; `write` neither reads nor
            // drops the old contents. Magic and estimator in one write.
            unsafe {
                out.write(PamRls {
                    magic: MAGIC_INIT,
                    outcome: PAM_RLS_FILLING,
                    error: f32::NAN,
                    _reserved: 0,
                    storage: Storage { rls },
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

/// One sample: the output `y(k)` and the input `u(k)` computed from it
/// (seed 002's time convention: `u(k)` enters the regressor `delay`
/// samples later). [`pam_rls_report`] says what the update did.
///
/// Returns [`PAM_OK`] for a finite sample (updated, frozen, filling, or
/// rejected as numerically unsafe); `PAM_FAULT_NONFINITE_MEASUREMENT` for
/// a NaN or infinite `u` or `y`: the estimate stays, the regressor history
/// restarts (not latched: the next finite sample refills it); or a
/// negative code for a bad or uninitialised `r`, with nothing changed.
///
/// # Safety
/// `r` must be null or point to a `PamRls` that is zero-filled or was
/// passed to [`pam_rls_init`]; nothing else may access `*r` during the
/// call.
#[no_mangle]
pub unsafe extern "C" fn pam_rls_update(r: *mut PamRls, u: f32, y: f32) -> i32 {
    // SAFETY: forwarded from this function's contract.
    let r = match unsafe { checked_mut(r) } {
        Ok(r) => r,
        Err(code) => return code,
    };
    let outcome = r.rls_mut().update(u, y);
    (r.outcome, r.error) = match outcome {
        None => (PAM_RLS_FILLING, f32::NAN),
        Some(RlsOutcome::Updated { error, .. }) => (PAM_RLS_UPDATED, error),
        Some(RlsOutcome::Frozen { error }) => (PAM_RLS_FROZEN, error),
        Some(RlsOutcome::Rejected) => (PAM_RLS_REJECTED, f32::NAN),
    };
    if u.is_finite() && y.is_finite() {
        PAM_OK
    } else {
        fault_code(Some(Fault::NonFiniteMeasurement))
    }
}

/// Back to `theta0` and `P(0)`, the history emptied. Returns [`PAM_OK`] or
/// a negative code.
///
/// # Safety
/// As for [`pam_rls_update`].
#[no_mangle]
pub unsafe extern "C" fn pam_rls_reset(r: *mut PamRls) -> i32 {
    // SAFETY: forwarded from this function's contract.
    let r = match unsafe { checked_mut(r) } {
        Ok(r) => r,
        Err(code) => return code,
    };
    r.rls_mut().reset();
    r.outcome = PAM_RLS_FILLING;
    r.error = f32::NAN;
    PAM_OK
}

/// The estimate `[a1..a_na, b0..b_{nb-1}, d]` into `theta` (`na + nb +
/// offset` entries written; `len` is the room there).
///
/// Returns [`PAM_OK`]; [`PAM_ERR_BAD_POINTER`]; [`PAM_ERR_INVALID_ARG`]
/// when `len` is below `na + nb + offset`; or another negative code for an
/// uninitialised `r`; nothing written on failure.
///
/// # Safety
/// As for [`pam_rls_update`], except that `*r` is only read; `theta` must
/// be null or point to `len` writable floats.
#[no_mangle]
pub unsafe extern "C" fn pam_rls_theta(r: *const PamRls, theta: *mut f32, len: usize) -> i32 {
    if !usable(theta) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let model = match unsafe { checked(r) } {
        Ok(r) => r.rls().model(),
        Err(code) => return code,
    };
    let n = model.structure().n_params();
    if len < n {
        return PAM_ERR_INVALID_ARG;
    }
    for (i, &x) in model.theta().iter().take(n).enumerate() {
        // SAFETY: non-null and aligned (checked), `i < n <= len` writable
        // floats by the contract; a raw write.
        unsafe { theta.add(i).write(x) };
    }
    PAM_OK
}

/// What the last update did into `*out`. Returns [`PAM_OK`] or a negative
/// code, with nothing written.
///
/// # Safety
/// As for [`pam_rls_theta`]; `out` must be null or point to a writable
/// `PamRlsReport`.
#[no_mangle]
pub unsafe extern "C" fn pam_rls_report(r: *const PamRls, out: *mut PamRlsReport) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let report = match unsafe { checked(r) } {
        Ok(r) => {
            let rls = r.rls().rls();
            PamRlsReport {
                outcome: r.outcome,
                // At most PAM_RLS_MAX_PARAMS (12).
                n_params: rls.config().n() as i32,
                error: r.error,
                lambda: rls.lambda(),
                trace: rls.trace(),
            }
        }
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, writable by the contract; a raw write.
    unsafe { out.write(report) };
    PAM_OK
}

/// `sizeof(PamRls)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_rls_size() -> usize {
    size_of::<PamRls>()
}

/// `_Alignof(PamRls)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_rls_align() -> usize {
    align_of::<PamRls>()
}
