//! RST (two-degree-of-freedom polynomial) pole-placement controller, with
//! seed 002's integrator in the loop and seed 001's demand filter.
//!
//! # Control law
//!
//! For a plant `A(z^-1) y(k) = B(z^-1) u(k)` (`B` carrying its delay as
//! leading zeros, see [`crate::linear::poly`]) the controller is
//!
//! ```text
//! R(z^-1) u(k) = H(z^-1) r(k) - G(z^-1) y(k)
//! R = (1 - z^-1) F      with the integrator (seed 002 Fig. 5, eq. 12)
//! R = F                 without it
//! F = 1 + f_1 z^-1 + ... (monic, eq. 13),  G = g_0 + g_1 z^-1 + ... (eq. 14)
//! ```
//!
//! `r` is the reference and `y` the measurement in the plant's output unit
//! (rad for seed 001, volt for seed 002), `u` the command in its input unit
//! (V, or duty cycle 0..1). The closed loop is
//!
//! ```text
//! y = B H / (A R + B G) r,        A R + B G = T   (the pole-placement equation, eq. 17)
//! ```
//!
//! so [`RstLaw::from_design`] solves `A_R F + B G = T` with
//! [`Diophantine`] (`A_R = (1 - z^-1) A` with the integrator, `A` without)
//! and picks `H` for unit static gain: `H = G(1)` with the integrator
//! (eq. 15; then `B(1) G(1) = T(1)` because `A_R(1) = 0`), `H = T(1) / B(1)`
//! without it. Either way `H` is a scalar. With the integrator the loop has
//! zero steady-state error for constant references *and* constant load or
//! offset disturbances (seed 002's `d` of eq. 11); without it only if `A`
//! itself has a root at `z = 1` (seed 001's eq. (1) does:
//! `A = (1 - z^-1)(1 - 0.76 z^-1)`) and there is no input disturbance.
//!
//! # Seed 001's demand filter, as read here
//!
//! Seed 001 (Richardson et al., section 4) augments a pole-placement
//! controller with a "demand filter" `H` (Fig. 6: `H` acts on the demand
//! `theta_3d` ahead of the summing junction, `G` in the feedback path,
//! `1/F` ahead of the plant) and states, after Vaughan & Plummer (1990),
//! that in the closed loop
//!
//! ```text
//! y_t = B / A_m r_t + F A / (A_m H) e_t                                    eq. (2)
//! ```
//!
//! `H` "only appears in the part of the transfer function that connects
//! errors in measurement and output response". Eq. (2) holds exactly (up
//! to the static-gain constant `k` on the reference, which it leaves out)
//! when `H(z^-1)` is a polynomial placed both on the demand and among the
//! closed-loop poles:
//!
//! ```text
//! A_R F + B G = A_m H_o          (design; H_o monic, deg 1)
//! R u = k H_o r - G y            (the law; demand polynomial H = k H_o)
//! k = A_m(1) / B(1)              (unit static gain; = G(1) / H_o(1) with the integrator)
//! ```
//!
//! `A_m` holds the closed-loop poles of the reference response (seed 001:
//! `0.3 +/- 0.05i`), `H_o` is seed 001's filter: a first-order low-pass
//! `1 / H_o` with cut-off `f_c`, discretised by pole matching,
//!
//! ```text
//! H_o(z^-1) = 1 - h z^-1,   h = exp(-2 pi f_c Ts)    (6 Hz at Ts = 10 ms: h = 0.68593)
//! ```
//!
//! ([`demand_filter`]). Writing `y_m = y + e` for the measured output
//! (measurement error `e`) and `v` for a disturbance added to the output,
//! the loop gives
//!
//! ```text
//! r -> y :   B k H_o / (A_m H_o)   = k B / A_m            (H_o cancels: unchanged)
//! r -> u :   A k H_o / (A_m H_o)   = k A / A_m            (unchanged too)
//! e -> u :  -A G / (A_m H_o)                              (measurement noise to command)
//! e -> y :  -B G / (A_m H_o)
//! v -> y :   A R / (A_m H_o)       = A F / (A_m H_o)  without the integrator: eq. (2)
//! ```
//!
//! so the reference response is exactly that of the controller without the
//! filter (designed for `A_m` alone, the extra closed-loop pole the
//! minimum-order design needs then sitting at `z = 0`), while every path
//! from measurement errors is low-passed by `1 / H_o` and uses the `G` of
//! the slower characteristic polynomial: for seed 001 the feedback gain at
//! the Nyquist frequency falls from `|G(-1)| = 26.7` to
//! `|G(-1) / H_o(-1)| = 7.0` V/rad, and the controller itself becomes
//! stable (`F = 1 + 1.16 z^-1` has its root at `-1.16`,
//! `F = 1 + 0.474 z^-1` at `-0.474`). With 1 mrad of white measurement
//! noise on the eq. (1) loop (test
//! `demand_filter_attenuates_measurement_noise`) the control signal's
//! standard deviation falls from 0.0367 V to 0.0111 V (ratio 3.3) and the
//! output's from 1.4 to 0.7 mrad. The filter is seed 001's noise-rejection
//! knob with the reference response held fixed; in Astrom & Wittenmark's
//! terms (*Computer-Controlled Systems*, the polynomial design with an
//! observer polynomial) `H_o` is the observer polynomial and `k H_o` the
//! usual `T = t_0 A_o`. [`RstLaw::with_demand_filter`] builds it; the tests
//! prove the unchanged reference response in simulation to 1e-9 and measure
//! the noise reduction.
//!
//! # Saturation and anti-windup
//!
//! The law is run in the form
//!
//! ```text
//! v(k) = H r(k) - G y(k) + (1 - R) u_a(k)      (1 - R has no z^0 term)
//! u(k) = u_a(k) = clamp(v(k), u_min, u_max)
//! ```
//!
//! where `u_a` is the *applied* (limited) command: the controller's memory
//! holds what the plant actually received, never the unlimited value. With
//! the integrator this is the incremental form `u(k) = u(k-1) + du(k)` whose
//! `F` recursion uses the applied increments. It is Astrom & Wittenmark's
//! anti-windup arrangement of a polynomial controller
//! (`A_o v = T r - S y + (A_o - R) u`) with `A_o = 1`: while the command
//! stays limited the controller is a finite-memory function of `y`, `r` and
//! the applied `u`, so nothing winds up, and the command leaves the limit
//! as soon as `v` does. Unlimited, it is exactly `R u = H r - G y`.
//!
//! # Start, retune, bad input
//!
//! * [`RstController::reset`] clears the histories (the loop "was at rest
//!   at `u = 0`"); the first step fills the `r` and `y` histories with its
//!   own values (as if they had been constant).
//! * [`RstController::preset`] sets the applied-command history to `u`
//!   (the loop "was at rest at `u`") for a bumpless start: the next output
//!   is `H(1) r - G(1) y + (1 - R(1)) u`, which with the integrator
//!   (`R(1) = 0`, `H(1) = G(1)`) is `u + G(1) (r - y)`: exactly `u` when the
//!   loop is closed on its set-point (`r = y`). (Without the integrator a
//!   law is at rest only where `F(1) u = H(1) r - G(1) y`.)
//! * [`RstController::retune`] swaps the polynomials and keeps the
//!   histories (the adaptive loop redesigns every sample this way). With the
//!   integrator the command level carries over (`u(k) = u(k-1) + du(k)`), and
//!   at rest (`r = y`, constant `u`) the next output is unchanged for any
//!   law with `H(1) = G(1)`.
//! * A non-finite `r` or `y` returns the last output and leaves the state
//!   untouched (as [`crate::control::pid::Pid::update`]); so does an update whose
//!   `v` would overflow.

