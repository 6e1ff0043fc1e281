//! ARX identification: batch least squares from recorded data and
//! recursive least squares (RLS) in square-root (UD) form with the variable
//! forgetting factor of seed 002.
//!
//! # Model
//!
//! Seed 002 (Caldwell et al.) eq. (11) models the elbow's position sensor
//! reading `y` (V) against the PWM duty cycle `u` (0..1) as
//!
//! ```text
//! A(q^-1) y(k) = B(q^-1) u(k) + d + n(k)
//! A(q^-1) = 1 + a1 q^-1 + ... + a_na q^-na
//! B(q^-1) = q^-delay (b0 + b1 q^-1 + ... + b_{nb-1} q^-(nb-1))
//! ```
//!
//! with `na = 3`, `nb = 3`, `delay = 3` (one unit is a 25 ms valve pulse
//! period), an offset `d` for the non-zero means of the data and white
//! noise `n`; Table 3 lists the average estimate. Seed 001 (Richardson et
//! al.) eq. (1), `y = 0.0845 z^-2 / (1 - 1.76 z^-1 + 0.76 z^-2) u`, is the
//! same form with `na = 2`, `nb = 1`, `delay = 2` and no offset.
//!
//! Written as a linear regression `y(k) = phi(k)^T theta + n(k)`:
//!
//! ```text
//! phi(k) = [-y(k-1), ..., -y(k-na), u(k-delay), ..., u(k-delay-nb+1), 1]
//! theta  = [ a1,     ...,  a_na,    b0,         ..., b_{nb-1},        d]
//! ```
//!
//! (the trailing `1` and `d` only with an offset). [`ArxStructure`] fixes
//! `na`, `nb`, `delay` and the offset at run time; the vectors have a
//! compile-time capacity `P >= na + nb + offset` and entries past the used
//! `n = na + nb + offset` are zero.
//!
//! **Time convention.** Sample `k` pairs the measurement `y(k)` with the
//! input `u(k)` computed from it (seed 002's loop: read the sensor, compute
//! the duty cycle, update the model). `u(k)` acts on `y(k + delay)`, so with
//! `delay >= 1` it does not enter `phi(k)`; `delay = 0` (direct feed-through)
//! is allowed and then uses `u(k)`.
//!
//! # Algorithms
//!
//! * [`LeastSquares`] / [`identify_arx`]: batch (optionally exponentially
//!   weighted) least squares. Instead of forming the normal equations
//!   `sum phi phi^T theta = sum phi y`, whose condition number is the square
//!   of the data's, each row `[phi^T | y]` is rotated into an upper
//!   triangular factor `[R | z]` by Givens rotations (QR without storing Q;
//!   Golub & Van Loan, *Matrix Computations*, section 5.2, Givens QR), so the
//!   cost `||R theta - z||^2 + loss` is kept in square-root form; `theta`
//!   follows by back substitution. No heap: `R` is an `SMatrix<T, P, P>`.
//! * [`Rls`]: RLS with Bierman's UD factorisation of the covariance,
//!   `P = U D U^T` with `U` unit upper triangular and `D` diagonal
//!   (Bierman, *Factorization Methods for Discrete Sequential Estimation*,
//!   1977; Astrom & Wittenmark, *Adaptive Control*, 2nd ed., ch. 11, on
//!   implementation). `U D^(1/2)` is a square root of `P`; updating the
//!   factors instead of `P` keeps `P` symmetric and positive definite by
//!   construction, which the plain covariance form loses in `f32` with
//!   `lambda` near 1 (see the tests). Seed 002 says only "we use a square
//!   root algorithm"; UD is the square-root-free member of that family (no
//!   `sqrt` per update).
//!
//! # Seed 002's variable forgetting factor, as read here
//!
//! The OCR'd paper text reads
//!
//! ```text
//! h(k) = a*h(k-l) + (1 - a)*P(k)
//!        hmin, I estimation error (k) I > y
//!        hmax, I estimation error (k) I < = y
//! ... a = 0.95, I"= 0.01, hmin= 0.95, h m a = 0.99999
//! ```
//!
//! where `h` is the OCR of lambda, `y` / `I"` of gamma, and `P(k)` of a
//! second symbol (beta here) defined by the two-case brace. So:
//!
//! ```text
//! lambda(k) = a lambda(k-1) + (1 - a) beta(k)
//! beta(k)   = lambda_min   if |e(k)| >  gamma
//!             lambda_max   if |e(k)| <= gamma
//! e(k)      = y(k) - phi(k)^T theta(k-1)        (a-priori prediction error)
//! ```
//!
//! with `a = 0.95`, `gamma = 0.01` (in `y` units, volts in seed 002),
//! `lambda_min = 0.95`, `lambda_max = 0.99999`. `lambda` is a first-order
//! low-pass (about 20 samples) of a switch: large errors shorten the memory
//! to about `1 / (1 - 0.95) = 20` samples, small errors lengthen it to
//! `10^5`. Being a convex combination it stays in `[lambda_min, lambda_max]`.
//! `lambda(k)` is computed before the update at `k` and used in it; the
//! paper does not give `lambda(0)`: we start at `lambda_max`.
//!
//! # Safeguards (ours, not the paper's)
//!
//! * Non-finite `phi` or `y` (or an update that would overflow) leaves the
//!   whole state unchanged and returns [`RlsOutcome::Rejected`].
//! * A regressor with `||phi||_2 <= min_regressor_norm` freezes the update
//!   ([`RlsOutcome::Frozen`]): without excitation forgetting would only
//!   inflate `P` by `1 / lambda` per sample ("covariance wind-up").
//! * The covariance inflation is limited so that `trace P <= trace_max`:
//!   the division by `lambda` becomes a division by
//!   `min(1, trace / trace_max)`. The limit is uniform, so while it holds
//!   the well-excited directions stop forgetting too (a simple cap, not
//!   directional forgetting).
//! * `P(0) = p0 I` with a large default `p0 = 1e6` (see
//!   [`RlsConfig::builder`] for why).

use crate::error::{finite, non_negative, positive, Error};
use crate::pipeline::finite_all;
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

// ---------------------------------------------------------------------------
// Panic-free element access (fixed capacities, run-time sizes); also the
// Diophantine solver's.

#[inline]
pub(crate) fn at<T: Real, const R: usize, const C: usize>(
    m: &SMatrix<T, R, C>,
    i: usize,
    j: usize,
) -> T {
    m.get((i, j)).copied().unwrap_or_else(T::zero)
}

#[inline]
pub(crate) fn put<T: Real, const R: usize, const C: usize>(
    m: &mut SMatrix<T, R, C>,
    i: usize,
    j: usize,
    v: T,
) {
    if let Some(x) = m.get_mut((i, j)) {
        *x = v;
    }
}

#[inline]
pub(crate) fn el<T: Real, const N: usize>(v: &SVector<T, N>, i: usize) -> T {
    v.get(i).copied().unwrap_or_else(T::zero)
}

#[inline]
pub(crate) fn set_el<T: Real, const N: usize>(v: &mut SVector<T, N>, i: usize, x: T) {
    if let Some(e) = v.get_mut(i) {
        *e = x;
    }
}

/// Machine epsilon of `T` ([`Real`] is implemented for `f32` and `f64`
/// only: `1 + 1e-10` rounds to 1 in `f32` and not in `f64`).
fn epsilon<T: Real>() -> T {
    if T::one() + T::lit(1e-10) == T::one() {
        T::lit(f32::EPSILON as f64)
    } else {
        T::lit(f64::EPSILON)
    }
}

/// Checks `0 < lambda <= 1`.
fn forgetting_factor<T: Real>(name: &'static str, lambda: T) -> Result<T, Error> {
    if positive(name, lambda)? <= T::one() {
        Ok(lambda)
    } else {
        Err(Error::OutOfRange(name))
    }
}

// ---------------------------------------------------------------------------
// Structure.

/// Orders of an ARX model `A(q^-1) y = B(q^-1) u + d` (seed 002 eq. 11).
///
/// `na` past outputs, `nb` input coefficients starting `delay` samples back,
/// and an optional offset `d`. The parameter vector is
/// `[a1..a_na, b0..b_{nb-1}, d]`, `n_params() = na + nb + offset` long.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct ArxStructure {
    pub(crate) na: usize,
    pub(crate) nb: usize,
    pub(crate) delay: usize,
    pub(crate) offset: bool,
}

impl ArxStructure {
    /// A structure with `na` output lags, `nb >= 1` input coefficients from
    /// `delay` samples back (`delay = 0` is direct feed-through) and an
    /// optional offset. Capacities are checked where a fixed-size block is
    /// built (`Error::CapacityExceeded`).
    pub fn new(na: usize, nb: usize, delay: usize, offset: bool) -> Result<Self, Error> {
        if nb == 0 {
            return Err(Error::NotPositive("nb"));
        }
        // Keeps every index computation below far from overflow.
        if na > 1 << 16 {
            return Err(Error::CapacityExceeded("na"));
        }
        if nb > 1 << 16 {
            return Err(Error::CapacityExceeded("nb"));
        }
        if delay > 1 << 16 {
            return Err(Error::CapacityExceeded("delay"));
        }
        Ok(Self {
            na,
            nb,
            delay,
            offset,
        })
    }

    /// Number of `a` coefficients.
    pub fn na(&self) -> usize {
        self.na
    }
    /// Number of `b` coefficients.
    pub fn nb(&self) -> usize {
        self.nb
    }
    /// Input delay in samples (the power of `q^-1` multiplying `b0`).
    pub fn delay(&self) -> usize {
        self.delay
    }
    /// Whether the offset `d` is estimated.
    pub fn offset(&self) -> bool {
        self.offset
    }
    /// `na + nb + offset`, the length of `theta` actually used.
    pub fn n_params(&self) -> usize {
        self.na + self.nb + usize::from(self.offset)
    }
    /// Past samples needed before the first regressor:
    /// `max(na, delay + nb - 1)`.
    pub fn depth(&self) -> usize {
        self.na.max(self.delay + self.nb - 1)
    }

