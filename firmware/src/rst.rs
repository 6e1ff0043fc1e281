//! The RST (two-degree-of-freedom polynomial) controller of seeds 001 and
//! 002 behind `pam_rst_*`: pam-core's `RstController<f32, 12>` running
//! `R u = H r - G y` (Caldwell et al., *Control of pneumatic muscle
//! actuators*, Fig. 5 and eq. 12-15; `R = (1 - z^-1) F` with the
//! integrator), either from the caller's `F`, `G`, `H` (`RstLaw::new`) or
//! designed by pole placement for a plant `A y = B u` and a closed-loop
//! polynomial `T` (`RstLaw::from_design`, eq. 17-23, or
//! `RstLaw::with_demand_filter`, Richardson et al.'s demand filter). The
//! controller is stored inline in [`PamRst`], which the C caller allocates.
//!
//! pam-core's controller holds its last output on a non-finite input; the
//! firmware latches the fault instead, as the safety gate of the other
//! loops does, and commands the options' safe command until reset.

use core::mem::{align_of, size_of};

use pam_core::control::rst::{demand_filter, DesignOrder, RstConfig, RstController, RstLaw};
use pam_core::linear::poly::Poly;
use pam_core::presets::seed002::SEED002_SAMPLE_TIME;

use crate::{
    c_array, checked, invalidate, scalar_fault, scalar_preset, scalar_reset, scalar_step, usable,
    write_out, Handle, ScalarLaw, PAM_ERR_BAD_POINTER, PAM_ERR_CONFIG, PAM_ERR_INVALID_ARG,
    PAM_ERR_INVALID_TS, PAM_OK,
};

/// Coefficients a polynomial holds (`PAM_RST_CAPACITY`), degree 11 at most:
/// the capacity of pam-core's seed 002 loops (`Seed002Adaptive`).
pub const PAM_RST_CAPACITY: usize = 12;
/// `sizeof(PamRst)` as the C header spells it (`PAM_RST_SIZE`).
pub const PAM_RST_SIZE: usize = 1024;
/// `_Alignof(PamRst)` as the C header spells it (`PAM_RST_ALIGN`).
pub const PAM_RST_ALIGN: usize = 8;

/// [`PamRstOptions::order`]: the minimum-order solution of the
/// pole-placement equation (seed 002 eq. 18-19).
pub const PAM_DESIGN_MINIMUM: i32 = 0;
/// [`PamRstOptions::order`]: seed 002's high-order controller `F0 + B P`,
/// `G0 - A_R P` with `P` of degree `np` minimising the sum of squares of
/// `G` (eq. 20-23).
pub const PAM_DESIGN_HIGH: i32 = 1;

/// Bytes reserved for the controller: the size minus the four header words.
const STORAGE_BYTES: usize = PAM_RST_SIZE - 16;

/// Written by a successful init ("PAMS").
pub(crate) const MAGIC_INIT: u32 = 0x5041_4D53;

/// The polynomials of the ABI, pam-core's.
pub(crate) type RstPoly = Poly<f32, PAM_RST_CAPACITY>;
type Rst = RstController<f32, PAM_RST_CAPACITY>;

// As for the cascade: the header hard-codes size and alignment.
const _: () = assert!(size_of::<Rst>() <= STORAGE_BYTES);
const _: () = assert!(align_of::<Rst>() <= PAM_RST_ALIGN);
const _: () = assert!(size_of::<PamRst>() == PAM_RST_SIZE);
const _: () = assert!(align_of::<PamRst>() == PAM_RST_ALIGN);
// Eight 4-byte fields; four arrays of 12 floats and four lengths.
const _: () = assert!(size_of::<PamRstOptions>() == 32);
const _: () = assert!(align_of::<PamRstOptions>() == 4);
const _: () = assert!(size_of::<PamRstLaw>() == (4 * PAM_RST_CAPACITY + 4) * 4);
const _: () = assert!(align_of::<PamRstLaw>() == 4);

/// Storage for one RST controller, allocated by the caller; opaque to C.
/// Zero-filled storage reads as not initialised.
#[repr(C, align(8))]
pub struct PamRst {
    /// [`MAGIC_INIT`] once `storage.rst` holds a built controller.
    magic: u32,
    /// The latched `PAM_FAULT_*` code, `PAM_OK` while running.
    fault: i32,
    /// The command while a fault is latched.
    safe_command: f32,
    _reserved: u32,
    storage: Storage,
}