use crate::error::{finite, positive, Error};
use crate::linear::diophantine::Diophantine;
use crate::linear::poly::Poly;
use crate::real::Real;

/// Which solution of the pole-placement equation a design uses.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum DesignOrder {
    /// The minimum-order `F0, G0` (seed 002 eq. 18-19,
    /// [`Diophantine::min_order`]).
    Minimum,
    /// Seed 002's high-order controller `F0 + B P`, `G0 - A_R P` with `P`
    /// of degree `np` minimising the sum of squares of `G` (eq. 20-23,
    /// [`Diophantine::high_order`]); the paper uses `np = 2`.
    High {
        /// Degree of `P`.
        np: usize,
    },
}

/// The polynomials of one RST law `R u = H r - G y` (module docs), with
/// `F` normalised to monic and `R = (1 - z^-1) F` or `F` precomputed.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RstLaw<T, const N: usize> {
    f: Poly<T, N>,
    g: Poly<T, N>,
    h: Poly<T, N>,
    r: Poly<T, N>,
    integrator: bool,
}

impl<T: Real, const N: usize> RstLaw<T, N> {
    /// A law from `F`, `G`, `H` (a scalar `H` is a degree-0 polynomial) and
    /// the integrator flag. `F(0)` must be non-zero; if it is not 1, all
    /// three polynomials are divided by it (the same law). `H` may be zero
    /// (a pure regulator).
    ///
    /// Errors: `NonFinite("f" | "g" | "h")`; `Inconsistent("f")` for
    /// `F(0) = 0` (the law would not determine `u(k)`);
    /// `CapacityExceeded("f")` if `R = (1 - z^-1) F` needs more than `N`
    /// coefficients.
    pub fn new(
        f: Poly<T, N>,
        g: Poly<T, N>,
        h: Poly<T, N>,
        integrator: bool,
    ) -> Result<Self, Error> {
        for (p, name) in [(&f, "f"), (&g, "g"), (&h, "h")] {
            if !p.is_finite() {
                return Err(Error::NonFinite(name));
            }
        }
        Self::normalized(f, g, h, integrator)
    }

    /// [`RstLaw::new`] for finite `F`, `G`, `H`: divides by `F(0)` (and
    /// checks the quotients, which can overflow) unless it is 1, and forms
    /// `R`.
    fn normalized(
        f: Poly<T, N>,
        g: Poly<T, N>,
        h: Poly<T, N>,
        integrator: bool,
    ) -> Result<Self, Error> {
        let f0 = f.coeff(0);
        if f0 == T::zero() {
            return Err(Error::Inconsistent("f"));
        }
        let (f, g, h) = if f0 == T::one() {
            (f, g, h)
        } else {
            let k = T::one() / f0;
            let scaled = (f.scale(k), g.scale(k), h.scale(k));
            for (p, name) in [(&scaled.0, "f"), (&scaled.1, "g"), (&scaled.2, "h")] {
                if !p.is_finite() {
                    return Err(Error::NonFinite(name));
                }
            }
            scaled
        };
        let r = if integrator {
            Poly::<T, N>::difference()
                .and_then(|d| d.mul(&f))
                .map_err(|_| Error::CapacityExceeded("f"))?
        } else {
            f
        };
        Ok(Self {
            f,
            g,
            h,
            r,
            integrator,
        })
    }

    /// Pole placement (module docs): solves `A_R F + B G = T` for the plant
    /// `A y = B u` (`A_R = (1 - z^-1) A` if `integrator`), with the
    /// minimum-order or seed 002's high-order solution, and sets the scalar
    /// `H = G(1)` (integrator; seed 002 eq. 15) or `H = T(1) / B(1)` so the
    /// closed loop `B H / T` has unit static gain.
    ///
    /// `T` is the whole characteristic polynomial; if its degree is below
    /// the one the minimum-order solution has (`deg A_R + deg F`), the
    /// remaining closed-loop poles sit at `z = 0`.
    ///
    /// Errors: those of [`Diophantine::new`], [`Diophantine::min_order`] and
    /// [`Diophantine::high_order`] (`Inconsistent("b")` when `A_R` and `B`
    /// have a common factor); `Inconsistent("b")` for `B(1) = 0` without
    /// the integrator; `CapacityExceeded("a")` if `(1 - z^-1) A` does not
    /// fit; [`RstLaw::new`]'s.
    pub fn from_design(
        a: &Poly<T, N>,
        b: &Poly<T, N>,
        t: &Poly<T, N>,
        order: DesignOrder,
        integrator: bool,
    ) -> Result<Self, Error> {
        Self::design(a, b, t, None, order, integrator)
    }