    fn check_params<const P: usize>(&self) -> Result<(), Error> {
        if self.n_params() > P {
            Err(Error::CapacityExceeded("na + nb + offset"))
        } else {
            Ok(())
        }
    }

    /// `phi(k)` from `u_at(age) = u(k - age)` and `y_at(age) = y(k - age)`;
    /// `None` if a needed sample is missing.
    fn regressor<T: Real, const P: usize>(
        &self,
        u_at: impl Fn(usize) -> Option<T>,
        y_at: impl Fn(usize) -> Option<T>,
    ) -> Option<SVector<T, P>> {
        let mut phi = SVector::<T, P>::zeros();
        for i in 1..=self.na {
            *phi.get_mut(i - 1)? = -y_at(i)?;
        }
        for j in 0..self.nb {
            *phi.get_mut(self.na + j)? = u_at(self.delay + j)?;
        }
        if self.offset {
            *phi.get_mut(self.na + self.nb)? = T::one();
        }
        Some(phi)
    }

    /// The input part of `phi(k)` alone, `[u(k-delay).., 1]` (excitation
    /// diagnosis).
    fn input_regressor<T: Real, const P: usize>(
        &self,
        u_at: impl Fn(usize) -> Option<T>,
    ) -> Option<SVector<T, P>> {
        let mut phi = SVector::<T, P>::zeros();
        for j in 0..self.nb {
            *phi.get_mut(j)? = u_at(self.delay + j)?;
        }
        if self.offset {
            *phi.get_mut(self.nb)? = T::one();
        }
        Some(phi)
    }
}

// ---------------------------------------------------------------------------
// Model.

/// An ARX model: a structure and its parameters
/// `theta = [a1..a_na, b0..b_{nb-1}, d]` (zero past `n_params()`).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ArxModel<T, const P: usize> {
    structure: ArxStructure,
    theta: SVector<T, P>,
}

impl<T: Real, const P: usize> ArxModel<T, P> {
    /// A model from a parameter vector laid out as `phi` (entries past
    /// `n_params()` are ignored and stored as zero).
    pub fn new(structure: ArxStructure, theta: &SVector<T, P>) -> Result<Self, Error> {
        structure.check_params::<P>()?;
        let n = structure.n_params();
        let mut t = SVector::<T, P>::zeros();
        for i in 0..n {
            set_el(&mut t, i, finite("theta", el(theta, i))?);
        }
        Ok(Self {
            structure,
            theta: t,
        })
    }

    /// A model from its polynomials: `a = [a1..a_na]`, `b = [b0..b_{nb-1}]`
    /// and the offset `d` (must be 0 without an offset term).
    pub fn from_coefficients(
        structure: ArxStructure,
        a: &[T],
        b: &[T],
        d: T,
    ) -> Result<Self, Error> {
        structure.check_params::<P>()?;
        if a.len() != structure.na {
            return Err(Error::BufferLength("a"));
        }
        if b.len() != structure.nb {
            return Err(Error::BufferLength("b"));
        }
        finite("d", d)?;
        if !structure.offset && d != T::zero() {
            return Err(Error::Inconsistent("d"));
        }
        let mut t = SVector::<T, P>::zeros();
        for (i, &x) in a.iter().chain(b.iter()).enumerate() {
            set_el(&mut t, i, finite(if i < a.len() { "a" } else { "b" }, x)?);
        }
        if structure.offset {
            set_el(&mut t, structure.na + structure.nb, d);
        }
        Ok(Self {
            structure,
            theta: t,
        })
    }

    /// The structure.
    pub fn structure(&self) -> ArxStructure {
        self.structure
    }
    /// The parameter vector (zero past `n_params()`).
    pub fn theta(&self) -> &SVector<T, P> {
        &self.theta
    }
    /// `[a1..a_na]` (the leading 1 of `A` is implicit).
    pub fn a(&self) -> &[T] {
        self.theta
            .as_slice()
            .get(..self.structure.na)
            .unwrap_or(&[])
    }
    /// `[b0..b_{nb-1}]`, the coefficients of `q^-delay .. q^-(delay+nb-1)`.
    pub fn b(&self) -> &[T] {
        let s = self.structure;
        self.theta.as_slice().get(s.na..s.na + s.nb).unwrap_or(&[])
    }
    /// The offset `d` (0 without an offset term).
    pub fn offset(&self) -> T {
        if self.structure.offset {
            el(&self.theta, self.structure.na + self.structure.nb)
        } else {
            T::zero()
        }
    }
    /// One-step prediction `phi^T theta`.
    pub fn predict(&self, phi: &SVector<T, P>) -> T {
        dot(head(phi, self.structure.n_params()), self.theta.as_slice())
    }
}

/// The first `n` entries of `v` (all of them if `n > P`).
fn head<T, const P: usize>(v: &SVector<T, P>, n: usize) -> &[T] {
    let all = v.as_slice();
    all.get(..n).unwrap_or(all)
}

/// `sum a_i b_i` over the shorter of the two, in increasing `i`.
fn dot<T: Real>(a: &[T], b: &[T]) -> T {
    a.iter().zip(b).fold(T::zero(), |s, (&x, &y)| s + x * y)
}

// ---------------------------------------------------------------------------
// Regressor builder.

/// Builds `phi(k)` on line from the sample stream, keeping the last `H`
/// samples of `u` and `y` in a ring buffer (`H >= structure.depth()`).
/// `Copy`; [`ArxRegressor::reset`] empties the history.
#[derive(Copy, Clone, Debug)]
pub struct ArxRegressor<T, const P: usize, const H: usize> {
    structure: ArxStructure,
    past_u: [T; H],
    past_y: [T; H],
    newest: usize,
    count: usize,
}

impl<T: Real, const P: usize, const H: usize> ArxRegressor<T, P, H> {
    /// An empty builder. Fails with `CapacityExceeded` if the structure
    /// needs more than `P` parameters, or more than `H` past samples
    /// (named `"na"` or `"delay"`, whichever sets the depth).
    pub fn new(structure: ArxStructure) -> Result<Self, Error> {
        structure.check_params::<P>()?;
        if structure.na > H {
            return Err(Error::CapacityExceeded("na"));
        }
        if structure.depth() > H {
            return Err(Error::CapacityExceeded("delay"));
        }
        Ok(Self {
            structure,
            past_u: [T::zero(); H],
            past_y: [T::zero(); H],
            newest: 0,
            count: 0,
        })
    }

    /// The structure.
    pub fn structure(&self) -> ArxStructure {
        self.structure
    }

    /// The stored samples `(u, y)`, oldest first (at most `H`).
    pub fn history(&self) -> impl Iterator<Item = (T, T)> + '_ {
        (1..=self.count).rev().filter_map(move |age| {
            Some((self.past(&self.past_u, age)?, self.past(&self.past_y, age)?))
        })
    }

    /// True once enough past samples are stored for a regressor.
    pub fn is_primed(&self) -> bool {
        self.count >= self.structure.depth()
    }

    /// Empties the history.
    pub fn reset(&mut self) {
        self.count = 0;
        self.newest = 0;
    }

    /// Sample `k` (see the module's time convention): returns `phi(k)`,
    /// the regressor that predicts this `y`, then stores `(u, y)`. `None`
    /// while the history is shorter than `structure.depth()`. A non-finite
    /// `u` or `y` empties the history (so no NaN ever enters a regressor and
    /// the lags stay aligned) and returns `None`.
    pub fn advance(&mut self, u: T, y: T) -> Option<SVector<T, P>> {
        if !(u.is_finite() && y.is_finite()) {
            self.reset();
            return None;
        }
        let phi = self.form(Some(u));
        self.push(u, y);
        phi
    }

    /// `phi(k + 1)` after sample `k` was stored, for a one-step-ahead
    /// prediction; needs `delay >= 1` (otherwise `u(k + 1)` is unknown).
    pub fn next_regressor(&self) -> Option<SVector<T, P>> {
        self.form(None)
    }

    fn past(&self, buf: &[T; H], age: usize) -> Option<T> {
        if age == 0 || age > self.count {
            return None;
        }
        // age 1 is the newest slot; age - 1 < count <= H, no underflow.
        let mut slot = self.newest + H - (age - 1);
        if slot >= H {
            slot -= H;
        }
        buf.get(slot).copied()
    }

    fn form(&self, u_now: Option<T>) -> Option<SVector<T, P>> {
        self.structure.regressor(
            |age| {
                if age == 0 {
                    u_now
                } else {
                    self.past(&self.past_u, age)
                }
            },
            |age| self.past(&self.past_y, age),
        )
    }

    fn push(&mut self, u: T, y: T) {
        let mut slot = self.newest + 1;
        if slot >= H {
            slot = 0;
        }
        if let Some(x) = self.past_u.get_mut(slot) {
            *x = u;
        }
        if let Some(x) = self.past_y.get_mut(slot) {
            *x = y;
        }
        self.newest = slot;
        self.count = (self.count + 1).min(H);
    }
}

// ---------------------------------------------------------------------------
// Batch least squares (square-root information form).

/// The default relative rank tolerance of [`LeastSquares::solve`]:
/// `sqrt(eps)` (1.5e-8 in `f64`, 3.5e-4 in `f32`).
pub fn default_rank_tolerance<T: Real>() -> T {
    epsilon::<T>().sqrt()
}

