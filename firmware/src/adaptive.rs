//! Seed 002's adaptive pole-placement loop (Caldwell et al., *Control of
//! pneumatic muscle actuators*, "Experimental Results" steps 1-4) behind
//! `pam_adaptive_*`: pam-core's `Seed002Adaptive<f32>`, every sample the
//! RST law of Fig. 5 with the integrator, a square-root RLS update of the
//! ARX model (eq. 11) with the variable forgetting factor, and the
//! redesign `(1 - z^-1) A F + B G = Td` (eq. 17, Td of eq. 16) behind
//! pam-core's safeguards, starting from Table 3's model. The loop is stored
//! inline in [`PamAdaptive`], which the C caller allocates.
//!
//! As for `pam_rst_*`, a non-finite input latches a fault and the options'
//! safe command until reset (pam-core's loop would hold its last output).

use core::mem::{align_of, size_of};

use pam_core::control::adaptive::{AdaptiveConfig, Keep, Redesign, Regressors};
use pam_core::estimate::identify::RlsOutcome;
use pam_core::presets::seed002::{seed002_model, Seed002Adaptive};

use crate::rls::{PAM_RLS_FILLING, PAM_RLS_FROZEN, PAM_RLS_REJECTED, PAM_RLS_UPDATED};
use crate::rst::{PamRstLaw, PAM_DESIGN_HIGH, PAM_DESIGN_MINIMUM, PAM_RST_CAPACITY};
use crate::{
    checked, invalidate, scalar_fault, scalar_preset, scalar_reset, scalar_step, usable, write_out,
    Handle, ScalarLaw, PAM_ERR_BAD_POINTER, PAM_ERR_CONFIG, PAM_ERR_INVALID_ARG, PAM_OK,
};

/// Parameters of seed 002's model `[a1, a2, a3, b0, b1, b2, d]`
/// (`PAM_ADAPTIVE_PARAMS`).
pub const PAM_ADAPTIVE_PARAMS: usize = 7;
/// `sizeof(PamAdaptive)` as the C header spells it (`PAM_ADAPTIVE_SIZE`).
pub const PAM_ADAPTIVE_SIZE: usize = 4096;
/// `_Alignof(PamAdaptive)` as the C header spells it (`PAM_ADAPTIVE_ALIGN`).
pub const PAM_ADAPTIVE_ALIGN: usize = 8;

/// [`PamAdaptiveOptions::regressors`]: `y` and `u` through the high-pass
/// `(1 - z^-1) / (1 - 0.9 z^-1)` before the regressor (pam-core's default).
pub const PAM_REGRESSORS_HIGH_PASS: i32 = 0;
/// [`PamAdaptiveOptions::regressors`]: the levels, seed 002 as printed.
pub const PAM_REGRESSORS_LEVELS: i32 = 1;

/// [`PamAdaptiveReport::redesign`]: a new law is in place.
pub const PAM_REDESIGN_DONE: i32 = 0;
/// A new law is in place, designed with `B(1)` projected into its bounds.
pub const PAM_REDESIGN_PROJECTED: i32 = 1;
/// Law kept: the estimate did not move (filling, frozen, rejected).
pub const PAM_REDESIGN_KEPT_NO_UPDATE: i32 = 2;
/// Law kept: poor excitation froze the estimator.
pub const PAM_REDESIGN_KEPT_POOR_EXCITATION: i32 = 3;
/// Law kept: a non-finite input.
pub const PAM_REDESIGN_KEPT_BAD_INPUT: i32 = 4;
/// Law kept, refused: the estimated `B(1)` is zero or has the wrong sign.
pub const PAM_REDESIGN_KEPT_GAIN_SIGN: i32 = 5;
/// Law kept, refused: a root of the estimated `A` beyond the bound.
pub const PAM_REDESIGN_KEPT_POLE_MODULUS: i32 = 6;
/// Law kept, refused: the pole-placement design failed.
pub const PAM_REDESIGN_KEPT_DESIGN: i32 = 7;
/// Law kept, refused: the new law is ill-conditioned.
pub const PAM_REDESIGN_KEPT_ILL_CONDITIONED: i32 = 8;