    /// Pole placement with seed 001's demand filter (module docs): solves
    /// `A_R F + B G = A_m H_o` and sets `H = k H_o`,
    /// `k = G(1) / H_o(1)` with the integrator, `A_m(1) / B(1)` without
    /// (the same number: `B(1) G(1) = A_m(1) H_o(1)`), so that `r -> y` is
    /// `k B / A_m` whatever `H_o` is. `am` carries the reference-response
    /// poles, `filter` is `H_o` (monic; see [`demand_filter`]).
    ///
    /// Errors: as [`RstLaw::from_design`]; `NonFinite("filter")`,
    /// `Inconsistent("filter")` if `H_o(0) != 1` or `H_o(1) = 0` (a filter
    /// pole at `z = 1` would cancel the static gain),
    /// `CapacityExceeded("t")` if `A_m H_o` does not fit.
    pub fn with_demand_filter(
        a: &Poly<T, N>,
        b: &Poly<T, N>,
        am: &Poly<T, N>,
        filter: &Poly<T, N>,
        order: DesignOrder,
        integrator: bool,
    ) -> Result<Self, Error> {
        if !filter.is_finite() {
            return Err(Error::NonFinite("filter"));
        }
        if filter.coeff(0) != T::one() || filter.eval_at_one() == T::zero() {
            return Err(Error::Inconsistent("filter"));
        }
        let t: Poly<T, N> = am.mul(filter).map_err(|_| Error::CapacityExceeded("t"))?;
        Self::design(a, b, &t, Some(filter), order, integrator)
    }

    fn design(
        a: &Poly<T, N>,
        b: &Poly<T, N>,
        t: &Poly<T, N>,
        filter: Option<&Poly<T, N>>,
        order: DesignOrder,
        integrator: bool,
    ) -> Result<Self, Error> {
        let a_r = if integrator {
            Poly::<T, N>::difference()
                .and_then(|d| d.mul(a))
                .map_err(|_| Error::CapacityExceeded("a"))?
        } else {
            *a
        };
        let dio = Diophantine::new(a_r, *b, *t)?;
        let sol = match order {
            DesignOrder::Minimum => dio.min_order()?,
            DesignOrder::High { np } => dio.high_order(np)?,
        };
        let gain = if integrator {
            sol.h()
        } else {
            let b1 = b.eval_at_one();
            if b1 == T::zero() {
                return Err(Error::Inconsistent("b"));
            }
            t.eval_at_one() / b1
        };
        let h = match filter {
            None => Poly::from_slice(&[gain]).map_err(|e| e.renamed("h"))?,
            Some(ho) => ho.scale(gain / ho.eval_at_one()),
        };
        if !h.is_finite() {
            return Err(Error::NonFinite("h"));
        }
        // The solver returns finite `F` and `G` only (its `NonFinite("f" |
        // "g")`), so `RstLaw::new`'s check of them would repeat its own.
        Self::normalized(sol.f, sol.g, h, integrator)
    }

    /// `F` (monic).
    pub fn f(&self) -> &Poly<T, N> {
        &self.f
    }
    /// `G`, the feedback polynomial.
    pub fn g(&self) -> &Poly<T, N> {
        &self.g
    }
    /// `H`, the demand polynomial (degree 0 for a scalar `H`).
    pub fn h(&self) -> &Poly<T, N> {
        &self.h
    }
    /// `R = (1 - z^-1) F` with the integrator, else `F`.
    pub fn r(&self) -> &Poly<T, N> {
        &self.r
    }
    /// Whether the law integrates (`R = (1 - z^-1) F`).
    pub fn integrator(&self) -> bool {
        self.integrator
    }
    /// `H(1)`, the static gain from the reference (seed 002 eq. 24 prints
    /// 0.0425 for its controllers).
    pub fn reference_gain(&self) -> T {
        self.h.eval_at_one()
    }
    /// The closed-loop characteristic polynomial `A R + B G` for the plant
    /// `A y = B u`, in the caller's capacity `M` (its z-plane roots are the
    /// closed-loop poles). `CapacityExceeded("product")` if it does not fit.
    pub fn characteristic<const M: usize>(
        &self,
        a: &Poly<T, N>,
        b: &Poly<T, N>,
    ) -> Result<Poly<T, M>, Error> {
        let ar: Poly<T, M> = a.mul(&self.r)?;
        let bg: Poly<T, M> = b.mul(&self.g)?;
        Ok(ar.add(&bg))
    }
}

/// The pole `h = exp(-2 pi f_c Ts)` of a first-order low-pass with cut-off
/// `cutoff_hz` (Hz) sampled at `ts` (s), by pole matching of
/// `1 / (s / (2 pi f_c) + 1)`. Seed 001: 6 Hz at 10 ms gives 0.68593.
///
/// Errors: `NotPositive("cutoff_hz" | "ts")` (or `NonFinite`);
/// `OutOfRange("cutoff_hz")` at or above the Nyquist frequency `1 / (2 ts)`.
pub fn low_pass_pole<T: Real>(cutoff_hz: T, ts: T) -> Result<T, Error> {
    positive("cutoff_hz", cutoff_hz)?;
    positive("ts", ts)?;
    if cutoff_hz * ts >= T::lit(0.5) {
        return Err(Error::OutOfRange("cutoff_hz"));
    }
    Ok((-T::two_pi() * cutoff_hz * ts).exp())
}

/// Seed 001's demand filter polynomial `H_o = 1 - h z^-1`,
/// `h` = [`low_pass_pole`]`(cutoff_hz, ts)`: `1 / H_o` is the first-order
/// low-pass (module docs). Errors as [`low_pass_pole`];
/// `CapacityExceeded("filter")` for `N < 2`.
pub fn demand_filter<T: Real, const N: usize>(cutoff_hz: T, ts: T) -> Result<Poly<T, N>, Error> {
    let h = low_pass_pole(cutoff_hz, ts)?;
    Poly::from_slice(&[T::one(), -h]).map_err(|e| e.renamed("filter"))
}

/// Validated RST configuration: a law, the sample time and the output
/// limits. Build it with [`RstConfig::builder`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RstConfig<T, const N: usize> {
    law: RstLaw<T, N>,
    ts: T,
    out_min: T,
    out_max: T,
}

/// Builder for [`RstConfig`]; checked in [`RstBuilder::build`].
#[derive(Copy, Clone, Debug)]
pub struct RstBuilder<T, const N: usize> {
    cfg: RstConfig<T, N>,
}