/// Exponentially weighted linear least squares in square-root form:
/// minimises
///
/// ```text
/// V(theta) = lambda^N (theta - theta0)^T (theta - theta0) / p0        (only with a prior)
///          + sum_{k=1..N} lambda^(N-k) (y(k) - phi(k)^T theta)^2
/// ```
///
/// by rotating each row `[phi^T | y]` (after scaling the factor by
/// `sqrt(lambda)`) into the upper triangular `[R | z]` with Givens
/// rotations, so that `V(theta) = ||R theta - z||^2 + loss`. With the prior
/// (`R = I / sqrt(p0)`, `z = theta0 / sqrt(p0)` at the start) its minimiser
/// is exactly what RLS with constant forgetting `lambda`, `P(0) = p0 I` and
/// `theta(0) = theta0` computes. `Copy`, no heap; the first `n <= P`
/// entries of each `phi` are used.
#[derive(Copy, Clone, Debug)]
pub struct LeastSquares<T, const P: usize> {
    n: usize,
    lambda: T,
    sqrt_lambda: T,
    prior: Option<(SVector<T, P>, T)>,
    r: SMatrix<T, P, P>,
    z: SVector<T, P>,
    column_energy: SVector<T, P>,
    loss: T,
    rows: usize,
}

impl<T: Real, const P: usize> LeastSquares<T, P> {
    /// Plain weighted least squares over `n` parameters, forgetting factor
    /// `0 < lambda <= 1` (1: ordinary least squares).
    pub fn new(n: usize, lambda: T) -> Result<Self, Error> {
        Self::build(n, lambda, None)
    }

    /// Least squares with the prior `theta0`, `p0 I` (the RLS initial
    /// condition), `p0 > 0`.
    pub fn with_prior(n: usize, lambda: T, theta0: &SVector<T, P>, p0: T) -> Result<Self, Error> {
        positive("p0", p0)?;
        for i in 0..n.min(P) {
            finite("theta0", el(theta0, i))?;
        }
        Self::build(n, lambda, Some((*theta0, p0)))
    }

    fn build(n: usize, lambda: T, prior: Option<(SVector<T, P>, T)>) -> Result<Self, Error> {
        if n > P {
            return Err(Error::CapacityExceeded("n"));
        }
        if n == 0 {
            return Err(Error::NotPositive("n"));
        }
        forgetting_factor("lambda", lambda)?;
        let mut ls = Self {
            n,
            lambda,
            sqrt_lambda: lambda.sqrt(),
            prior,
            r: SMatrix::zeros(),
            z: SVector::zeros(),
            column_energy: SVector::zeros(),
            loss: T::zero(),
            rows: 0,
        };
        ls.reset();
        Ok(ls)
    }

    /// Forgets all rows (back to the prior, if any).
    pub fn reset(&mut self) {
        self.r = SMatrix::zeros();
        self.z = SVector::zeros();
        self.column_energy = SVector::zeros();
        self.loss = T::zero();
        self.rows = 0;
        if let Some((theta0, p0)) = self.prior {
            let w = T::one() / p0.sqrt();
            for i in 0..self.n {
                put(&mut self.r, i, i, w);
                set_el(&mut self.z, i, w * el(&theta0, i));
                set_el(&mut self.column_energy, i, T::one() / p0);
            }
        }
    }

    /// Adds the row `y = phi^T theta + e`. A non-finite `y` or `phi` entry
    /// is ignored (returns false).
    pub fn push(&mut self, phi: &SVector<T, P>, y: T) -> bool {
        let n = self.n;
        if !(y.is_finite() && phi.iter().take(n).all(|v| v.is_finite())) {
            return false;
        }
        if self.lambda < T::one() {
            self.r *= self.sqrt_lambda;
            self.z *= self.sqrt_lambda;
            self.column_energy *= self.lambda;
            self.loss *= self.lambda;
        }
        for i in 0..n {
            let p = el(phi, i);
            let energy = el(&self.column_energy, i) + p * p;
            set_el(&mut self.column_energy, i, energy);
        }
        let mut row = *phi;
        let mut yr = y;
        for i in 0..n {
            let b = el(&row, i);
            if b == T::zero() {
                continue;
            }
            let a = at(&self.r, i, i);
            let rho = a.hypot(b);
            let c = a / rho;
            let s = b / rho;
            put(&mut self.r, i, i, rho);
            for j in i + 1..n {
                let rij = at(&self.r, i, j);
                let pj = el(&row, j);
                put(&mut self.r, i, j, c * rij + s * pj);
                set_el(&mut row, j, c * pj - s * rij);
            }
            let zi = el(&self.z, i);
            set_el(&mut self.z, i, c * zi + s * yr);
            yr = c * yr - s * zi;
        }
        self.loss += yr * yr;
        self.rows += 1;
        true
    }

    /// The minimiser of `V` with the default rank tolerance.
    pub fn solve(&self) -> Result<SVector<T, P>, Error> {
        self.solve_with_tolerance(default_rank_tolerance::<T>())
    }

    /// The minimiser of `V`. Fails with `Error::Inconsistent("data")` when
    /// the data do not determine `theta` (poor excitation, too few rows,
    /// an over-parameterised model): for some column `i`,
    /// `|R_ii| <= tol * ||column i||`. `|R_ii| / ||column i||` is the sine of
    /// the angle between column `i` of the (weighted) regressor matrix and
    /// the span of the columns before it, so the test does not depend on
    /// the units of the signals.
    pub fn solve_with_tolerance(&self, tol: T) -> Result<SVector<T, P>, Error> {
        let tol = non_negative("tol", tol)?;
        let n = self.n;
        for i in 0..n {
            let rii = at(&self.r, i, i);
            let limit = tol * el(&self.column_energy, i).sqrt();
            // `rii <= limit`, NaN included.
            if rii.partial_cmp(&limit) != Some(core::cmp::Ordering::Greater) {
                return Err(Error::Inconsistent("data"));
            }
        }
        let mut theta = SVector::<T, P>::zeros();
        for i in (0..n).rev() {
            let mut s = el(&self.z, i);
            for j in i + 1..n {
                s -= at(&self.r, i, j) * el(&theta, j);
            }
            set_el(&mut theta, i, s / at(&self.r, i, i));
        }
        if theta.iter().all(|v| v.is_finite()) {
            Ok(theta)
        } else {
            Err(Error::NonFinite("theta"))
        }
    }

    /// The weighted sum of squared residuals at the minimiser (with a
    /// prior, the prior term included): `min V`.
    pub fn loss(&self) -> T {
        self.loss
    }

    /// Rows accepted so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The triangular factor `R` (`R^T R` is the weighted information
    /// matrix `sum lambda^(N-k) phi phi^T` plus the prior's).
    pub fn r_factor(&self) -> &SMatrix<T, P, P> {
        &self.r
    }
}

/// The result of [`identify_arx`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ArxFit<T, const P: usize> {
    /// The estimated model.
    pub model: ArxModel<T, P>,
    /// Weighted sum of squared residuals.
    pub loss: T,
    /// Number of regression rows (samples after the first `depth()`).
    pub rows: usize,
}

impl<T: Real, const P: usize> ArxFit<T, P> {
    /// Root mean square residual `sqrt(loss / rows)` (meaningful for
    /// `lambda = 1`).
    pub fn rms_residual(&self) -> T {
        (self.loss / T::lit(self.rows as f64)).sqrt()
    }
}

/// Batch least-squares identification of an ARX model (seed 001 eq. 1,
/// seed 002 eq. 11) from recorded samples `u[k]`, `y[k]` (same time
/// convention as the module: `u[k]` is the input computed at sample `k`).
/// Uses the rows `k = depth()..len`, weighted by `lambda^(len-1-k)`
/// (`lambda = 1`: ordinary least squares).
///
/// Errors: `BufferLength("y")` if the lengths differ,
/// `NonFinite("u" | "y")` for a NaN or infinite sample,
/// `BufferLength("data")` for fewer rows than parameters,
/// `Inconsistent("u")` if the input is not exciting enough on its own
/// (e.g. constant `u` with an offset, zero `u`), `Inconsistent("data")` if
/// the regression is rank-deficient otherwise (e.g. an over-parameterised
/// model with a common factor in `A` and `B`, noise-free data).
pub fn identify_arx<T: Real, const P: usize>(
    structure: ArxStructure,
    u: &[T],
    y: &[T],
    lambda: T,
) -> Result<ArxFit<T, P>, Error> {
    structure.check_params::<P>()?;
    forgetting_factor("lambda", lambda)?;
    if u.len() != y.len() {
        return Err(Error::BufferLength("y"));
    }
    if !u.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite("u"));
    }
    if !y.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite("y"));
    }
    let n = structure.n_params();
    let start = structure.depth();
    if y.len().saturating_sub(start) < n {
        return Err(Error::BufferLength("data"));
    }
    let mut ls = LeastSquares::<T, P>::new(n, lambda)?;
    for (k, &yk) in y.iter().enumerate().skip(start) {
        let phi = structure
            .regressor::<T, P>(
                |age| k.checked_sub(age).and_then(|i| u.get(i)).copied(),
                |age| k.checked_sub(age).and_then(|i| y.get(i)).copied(),
            )
            .ok_or(Error::BufferLength("data"))?;
        ls.push(&phi, yk);
    }
    match ls.solve() {
        Ok(theta) => Ok(ArxFit {
            model: ArxModel::new(structure, &theta)?,
            loss: ls.loss(),
            rows: ls.rows(),
        }),
        Err(Error::Inconsistent(_)) => {
            // Diagnose: are the input columns [u lags, 1] deficient alone?
            let n_in = structure.nb + usize::from(structure.offset);
            let mut inp = LeastSquares::<T, P>::new(n_in, lambda)?;
            for k in start..u.len() {
                if let Some(phi) = structure.input_regressor::<T, P>(|age| {
                    k.checked_sub(age).and_then(|i| u.get(i)).copied()
                }) {
                    inp.push(&phi, T::zero());
                }
            }
            if inp.solve().is_err() {
                Err(Error::Inconsistent("u"))
            } else {
                Err(Error::Inconsistent("data"))
            }
        }
        Err(e) => Err(e),
    }
}