/// Bytes reserved for the loop: the size minus the four header words.
const STORAGE_BYTES: usize = PAM_ADAPTIVE_SIZE - 16;

/// Written by a successful init ("PAMD").
pub(crate) const MAGIC_INIT: u32 = 0x5041_4D44;

type Adaptive = Seed002Adaptive<f32>;

// As for the cascade: the header hard-codes size and alignment.
const _: () = assert!(size_of::<Adaptive>() <= STORAGE_BYTES);
const _: () = assert!(align_of::<Adaptive>() <= PAM_ADAPTIVE_ALIGN);
const _: () = assert!(size_of::<PamAdaptive>() == PAM_ADAPTIVE_SIZE);
const _: () = assert!(align_of::<PamAdaptive>() == PAM_ADAPTIVE_ALIGN);
// The law's polynomials are the RST ABI's.
const _: () = assert!(PAM_RST_CAPACITY == 12);
const _: () = assert!(size_of::<PamAdaptiveOptions>() == 16);
const _: () = assert!(align_of::<PamAdaptiveOptions>() == 4);
const _: () = assert!(size_of::<PamAdaptiveReport>() == 36);

/// Storage for one adaptive loop, allocated by the caller; opaque to C.
/// Zero-filled storage reads as not initialised.
#[repr(C, align(8))]
pub struct PamAdaptive {
    /// [`MAGIC_INIT`] once `storage.adaptive` holds a built loop.
    magic: u32,
    /// The latched `PAM_FAULT_*` code, `PAM_OK` while running.
    fault: i32,
    /// The command while a fault is latched.
    safe_command: f32,
    _reserved: u32,
    storage: Storage,
}

/// The loop, padded to a fixed size (see the cascade's `Storage`).
#[repr(C)]
union Storage {
    _reserve: [u8; STORAGE_BYTES],
    adaptive: Adaptive,
}

// SAFETY: `repr(C)`, `magic: u32` first; every other field is plain data
// or a union with a byte array, valid for any initialised bytes; only
// `pam_adaptive_init` sets the magic word, in the write that stores the loop.
unsafe impl Handle for PamAdaptive {
    const MAGIC: u32 = MAGIC_INIT;
}

impl ScalarLaw for PamAdaptive {
    fn fault_mut(&mut self) -> &mut i32 {
        &mut self.fault
    }
    fn fault(&self) -> i32 {
        self.fault
    }
    fn safe_command(&self) -> f32 {
        self.safe_command
    }
    fn step_law(&mut self, r: f32, y: f32) -> f32 {
        self.adaptive_mut().step(r, y)
    }
    fn preset_law(&mut self, u: f32) -> Result<(), pam_core::Error> {
        self.adaptive_mut().preset(u)
    }
    fn reset_law(&mut self) {
        self.adaptive_mut().reset();
    }
}

impl PamAdaptive {
    /// The loop.
    fn adaptive(&self) -> &Adaptive {
        // SAFETY: a `PamAdaptive` is only handed out by `checked`, which
        // checks `magic == MAGIC_INIT`; `pam_adaptive_init` sets that only
        // in the same write that stores a built loop in `storage.adaptive`.
        unsafe { &self.storage.adaptive }
    }
    /// The loop, mutably.
    fn adaptive_mut(&mut self) -> &mut Adaptive {
        // SAFETY: as in `adaptive`.
        unsafe { &mut self.storage.adaptive }
    }
}

/// How [`pam_adaptive_init`] builds the loop; [`pam_adaptive_options_default`]
/// fills in pam-core's `AdaptiveConfig::seed002()`.
#[repr(C)]
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PamAdaptiveOptions {
    /// `PAM_DESIGN_MINIMUM` or `PAM_DESIGN_HIGH` (seed 002's).
    pub order: i32,
    /// With `PAM_DESIGN_HIGH`: the degree of `P`, `0..=PAM_RST_CAPACITY - 1`
    /// (seed 002: 2; above 5 `R = (1 - z^-1) F` outgrows the capacity and
    /// init fails).
    pub np: i32,
    /// `PAM_REGRESSORS_HIGH_PASS` or `PAM_REGRESSORS_LEVELS`.
    pub regressors: i32,
    /// The duty cycle while a fault is latched, finite and within 0..1.
    pub safe_command: f32,
}