impl<T: Real, const N: usize> RstConfig<T, N> {
    /// Starts a configuration for `law` at sample time `ts` (s), with
    /// unlimited output.
    pub fn builder(ts: T, law: RstLaw<T, N>) -> RstBuilder<T, N> {
        RstBuilder {
            cfg: RstConfig {
                law,
                ts,
                out_min: T::lit(f64::NEG_INFINITY),
                out_max: T::lit(f64::INFINITY),
            },
        }
    }
    /// The control law.
    pub fn law(&self) -> &RstLaw<T, N> {
        &self.law
    }
    /// Sample time (s).
    pub fn ts(&self) -> T {
        self.ts
    }
    /// Output limits `(min, max)`.
    pub fn limits(&self) -> (T, T) {
        (self.out_min, self.out_max)
    }
}

impl<T: Real, const N: usize> RstBuilder<T, N> {
    /// Sets the output (command) limits, e.g. seed 002's duty cycle 0..1.
    pub fn limits(mut self, min: T, max: T) -> Self {
        self.cfg.out_min = min;
        self.cfg.out_max = max;
        self
    }
    /// Validates and returns the configuration: `ts > 0`, limits ordered
    /// and not NaN (infinite limits allowed).
    pub fn build(self) -> Result<RstConfig<T, N>, Error> {
        let c = self.cfg;
        positive("ts", c.ts)?;
        if c.out_min.is_nan() {
            return Err(Error::NonFinite("out_min"));
        }
        if c.out_max.is_nan() {
            return Err(Error::NonFinite("out_max"));
        }
        if c.out_max == T::lit(f64::NEG_INFINITY) {
            return Err(Error::Inconsistent("out_max"));
        }
        if c.out_min >= c.out_max {
            return Err(Error::Inconsistent("out_min"));
        }
        Ok(c)
    }
}

/// The RST controller's state: the signal histories, small and `Copy`.
/// Entry `i` of each history is the value at `k - 1 - i`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RstState<T, const N: usize> {
    /// Applied (limited) commands `u(k-1), u(k-2), ...`.
    pub past_u: [T; N],
    /// Measurements `y(k-1), ...`.
    pub past_y: [T; N],
    /// References `r(k-1), ...`.
    pub past_r: [T; N],
    /// Last (limited) output.
    pub output: T,
    /// False until the first step after a reset or preset (the `r` and
    /// `y` histories are then filled with that step's values).
    pub primed: bool,
}

impl<T: Real, const N: usize> RstState<T, N> {
    fn at_rest(u: T) -> Self {
        Self {
            past_u: [u; N],
            past_y: [T::zero(); N],
            past_r: [T::zero(); N],
            output: u,
            primed: false,
        }
    }
}

/// A discrete RST controller (module docs).
#[derive(Copy, Clone, Debug)]
pub struct RstController<T, const N: usize> {
    config: RstConfig<T, N>,
    state: RstState<T, N>,
}

/// `buf[lag - 1]`, or `now` for lag 0.
#[inline]
fn lagged<T: Real, const N: usize>(buf: &[T; N], now: T, lag: usize) -> T {
    match lag.checked_sub(1) {
        None => now,
        Some(i) => buf.get(i).copied().unwrap_or_else(T::zero),
    }
}

/// Shifts `x` into the front of `buf` (the oldest entry drops out);
/// panic-free for any `N`.
#[inline]
fn push<T: Copy, const N: usize>(buf: &mut [T; N], x: T) {
    let mut carry = x;
    for slot in buf.iter_mut() {
        core::mem::swap(slot, &mut carry);
    }
}

impl<T: Real, const N: usize> RstController<T, N> {
    /// A controller at rest at `u = 0`.
    pub fn new(config: RstConfig<T, N>) -> Self {
        Self {
            config,
            state: RstState::at_rest(T::zero()),
        }
    }

    /// One sample: the limited command for reference `r` and measurement
    /// `y` (module docs). Non-finite input holds the last output.
    pub fn step(&mut self, r: T, y: T) -> T {
        if !(r.is_finite() && y.is_finite()) {
            return self.state.output;
        }
        let law = &self.config.law;
        let s = &mut self.state;
        if !s.primed {
            s.past_r = [r; N];
            s.past_y = [y; N];
        }
        let mut v = T::zero();
        for (i, hi) in law.h.coeffs().iter().enumerate() {
            v += *hi * lagged(&s.past_r, r, i);
        }
        for (i, gi) in law.g.coeffs().iter().enumerate() {
            v -= *gi * lagged(&s.past_y, y, i);
        }
        for (i, ri) in law.r.coeffs().iter().enumerate().skip(1) {
            v -= *ri * lagged(&s.past_u, T::zero(), i);
        }
        if !v.is_finite() {
            return s.output;
        }
        let u = v.clamped(self.config.out_min, self.config.out_max);
        push(&mut s.past_r, r);
        push(&mut s.past_y, y);
        push(&mut s.past_u, u);
        s.output = u;
        s.primed = true;
        u
    }

    /// Bumpless start at `u` (limited; module docs): the applied-command
    /// history becomes `u`, the `r` and `y` histories are refilled by the
    /// next step. `NonFinite("output")` if `u` is not finite.
    pub fn preset(&mut self, u: T) -> Result<(), Error> {
        let u = finite("output", u)?.clamped(self.config.out_min, self.config.out_max);
        self.state = RstState::at_rest(u);
        Ok(())
    }

    /// Swaps the control law, keeping the histories (module docs).
    pub fn retune(&mut self, law: RstLaw<T, N>) {
        self.config.law = law;
    }

    /// Clears the state (at rest at `u = 0`); the configuration stays.
    pub fn reset(&mut self) {
        self.state = RstState::at_rest(T::zero());
    }

    /// The configuration.
    pub fn config(&self) -> &RstConfig<T, N> {
        &self.config
    }

    /// The state.
    pub fn state(&self) -> &RstState<T, N> {
        &self.state
    }