// ---------------------------------------------------------------------------
// Recursive least squares, UD form.

/// How the RLS forgets old data.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Forgetting<T> {
    /// A constant factor `0 < lambda <= 1`.
    Constant(T),
    /// Seed 002's variable factor
    /// `lambda(k) = a lambda(k-1) + (1 - a) beta(k)`, `beta(k) = lambda_min`
    /// if `|e(k)| > gamma` else `lambda_max` (see the module docs).
    Variable {
        /// Smoothing `0 <= a < 1` (seed 002: 0.95).
        a: T,
        /// Error threshold `gamma >= 0`, in output units (seed 002: 0.01 V).
        gamma: T,
        /// Factor after large errors (seed 002: 0.95).
        lambda_min: T,
        /// Factor after small errors (seed 002: 0.99999).
        lambda_max: T,
    },
}

impl<T: Real> Forgetting<T> {
    /// `lambda(0)`: the constant, or `lambda_max`.
    fn initial(&self) -> T {
        match *self {
            Forgetting::Constant(l) => l,
            Forgetting::Variable { lambda_max, .. } => lambda_max,
        }
    }

    fn validate(&self) -> Result<(), Error> {
        match *self {
            Forgetting::Constant(l) => forgetting_factor("lambda", l).map(|_| ()),
            Forgetting::Variable {
                a,
                gamma,
                lambda_min,
                lambda_max,
            } => {
                if non_negative("a", a)? >= T::one() {
                    return Err(Error::OutOfRange("a"));
                }
                non_negative("gamma", gamma)?;
                forgetting_factor("lambda_min", lambda_min)?;
                forgetting_factor("lambda_max", lambda_max)?;
                if lambda_min > lambda_max {
                    return Err(Error::Inconsistent("lambda_min"));
                }
                Ok(())
            }
        }
    }
}

/// Validated RLS configuration. Build it with [`RlsConfig::builder`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RlsConfig<T> {
    n: usize,
    p0: T,
    forgetting: Forgetting<T>,
    trace_max: T,
    min_regressor_norm: T,
}

/// Builder for [`RlsConfig`]; checked in [`RlsBuilder::build`].
#[derive(Copy, Clone, Debug)]
pub struct RlsBuilder<T> {
    n: usize,
    p0: T,
    forgetting: Forgetting<T>,
    trace_max: Option<T>,
    min_regressor_norm: T,
}

impl<T: Real> RlsConfig<T> {
    /// Starts a configuration for `n` parameters with `P(0) = p0 I`,
    /// `p0 = 1e6`, seed 002's variable forgetting, `trace_max = n p0`
    /// (never more uncertain than at the start) and
    /// `min_regressor_norm = 0` (freeze only on an all-zero regressor).
    ///
    /// Why `p0 = 1e6`: the prior acts as a regulariser of weight `1 / p0`
    /// pulling `theta` towards `theta0`. In seed 002's data the output
    /// stays near its operating point, so the `y` lags and the offset
    /// column are nearly collinear and the weakest direction of the
    /// information matrix `sum phi phi^T` holds only about 0.05 after
    /// 20 000 samples; `p0 = 1e3` biases that direction by about 2 % (the
    /// test `variable_forgetting_rls_converges_to_table_3` saw 2e-2 on the
    /// `a` coefficients), `p0 = 1e6` makes the prior negligible. The UD
    /// form keeps `f32` accurate with such a `p0` (tested up to `1e8`).
    /// Choose a small `p0` when `theta0` is trusted (seed 002 starts its
    /// adaptive loop from Table 3).
    pub fn builder(n: usize) -> RlsBuilder<T> {
        RlsBuilder {
            n,
            p0: T::lit(1e6),
            forgetting: Forgetting::seed002(),
            trace_max: None,
            min_regressor_norm: T::zero(),
        }
    }
    /// Number of parameters.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Initial covariance scale `p0` (`P(0) = p0 I`).
    pub fn p0(&self) -> T {
        self.p0
    }
    /// The forgetting scheme.
    pub fn forgetting(&self) -> Forgetting<T> {
        self.forgetting
    }
    /// Covariance trace cap.
    pub fn trace_max(&self) -> T {
        self.trace_max
    }
    /// Regressor norm at or below which the update is frozen.
    pub fn min_regressor_norm(&self) -> T {
        self.min_regressor_norm
    }
}

impl<T: Real> RlsBuilder<T> {
    /// Sets `p0 > 0` (`P(0) = p0 I`).
    pub fn p0(mut self, p0: T) -> Self {
        self.p0 = p0;
        self
    }
    /// Chooses the forgetting scheme.
    pub fn forgetting(mut self, f: Forgetting<T>) -> Self {
        self.forgetting = f;
        self
    }
    /// Sets the covariance trace cap (`> 0`; default `n p0`).
    pub fn trace_max(mut self, t: T) -> Self {
        self.trace_max = Some(t);
        self
    }
    /// Sets the freeze threshold on `||phi||_2` (`>= 0`).
    pub fn min_regressor_norm(mut self, m: T) -> Self {
        self.min_regressor_norm = m;
        self
    }
    /// Validates and returns the configuration.
    pub fn build(self) -> Result<RlsConfig<T>, Error> {
        if self.n == 0 {
            return Err(Error::NotPositive("n"));
        }
        positive("p0", self.p0)?;
        self.forgetting.validate()?;
        let trace_max = match self.trace_max {
            Some(t) => positive("trace_max", t)?,
            None => positive("trace_max", self.p0 * T::lit(self.n as f64))?,
        };
        non_negative("min_regressor_norm", self.min_regressor_norm)?;
        Ok(RlsConfig {
            n: self.n,
            p0: self.p0,
            forgetting: self.forgetting,
            trace_max,
            min_regressor_norm: self.min_regressor_norm,
        })
    }
}

/// What one RLS update did.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum RlsOutcome<T> {
    /// The estimate was updated; `error` is the a-priori prediction error
    /// `y - phi^T theta(k-1)`; `limited` says the trace cap replaced the
    /// division by `lambda` by a milder one.
    Updated {
        /// A-priori prediction error.
        error: T,
        /// The trace cap was active.
        limited: bool,
    },
    /// `||phi|| <= min_regressor_norm`: nothing changed (not even `lambda`).
    Frozen {
        /// A-priori prediction error.
        error: T,
    },
    /// A non-finite input, or an update that would not stay finite and
    /// positive definite: nothing changed.
    Rejected,
}

impl<T: Copy> RlsOutcome<T> {
    /// The a-priori prediction error, unless rejected.
    pub fn error(&self) -> Option<T> {
        match *self {
            RlsOutcome::Updated { error, .. } | RlsOutcome::Frozen { error } => Some(error),
            RlsOutcome::Rejected => None,
        }
    }
    /// True if the estimate moved.
    pub fn is_updated(&self) -> bool {
        matches!(self, RlsOutcome::Updated { .. })
    }
}

/// RLS state: `theta`, the UD factors of `P` and `lambda`; small, `Copy`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RlsState<T, const P: usize> {
    /// Parameter estimate (zero past `n`).
    pub theta: SVector<T, P>,
    /// Unit upper triangular factor `U` (identity on the used block, zero
    /// outside it).
    pub u: SMatrix<T, P, P>,
    /// Diagonal factor `D` (zero past `n`).
    pub d: SVector<T, P>,
    /// The forgetting factor of the last update (`lambda(0)` after reset).
    pub lambda: T,
}

/// Recursive least squares, UD square-root form, with constant or seed 002
/// variable forgetting. One update costs `O(n^2)`, no `sqrt`, no heap.
///
/// Per update (Bierman's algorithm with `P = U D U^T`):
///
/// ```text
/// e      = y - phi^T theta                       a-priori error
/// lambda = forgetting(lambda, e)                 (constant or seed 002)
/// f = U^T phi,  g = D f,  alpha_0 = lambda
/// for j = 1..n:  alpha_j = alpha_{j-1} + f_j g_j
///                d_j    <- d_j alpha_{j-1} / alpha_j
///                for i < j:  u_ij <- u_ij - (f_j / alpha_{j-1}) k_i,  k_i <- k_i + u_ij(old) g_j
///                k_j = g_j
/// theta <- theta + k e / alpha_n                 K = P phi / (lambda + phi^T P phi)
/// D     <- D / lambda_eff                        P <- (P - K phi^T P) / lambda
/// ```
///
/// `lambda_eff = lambda` unless `trace(P) / lambda` would exceed
/// `trace_max`; then `lambda_eff = min(1, trace / trace_max)`.
#[derive(Copy, Clone, Debug)]
pub struct Rls<T, const P: usize> {
    config: RlsConfig<T>,
    theta0: SVector<T, P>,
    state: RlsState<T, P>,
}

impl<T: Real, const P: usize> Rls<T, P> {
    /// An estimator starting at `theta0` with `P(0) = p0 I`. Fails if
    /// `n > P` (`CapacityExceeded("n")`) or `theta0` is not finite.
    pub fn new(config: RlsConfig<T>, theta0: &SVector<T, P>) -> Result<Self, Error> {
        if config.n > P {
            return Err(Error::CapacityExceeded("n"));
        }
        let mut t0 = SVector::<T, P>::zeros();
        for i in 0..config.n {
            set_el(&mut t0, i, finite("theta0", el(theta0, i))?);
        }
        let mut rls = Self {
            config,
            theta0: t0,
            state: RlsState {
                theta: t0,
                u: SMatrix::zeros(),
                d: SVector::zeros(),
                lambda: config.forgetting.initial(),
            },
        };
        rls.reset();
        Ok(rls)
    }