impl PamAdaptiveOptions {
    /// `AdaptiveConfig::seed002()`: the high-order design with `np = 2`,
    /// the high-pass regressors; safe at duty 0.
    fn seed002() -> Self {
        PamAdaptiveOptions {
            order: PAM_DESIGN_HIGH,
            np: 2,
            regressors: PAM_REGRESSORS_HIGH_PASS,
            safe_command: 0.0,
        }
    }
}

/// What the last sample did, and the counts since init or reset.
#[repr(C)]
#[derive(Copy, Clone, Debug)]
pub struct PamAdaptiveReport {
    /// Samples run (saturating at `UINT32_MAX`, as the counts below).
    pub steps: u32,
    /// New laws put in place.
    pub redesigns: u32,
    /// Of those, with the gain projection active.
    pub projections: u32,
    /// Samples with the estimator frozen for poor excitation.
    pub frozen: u32,
    /// Updates whose law a safeguard refused.
    pub refused: u32,
    /// `PAM_REDESIGN_*` of the last sample.
    pub redesign: i32,
    /// `PAM_RLS_*` of the last sample's estimator update
    /// (`PAM_RLS_FILLING` when it did not run).
    pub rls_outcome: i32,
    /// The RMS input increment the excitation check saw.
    pub excitation: f32,
    /// The RLS forgetting factor now.
    pub lambda: f32,
}

/// The configured loop, or the code to return.
fn build(options: &PamAdaptiveOptions) -> Result<Adaptive, i32> {
    let order = match (options.order, usize::try_from(options.np)) {
        (PAM_DESIGN_MINIMUM, _) => pam_core::control::rst::DesignOrder::Minimum,
        (PAM_DESIGN_HIGH, Ok(np)) if np < PAM_RST_CAPACITY => {
            pam_core::control::rst::DesignOrder::High { np }
        }
        _ => return Err(PAM_ERR_INVALID_ARG),
    };
    let base = AdaptiveConfig::<f32, PAM_RST_CAPACITY>::seed002().map_err(|_| PAM_ERR_CONFIG)?;
    let regressors = match options.regressors {
        PAM_REGRESSORS_HIGH_PASS => base.regressors(),
        PAM_REGRESSORS_LEVELS => Regressors::Levels,
        _ => return Err(PAM_ERR_INVALID_ARG),
    };
    let (u_min, u_max) = base.limits();
    let s = options.safe_command;
    // NaN fails the comparisons.
    if !(s >= u_min && s <= u_max) {
        return Err(PAM_ERR_INVALID_ARG);
    }
    let config = || -> Result<Adaptive, pam_core::Error> {
        let config = AdaptiveConfig::builder(base.ts(), *base.td(), *base.rls())
            .order(order)
            .limits(u_min, u_max)
            .regressors(regressors)
            .safeguards(*base.safeguards())
            .build()?;
        Adaptive::new(config, &seed002_model()?)
    };
    config().map_err(|_| PAM_ERR_CONFIG)
}

/// `AdaptiveConfig::seed002()`'s options into `*out`: [`PAM_DESIGN_HIGH`]
/// with `np` 2, [`PAM_REGRESSORS_HIGH_PASS`], `safe_command` 0. Returns
/// [`PAM_OK`] or [`PAM_ERR_BAD_POINTER`], with nothing written.
///
/// # Safety
/// `out` must be null or point to a writable `PamAdaptiveOptions`.
#[no_mangle]
pub unsafe extern "C" fn pam_adaptive_options_default(out: *mut PamAdaptiveOptions) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { write_out(out, PamAdaptiveOptions::seed002()) }
}