/// The controller, padded to a fixed size (see the cascade's `Storage`).
#[repr(C)]
union Storage {
    _reserve: [u8; STORAGE_BYTES],
    rst: Rst,
}

// SAFETY: `repr(C)`, `magic: u32` first; every other field is plain data
// or a union with a byte array, valid for any initialised bytes; only
// `build_into` sets the magic word, in the write that stores the controller.
unsafe impl Handle for PamRst {
    const MAGIC: u32 = MAGIC_INIT;
}

impl ScalarLaw for PamRst {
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
        self.rst_mut().step(r, y)
    }
    fn preset_law(&mut self, u: f32) -> Result<(), pam_core::Error> {
        self.rst_mut().preset(u)
    }
    fn reset_law(&mut self) {
        self.rst_mut().reset();
    }
}

impl PamRst {
    /// The controller.
    fn rst(&self) -> &Rst {
        // SAFETY: a `PamRst` is only handed out by `checked`, which checks
        // `magic == MAGIC_INIT`; `build_into` sets that only in the same
        // write that stores a built controller in `storage.rst`.
        unsafe { &self.storage.rst }
    }
    /// The controller, mutably.
    fn rst_mut(&mut self) -> &mut Rst {
        // SAFETY: as in `rst`.
        unsafe { &mut self.storage.rst }
    }
}

/// How [`pam_rst_init_law`] and [`pam_rst_init_design`] build the
/// controller; [`pam_rst_options_default`] fills in seed 002's.
#[repr(C)]
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PamRstOptions {
    /// Sample time (s), finite and positive; seed 002's is 0.025.
    pub ts_s: f32,
    /// Lower command limit (the plant's input unit), not NaN;
    /// `-INFINITY` for none.
    pub u_min: f32,
    /// Upper command limit, above `u_min`; `INFINITY` for none.
    pub u_max: f32,
    /// The command while a fault is latched, finite and within the limits.
    pub safe_command: f32,
    /// 1: `R = (1 - z^-1) F`, the integrator in the forward path (and in
    /// a design `A_R = (1 - z^-1) A`); 0: `R = F`.
    pub integrator: i32,
    /// Design only: [`PAM_DESIGN_MINIMUM`] or [`PAM_DESIGN_HIGH`].
    pub order: i32,
    /// Design only, with [`PAM_DESIGN_HIGH`]: the degree of `P`,
    /// `0..=PAM_RST_CAPACITY - 1`.
    pub np: i32,
    /// Design only: the demand filter's cut-off (Hz), below the Nyquist
    /// frequency `1 / (2 ts_s)`; 0 designs without it.
    pub demand_filter_hz: f32,
}

impl PamRstOptions {
    /// Seed 002's controller: 25 ms, the duty cycle 0..1, safe at duty 0,
    /// the integrator, the high-order design with `np = 2`, no demand
    /// filter.
    fn seed002() -> Self {
        PamRstOptions {
            ts_s: SEED002_SAMPLE_TIME as f32,
            u_min: 0.0,
            u_max: 1.0,
            safe_command: 0.0,
            integrator: 1,
            order: PAM_DESIGN_HIGH,
            np: 2,
            demand_filter_hz: 0.0,
        }
    }

    /// The options' own checks, before pam-core sees them: the sample
    /// time, the flags, the limits and the safe command.
    fn validated(&self) -> Result<bool, i32> {
        if !(self.ts_s.is_finite() && self.ts_s > 0.0) {
            return Err(PAM_ERR_INVALID_TS);
        }
        let integrator = match self.integrator {
            0 => false,
            1 => true,
            _ => return Err(PAM_ERR_INVALID_ARG),
        };
        // NaN fails the comparisons.
        let ordered = self.u_min < self.u_max;
        let safe = self.safe_command.is_finite()
            && self.safe_command >= self.u_min
            && self.safe_command <= self.u_max;
        if !(ordered && safe) {
            return Err(PAM_ERR_INVALID_ARG);
        }
        Ok(integrator)
    }

    /// The design order of the flags.
    fn design_order(&self) -> Result<DesignOrder, i32> {
        match (self.order, usize::try_from(self.np)) {
            (PAM_DESIGN_MINIMUM, _) => Ok(DesignOrder::Minimum),
            (PAM_DESIGN_HIGH, Ok(np)) if np < PAM_RST_CAPACITY => Ok(DesignOrder::High { np }),
            _ => Err(PAM_ERR_INVALID_ARG),
        }
    }
}