    /// Back to `theta0`, `P = p0 I`, `lambda(0)`.
    pub fn reset(&mut self) {
        let n = self.config.n;
        let mut u = SMatrix::<T, P, P>::zeros();
        let mut d = SVector::<T, P>::zeros();
        for i in 0..n {
            put(&mut u, i, i, T::one());
            set_el(&mut d, i, self.config.p0);
        }
        self.state = RlsState {
            theta: self.theta0,
            u,
            d,
            lambda: self.config.forgetting.initial(),
        };
    }

    /// One sample `y = phi^T theta + e` (entries of `phi` past `n` are
    /// ignored).
    #[allow(clippy::eq_op)] // x - x is the finiteness test
    pub fn update(&mut self, phi: &SVector<T, P>, y: T) -> RlsOutcome<T> {
        let n = self.config.n;
        let phi = head(phi, n);
        let error = y - dot(phi, self.state.theta.as_slice());
        let norm_sq = phi.iter().fold(T::zero(), |s, &v| s + v * v);
        // A non-finite `y` or `phi` entry makes one of the two non-finite.
        if !finite_all([error, norm_sq]) {
            return RlsOutcome::Rejected;
        }
        let m = self.config.min_regressor_norm;
        if norm_sq <= m * m {
            return RlsOutcome::Frozen { error };
        }
        let lambda = match self.config.forgetting {
            Forgetting::Constant(l) => l,
            Forgetting::Variable {
                a,
                gamma,
                lambda_min,
                lambda_max,
            } => {
                let beta = if error.abs() > gamma {
                    lambda_min
                } else {
                    lambda_max
                };
                a * self.state.lambda + (T::one() - a) * beta
            }
        };

        // Updated in place; the copy restores a rejected update.
        let previous = self.state;
        let cap = self.config.trace_max;
        let s = &mut self.state;
        // Column j of U (rows i < j) is read for f_j = phi_j + sum u_ij phi_i
        // and then updated in the same pass: f_j only needs the old column.
        let mut k = [T::zero(); P];
        let mut alpha = lambda;
        // Sum of `x - x` over the new U entries: zero iff all are finite
        // (as `finite_all`).
        let mut new_u = T::zero();
        let columns = s.u.data.0.iter_mut().zip(s.d.as_mut_slice());
        for (j, ((column, dj), &phi_j)) in columns.zip(phi).enumerate() {
            let above = column.get_mut(..j).unwrap_or_default();
            let fj = above
                .iter()
                .zip(phi)
                .fold(phi_j, |sum, (&uij, &phi_i)| sum + uij * phi_i);
            let gj = *dj * fj;
            let alpha_prev = alpha;
            alpha = alpha_prev + fj * gj;
            *dj = *dj * alpha_prev / alpha;
            let nu = -fj / alpha_prev;
            for (uij, ki) in above.iter_mut().zip(k.iter_mut()) {
                let old = *uij;
                *uij = old + *ki * nu;
                *ki += old * gj;
                new_u += *uij - *uij;
            }
            if let Some(kj) = k.get_mut(j) {
                *kj = gj;
            }
        }
        let step = error / alpha;
        for (ti, &ki) in s.theta.iter_mut().zip(k.iter()).take(n) {
            *ti += ki * step;
        }
        // Forgetting, limited by the trace cap.
        let trace = trace_ud(&s.u, &s.d, n);
        let (lambda_eff, limited) = if trace <= cap * lambda {
            (lambda, false)
        } else {
            ((trace / cap).min(T::one()), true)
        };
        let mut positive = true;
        for dj in s.d.iter_mut().take(n) {
            *dj /= lambda_eff;
            positive &= *dj > T::zero();
        }
        s.lambda = lambda;

        // theta and D are zero past n.
        let ok = positive
            && new_u == T::zero()
            && finite_all::<T, P>(s.theta.into())
            && finite_all::<T, P>(s.d.into());
        if !ok {
            self.state = previous;
            return RlsOutcome::Rejected;
        }
        RlsOutcome::Updated { error, limited }
    }

    /// One-step prediction `phi^T theta`.
    pub fn predict(&self, phi: &SVector<T, P>) -> T {
        dot(head(phi, self.config.n), self.state.theta.as_slice())
    }
    /// The estimate `theta` (zero past `n`).
    pub fn theta(&self) -> &SVector<T, P> {
        &self.state.theta
    }
    /// The forgetting factor used by the last update.
    pub fn lambda(&self) -> T {
        self.state.lambda
    }
    /// `trace P = sum_j d_j (1 + sum_{i<j} u_ij^2)`.
    pub fn trace(&self) -> T {
        trace_ud(&self.state.u, &self.state.d, self.config.n)
    }
    /// The covariance `P = U D U^T` (zero outside the used block).
    pub fn covariance(&self) -> SMatrix<T, P, P> {
        let s = &self.state;
        s.u * SMatrix::<T, P, P>::from_diagonal(&s.d) * s.u.transpose()
    }
    /// The configuration.
    pub fn config(&self) -> &RlsConfig<T> {
        &self.config
    }
    /// The state.
    pub fn state(&self) -> &RlsState<T, P> {
        &self.state
    }
    /// Continues from `state` (what [`Rls::state`] gave, e.g. for a copy
    /// sent to another process). Refuses a non-finite entry
    /// (`NonFinite("state")`), a negative `D` entry or a `lambda` outside
    /// `(0, 1]` (`OutOfRange("state")`).
    pub fn resume(&mut self, state: RlsState<T, P>) -> Result<(), Error> {
        let entries = state
            .theta
            .iter()
            .chain(state.u.iter())
            .chain(state.d.iter());
        if !(entries.copied().all(|x| x.is_finite()) && state.lambda.is_finite()) {
            return Err(Error::NonFinite("state"));
        }
        if state.d.iter().any(|&d| d < T::zero())
            || state.lambda <= T::zero()
            || state.lambda > T::one()
        {
            return Err(Error::OutOfRange("state"));
        }
        self.state = state;
        Ok(())
    }
}

fn trace_ud<T: Real, const P: usize>(u: &SMatrix<T, P, P>, d: &SVector<T, P>, n: usize) -> T {
    let columns = u.data.0.iter().zip(d.iter()).take(n);
    columns
        .enumerate()
        .fold(T::zero(), |tr, (j, (column, &dj))| {
            let above = column.get(..j).unwrap_or_default();
            tr + dj * above.iter().fold(T::one(), |s, &uij| s + uij * uij)
        })
}

// ---------------------------------------------------------------------------
// On-line ARX identification.

/// [`ArxRegressor`] feeding an [`Rls`]: seed 002's on-line identification,
/// one call per sample.
#[derive(Copy, Clone, Debug)]
pub struct ArxRls<T, const P: usize, const H: usize> {
    regressor: ArxRegressor<T, P, H>,
    rls: Rls<T, P>,
}

impl<T: Real, const P: usize, const H: usize> ArxRls<T, P, H> {
    /// Starts at `initial` (its structure fixes the regressor); `config`
    /// must be for `initial.structure().n_params()` parameters
    /// (`Inconsistent("n")` otherwise).
    pub fn new(config: RlsConfig<T>, initial: &ArxModel<T, P>) -> Result<Self, Error> {
        let structure = initial.structure();
        if config.n != structure.n_params() {
            return Err(Error::Inconsistent("n"));
        }
        Ok(Self {
            regressor: ArxRegressor::new(structure)?,
            rls: Rls::new(config, initial.theta())?,
        })
    }

    /// Sample `k`: `y(k)` and the input `u(k)` computed from it. `None`
    /// while the history fills (after a start, a reset or a non-finite
    /// sample, which also returns `Some(Rejected)` and empties the history).
    pub fn update(&mut self, u: T, y: T) -> Option<RlsOutcome<T>> {
        if !(u.is_finite() && y.is_finite()) {
            self.regressor.reset();
            return Some(RlsOutcome::Rejected);
        }
        let phi = self.regressor.advance(u, y)?;
        Some(self.rls.update(&phi, y))
    }