/// Builds seed 002's adaptive loop (25 ms, the duty cycle 0..1 out, the
/// position sensor's volts in; Table 3's model and the law designed from
/// it to start; pam-core's `Safeguards::seed002()`) with the options'
/// design order, regressors and safe command, into `*out`.
///
/// Returns [`PAM_OK`]; [`PAM_ERR_BAD_POINTER`] for a null or misaligned
/// `out` or `options`; [`PAM_ERR_INVALID_ARG`] for an unknown order or
/// regressor flag, `np` outside `0..PAM_RST_CAPACITY`, a safe command that
/// is NaN or outside 0..1; [`PAM_ERR_CONFIG`] when pam-core refuses the
/// loop (e.g. `np` above 5: the high-order `R` does not fit the
/// capacity). On failure `*out` is marked not initialised (if `out` is
/// usable).
///
/// # Safety
/// `out` must be null or point to writable memory of `PAM_ADAPTIVE_SIZE`
/// bytes that nothing else accesses during the call (its previous
/// contents do not matter); `options` null or a readable
/// `PamAdaptiveOptions`.
#[no_mangle]
pub unsafe extern "C" fn pam_adaptive_init(
    out: *mut PamAdaptive,
    options: *const PamAdaptiveOptions,
) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    let built = if usable(options) {
        // SAFETY: non-null, aligned, readable by the contract; a copy.
        let options = unsafe { options.read() };
        build(&options).map(|a| (a, options.safe_command))
    } else {
        Err(PAM_ERR_BAD_POINTER)
    };
    match built {
        Ok((adaptive, safe_command)) => {
            // SAFETY: `out` is usable and by the contract points to
            // writable memory of the right size; `write` neither reads nor
            // drops the old contents. Magic and loop in one write.
            unsafe {
                out.write(PamAdaptive {
                    magic: MAGIC_INIT,
                    fault: PAM_OK,
                    safe_command,
                    _reserved: 0,
                    storage: Storage { adaptive },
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

/// One 25 ms sample, seed 002's steps 1-4: the reference `r` and the
/// reading `y` (V) in, the duty cycle out through `command`; the model
/// update and the redesign run inside.
///
/// Returns [`PAM_OK`]; or a positive `PAM_FAULT_*` code while the loop
/// holds its safe command, latched by a NaN or infinite reading
/// (`PAM_FAULT_NONFINITE_MEASUREMENT`) or reference
/// (`PAM_FAULT_NONFINITE_SETPOINT`) until [`pam_adaptive_reset`] (the
/// estimate and the law do not move meanwhile); or a negative code, with
/// nothing written and the loop not advanced, for a bad pointer or an
/// uninitialised `a`.
///
/// # Safety
/// `a` must be null or point to a `PamAdaptive` that is zero-filled or was
/// passed to [`pam_adaptive_init`]; `command` must be null or point to a
/// writable `float`. Nothing else may access `*a` during the call.
#[no_mangle]
pub unsafe extern "C" fn pam_adaptive_step(
    a: *mut PamAdaptive,
    r: f32,
    y: f32,
    command: *mut f32,
) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { scalar_step(a, r, y, command) }
}

/// Bumpless start at the duty `u` (limited to 0..1): with `r = y` the next
/// command is `u` (`AdaptivePolePlacement::preset`). A latched fault
/// stays. Returns [`PAM_OK`], [`PAM_ERR_INVALID_ARG`] for a NaN or
/// infinite `u` (nothing changed), or a negative code for a bad or
/// uninitialised `a`.
///
/// # Safety
/// As for [`pam_adaptive_step`].
#[no_mangle]
pub unsafe extern "C" fn pam_adaptive_preset(a: *mut PamAdaptive, u: f32) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { scalar_preset(a, u) }
}

/// Back to Table 3's model and law, empty histories, at rest at duty 0,
/// counts and any latched fault cleared; the options stay. Returns
/// [`PAM_OK`] or a negative code.
///
/// # Safety
/// As for [`pam_adaptive_step`].
#[no_mangle]
pub unsafe extern "C" fn pam_adaptive_reset(a: *mut PamAdaptive) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { scalar_reset(a) }
}

/// The latched fault: [`PAM_OK`], a positive `PAM_FAULT_*` code, or a
/// negative code for a bad pointer or an uninitialised `a`.
///
/// # Safety
/// As for [`pam_adaptive_step`], except that `*a` is only read.
#[no_mangle]
pub unsafe extern "C" fn pam_adaptive_fault(a: *const PamAdaptive) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { scalar_fault(a) }
}

/// The `PAM_REDESIGN_*` code of a step's redesign.
fn redesign_code(r: Redesign) -> i32 {
    match r {
        Redesign::Done { projected: false } => PAM_REDESIGN_DONE,
        Redesign::Done { projected: true } => PAM_REDESIGN_PROJECTED,
        Redesign::Kept(Keep::NoUpdate) => PAM_REDESIGN_KEPT_NO_UPDATE,
        Redesign::Kept(Keep::PoorExcitation) => PAM_REDESIGN_KEPT_POOR_EXCITATION,
        Redesign::Kept(Keep::BadInput) => PAM_REDESIGN_KEPT_BAD_INPUT,
        Redesign::Kept(Keep::GainSign) => PAM_REDESIGN_KEPT_GAIN_SIGN,
        Redesign::Kept(Keep::PoleModulus) => PAM_REDESIGN_KEPT_POLE_MODULUS,
        Redesign::Kept(Keep::Design(_)) => PAM_REDESIGN_KEPT_DESIGN,
        Redesign::Kept(Keep::IllConditioned) => PAM_REDESIGN_KEPT_ILL_CONDITIONED,
    }
}

/// What the last sample did and the counts into `*out`. Returns
/// [`PAM_OK`] or a negative code, with nothing written.
///
/// # Safety
/// As for [`pam_adaptive_fault`]; `out` must be null or point to a
/// writable `PamAdaptiveReport`.
#[no_mangle]
pub unsafe extern "C" fn pam_adaptive_report(
    a: *const PamAdaptive,
    out: *mut PamAdaptiveReport,
) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let report = match unsafe { checked(a) } {
        Ok(a) => {
            let l = a.adaptive();
            let c = l.counters();
            let r = l.report();
            let count = |n: u64| u32::try_from(n).unwrap_or(u32::MAX);
            PamAdaptiveReport {
                steps: count(c.steps),
                redesigns: count(c.redesigns),
                projections: count(c.projections),
                frozen: count(c.frozen),
                refused: count(c.refused),
                redesign: redesign_code(r.redesign),
                rls_outcome: match r.rls {
                    None => PAM_RLS_FILLING,
                    Some(RlsOutcome::Updated { .. }) => PAM_RLS_UPDATED,
                    Some(RlsOutcome::Frozen { .. }) => PAM_RLS_FROZEN,
                    Some(RlsOutcome::Rejected) => PAM_RLS_REJECTED,
                },
                excitation: r.excitation,
                lambda: l.rls().lambda(),
            }
        }
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, writable by the contract; a raw write.
    unsafe { out.write(report) };
    PAM_OK
}

/// The current RLS estimate `[a1, a2, a3, b0, b1, b2, d]` into `theta`
/// (with the high-pass regressors `d` is that of the filtered equation,
/// about 0). Returns [`PAM_OK`] or a negative code, with nothing written.
///
/// # Safety
/// As for [`pam_adaptive_fault`]; `theta` must be null or point to seven
/// writable floats.
#[no_mangle]
pub unsafe extern "C" fn pam_adaptive_model(
    a: *const PamAdaptive,
    theta: *mut [f32; PAM_ADAPTIVE_PARAMS],
) -> i32 {
    if !usable(theta) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let value = match unsafe { checked(a) } {
        Ok(a) => (*a.adaptive().model().theta()).into(),
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, seven writable floats by the contract.
    unsafe { theta.write(value) };
    PAM_OK
}

/// The law in use (designed from the last accepted estimate, Table 3's
/// after init and reset) into `*out`. Returns [`PAM_OK`] or a negative
/// code, with nothing written.
///
/// # Safety
/// As for [`pam_adaptive_fault`]; `out` must be null or point to a
/// writable `PamRstLaw`.
#[no_mangle]
pub unsafe extern "C" fn pam_adaptive_law(a: *const PamAdaptive, out: *mut PamRstLaw) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let law = match unsafe { checked(a) } {
        Ok(a) => PamRstLaw::from(a.adaptive().law()),
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, writable by the contract; a raw write.
    unsafe { out.write(law) };
    PAM_OK
}

/// `sizeof(PamAdaptive)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_adaptive_size() -> usize {
    size_of::<PamAdaptive>()
}

/// `_Alignof(PamAdaptive)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_adaptive_align() -> usize {
    align_of::<PamAdaptive>()
}