/// An RST law's polynomials as C reads them: coefficient `k` of `z^-k` at
/// index `k`, `*_len` (degree + 1) of them used, the rest 0.
#[repr(C)]
#[derive(Copy, Clone, Debug)]
pub struct PamRstLaw {
    /// `F`, monic.
    pub f: [f32; PAM_RST_CAPACITY],
    /// `G`, the feedback polynomial.
    pub g: [f32; PAM_RST_CAPACITY],
    /// `H`, the demand polynomial (one coefficient without demand filter).
    pub h: [f32; PAM_RST_CAPACITY],
    /// `R = (1 - z^-1) F` with the integrator, `F` without.
    pub r: [f32; PAM_RST_CAPACITY],
    /// Coefficients used in `f`.
    pub f_len: i32,
    /// Coefficients used in `g`.
    pub g_len: i32,
    /// Coefficients used in `h`.
    pub h_len: i32,
    /// Coefficients used in `r`.
    pub r_len: i32,
}

impl From<&RstLaw<f32, PAM_RST_CAPACITY>> for PamRstLaw {
    fn from(law: &RstLaw<f32, PAM_RST_CAPACITY>) -> Self {
        /// The coefficients and their count (at most the capacity, 12).
        fn c(p: &RstPoly) -> ([f32; PAM_RST_CAPACITY], i32) {
            let mut out = [0.0; PAM_RST_CAPACITY];
            let mut len = 0;
            for (slot, &x) in out.iter_mut().zip(p.coeffs()) {
                *slot = x;
                len += 1;
            }
            (out, len)
        }
        let (f, f_len) = c(law.f());
        let (g, g_len) = c(law.g());
        let (h, h_len) = c(law.h());
        let (r, r_len) = c(law.r());
        PamRstLaw {
            f,
            g,
            h,
            r,
            f_len,
            g_len,
            h_len,
            r_len,
        }
    }
}

/// The polynomial of the `len` coefficients at `p`.
///
/// # Safety
/// As for [`c_array`].
unsafe fn poly(p: *const f32, len: usize) -> Result<RstPoly, i32> {
    // SAFETY: forwarded from this function's contract.
    let coeffs = unsafe { c_array(p, len, PAM_RST_CAPACITY) }?;
    Poly::from_slice(coeffs).map_err(|_| PAM_ERR_INVALID_ARG)
}

/// The options behind `options`, or the code to return.
///
/// # Safety
/// `options` must be null or point to a readable `PamRstOptions`.
unsafe fn read_options(options: *const PamRstOptions) -> Result<PamRstOptions, i32> {
    if !usable(options) {
        return Err(PAM_ERR_BAD_POINTER);
    }
    // SAFETY: non-null, aligned, readable by the contract; a copy.
    Ok(unsafe { options.read() })
}

/// The controller of `law` with the options' sample time and limits.
fn controller(
    law: Result<RstLaw<f32, PAM_RST_CAPACITY>, i32>,
    o: &PamRstOptions,
) -> Result<Rst, i32> {
    let config = RstConfig::builder(o.ts_s, law?)
        .limits(o.u_min, o.u_max)
        .build()
        .map_err(|_| PAM_ERR_CONFIG)?;
    Ok(RstController::new(config))
}