    /// The last output.
    pub fn output(&self) -> T {
        self.state.output
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::poly::{c_abs, Complex};
    use proptest::prelude::*;

    type P<T> = Poly<T, 12>;

    use crate::sim::noise::WhiteNoise;

    /// Seed 001 eq. (1): `A = 1 - 1.76 z^-1 + 0.76 z^-2`, `B = 0.0845 z^-2`.
    fn seed001<T: Real>() -> (P<T>, P<T>) {
        (
            P::from_slice(&[1.0, -1.76, 0.76].map(T::lit)).unwrap(),
            P::from_slice(&[0.0, 0.0, 0.0845].map(T::lit)).unwrap(),
        )
    }

    /// Seed 001's reference poles `0.3 +/- 0.05i`.
    fn seed001_am<T: Real>() -> P<T> {
        P::from_roots(&[(T::lit(0.3), T::lit(0.05)), (T::lit(0.3), T::lit(-0.05))]).unwrap()
    }

    /// 6 Hz at the 10 ms sample time chosen for seed 001 (a gap fill, docs/model.md).
    const TS001: f64 = 0.01;

    fn seed001_laws<T: Real>(integrator: bool) -> (RstLaw<T, 12>, RstLaw<T, 12>) {
        let (a, b) = seed001::<T>();
        let am = seed001_am::<T>();
        let plain = RstLaw::from_design(&a, &b, &am, DesignOrder::Minimum, integrator).unwrap();
        let ho = demand_filter(T::lit(6.0), T::lit(TS001)).unwrap();
        let filtered =
            RstLaw::with_demand_filter(&a, &b, &am, &ho, DesignOrder::Minimum, integrator).unwrap();
        (plain, filtered)
    }

    fn roots_of<T: Real>(p: &P<T>) -> Vec<Complex<f64>> {
        let mut buf = [(T::zero(), T::zero()); 12];
        let n = p.roots(&mut buf).unwrap();
        buf[..n]
            .iter()
            .map(|z| (z.0.as_f64(), z.1.as_f64()))
            .collect()
    }

    /// Each wanted root matches a distinct computed one within `tol`
    /// (greedy nearest match; conjugates sort unreliably at rounding level).
    fn assert_roots<T: Real>(p: &P<T>, want: &[Complex<f64>], tol: f64) {
        let mut got = roots_of(p);
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        let all = got.clone();
        for w in want {
            let (i, d) = got
                .iter()
                .enumerate()
                .map(|(i, g)| (i, c_abs((g.0 - w.0, g.1 - w.1))))
                .min_by(|x, y| x.1.partial_cmp(&y.1).unwrap())
                .unwrap();
            assert!(d < tol, "roots {all:?}, want {want:?}");
            got.swap_remove(i);
        }
    }

    /// `exp(-2 pi 6 0.01)`.
    fn h6() -> f64 {
        (-2.0 * core::f64::consts::PI * 6.0 * TS001).exp()
    }

    #[test]
    fn seed001_closed_loop_poles() {
        let (a, b) = seed001::<f64>();
        let pair = [(0.3, 0.05), (0.3, -0.05)];
        for integrator in [false, true] {
            let (plain, filtered) = seed001_laws::<f64>(integrator);
            // minimum order: deg F = 1, deg G = deg A_R - 1; A R + B G has
            // degree 3 (4 with the integrator): the requested pair plus
            // poles at 0 (plain) or the filter pole h and 0 (filtered)
            assert_eq!(plain.f().degree(), 1);
            assert_eq!(plain.g().degree(), if integrator { 2 } else { 1 });
            let zeros = if integrator { 2 } else { 1 };
            let mut want = pair.to_vec();
            want.extend(vec![(0.0, 0.0); zeros]);
            let cl: P<f64> = plain.characteristic(&a, &b).unwrap();
            assert_roots(&cl, &want, 1e-6);
            let mut want = pair.to_vec();
            want.push((h6(), 0.0));
            want.extend(vec![(0.0, 0.0); zeros - 1]);
            let cl: P<f64> = filtered.characteristic(&a, &b).unwrap();
            assert_roots(&cl, &want, 1e-6);
            // the demand polynomial is k H_o, and k makes the gain 1
            assert_eq!(plain.h().degree(), 0);
            assert_eq!(filtered.h().degree(), 1);
            assert!((filtered.h().coeff(1) / filtered.h().coeff(0) + h6()).abs() < 1e-12);
            // H = k (plain) and H = k H_o (filtered), k = A_m(1) / B(1)
            let k = seed001_am::<f64>().eval_at_one() / b.eval_at_one();
            assert!((plain.reference_gain() - k).abs() < 1e-9);
            assert!((filtered.h().coeff(0) - k).abs() < 1e-9);
            assert!((filtered.reference_gain() - k * (1.0 - h6())).abs() < 1e-9);
        }
        // the low-pass pole itself
        assert!((low_pass_pole(6.0, TS001).unwrap() - 0.68593).abs() < 1e-5);
    }

    #[test]
    fn seed001_closed_loop_poles_f32() {
        let (a, b) = seed001::<f32>();
        let (plain, filtered) = seed001_laws::<f32>(false);
        let cl: P<f32> = plain.characteristic(&a, &b).unwrap();
        assert_roots(&cl, &[(0.3, 0.05), (0.3, -0.05), (0.0, 0.0)], 1e-4);
        let cl: P<f32> = filtered.characteristic(&a, &b).unwrap();
        assert_roots(&cl, &[(0.3, 0.05), (0.3, -0.05), (h6(), 0.0)], 1e-4);
    }

    /// The printed minimum-order design of seed 001 (plain), for the record:
    /// `F = 1 + 1.16 z^-1`, `G = 16.262 - 10.433 z^-1`; with the 6 Hz filter
    /// `F = 1 + 0.474 z^-1`, `G = 6.844 - 5.014 z^-1`.
    #[test]
    fn seed001_coefficients() {
        let (plain, filtered) = seed001_laws::<f64>(false);
        let close = |x: f64, y: f64| (x - y).abs() < 1e-3;
        assert!(close(plain.f().coeff(1), 1.16));
        assert!(close(plain.g().coeff(0), 1.3741 / 0.0845));
        assert!(close(plain.g().coeff(1), -0.76 * 1.16 / 0.0845));
        let h = h6();
        let f1 = 1.76 - 0.6 - h;
        assert!(close(filtered.f().coeff(1), f1));
        assert!(close(
            filtered.g().coeff(0),
            (0.0925 + 0.6 * h + 1.76 * f1 - 0.76) / 0.0845
        ));
        assert!(close(
            filtered.g().coeff(1),
            (-0.0925 * h - 0.76 * f1) / 0.0845
        ));
        // the Nyquist-frequency feedback gains quoted in the module docs
        let at_nyquist = |p: &P<f64>| p.eval_inverse((-1.0, 0.0)).0;
        let g_plain = at_nyquist(plain.g()).abs();
        let ho = demand_filter::<f64, 12>(6.0, TS001).unwrap();
        let g_filtered = (at_nyquist(filtered.g()) / at_nyquist(&ho)).abs();
        assert!((g_plain - 26.7).abs() < 0.05, "{g_plain}");
        assert!((g_filtered - 7.0).abs() < 0.05, "{g_filtered}");
    }

    /// Seed 001 eq. (1) as a difference equation,
    /// `y(k) = 1.76 y(k-1) - 0.76 y(k-2) + 0.0845 u(k-2)`, in closed loop
    /// with `law`: at sample `k` the controller reads `y(k) + noise(k)` and
    /// its `u(k)` acts from `y(k+2)` on. Returns `(y, u)` (true output).
    fn simulate_seed001<T: Real>(
        law: RstLaw<T, 12>,
        reference: impl Fn(usize) -> f64,
        noise: &[f64],
        limits: (f64, f64),
    ) -> (Vec<f64>, Vec<f64>) {
        let cfg = RstConfig::builder(T::lit(TS001), law)
            .limits(T::lit(limits.0), T::lit(limits.1))
            .build()
            .unwrap();
        let mut c = RstController::new(cfg);
        let n = noise.len();
        let (mut y, mut u) = (vec![0.0; n], vec![0.0; n]);
        for k in 0..n {
            if k >= 2 {
                y[k] = 1.76 * y[k - 1] - 0.76 * y[k - 2] + 0.0845 * u[k - 2];
            }
            u[k] = c
                .step(T::lit(reference(k)), T::lit(y[k] + noise[k]))
                .as_f64();
        }
        (y, u)
    }

    fn std_dev(x: &[f64]) -> f64 {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt()
    }

    const STEP_AT: usize = 20;
    const STEP: f64 = 0.1;

    fn step_ref(k: usize) -> f64 {
        if k >= STEP_AT {
            STEP
        } else {
            0.0
        }
    }

    /// Unit static gain and the unchanged reference response: noise-free,
    /// the r -> y (and r -> u) step responses with and without the demand
    /// filter agree to 1e-9 (the filter's pole is cancelled exactly).
    #[test]
    fn demand_filter_leaves_the_reference_response_unchanged() {
        let quiet = vec![0.0; 400];
        for integrator in [false, true] {
            let (plain, filtered) = seed001_laws::<f64>(integrator);
            let lim = (-10.0, 10.0);
            let (y0, u0) = simulate_seed001(plain, step_ref, &quiet, lim);
            let (y1, u1) = simulate_seed001(filtered, step_ref, &quiet, lim);
            let dy = y0
                .iter()
                .zip(&y1)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let du = u0
                .iter()
                .zip(&u1)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(dy < 1e-9, "r -> y differs by {dy}");
            assert!(du < 1e-9, "r -> u differs by {du}");
            // unit static gain, and the limits were never reached
            assert!((y0[399] - STEP).abs() < 1e-9 && (y1[399] - STEP).abs() < 1e-9);
            assert!(u0.iter().all(|u| u.abs() < 5.0));
            // the response is that of k B / A_m: y(STEP_AT + 2) = k b0 STEP
            let k = seed001_am::<f64>().eval_at_one() / 0.0845;
            assert!((y0[STEP_AT + 2] - k * 0.0845 * STEP).abs() < 1e-12);
        }
        // f32: the same property to single-precision rounding
        let (plain, filtered) = seed001_laws::<f32>(false);
        let (y0, _) = simulate_seed001(plain, step_ref, &quiet, (-10.0, 10.0));
        let (y1, _) = simulate_seed001(filtered, step_ref, &quiet, (-10.0, 10.0));
        let dy = y0
            .iter()
            .zip(&y1)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(dy < 1e-5, "f32 r -> y differs by {dy}");
        assert!((y1[399] - STEP).abs() < 1e-5);
    }

    /// White measurement noise (std 1e-3 rad) on the 0.1 rad step: the
    /// demand filter cuts the control signal's noise while the reference
    /// response stays the same.
    #[test]
    fn demand_filter_attenuates_measurement_noise() {
        let n = 6000;
        let sigma = 1e-3;
        let mut rng = WhiteNoise::new(1.0, 2005).unwrap();
        let noise: Vec<f64> = (0..n).map(|_| sigma * rng.sample()).collect();
        let quiet = vec![0.0; n];
        let lim = (-10.0, 10.0);
        for integrator in [false, true] {
            let (plain, filtered) = seed001_laws::<f64>(integrator);
            let (y0, u0) = simulate_seed001(plain, step_ref, &noise, lim);
            let (y1, u1) = simulate_seed001(filtered, step_ref, &noise, lim);
            let (yr, ur) = simulate_seed001(plain, step_ref, &quiet, lim);
            // control-signal noise after the step has settled (std of u)
            let settled = STEP_AT + 100..n;
            let s0 = std_dev(&u0[settled.clone()]);
            let s1 = std_dev(&u1[settled.clone()]);
            let ratio = s0 / s1;
            // noise on the true output, too
            let e0 = std_dev(&y0[settled.clone()]);
            let e1 = std_dev(&y1[settled.clone()]);
            println!(
                "seed 001 (integrator {integrator}): u noise std {s0:.4} V without H, \
                 {s1:.4} V with H (ratio {ratio:.2}); y noise std {e0:.2e} vs {e1:.2e} rad"
            );
            // seed 001's case (its plant integrates already) is the
            // plain one; the integrating law is more aggressive
            assert!(ratio > if integrator { 2.0 } else { 3.0 }, "ratio {ratio}");
            assert!(e1 < e0);
            // same reference response: what differs from the noise-free run
            // is only noise (the mean deviation over the transient is tiny)
            for (y, u) in [(&y0, &u0), (&y1, &u1)] {
                let transient = STEP_AT..STEP_AT + 30;
                let mean_dy = transient.clone().map(|k| y[k] - yr[k]).sum::<f64>().abs() / 30.0;
                assert!(mean_dy < 2.0 * sigma, "{mean_dy}");
                let mean_du = transient.map(|k| u[k] - ur[k]).sum::<f64>().abs() / 30.0;
                assert!(mean_du < 0.1 * STEP * 5.83, "{mean_du}");
            }
            // and unbiased steady state
            let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
            assert!((mean(&y0[settled.clone()]) - STEP).abs() < 1e-3);
            assert!((mean(&y1[settled]) - STEP).abs() < 1e-3);
        }
    }

    /// Seed 002 eq. (18)-(24) through `from_design`: both controllers give
    /// `H = G(1) = 0.0425`.
    #[test]
    fn seed002_designs_give_h_0_0425() {
        let a = P::<f64>::from_slice(&[1.0, -2.4463, 2.0028, -0.5529]).unwrap();
        let b = P::from_slice(&[0.0, 0.0, 0.0, 0.0078, 0.0529, -0.0212]).unwrap();
        let td = P::from_slice(&[1.0, -2.64, 2.3228, -0.68112]).unwrap();
        for order in [DesignOrder::Minimum, DesignOrder::High { np: 2 }] {
            let law = RstLaw::from_design(&a, &b, &td, order, true).unwrap();
            assert!(law.integrator());
            assert_eq!(law.h().degree(), 0);
            assert_eq!((law.reference_gain() * 1e4).round() / 1e4, 0.0425);
            // (to the rounding of the sum: |g_i| reach 35 for G(1) = 0.04,
            // and F(0) = 1 only to rounding, so `new` rescales)
            let size: f64 = law.g().coeffs().iter().map(|g| g.abs()).sum();
            assert!(
                (law.reference_gain() - law.g().eval_at_one()).abs() < 8.0 * f64::EPSILON * size
            );
            // R = (1 - z^-1) F, and the closed loop has Td's roots (+ zeros)
            assert_eq!(law.r().degree(), law.f().degree() + 1);
            let cl: P<f64> = law.characteristic(&a, &b).unwrap();
            let top = roots_of(&cl);
            let mut big: Vec<_> = top.iter().filter(|z| c_abs(**z) > 0.5).copied().collect();
            big.sort_by(|x, y| x.0.partial_cmp(&y.0).unwrap());
            assert_eq!(big.len(), 3);
            for (z, p) in big.iter().zip([0.86, 0.88, 0.90]) {
                assert!((z.0 - p).abs() < 1e-4 && z.1.abs() < 1e-4, "{big:?}");
            }
        }
        let law = RstLaw::from_design(&a, &b, &td, DesignOrder::Minimum, true).unwrap();
        assert_eq!(law.f().degree(), 4);
        assert!((law.g().coeff(0) - 13.3012).abs() < 5e-5);
        let law = RstLaw::from_design(&a, &b, &td, DesignOrder::High { np: 2 }, true).unwrap();
        assert_eq!(law.f().degree(), 7);
        assert_eq!(law.g().degree(), 6);
        assert!((law.g().coeff(0) - 1.6653).abs() < 0.005);
    }

    fn integrating_law() -> RstLaw<f64, 12> {
        let a = P::<f64>::from_slice(&[1.0, -2.4463, 2.0028, -0.5529]).unwrap();
        let b = P::from_slice(&[0.0, 0.0, 0.0, 0.0078, 0.0529, -0.0212]).unwrap();
        let td = P::from_slice(&[1.0, -2.64, 2.3228, -0.68112]).unwrap();
        RstLaw::from_design(&a, &b, &td, DesignOrder::High { np: 2 }, true).unwrap()
    }

    fn duty_controller() -> RstController<f64, 12> {
        RstController::new(
            RstConfig::builder(0.025, integrating_law())
                .limits(0.0, 1.0)
                .build()
                .unwrap(),
        )
    }

    #[test]
    fn preset_is_bumpless_on_the_set_point() {
        let mut c = duty_controller();
        c.preset(0.66).unwrap();
        assert_eq!(c.output(), 0.66);
        let u = c.step(1.0, 1.0);
        assert!((u - 0.66).abs() < 1e-12, "{u}");
        // off the set-point the first move is G(1) (r - y)
        c.preset(0.66).unwrap();
        let u = c.step(1.1, 1.0);
        assert!((u - 0.66 - 0.1 * integrating_law().g().eval_at_one()).abs() < 1e-12);
        // limited and checked
        c.preset(3.0).unwrap();
        assert_eq!(c.output(), 1.0);
        assert_eq!(c.preset(f64::NAN), Err(Error::NonFinite("output")));
    }

    #[test]
    fn retune_at_rest_keeps_the_output() {
        let mut c = duty_controller();
        c.preset(0.5).unwrap();
        for _ in 0..20 {
            c.step(0.8, 0.8);
        }
        let a = P::<f64>::from_slice(&[1.0, -2.4, 1.95, -0.54]).unwrap();
        let b = P::from_slice(&[0.0, 0.0, 0.0, 0.01, 0.05, -0.02]).unwrap();
        let td = P::from_slice(&[1.0, -2.64, 2.3228, -0.68112]).unwrap();
        let other = RstLaw::from_design(&a, &b, &td, DesignOrder::Minimum, true).unwrap();
        let before = *c.state();
        c.retune(other);
        assert_eq!(*c.state(), before);
        assert!((c.step(0.8, 0.8) - 0.5).abs() < 1e-12);
        assert_eq!(c.config().law(), &other);
    }

    /// Anti-windup: with the plant stalled (y stuck) the command sits on
    /// its limit for 2000 samples; once the reference returns to y the
    /// command leaves the limit at once and settles within deg R samples
    /// (a wound-up integrator would need thousands).
    #[test]
    fn saturation_does_not_wind_up() {
        let mut c = duty_controller();
        c.preset(0.5).unwrap();
        for _ in 0..2000 {
            let u = c.step(2.0, 0.7);
            assert!((0.0..=1.0).contains(&u));
        }
        assert_eq!(c.output(), 1.0);
        assert!(c.state().past_u.iter().all(|u| *u == 1.0));
        // the error reverses (r just below y): off the limit at once, by
        // the same first move G(1) (r - y) as from rest
        let g1 = integrating_law().g().eval_at_one();
        let first = c.step(0.69, 0.7);
        assert!((first - (1.0 - 0.01 * g1)).abs() < 1e-9, "{first}");
        // back on the set-point, the F recursion settles the command
        // inside the limits (no stored excess to unwind)
        for _ in 0..400 {
            let u = c.step(0.7, 0.7);
            assert!(u < 1.0 && u > 0.9, "{u}");
        }
        let u = c.output();
        assert!((c.step(0.7, 0.7) - u).abs() < 1e-9);
        // the unlimited law, by contrast, ramps by G(1) 1.3 / F(1) = 0.0165
        // per sample: 33 after 2000 samples
        let free = RstConfig::builder(0.025, integrating_law())
            .build()
            .unwrap();
        let mut w = RstController::new(free);
        w.preset(0.5).unwrap();
        for _ in 0..2000 {
            w.step(2.0, 0.7);
        }
        assert!(w.output() > 30.0, "{}", w.output());
    }

    #[test]
    fn non_finite_input_holds_the_output() {
        let mut c = duty_controller();
        c.preset(0.5).unwrap();
        let u = c.step(0.9, 0.8);
        let s = *c.state();
        assert_eq!(c.step(f64::NAN, 0.8), u);
        assert_eq!(c.step(0.9, f64::INFINITY), u);
        assert_eq!(*c.state(), s);
        c.reset();
        assert_eq!(c.output(), 0.0);
        assert!(!c.state().primed);
    }

    #[test]
    fn builders_validate() {
        let law = integrating_law();
        assert_eq!(
            RstConfig::builder(0.0, law).build(),
            Err(Error::NotPositive("ts"))
        );
        assert_eq!(
            RstConfig::builder(0.025, law).limits(1.0, 0.0).build(),
            Err(Error::Inconsistent("out_min"))
        );
        assert_eq!(
            RstConfig::builder(0.025, law).limits(f64::NAN, 1.0).build(),
            Err(Error::NonFinite("out_min"))
        );
        let one = P::<f64>::one();
        let zero = P::<f64>::zero();
        assert_eq!(
            RstLaw::new(zero, one, one, false),
            Err(Error::Inconsistent("f"))
        );
        let nan = P::from_slice(&[1.0, f64::NAN]);
        assert_eq!(nan, Err(Error::NonFinite("poly")));
        // F(0) = 2 is normalised away
        let f = P::from_slice(&[2.0, 1.0]).unwrap();
        let g = P::from_slice(&[4.0]).unwrap();
        let l = RstLaw::new(f, g, g, true).unwrap();
        assert_eq!(l.f().coeffs(), &[1.0, 0.5]);
        assert_eq!(l.g().coeffs(), &[2.0]);
        assert_eq!(l.r().coeffs(), &[1.0, -0.5, -0.5]);
        // R must fit
        let full = Poly::<f64, 3>::from_slice(&[1.0, 0.1, 0.2]).unwrap();
        let c = Poly::<f64, 3>::one();
        assert_eq!(
            RstLaw::new(full, c, c, true),
            Err(Error::CapacityExceeded("f"))
        );
        assert!(RstLaw::new(full, c, c, false).is_ok());
        // demand filter
        assert_eq!(
            low_pass_pole(60.0, 0.01),
            Err(Error::OutOfRange("cutoff_hz"))
        );
        assert_eq!(
            low_pass_pole(0.0, 0.01),
            Err(Error::NotPositive("cutoff_hz"))
        );
        assert_eq!(low_pass_pole(6.0, -0.01), Err(Error::NotPositive("ts")));
        let (a, b) = seed001::<f64>();
        let am = seed001_am::<f64>();
        let bad = P::from_slice(&[2.0, -0.5]).unwrap();
        assert_eq!(
            RstLaw::with_demand_filter(&a, &b, &am, &bad, DesignOrder::Minimum, false),
            Err(Error::Inconsistent("filter"))
        );
        // a common factor: A and B share (1 - 0.5 z^-1)
        let a2 = P::from_roots(&[(0.5, 0.0), (0.2, 0.0)]).unwrap();
        let b2 = P::from_slice(&[0.0, 1.0, -0.5]).unwrap();
        assert_eq!(
            RstLaw::from_design(&a2, &b2, &am, DesignOrder::Minimum, false),
            Err(Error::Inconsistent("b"))
        );
        // B(1) = 0 without the integrator has no static gain to normalise
        let b3 = P::from_slice(&[0.0, 1.0, -1.0]).unwrap();
        assert_eq!(
            RstLaw::from_design(&a2, &b3, &am, DesignOrder::Minimum, false),
            Err(Error::Inconsistent("b"))
        );
    }

    proptest! {
        #[test]
        fn output_respects_limits(ys in proptest::collection::vec(-5.0f64..5.0, 1..300),
                                  rs in proptest::collection::vec(-5.0f64..5.0, 1..300)) {
            let mut c = duty_controller();
            for (y, r) in ys.iter().zip(rs.iter().cycle()) {
                let u = c.step(*r, *y);
                prop_assert!((0.0..=1.0).contains(&u));
            }
        }

        /// Unlimited and unsaturated, the controller is exactly
        /// `R u = H r - G y` (checked on the recorded signals).
        #[test]
        fn unlimited_output_satisfies_the_law(ys in proptest::collection::vec(-1.0f64..1.0, 20..100),
                                              r in -1.0f64..1.0) {
            let (plain, filtered) = seed001_laws::<f64>(true);
            for law in [plain, filtered] {
                let mut c = RstController::new(RstConfig::builder(TS001, law).build().unwrap());
                let u: Vec<f64> = ys.iter().map(|y| c.step(r, *y)).collect();
                // from sample deg R on, every term refers to recorded values
                let lag = law.r().degree().max(law.g().degree()).max(law.h().degree());
                for k in lag..ys.len() {
                    // (relative to the terms' size: the plain seed 001 law's
                    // F = 1 + 1.16 z^-1 is an unstable filter, so open-loop
                    // outputs grow like 1.16^k)
                    let (mut lhs, mut size) = (0.0, 0.0);
                    for (i, ri) in law.r().coeffs().iter().enumerate() {
                        lhs += ri * u[k - i];
                        size += (ri * u[k - i]).abs();
                    }
                    let mut rhs = law.reference_gain() * r;
                    for (i, gi) in law.g().coeffs().iter().enumerate() {
                        rhs -= gi * ys[k - i];
                        size += (gi * ys[k - i]).abs();
                    }
                    prop_assert!((lhs - rhs).abs() < 1e-12 * (1.0 + size), "k {} lhs {} rhs {}", k, lhs, rhs);
                }
            }
        }
    }
}