    /// The current model.
    pub fn model(&self) -> ArxModel<T, P> {
        ArxModel {
            structure: self.regressor.structure(),
            theta: *self.rls.theta(),
        }
    }
    /// The estimator.
    pub fn rls(&self) -> &Rls<T, P> {
        &self.rls
    }
    /// The regressor builder.
    pub fn regressor(&self) -> &ArxRegressor<T, P, H> {
        &self.regressor
    }
    /// Continues from a saved estimator state and regressor history (what
    /// [`Rls::state`] and [`ArxRegressor::history`] gave): a copy that goes
    /// on exactly as the original would. Refuses what [`Rls::resume`]
    /// refuses and a non-finite sample (`NonFinite("history")`), changing
    /// nothing then.
    pub fn resume(&mut self, state: RlsState<T, P>, history: &[(T, T)]) -> Result<(), Error> {
        if !history.iter().all(|(u, y)| u.is_finite() && y.is_finite()) {
            return Err(Error::NonFinite("history"));
        }
        self.rls.resume(state)?;
        self.regressor.reset();
        for &(u, y) in history {
            self.regressor.push(u, y);
        }
        Ok(())
    }
    /// Empties the history and restarts the estimator at its initial model.
    pub fn reset(&mut self) {
        self.regressor.reset();
        self.rls.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// splitmix64: deterministic, good enough for test signals.
    struct Rng(u64);
    impl Rng {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
        fn uniform(&mut self) -> f64 {
            (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
        }
        fn gauss(&mut self) -> f64 {
            let u1 = self.uniform().max(1e-300);
            let u2 = self.uniform();
            (-2.0 * u1.ln()).sqrt() * (2.0 * core::f64::consts::PI * u2).cos()
        }
    }

    /// Maximal-length 10-bit LFSR (x^10 + x^7 + 1, period 1023): a PRBS of
    /// +-1, each bit held `hold` samples.
    struct Prbs {
        reg: u16,
        hold: usize,
        count: usize,
        level: f64,
    }
    impl Prbs {
        fn new(hold: usize) -> Self {
            Self {
                reg: 0x2a5,
                hold,
                count: 0,
                level: 1.0,
            }
        }
        fn next(&mut self) -> f64 {
            if self.count == 0 {
                let bit = ((self.reg >> 9) ^ (self.reg >> 6)) & 1;
                self.reg = ((self.reg << 1) | bit) & 0x3ff;
                self.level = if bit == 1 { 1.0 } else { -1.0 };
            }
            self.count = (self.count + 1) % self.hold;
            self.level
        }
    }

    const TABLE3_A: [f64; 3] = [-2.4463, 2.0028, -0.5529];
    const TABLE3_B: [f64; 3] = [0.0078, 0.0529, -0.0212];
    const TABLE3_D: f64 = -0.0237;

    fn table3_theta() -> [f64; 7] {
        [
            TABLE3_A[0],
            TABLE3_A[1],
            TABLE3_A[2],
            TABLE3_B[0],
            TABLE3_B[1],
            TABLE3_B[2],
            TABLE3_D,
        ]
    }

    /// Seed 002 Table 3 model, written out as its difference equation:
    /// y(k) = -a1 y(k-1) - a2 y(k-2) - a3 y(k-3)
    ///        + b0 u(k-3) + b1 u(k-4) + b2 u(k-5) + d + n(k),
    /// u = 0.5 +- 0.1 (PRBS held 2 samples, around the mid duty cycle as in
    /// the paper's experiments), n white Gaussian of std `sigma`. Starts at
    /// the steady state of u = 0.5 and drops a 200-sample warm-up.
    fn table3_data(len: usize, sigma: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let a = TABLE3_A;
        let b = TABLE3_B;
        let a1: f64 = 1.0 + a.iter().sum::<f64>();
        let y_ss = (0.5 * b.iter().sum::<f64>() + TABLE3_D) / a1;
        let mut rng = Rng(seed);
        let mut prbs = Prbs::new(2);
        let warm = 200;
        let mut u = vec![0.5; len + warm];
        let mut y = vec![y_ss; len + warm];
        for k in 5..len + warm {
            u[k] = 0.5 + 0.1 * prbs.next();
            y[k] = -a[0] * y[k - 1] - a[1] * y[k - 2] - a[2] * y[k - 3]
                + b[0] * u[k - 3]
                + b[1] * u[k - 4]
                + b[2] * u[k - 5]
                + TABLE3_D
                + sigma * rng.gauss();
        }
        (u[warm..].to_vec(), y[warm..].to_vec())
    }

    /// Seed 001 eq. (1): y(k) = 1.76 y(k-1) - 0.76 y(k-2) + 0.0845 u(k-2) +
    /// n(k), u a zero-mean +-1 PRBS. A has a root at 1 (an integrator), so y
    /// wanders; the equation-error noise keeps least squares unbiased.
    fn seed001_data(len: usize, sigma: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut rng = Rng(seed);
        let mut prbs = Prbs::new(3);
        let mut u = vec![0.0; len];
        let mut y = vec![0.0; len];
        for k in 0..len {
            u[k] = prbs.next();
            if k >= 2 {
                y[k] = 1.76 * y[k - 1] - 0.76 * y[k - 2] + 0.0845 * u[k - 2] + sigma * rng.gauss();
            }
        }
        (u, y)
    }

    fn vec7<T: Real>(x: &[f64; 7]) -> SVector<T, 7> {
        SVector::<T, 7>::from_fn(|i, _| T::lit(x[i]))
    }

    fn max_err<T: Real, const P: usize>(a: &SVector<T, P>, b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x.as_f64() - y).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn regressor_matches_eq_11_layout() {
        let mut r = ArxRegressor::<f64, 7, 5>::new(ArxStructure::SEED002).unwrap();
        // u(k) = k, y(k) = 10 k
        for k in 0..5 {
            assert!(r.advance(k as f64, 10.0 * k as f64).is_none());
        }
        assert!(r.is_primed());
        let phi = r.advance(5.0, 50.0).unwrap();
        let want = [-40.0, -30.0, -20.0, 2.0, 1.0, 0.0, 1.0];
        assert_eq!(phi.as_slice(), &want);
        // phi(6) from the stored history
        let next = r.next_regressor().unwrap();
        assert_eq!(next.as_slice(), &[-50.0, -40.0, -30.0, 3.0, 2.0, 1.0, 1.0]);
        // ring wrap-around over many samples
        for k in 6..40 {
            let phi = r.advance(k as f64, 10.0 * k as f64).unwrap();
            let kf = k as f64;
            let want = [
                -10.0 * (kf - 1.0),
                -10.0 * (kf - 2.0),
                -10.0 * (kf - 3.0),
                kf - 3.0,
                kf - 4.0,
                kf - 5.0,
                1.0,
            ];
            assert_eq!(phi.as_slice(), &want);
        }
        // NaN empties the history
        assert!(r.advance(f64::NAN, 0.0).is_none());
        assert!(!r.is_primed());
        // delay 0: u(k) enters phi(k); no one-step-ahead regressor
        let s = ArxStructure::new(1, 2, 0, false).unwrap();
        let mut r0 = ArxRegressor::<f64, 3, 1>::new(s).unwrap();
        assert!(r0.advance(1.0, 2.0).is_none());
        assert_eq!(r0.advance(3.0, 4.0).unwrap().as_slice(), &[-2.0, 3.0, 1.0]);
        assert!(r0.next_regressor().is_none());
    }

    #[test]
    fn structure_and_capacity_errors() {
        assert_eq!(
            ArxStructure::new(2, 0, 1, false),
            Err(Error::NotPositive("nb"))
        );
        assert_eq!(ArxStructure::SEED002.n_params(), 7);
        assert_eq!(ArxStructure::SEED002.depth(), 5);
        assert_eq!(ArxStructure::SEED001.depth(), 2);
        assert_eq!(
            ArxRegressor::<f64, 6, 5>::new(ArxStructure::SEED002).err(),
            Some(Error::CapacityExceeded("na + nb + offset"))
        );
        assert_eq!(
            ArxRegressor::<f64, 7, 4>::new(ArxStructure::SEED002).err(),
            Some(Error::CapacityExceeded("delay"))
        );
        assert_eq!(
            ArxRegressor::<f64, 7, 2>::new(ArxStructure::SEED002).err(),
            Some(Error::CapacityExceeded("na"))
        );
        assert_eq!(
            identify_arx::<f64, 6>(ArxStructure::SEED002, &[0.0; 20], &[0.0; 20], 1.0).err(),
            Some(Error::CapacityExceeded("na + nb + offset"))
        );
        let cfg = RlsConfig::<f64>::builder(8).build().unwrap();
        assert_eq!(
            Rls::<f64, 7>::new(cfg, &SVector::zeros()).err(),
            Some(Error::CapacityExceeded("n"))
        );
        let m = ArxModel::<f64, 7>::from_coefficients(
            ArxStructure::SEED002,
            &TABLE3_A,
            &TABLE3_B,
            TABLE3_D,
        )
        .unwrap();
        assert_eq!(m.a(), &TABLE3_A);
        assert_eq!(m.b(), &TABLE3_B);
        assert_eq!(m.offset(), TABLE3_D);
        assert_eq!(
            ArxModel::<f64, 7>::from_coefficients(ArxStructure::SEED002, &[1.0], &TABLE3_B, 0.0)
                .err(),
            Some(Error::BufferLength("a"))
        );
        assert_eq!(
            ArxModel::<f64, 3>::from_coefficients(ArxStructure::SEED001, &[1.0, 2.0], &[3.0], 1.0)
                .err(),
            Some(Error::Inconsistent("d"))
        );
        let wrong_n = RlsConfig::<f64>::builder(6).build().unwrap();
        assert_eq!(
            ArxRls::<f64, 7, 5>::new(wrong_n, &m).err(),
            Some(Error::Inconsistent("n"))
        );
    }

    #[test]
    fn builder_rejects_bad_values() {
        let b = RlsConfig::<f64>::builder(3);
        assert_eq!(b.p0(0.0).build(), Err(Error::NotPositive("p0")));
        assert_eq!(b.p0(f64::NAN).build(), Err(Error::NonFinite("p0")));
        assert_eq!(
            RlsConfig::<f64>::builder(0).build(),
            Err(Error::NotPositive("n"))
        );
        assert_eq!(
            b.forgetting(Forgetting::Constant(1.5)).build(),
            Err(Error::OutOfRange("lambda"))
        );
        assert_eq!(
            b.forgetting(Forgetting::Constant(0.0)).build(),
            Err(Error::NotPositive("lambda"))
        );
        let v = |a, gamma, lmin, lmax| Forgetting::Variable {
            a,
            gamma,
            lambda_min: lmin,
            lambda_max: lmax,
        };
        assert_eq!(
            b.forgetting(v(1.0, 0.01, 0.95, 0.99)).build(),
            Err(Error::OutOfRange("a"))
        );
        assert_eq!(
            b.forgetting(v(0.9, -0.01, 0.95, 0.99)).build(),
            Err(Error::Negative("gamma"))
        );
        assert_eq!(
            b.forgetting(v(0.9, 0.01, 0.999, 0.99)).build(),
            Err(Error::Inconsistent("lambda_min"))
        );
        assert_eq!(
            b.forgetting(v(0.9, 0.01, 0.95, 1.01)).build(),
            Err(Error::OutOfRange("lambda_max"))
        );
        assert_eq!(
            b.trace_max(-1.0).build(),
            Err(Error::NotPositive("trace_max"))
        );
        assert_eq!(
            b.min_regressor_norm(-1.0).build(),
            Err(Error::Negative("min_regressor_norm"))
        );
        let c = b.build().unwrap();
        assert_eq!(c.trace_max(), 3e6);
        assert_eq!(c.p0(), 1e6);
        assert_eq!(c.forgetting(), Forgetting::seed002());
        assert_eq!(
            LeastSquares::<f64, 3>::new(4, 1.0).err(),
            Some(Error::CapacityExceeded("n"))
        );
        assert_eq!(
            LeastSquares::<f64, 3>::new(3, 1.2).err(),
            Some(Error::OutOfRange("lambda"))
        );
    }

    /// (1) RLS with constant lambda is the minimiser of the exponentially
    /// weighted cost with the prior `P(0) = p0 I`, `theta(0)`; the batch
    /// square-root solver computes the same minimiser independently.
    fn rls_equals_weighted_batch(lambda: f64, p0: f64, seed: u64) -> f64 {
        let (u, y) = table3_data(400, 0.01, seed);
        let s = ArxStructure::SEED002;
        let theta0 = vec7::<f64>(&[0.1, -0.2, 0.3, 0.0, 0.1, 0.0, 0.05]);
        let cfg = RlsConfig::builder(7)
            .p0(p0)
            .forgetting(Forgetting::Constant(lambda))
            .trace_max(1e12)
            .build()
            .unwrap();
        let mut rls = Rls::<f64, 7>::new(cfg, &theta0).unwrap();
        let mut ls = LeastSquares::<f64, 7>::with_prior(7, lambda, &theta0, p0).unwrap();
        let mut reg = ArxRegressor::<f64, 7, 5>::new(s).unwrap();
        let mut worst: f64 = 0.0;
        for (k, (&uk, &yk)) in u.iter().zip(&y).enumerate() {
            if let Some(phi) = reg.advance(uk, yk) {
                let out = rls.update(&phi, yk);
                assert!(matches!(out, RlsOutcome::Updated { limited: false, .. }));
                assert!(ls.push(&phi, yk));
                if k % 20 == 0 || k == u.len() - 1 {
                    let batch = ls.solve_with_tolerance(0.0).unwrap();
                    let scale = batch.norm().max(1.0);
                    worst = worst.max((rls.theta() - batch).norm() / scale);
                }
            }
        }
        worst
    }

    #[test]
    fn rls_constant_lambda_matches_batch_examples() {
        for (lambda, p0) in [(1.0, 1e3), (0.99, 1e3), (0.95, 10.0), (0.999, 1e4)] {
            let worst = rls_equals_weighted_batch(lambda, p0, 7);
            eprintln!(
                "lambda {lambda} p0 {p0}: max |theta_rls - theta_ls| / |theta| = {worst:.2e}"
            );
            assert!(worst < 1e-8, "lambda {lambda} p0 {p0}: {worst:e}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn rls_constant_lambda_matches_batch(lambda in 0.95f64..=1.0, p0 in 1.0f64..1e4, seed in 0u64..1000) {
            let worst = rls_equals_weighted_batch(lambda, p0, seed);
            prop_assert!(worst < 1e-8, "{}", worst);
        }
    }

    /// The textbook covariance-form RLS, `P <- (P - K phi^T P) / lambda`, in
    /// the test only: shows what the UD form protects against.
    struct NaiveRls {
        theta: SVector<f32, 7>,
        p: SMatrix<f32, 7, 7>,
        lambda: f32,
    }
    impl NaiveRls {
        fn update(
            &mut self,
            phi: &SVector<f32, 7>,
            y: f32,
            a: f32,
            gamma: f32,
            lmin: f32,
            lmax: f32,
        ) {
            let e = y - phi.dot(&self.theta);
            let beta = if e.abs() > gamma { lmin } else { lmax };
            self.lambda = a * self.lambda + (1.0 - a) * beta;
            let pphi = self.p * phi;
            let k = pphi / (self.lambda + phi.dot(&pphi));
            self.theta += k * e;
            self.p = (self.p - k * pphi.transpose()) / self.lambda;
        }
    }

    /// (2) f32 UD-RLS tracks f64 over 20 000 samples of noisy Table 3 data
    /// with seed 002's variable forgetting.
    #[test]
    fn f32_square_root_rls_tracks_f64() {
        let n = 20_000;
        let (u, y) = table3_data(n, 0.003, 11);
        let s = ArxStructure::SEED002;
        let truth = table3_theta();
        let cfg64 = RlsConfig::<f64>::builder(7).build().unwrap();
        let cfg32 = RlsConfig::<f32>::builder(7).build().unwrap();
        let mut a =
            ArxRls::<f64, 7, 5>::new(cfg64, &ArxModel::new(s, &SVector::zeros()).unwrap()).unwrap();
        let mut b =
            ArxRls::<f32, 7, 5>::new(cfg32, &ArxModel::new(s, &SVector::zeros()).unwrap()).unwrap();
        let mut naive = NaiveRls {
            theta: SVector::zeros(),
            p: SMatrix::identity() * 1e6,
            lambda: 0.99999,
        };
        let mut reg = ArxRegressor::<f32, 7, 5>::new(s).unwrap();
        let mut worst_after_1000: f64 = 0.0;
        let mut naive_worst: f64 = 0.0;
        let mut naive_blowup = None;
        let mut rejected = 0;
        for k in 0..n {
            a.update(u[k], y[k]);
            if let Some(RlsOutcome::Rejected) = b.update(u[k] as f32, y[k] as f32) {
                rejected += 1;
            }
            if let Some(phi) = reg.advance(u[k] as f32, y[k] as f32) {
                naive.update(&phi, y[k] as f32, 0.95, 0.01, 0.95, 0.99999);
            }
            if k >= 1000 {
                let t64 = a.rls().theta();
                let d = max_err(b.rls().theta(), t64.as_slice());
                worst_after_1000 = worst_after_1000.max(d);
                let dn = if naive.theta.iter().all(|v| v.is_finite()) {
                    max_err(&naive.theta, t64.as_slice())
                } else {
                    naive_blowup.get_or_insert(k);
                    f64::INFINITY
                };
                naive_worst = naive_worst.max(dn);
            }
        }
        let end64 = max_err(a.rls().theta(), &truth);
        let end32 = max_err(b.rls().theta(), &truth);
        eprintln!(
            "f32 UD vs f64 UD: max |dtheta| over k >= 1000 = {worst_after_1000:.2e}; \
             naive f32 covariance form vs f64: {naive_worst:.2e} (non-finite from sample {naive_blowup:?}); \
             final |theta - Table 3|: f64 {end64:.2e}, f32 {end32:.2e}; \
             lambda f64 {:.6} f32 {:.6}",
            a.rls().lambda(),
            b.rls().lambda()
        );
        assert_eq!(rejected, 0);
        assert!(worst_after_1000 < 2e-3, "{worst_after_1000:e}");
        assert!(end32 < 2e-2, "{end32:e}");
    }

    /// (3) Seed 002's on-line identification: data from the Table 3 model,
    /// PRBS input around the mid duty cycle, small noise; the variable
    /// forgetting RLS starting from zero converges to Table 3.
    #[test]
    fn variable_forgetting_rls_converges_to_table_3() {
        let n = 20_000;
        let sigma = 0.002;
        let (u, y) = table3_data(n, sigma, 3);
        let s = ArxStructure::SEED002;
        let truth = table3_theta();
        let cfg = RlsConfig::<f64>::builder(7).build().unwrap();
        let mut est =
            ArxRls::<f64, 7, 5>::new(cfg, &ArxModel::new(s, &SVector::zeros()).unwrap()).unwrap();
        let mut large = 0usize;
        for k in 0..n {
            if let Some(out) = est.update(u[k], y[k]) {
                assert!(out.is_updated());
                if k > n / 2 && out.error().unwrap().abs() > 0.01 {
                    large += 1;
                }
            }
        }
        // Reference accuracy: the batch least-squares estimate on the same
        // data (lambda_max^n ~ 0.82, so RLS weights nearly all of it).
        let fit = identify_arx::<f64, 7>(s, &u, &y, 1.0).unwrap();
        let theta = est.rls().theta();
        let err = max_err(theta, &truth);
        let batch_err = max_err(fit.model.theta(), &truth);
        eprintln!(
            "VFF RLS: max |theta - Table 3| = {err:.2e} (batch LS {batch_err:.2e}), \
             lambda = {:.6}, trace P = {:.2e}, |e| > gamma in {large} of the last {} samples",
            est.rls().lambda(),
            est.rls().trace(),
            n / 2
        );
        // With lambda ~ 1 and white equation noise of variance sigma^2 the
        // estimate's covariance is sigma^2 P (P the RLS covariance, about
        // the inverse information matrix): the tolerance per parameter is
        // 4.5 standard deviations of that.
        let p = est.rls().covariance();
        let mut worst_z: f64 = 0.0;
        for (i, (t, w)) in theta.iter().zip(truth).enumerate() {
            let sd = sigma * p[(i, i)].sqrt();
            let z = (t - w).abs() / sd;
            worst_z = worst_z.max(z);
            eprintln!("  theta[{i}] = {t:+.5} (Table 3 {w:+.4}), sd {sd:.1e}, |err| / sd = {z:.2}");
        }
        // lambda settles near lambda_max once the errors are below gamma
        assert!(est.rls().lambda() > 0.9999);
        assert!(worst_z < 4.5, "{worst_z}");
        assert!(err < 3e-2, "{err:e}");
        let vs_batch = max_err(theta, fit.model.theta().as_slice());
        eprintln!("  max |theta_rls - theta_batch| = {vs_batch:.2e}");
        assert!(vs_batch < 1e-2);
    }

    /// (4) Batch least squares recovers seed 001's eq. (1) model.
    #[test]
    fn batch_ls_recovers_seed_001_eq_1() {
        let s = ArxStructure::SEED001;
        let truth = [-1.76, 0.76, 0.0845];
        // noise-free: exact to rounding
        let (u, y) = seed001_data(500, 0.0, 1);
        let fit = identify_arx::<f64, 3>(s, &u, &y, 1.0).unwrap();
        let exact = max_err(fit.model.theta(), &truth);
        assert!(exact < 1e-10, "{exact:e}");
        assert!(fit.rms_residual() < 1e-10);
        assert_eq!(fit.rows, 498);
        // f32, noise-free
        let u32: Vec<f32> = u.iter().map(|&v| v as f32).collect();
        let y32: Vec<f32> = y.iter().map(|&v| v as f32).collect();
        let fit32 = identify_arx::<f32, 3>(s, &u32, &y32, 1.0).unwrap();
        let exact32 = max_err(fit32.model.theta(), &truth);
        // with noise (equation error, std 0.01 rad against a 0.0845 gain)
        let (u, y) = seed001_data(5000, 0.01, 2);
        let noisy = identify_arx::<f64, 3>(s, &u, &y, 1.0).unwrap();
        let err = max_err(noisy.model.theta(), &truth);
        let rel_b = (noisy.model.b()[0] - 0.0845).abs() / 0.0845;
        eprintln!(
            "seed 001: noise-free f64 {exact:.1e}, f32 {exact32:.1e}; noisy max err {err:.2e}, \
             b0 rel err {rel_b:.2e}, rms residual {:.4} (noise 0.01)",
            noisy.rms_residual()
        );
        assert!(exact32 < 1e-3, "{exact32:e}");
        assert!(err < 5e-3, "{err:e}");
        assert!(rel_b < 0.05, "{rel_b:e}");
        assert!((noisy.rms_residual() - 0.01).abs() < 1e-3);
        // the same through a larger, padded capacity
        let padded = identify_arx::<f64, 7>(s, &u, &y, 1.0).unwrap();
        assert!(max_err(padded.model.theta(), noisy.model.theta().as_slice()) < 1e-12);
    }

    /// (5) Bad input is rejected, naming the parameter.
    #[test]
    fn bad_input_errors() {
        let s = ArxStructure::SEED001;
        let (u, y) = seed001_data(200, 0.0, 5);
        assert_eq!(
            identify_arx::<f64, 3>(s, &u, &y[..199], 1.0).err(),
            Some(Error::BufferLength("y"))
        );
        assert_eq!(
            identify_arx::<f64, 3>(s, &u[..4], &y[..4], 1.0).err(),
            Some(Error::BufferLength("data"))
        );
        let mut bad = y.clone();
        bad[50] = f64::NAN;
        assert_eq!(
            identify_arx::<f64, 3>(s, &u, &bad, 1.0).err(),
            Some(Error::NonFinite("y"))
        );
        let mut badu = u.clone();
        badu[3] = f64::INFINITY;
        assert_eq!(
            identify_arx::<f64, 3>(s, &badu, &y, 1.0).err(),
            Some(Error::NonFinite("u"))
        );
        assert_eq!(
            identify_arx::<f64, 3>(s, &u, &y, 0.0).err(),
            Some(Error::NotPositive("lambda"))
        );
        // no input at all
        let zeros = vec![0.0; 200];
        assert_eq!(
            identify_arx::<f64, 3>(s, &zeros, &y, 1.0).err(),
            Some(Error::Inconsistent("u"))
        );
        // constant input with an offset term: u and 1 are collinear
        let s2 = ArxStructure::SEED002;
        let ones = vec![0.5; 300];
        let (_, y2) = table3_data(300, 0.01, 1);
        assert_eq!(
            identify_arx::<f64, 7>(s2, &ones, &y2, 1.0).err(),
            Some(Error::Inconsistent("u"))
        );
        // over-parameterised noise-free data: A and B share a free common
        // factor, the y lags are dependent although u excites
        let over = ArxStructure::new(3, 2, 2, false).unwrap();
        assert_eq!(
            identify_arx::<f64, 5>(over, &u, &y, 1.0).err(),
            Some(Error::Inconsistent("data"))
        );
    }

    #[test]
    fn rls_safeguards() {
        let s = ArxStructure::SEED002;
        let (u, y) = table3_data(300, 0.003, 9);
        let cfg = RlsConfig::<f32>::builder(7).build().unwrap();
        let mut est =
            ArxRls::<f32, 7, 5>::new(cfg, &ArxModel::new(s, &SVector::zeros()).unwrap()).unwrap();
        for k in 0..300 {
            est.update(u[k] as f32, y[k] as f32);
        }
        let before = *est.rls().state();
        // non-finite samples change nothing and report Rejected
        assert_eq!(est.update(f32::NAN, 0.0), Some(RlsOutcome::Rejected));
        assert_eq!(est.update(0.5, f32::INFINITY), Some(RlsOutcome::Rejected));
        assert_eq!(*est.rls().state(), before);
        // the history refills before updating again
        for k in 0..5 {
            assert_eq!(est.update(u[k] as f32, y[k] as f32), None);
        }
        // a direct non-finite regressor is rejected too
        let mut rls = *est.rls();
        let mut phi = SVector::<f32, 7>::repeat(1.0);
        phi[2] = f32::NAN;
        assert_eq!(rls.update(&phi, 1.0), RlsOutcome::Rejected);
        // huge data never produce NaN
        let big = SVector::<f32, 7>::repeat(1e30);
        let out = rls.update(&big, 1e30);
        assert!(rls.theta().iter().all(|v| v.is_finite()));
        assert!(rls.trace().is_finite());
        let _ = out;
        // frozen on a zero regressor: no covariance wind-up
        let cfg = RlsConfig::<f64>::builder(3).build().unwrap();
        let mut r = Rls::<f64, 3>::new(cfg, &SVector::zeros()).unwrap();
        let tr = r.trace();
        assert_eq!(
            r.update(&SVector::zeros(), 0.5),
            RlsOutcome::Frozen { error: 0.5 }
        );
        assert_eq!(r.trace(), tr);
        // trace cap: a regressor exciting one direction only, lambda 0.95,
        // would inflate the other two as 0.95^-k
        let cfg = RlsConfig::<f64>::builder(3)
            .forgetting(Forgetting::Constant(0.95))
            .build()
            .unwrap();
        let mut r = Rls::<f64, 3>::new(cfg, &SVector::zeros()).unwrap();
        let phi = SVector::<f64, 3>::new(1.0, 0.0, 0.0);
        let mut limited = 0;
        for _ in 0..2000 {
            if let RlsOutcome::Updated { limited: true, .. } = r.update(&phi, 2.0) {
                limited += 1;
            }
            assert!(r.trace() <= 3e6 * (1.0 + 1e-12));
        }
        assert!(limited > 0);
        // while the cap holds, forgetting is off in every direction
        // (lambda_eff ~ 1): the excited parameter converges like 1/k.
        assert!((r.theta()[0] - 2.0).abs() < 1e-5);
        // the covariance getter agrees with the trace
        assert!((r.covariance().trace() - r.trace()).abs() < 1e-9 * r.trace());
        // reset restores the prior
        r.reset();
        assert_eq!(r.trace(), 3e6);
        assert_eq!(r.theta(), &SVector::<f64, 3>::zeros());
    }

    #[test]
    fn variable_forgetting_follows_the_formula() {
        let cfg = RlsConfig::<f64>::builder(1).build().unwrap();
        let mut r = Rls::<f64, 1>::new(cfg, &SVector::zeros()).unwrap();
        assert_eq!(r.lambda(), 0.99999);
        let phi = SVector::<f64, 1>::new(1.0);
        // large error: lambda = 0.95 * 0.99999 + 0.05 * 0.95
        r.update(&phi, 1.0);
        let l1 = 0.95 * 0.99999 + 0.05 * 0.95;
        assert!((r.lambda() - l1).abs() < 1e-15);
        // theta is now ~1 (p0 = 1e3): error 0 <= gamma, beta = lambda_max
        r.update(&phi, r.theta()[0]);
        assert!((r.lambda() - (0.95 * l1 + 0.05 * 0.99999)).abs() < 1e-15);
        // a long run of large errors drives lambda to lambda_min
        for k in 0..400 {
            r.update(&phi, if k % 2 == 0 { 10.0 } else { -10.0 });
        }
        assert!((r.lambda() - 0.95).abs() < 1e-6);
    }

    #[test]
    fn a_resumed_copy_goes_on_as_the_original() {
        let (u, y) = table3_data(400, 0.002, 5);
        let s = ArxStructure::SEED002;
        let cfg = RlsConfig::<f64>::builder(7).build().unwrap();
        let start = ArxModel::new(s, &SVector::zeros()).unwrap();
        let mut original = ArxRls::<f64, 7, 5>::new(cfg, &start).unwrap();
        for k in 0..200 {
            original.update(u[k], y[k]);
        }
        let history: Vec<(f64, f64)> = original.regressor().history().collect();
        assert_eq!(history.last(), Some(&(u[199], y[199])));
        let mut copy = ArxRls::<f64, 7, 5>::new(cfg, &start).unwrap();
        copy.resume(*original.rls().state(), &history).unwrap();
        for k in 200..400 {
            assert_eq!(original.update(u[k], y[k]), copy.update(u[k], y[k]));
            assert_eq!(original.rls().state(), copy.rls().state());
        }
        let mut bad = *original.rls().state();
        bad.lambda = f64::NAN;
        assert_eq!(copy.resume(bad, &history), Err(Error::NonFinite("state")));
        bad.lambda = 1.5;
        assert_eq!(copy.resume(bad, &history), Err(Error::OutOfRange("state")));
        let nan = [(f64::NAN, 0.0)];
        assert_eq!(
            copy.resume(*original.rls().state(), &nan),
            Err(Error::NonFinite("history"))
        );
    }
}