/// Builds into `out`, or marks it not initialised.
///
/// # Safety
/// `out` must be usable and point to writable memory of `PAM_RST_SIZE`
/// bytes that nothing else accesses during the call.
unsafe fn build_into(out: *mut PamRst, built: Result<(Rst, f32), i32>) -> i32 {
    match built {
        Ok((rst, safe_command)) => {
            // SAFETY: by the contract; `write` neither reads nor drops the
            // old contents. Magic and controller are stored in one write.
            unsafe {
                out.write(PamRst {
                    magic: MAGIC_INIT,
                    fault: PAM_OK,
                    safe_command,
                    _reserved: 0,
                    storage: Storage { rst },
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

/// Seed 002's controller options into `*out`: `ts_s` 0.025, limits 0..1
/// (the duty cycle), `safe_command` 0, the integrator, [`PAM_DESIGN_HIGH`]
/// with `np` 2, no demand filter. Returns [`PAM_OK`] or
/// [`PAM_ERR_BAD_POINTER`], with nothing written.
///
/// # Safety
/// `out` must be null or point to a writable `PamRstOptions`.
#[no_mangle]
pub unsafe extern "C" fn pam_rst_options_default(out: *mut PamRstOptions) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { write_out(out, PamRstOptions::seed002()) }
}

/// Builds the controller `R u = H r - G y` of the given `F`, `G`, `H`
/// (`f_len`, `g_len`, `h_len` coefficients, 1 to `PAM_RST_CAPACITY` each;
/// `F(0) != 0`, the three are divided by it if it is not 1) with the
/// options' sample time, limits, safe command and integrator
/// (`RstLaw::new`); the design fields are not read.
///
/// Returns [`PAM_OK`]; [`PAM_ERR_BAD_POINTER`] for a null or misaligned
/// pointer; [`PAM_ERR_INVALID_TS`]; [`PAM_ERR_INVALID_ARG`] for a length of
/// 0 or above the capacity, a NaN or infinite coefficient, an integrator
/// flag other than 0 or 1, NaN or unordered limits, a safe command outside
/// them; [`PAM_ERR_CONFIG`] when pam-core refuses the law (`F(0) = 0`, `R`
/// too long for the capacity). On failure `*out` is marked not
/// initialised (if `out` is usable).
///
/// # Safety
/// `out` must be null or point to writable memory of `PAM_RST_SIZE` bytes
/// that nothing else accesses during the call (its previous contents do
/// not matter); `f`, `g`, `h` must be null or point to `f_len`, `g_len`,
/// `h_len` readable floats; `options` null or a readable `PamRstOptions`.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn pam_rst_init_law(
    out: *mut PamRst,
    f: *const f32,
    f_len: usize,
    g: *const f32,
    g_len: usize,
    h: *const f32,
    h_len: usize,
    options: *const PamRstOptions,
) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    let built = || -> Result<(Rst, f32), i32> {
        // SAFETY: forwarded from this function's contract.
        let (f, g, h, o) = unsafe {
            (
                poly(f, f_len)?,
                poly(g, g_len)?,
                poly(h, h_len)?,
                read_options(options)?,
            )
        };
        let integrator = o.validated()?;
        let law = RstLaw::new(f, g, h, integrator).map_err(|_| PAM_ERR_CONFIG);
        Ok((controller(law, &o)?, o.safe_command))
    };
    // SAFETY: `out` is usable; the rest is forwarded from the contract.
    unsafe { build_into(out, built()) }
}

/// Designs the controller by pole placement for the plant `A y = B u`
/// (`B` with its delay as leading zeros) and the closed-loop polynomial
/// `T` (`a_len`, `b_len`, `t_len` coefficients, 1 to `PAM_RST_CAPACITY`
/// each): solves `A_R F + B G = T` (`A_R = (1 - z^-1) A` with the
/// integrator) with the options' order and sets `H` for unit static gain
/// (`RstLaw::from_design`); with a demand filter of `demand_filter_hz`,
/// `A_R F + B G = T H_o` and `H = k H_o` (`RstLaw::with_demand_filter`).
///
/// Returns as [`pam_rst_init_law`]; [`PAM_ERR_INVALID_ARG`] also for an
/// unknown order, `np` outside `0..PAM_RST_CAPACITY`, a demand filter
/// cut-off that is negative, NaN or infinite; [`PAM_ERR_CONFIG`] when
/// pam-core refuses the design: `A_R` and `B` not coprime (a common root,
/// e.g. `B = 0`), `B(1) = 0` without the integrator, a system beyond the
/// solver's capacity, a cut-off at or above the Nyquist frequency.
///
/// # Safety
/// As for [`pam_rst_init_law`], with `a`, `b`, `t` for `f`, `g`, `h`.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn pam_rst_init_design(
    out: *mut PamRst,
    a: *const f32,
    a_len: usize,
    b: *const f32,
    b_len: usize,
    t: *const f32,
    t_len: usize,
    options: *const PamRstOptions,
) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    let built = || -> Result<(Rst, f32), i32> {
        // SAFETY: forwarded from this function's contract.
        let (a, b, t, o) = unsafe {
            (
                poly(a, a_len)?,
                poly(b, b_len)?,
                poly(t, t_len)?,
                read_options(options)?,
            )
        };
        let integrator = o.validated()?;
        let order = o.design_order()?;
        let hz = o.demand_filter_hz;
        if !(hz.is_finite() && hz >= 0.0) {
            return Err(PAM_ERR_INVALID_ARG);
        }
        let law = if hz == 0.0 {
            RstLaw::from_design(&a, &b, &t, order, integrator)
        } else {
            demand_filter(hz, o.ts_s).and_then(|filter: RstPoly| {
                RstLaw::with_demand_filter(&a, &b, &t, &filter, order, integrator)
            })
        };
        Ok((
            controller(law.map_err(|_| PAM_ERR_CONFIG), &o)?,
            o.safe_command,
        ))
    };
    // SAFETY: `out` is usable; the rest is forwarded from the contract.
    unsafe { build_into(out, built()) }
}

/// One sample: the reference `r` and the measurement `y` (the plant's
/// output unit) in, the limited command `u` out through `command`.
///
/// Returns [`PAM_OK`]; or a positive `PAM_FAULT_*` code while the
/// controller holds its safe command (`safe_command`), latched by a NaN or
/// infinite measurement (`PAM_FAULT_NONFINITE_MEASUREMENT`) or reference
/// (`PAM_FAULT_NONFINITE_SETPOINT`) until [`pam_rst_reset`]; or a negative
/// code, with nothing written and the controller not advanced, for a bad
/// pointer or an uninitialised `c`. (A finite sample whose command would
/// overflow holds the last command, pam-core's `RstController::step`.)
///
/// # Safety
/// `c` must be null or point to a `PamRst` that is zero-filled or was
/// passed to an init function; `command` must be null or point to a
/// writable `float`. Nothing else may access `*c` during the call.
#[no_mangle]
pub unsafe extern "C" fn pam_rst_step(c: *mut PamRst, r: f32, y: f32, command: *mut f32) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { scalar_step(c, r, y, command) }
}

/// Bumpless start at the command `u` (limited): the applied-command
/// history becomes `u` (`RstController::preset`; with the integrator and
/// `r = y` the next command is `u`). A latched fault stays.
///
/// Returns [`PAM_OK`], [`PAM_ERR_INVALID_ARG`] for a NaN or infinite `u`
/// (nothing changed), or a negative code for a bad or uninitialised `c`.
///
/// # Safety
/// As for [`pam_rst_step`].
#[no_mangle]
pub unsafe extern "C" fn pam_rst_preset(c: *mut PamRst, u: f32) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { scalar_preset(c, u) }
}

/// Clears the histories (at rest at `u = 0`) and any latched fault; the
/// law and options stay. Returns [`PAM_OK`] or a negative code.
///
/// # Safety
/// As for [`pam_rst_step`].
#[no_mangle]
pub unsafe extern "C" fn pam_rst_reset(c: *mut PamRst) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { scalar_reset(c) }
}

/// The latched fault: [`PAM_OK`], a positive `PAM_FAULT_*` code, or a
/// negative code for a bad pointer or an uninitialised `c`.
///
/// # Safety
/// As for [`pam_rst_step`], except that `*c` is only read.
#[no_mangle]
pub unsafe extern "C" fn pam_rst_fault(c: *const PamRst) -> i32 {
    // SAFETY: forwarded from this function's contract.
    unsafe { scalar_fault(c) }
}

/// The controller's law into `*out`. Returns [`PAM_OK`] or a negative
/// code, with nothing written.
///
/// # Safety
/// As for [`pam_rst_fault`]; `out` must be null or point to a writable
/// `PamRstLaw`.
#[no_mangle]
pub unsafe extern "C" fn pam_rst_law(c: *const PamRst, out: *mut PamRstLaw) -> i32 {
    if !usable(out) {
        return PAM_ERR_BAD_POINTER;
    }
    // SAFETY: forwarded from this function's contract.
    let law = match unsafe { checked(c) } {
        Ok(c) => PamRstLaw::from(c.rst().config().law()),
        Err(code) => return code,
    };
    // SAFETY: non-null, aligned, writable by the contract; a raw write.
    unsafe { out.write(law) };
    PAM_OK
}

/// `sizeof(PamRst)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_rst_size() -> usize {
    size_of::<PamRst>()
}

/// `_Alignof(PamRst)` on the Rust side; C checks it against its own.
#[no_mangle]
pub extern "C" fn pam_rst_align() -> usize {
    align_of::<PamRst>()
}
