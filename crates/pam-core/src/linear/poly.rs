//! Polynomials in the delay operator `z^-1` on fixed-capacity arrays.
//!
//! A [`Poly<T, N>`] holds
//!
//! ```text
//! P(z^-1) = c_0 + c_1 z^-1 + ... + c_n z^-n,      n = degree() < N
//! ```
//!
//! in a `[T; N]`, the form in which seed 002 (Caldwell et al. 1995) writes
//! its model `A(z^-1)`, `B(z^-1)` (eq. 11), its controller `F(z^-1)`,
//! `G(z^-1)` (eq. 13-14) and its closed-loop polynomial `Td(z^-1)` (eq. 16).
//! Coefficients are dimensionless (or in the caller's units: `B` of seed 002
//! is volt per unit duty cycle); `z^-1` is one sample of delay.
//!
//! **Degrees are nominal and explicit.** `degree()` is the degree the
//! polynomial was built with (the slice length minus one, or the sum of the
//! degrees for a product), not the index of the last non-zero coefficient.
//! A model whose estimated last coefficient happens to be zero keeps its
//! structure, which is what a pole-placement design needs (the Sylvester
//! system's size follows the nominal degrees). Coefficients beyond the
//! degree are kept at zero, so `==` compares values and degrees.
//!
//! **Roots live in the z-plane.** [`Poly::roots`] returns the roots of
//! `z^n P(z^-1) = c_0 z^n + c_1 z^(n-1) + ... + c_n`, i.e. the poles (or
//! zeros) of a transfer function with this denominator (numerator). Zero
//! low-order coefficients (a pure delay `z^-d`, as in seed 002's
//! `B = z^-3 (b_0 + b_1 z^-1 + b_2 z^-2)`) lower that polynomial's degree and
//! give no finite root; zero high-order coefficients give roots at `z = 0`.
//! They are found by the Aberth–Ehrlich iteration (simultaneous Newton
//! corrections with mutual repulsion; Bini, *Numer. Algorithms* 13, 1996),
//! a root being accepted once `|p(z)|` falls below the rounding-error bound
//! of its evaluation, with a fixed iteration cap ([`ROOT_ITERATIONS`]).
//!
//! Complex numbers are `(re, im)` pairs ([`Complex`]); nothing allocates.

use crate::error::Error;
use crate::pipeline::finite_all;
use crate::real::Real;
use core::cmp::Ordering;

/// A complex number as `(re, im)`.
pub type Complex<T> = (T, T);

/// Iteration cap of the root finder. Simple roots converge cubically (a
/// handful of sweeps); a double root converges linearly, halving its error
/// per sweep, so 500 sweeps cover every multiplicity the kernel meets.
pub const ROOT_ITERATIONS: usize = 500;

/// A polynomial `c_0 + c_1 z^-1 + ... + c_n z^-n` of nominal degree
/// `n < N` (see the module docs for what "nominal" means).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Poly<T, const N: usize> {
    coeffs: [T; N],
    degree: usize,
}

impl<T: Real, const N: usize> Poly<T, N> {
    /// Compile-time guard: a polynomial needs room for `c_0`.
    const NONEMPTY: () = assert!(N >= 1, "Poly capacity N must be at least 1");

    /// The zero polynomial (degree 0).
    pub fn zero() -> Self {
        #[allow(clippy::let_unit_value)]
        let () = Self::NONEMPTY;
        Self {
            coeffs: [T::zero(); N],
            degree: 0,
        }
    }

    /// The constant 1.
    pub fn one() -> Self {
        let mut p = Self::zero();
        if let Some(c) = p.coeffs.first_mut() {
            *c = T::one();
        }
        p
    }

    /// `c_0 + c_1 z^-1 + ...` from `coeffs = [c_0, c_1, ...]`; degree
    /// `coeffs.len() - 1` (an empty slice gives the zero polynomial).
    /// Errors: `CapacityExceeded("poly")` for more than `N` coefficients,
    /// `NonFinite("poly")` for a NaN or infinite one (rename with
    /// [`Error::renamed`] to name the polynomial).
    pub fn from_slice(coeffs: &[T]) -> Result<Self, Error> {
        let mut p = Self::zero();
        if coeffs.len() > N {
            return Err(Error::CapacityExceeded("poly"));
        }
        for (slot, c) in p.coeffs.iter_mut().zip(coeffs) {
            *slot = *c;
        }
        if !p.is_finite() {
            return Err(Error::NonFinite("poly"));
        }
        p.degree = coeffs.len().saturating_sub(1);
        Ok(p)
    }

    /// The pure delay `z^-k` (degree `k`).
    pub fn delay(k: usize) -> Result<Self, Error> {
        Self::one().shift(k)
    }

    /// The difference operator (discrete integrator's denominator)
    /// `1 - z^-1` of seed 002 eq. (12) and (17).
    pub fn difference() -> Result<Self, Error> {
        Self::from_slice(&[T::one(), -T::one()])
    }

    /// The monic polynomial `prod_i (1 - r_i z^-1)` whose z-plane roots are
    /// `roots` (degree `roots.len()`), e.g. a desired closed-loop
    /// characteristic polynomial from its poles. Complex roots must come in
    /// conjugate pairs: the imaginary parts of the product must vanish (to
    /// rounding), else `Inconsistent("roots")`.
    pub fn from_roots(roots: &[Complex<T>]) -> Result<Self, Error> {
        if roots.len() >= N {
            return Err(Error::CapacityExceeded("roots"));
        }
        if roots
            .iter()
            .any(|(re, im)| !(re.is_finite() && im.is_finite()))
        {
            return Err(Error::NonFinite("roots"));
        }
        let mut re = [T::zero(); N];
        let mut im = [T::zero(); N];
        if let Some(c) = re.first_mut() {
            *c = T::one();
        }
        // Multiply by (1 - r z^-1) in place, highest coefficient first.
        for (k, &(rr, ri)) in roots.iter().enumerate() {
            for j in (1..=k + 1).rev() {
                let (pr, pi) = match (re.get(j - 1), im.get(j - 1)) {
                    (Some(&a), Some(&b)) => (a, b),
                    _ => (T::zero(), T::zero()),
                };
                if let (Some(a), Some(b)) = (re.get_mut(j), im.get_mut(j)) {
                    *a -= pr * rr - pi * ri;
                    *b -= pr * ri + pi * rr;
                }
            }
        }
        let scale = re
            .iter()
            .zip(&im)
            .fold(T::one(), |m, (a, b)| m.max(a.abs()).max(b.abs()));
        let tol = T::lit(64.0 * (roots.len() as f64 + 1.0)) * T::default_epsilon() * scale;
        if im.iter().any(|b| b.abs() > tol) {
            return Err(Error::Inconsistent("roots"));
        }
        Self::from_slice(re.get(..roots.len() + 1).unwrap_or(&[]))
    }

    /// Nominal degree `n`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Capacity `N` (the degree is at most `N - 1`).
    pub fn capacity(&self) -> usize {
        N
    }

    /// The coefficients `[c_0, ..., c_n]` (length `degree() + 1`).
    pub fn coeffs(&self) -> &[T] {
        self.coeffs.get(..self.degree + 1).unwrap_or(&self.coeffs)
    }

    /// Coefficient `c_k` of `z^-k` (zero beyond the degree).
    pub fn coeff(&self, k: usize) -> T {
        if k > self.degree {
            return T::zero();
        }
        self.coeffs.get(k).copied().unwrap_or_else(T::zero)
    }

    /// Number of leading zero coefficients: the `d` of `P = z^-d P'` with
    /// `P'(0) != 0` (seed 002's `B` has `d = 3`). The zero polynomial gives
    /// `degree() + 1`.
    pub fn pure_delay(&self) -> usize {
        self.coeffs()
            .iter()
            .take_while(|c| **c == T::zero())
            .count()
    }

    /// True if every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        self.coeffs().iter().all(|c| *c == T::zero())
    }

    /// True if every coefficient is finite (those past the degree are zero).
    pub fn is_finite(&self) -> bool {
        finite_all(self.coeffs)
    }

    /// The same coefficients with nominal degree lowered to the last
    /// non-zero coefficient (the zero polynomial gets degree 0).
    pub fn trimmed(&self) -> Self {
        let mut p = *self;
        p.degree = self
            .coeffs()
            .iter()
            .rposition(|c| *c != T::zero())
            .unwrap_or(0);
        p
    }

    /// The same polynomial with nominal degree `degree`: pads with zeros,
    /// or drops high-order coefficients if they are zero
    /// (`Inconsistent("degree")` if one is not, `CapacityExceeded("degree")`
    /// beyond the capacity).
    pub fn with_degree(&self, degree: usize) -> Result<Self, Error> {
        if degree >= N {
            return Err(Error::CapacityExceeded("degree"));
        }
        if self
            .coeffs()
            .iter()
            .skip(degree + 1)
            .any(|c| *c != T::zero())
        {
            return Err(Error::Inconsistent("degree"));
        }
        let mut p = *self;
        p.degree = degree;
        Ok(p)
    }

    /// Sum `c_0^2 + ... + c_n^2` (the quantity seed 002's high-order
    /// controller minimises for `G`, section "Controller Design").
    pub fn sum_of_squares(&self) -> T {
        self.coeffs().iter().fold(T::zero(), |s, c| s + *c * *c)
    }

    /// `self + other`, degree `max` of the two.
    pub fn add(&self, other: &Self) -> Self {
        let mut p = *self;
        for (a, b) in p.coeffs.iter_mut().zip(other.coeffs.iter()) {
            *a += *b;
        }
        p.degree = self.degree.max(other.degree);
        p
    }

    /// `self - other`, degree `max` of the two.
    pub fn sub(&self, other: &Self) -> Self {
        self.add(&other.scale(-T::one()))
    }

    /// `k self`, same degree.
    pub fn scale(&self, k: T) -> Self {
        let mut p = *self;
        for c in p.coeffs.iter_mut() {
            *c *= k;
        }
        p
    }

    /// `z^-k self` (degree + `k`); `CapacityExceeded("shift")` beyond the
    /// capacity.
    pub fn shift(&self, k: usize) -> Result<Self, Error> {
        let degree = self.degree.saturating_add(k);
        if degree >= N {
            return Err(Error::CapacityExceeded("shift"));
        }
        let mut p = Self::zero();
        for (slot, c) in p.coeffs.iter_mut().skip(k).zip(self.coeffs()) {
            *slot = *c;
        }
        p.degree = degree;
        Ok(p)
    }

    /// The product `self * other` (convolution of the coefficients, degree
    /// the sum of the degrees) in a polynomial of the caller's capacity `M`;
    /// `CapacityExceeded("product")` if it does not fit.
    pub fn mul<const K: usize, const M: usize>(
        &self,
        other: &Poly<T, K>,
    ) -> Result<Poly<T, M>, Error> {
        let degree = self.degree + other.degree();
        if degree >= M {
            return Err(Error::CapacityExceeded("product"));
        }
        let mut p = Poly::<T, M>::zero();
        for (i, a) in self.coeffs().iter().enumerate() {
            for (slot, b) in p.coeffs.iter_mut().skip(i).zip(other.coeffs()) {
                *slot += *a * *b;
            }
        }
        p.degree = degree;
        Ok(p)
    }

    /// The same polynomial in capacity `M`; `CapacityExceeded("poly")` if
    /// the degree does not fit.
    pub fn resize<const M: usize>(&self) -> Result<Poly<T, M>, Error> {
        Poly::<T, M>::from_slice(self.coeffs())
    }

    /// `P(1) = c_0 + c_1 + ... + c_n`: the static gain (seed 002 eq. 15,
    /// `H = G(1)`).
    pub fn eval_at_one(&self) -> T {
        self.coeffs().iter().fold(T::zero(), |s, c| s + *c)
    }

    /// `P` at `z^-1 = w` (complex), by Horner's rule.
    pub fn eval_inverse(&self, w: Complex<T>) -> Complex<T> {
        self.coeffs()
            .iter()
            .rev()
            .fold((T::zero(), T::zero()), |acc, c| {
                let (re, im) = c_mul(acc, w);
                (re + *c, im)
            })
    }

    /// `P` at `z = e^{j omega}` (`omega` in rad per sample, i.e.
    /// `2 pi f Ts`): `sum_k c_k e^{-j k omega}` as `(re, im)`.
    pub fn eval_unit_circle(&self, omega: T) -> Complex<T> {
        let (s, c) = omega.sin_cos();
        self.eval_inverse((c, -s))
    }

    /// `P` at a z-plane point `z` (`z^-1 = 1/z`); `z = 0` gives
    /// `NonFinite("z")` unless `P` is a constant.
    pub fn eval_z(&self, z: Complex<T>) -> Result<Complex<T>, Error> {
        if self.degree == 0 {
            return Ok((self.coeff(0), T::zero()));
        }
        let w = c_div((T::one(), T::zero()), z);
        let v = self.eval_inverse(w);
        if v.0.is_finite() && v.1.is_finite() {
            Ok(v)
        } else {
            Err(Error::NonFinite("z"))
        }
    }

    /// The z-plane roots (see the module docs) into `out`, sorted by
    /// decreasing modulus; returns how many were written,
    /// `degree() - pure_delay()`.
    ///
    /// Errors: `NonFinite("poly")` for non-finite coefficients,
    /// `Inconsistent("poly")` for the zero polynomial (every `z` is a root),
    /// `BufferLength("roots")` if `out` is shorter than the root count,
    /// `OutOfRange("roots")` if the iteration did not converge within
    /// [`ROOT_ITERATIONS`] sweeps (the roots written are then the last
    /// iterates), `NonFinite("roots")` if it diverged.
    pub fn roots(&self, out: &mut [Complex<T>]) -> Result<usize, Error> {
        if !self.is_finite() {
            return Err(Error::NonFinite("poly"));
        }
        let delay = self.pure_delay();
        if delay > self.degree {
            return Err(Error::Inconsistent("poly"));
        }
        // d_0 z^m + ... + d_m with d_0 != 0.
        let d = self.coeffs().get(delay..).unwrap_or(&[]);
        let m = d.len().saturating_sub(1);
        let out = out.get_mut(..m).ok_or(Error::BufferLength("roots"))?;
        let at_zero = d.iter().rev().take_while(|c| **c == T::zero()).count();
        let core = d.get(..d.len().saturating_sub(at_zero)).unwrap_or(&[]);
        let k = core.len().saturating_sub(1);
        // k <= m = out.len() (core is a prefix of d); the min shows the
        // optimiser, so the split cannot panic (the firmware's link check).
        let (moving, zeros) = out.split_at_mut(k.min(out.len()));
        for z in zeros.iter_mut() {
            *z = (T::zero(), T::zero());
        }
        let result = aberth::<T, N>(core, moving);
        if result.is_ok() {
            conjugate_pairs::<T, N>(moving);
        }
        out.sort_unstable_by(|a, b| c_abs(*b).partial_cmp(&c_abs(*a)).unwrap_or(Ordering::Equal));
        result.map(|()| m)
    }

    /// True when every z-plane root has modulus below `radius` (`> 0`),
    /// without finding the roots: the Schur-Cohn-Jury test (E. I. Jury,
    /// *Theory and Application of the z-Transform Method*, 1964, section
    /// 3.4) of `z^n P(radius z)`. With `d_k = c_k / radius^k`, a step
    /// requires `|d_m| < |d_0|` and replaces `d` by `d_0 d_k - d_m d_(m-k)`,
    /// `k < m`, one degree lower; every root is inside exactly when every
    /// step passes. `n^2` multiplications, where [`Poly::max_root_modulus`]
    /// iterates. False for a zero leading coefficient (a root at infinity),
    /// non-finite coefficients or a non-positive `radius`.
    pub fn roots_within(&self, radius: T) -> bool {
        if radius.is_nan() || radius <= T::zero() || !self.is_finite() {
            return false;
        }
        let mut d = [T::zero(); N];
        let mut scale = T::one();
        for (slot, c) in d.iter_mut().zip(self.coeffs()) {
            *slot = *c * scale;
            scale /= radius;
        }
        let mut m = self.degree;
        loop {
            let (first, last) = match (d.first(), d.get(m)) {
                (Some(&f), Some(&l)) => (f, l),
                _ => return false,
            };
            if m == 0 {
                return first != T::zero() && first.is_finite();
            }
            if last.is_nan() || first.is_nan() || last.abs() >= first.abs() {
                return false;
            }
            // in place by the pairs (k, m - k), k <= m - k; d_m drops out
            for k in 0..=m / 2 {
                let (head, tail) = d.split_at_mut((m - k).min(N));
                match (head.get_mut(k), tail.first_mut()) {
                    (Some(dk), Some(dr)) => {
                        let (x, y) = (*dk, *dr);
                        *dk = first * x - last * y;
                        if k > 0 {
                            *dr = first * y - last * x;
                        }
                    }
                    // k = m - k: the middle coefficient pairs with itself
                    (None, Some(dr)) => *dr = first * *dr - last * *dr,
                    _ => return false,
                }
            }
            m -= 1;
        }
    }

    /// The largest modulus of the z-plane roots (the spectral radius of a
    /// characteristic polynomial: below 1 means stable); 0 for a polynomial
    /// without finite roots. Errors as [`Poly::roots`].
    pub fn max_root_modulus(&self) -> Result<T, Error> {
        let mut buf = [(T::zero(), T::zero()); N];
        let n = self.roots(&mut buf)?;
        Ok(buf.iter().take(n).fold(T::zero(), |m, z| m.max(c_abs(*z))))
    }
}

/// `a b`.
pub(crate) fn c_mul<T: Real>(a: Complex<T>, b: Complex<T>) -> Complex<T> {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

/// `a / b` by Smith's algorithm (no overflow in `|b|^2`); division by zero
/// gives non-finite parts.
pub(crate) fn c_div<T: Real>(a: Complex<T>, b: Complex<T>) -> Complex<T> {
    let (c, d) = b;
    if c.abs() >= d.abs() {
        let r = d / c;
        let den = c + d * r;
        ((a.0 + a.1 * r) / den, (a.1 - a.0 * r) / den)
    } else {
        let r = c / d;
        let den = c * r + d;
        ((a.0 * r + a.1) / den, (a.1 * r - a.0) / den)
    }
}

/// `|a|` without overflow.
pub(crate) fn c_abs<T: Real>(a: Complex<T>) -> T {
    a.0.hypot(a.1)
}

/// Aberth–Ehrlich iteration for the roots of `d_0 z^k + ... + d_k`
/// (`d_0 != 0`, `d_k != 0`, `k = d.len() - 1 = z.len()`), Gauss–Seidel
/// style (each corrected root is used at once). Starting points: a circle
/// of radius `|d_k / d_0|^(1/k)` (the geometric mean of the root moduli),
/// offset in angle so no start sits on the real axis.
fn aberth<T: Real, const N: usize>(d: &[T], z: &mut [Complex<T>]) -> Result<(), Error> {
    let k = z.len();
    if k == 0 {
        return Ok(());
    }
    let d0 = d.first().copied().unwrap_or_else(T::one);
    let dk = d.last().copied().unwrap_or_else(T::one);
    let radius = (dk / d0).abs().powf(T::one() / T::lit(k as f64));
    let step = T::two_pi() / T::lit(k as f64);
    for (j, zj) in z.iter_mut().enumerate() {
        let angle = step * T::lit(j as f64) + T::lit(0.7);
        let (s, c) = angle.bounded_sin_cos();
        *zj = (radius * c, radius * s);
    }
    let eps = T::default_epsilon();
    let accept = T::lit(4.0 * (k as f64 + 1.0)) * eps;
    let mut done = [false; N];
    for _ in 0..ROOT_ITERATIONS {
        let mut all_done = true;
        for i in 0..k {
            if done.get(i).copied().unwrap_or(true) {
                continue;
            }
            let zi = z.get(i).copied().unwrap_or((T::zero(), T::zero()));
            // Horner for p, p' and the rounding bound sum |d_j| |z|^(k-j).
            let r = c_abs(zi);
            let mut p = (d0, T::zero());
            let mut dp = (T::zero(), T::zero());
            let mut bound = d0.abs();
            for c in d.iter().skip(1) {
                let t = c_mul(dp, zi);
                dp = (t.0 + p.0, t.1 + p.1);
                let t = c_mul(p, zi);
                p = (t.0 + *c, t.1);
                bound = bound * r + c.abs();
            }
            if c_abs(p) <= accept * bound {
                if let Some(f) = done.get_mut(i) {
                    *f = true;
                }
                continue;
            }
            all_done = false;
            // Aberth correction w = p / (p' - p sum_{j != i} 1 / (z_i - z_j)).
            let mut s = (T::zero(), T::zero());
            for (j, zj) in z.iter().enumerate() {
                if j != i {
                    let inv = c_div((T::one(), T::zero()), (zi.0 - zj.0, zi.1 - zj.1));
                    s = (s.0 + inv.0, s.1 + inv.1);
                }
            }
            let ps = c_mul(p, s);
            let den = (dp.0 - ps.0, dp.1 - ps.1);
            let next = if den.0 == T::zero() && den.1 == T::zero() {
                // Stationary point: nudge off it (rotate and push out).
                let (sn, cs) = T::lit(0.1).bounded_sin_cos();
                let bump = T::one() + eps.sqrt();
                let rotated = c_mul(zi, (cs * bump, sn * bump));
                (rotated.0 + eps.sqrt(), rotated.1)
            } else {
                let w = c_div(p, den);
                (zi.0 - w.0, zi.1 - w.1)
            };
            if !(next.0.is_finite() && next.1.is_finite()) {
                return Err(Error::NonFinite("roots"));
            }
            if let Some(slot) = z.get_mut(i) {
                *slot = next;
            }
        }
        if all_done {
            return Ok(());
        }
    }
    Err(Error::OutOfRange("roots"))
}

/// The roots of a real polynomial made exactly conjugate-symmetric. Each
/// root above the real axis is paired with the unpaired root below it
/// nearest its conjugate, if that lies within `sqrt(eps) (1 + |z|)`, and
/// the two become the pair's mean and its conjugate; an unpaired root that
/// close to the real axis becomes real. Aberth's iteration starts off the
/// axis and accepts each root on its own, so its pairs are conjugate only
/// to that acceptance (about 1e-8 on clustered roots); the mean of the two
/// estimates is no further from the true pair than the worse of them.
fn conjugate_pairs<T: Real, const N: usize>(z: &mut [Complex<T>]) {
    let tol = T::default_epsilon().sqrt();
    let close = |d: T, at: Complex<T>| d <= tol * (T::one() + c_abs(at));
    let mut paired = [false; N];
    for i in 0..z.len() {
        let Some(&zi) = z.get(i) else { continue };
        if paired.get(i).copied().unwrap_or(true) || zi.1 <= T::zero() {
            continue;
        }
        let mut nearest: Option<(usize, T)> = None;
        for (j, zj) in z.iter().enumerate() {
            if zj.1 >= T::zero() || paired.get(j).copied().unwrap_or(true) {
                continue;
            }
            let d = c_abs((zj.0 - zi.0, zj.1 + zi.1));
            if nearest.map_or(true, |(_, best)| d < best) {
                nearest = Some((j, d));
            }
        }
        let Some((j, _)) = nearest.filter(|&(_, d)| close(d, zi)) else {
            continue;
        };
        let Some(&zj) = z.get(j) else { continue };
        let half = T::lit(0.5);
        let mean = ((zi.0 + zj.0) * half, (zi.1 - zj.1) * half);
        for (k, root) in [(i, mean), (j, (mean.0, -mean.1))] {
            if let (Some(slot), Some(mark)) = (z.get_mut(k), paired.get_mut(k)) {
                *slot = root;
                *mark = true;
            }
        }
    }
    for (root, done) in z.iter_mut().zip(paired.iter()) {
        if !done && close(root.1.abs(), *root) {
            root.1 = T::zero();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    type P8 = Poly<f64, 8>;

    #[test]
    fn a_real_polynomial_has_exactly_conjugate_roots() {
        // four close conjugate pairs (root condition about 1e6), where
        // Aberth's own pairs agree only to about 1e-8
        let pairs = [
            (-0.20807342, 0.45464871),
            (-0.68061984, 0.09702001),
            (-0.5624676, 0.00603735),
            (-0.46405898, 0.06615),
        ];
        let mut c = vec![1.0];
        for (re, im) in pairs {
            // (z^2 - 2 re z + re^2 + im^2) in powers of z^-1
            c = naive_conv(&c, &[1.0, -2.0 * re, re * re + im * im]);
        }
        let p = Poly::<f64, 12>::from_slice(&c).unwrap();
        let mut r = [(0.0, 0.0); 12];
        let n = p.roots(&mut r).unwrap();
        let roots = &r[..n];
        for z in roots {
            assert!(
                roots.iter().any(|w| w.0 == z.0 && w.1 == -z.1),
                "{z:?} has no exact conjugate in {roots:?}"
            );
            let nearest = pairs
                .iter()
                .map(|&(re, im)| c_abs((z.0 - re, z.1.abs() - im)))
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-6, "{z:?}");
        }
        // a real root comes out real
        let q = P8::from_slice(&naive_conv(&[1.0, -0.5], &[1.0, 0.2, 0.3])).unwrap();
        let mut r = [(0.0, 0.0); 8];
        let n = q.roots(&mut r).unwrap();
        assert_eq!(
            r[..n].iter().filter(|z| z.1 == 0.0).count(),
            1,
            "{:?}",
            &r[..n]
        );
    }

    fn naive_conv(a: &[f64], b: &[f64]) -> Vec<f64> {
        let mut r = vec![0.0; a.len() + b.len() - 1];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                r[i + j] += x * y;
            }
        }
        r
    }

    /// `c_0 prod (z - r_i)` in z-plane coefficient order (highest power
    /// first), i.e. the coefficients `c_0..c_n` of the `z^-1` polynomial.
    fn from_z_roots(c0: f64, roots: &[(f64, f64)]) -> Vec<(f64, f64)> {
        let mut p = vec![(c0, 0.0)];
        for &r in roots {
            let mut q = vec![(0.0, 0.0); p.len() + 1];
            for (k, &c) in p.iter().enumerate() {
                q[k].0 += c.0;
                q[k].1 += c.1;
                let t = c_mul(c, r);
                q[k + 1].0 -= t.0;
                q[k + 1].1 -= t.1;
            }
            p = q;
        }
        p
    }

    #[test]
    fn constructors_validate() {
        assert_eq!(
            P8::from_slice(&[1.0; 9]),
            Err(Error::CapacityExceeded("poly"))
        );
        assert_eq!(
            P8::from_slice(&[1.0, f64::NAN]),
            Err(Error::NonFinite("poly"))
        );
        let z = P8::from_slice(&[]).unwrap();
        assert!(z.is_zero() && z.degree() == 0);
        assert_eq!(P8::delay(3).unwrap().coeffs(), &[0.0, 0.0, 0.0, 1.0]);
        assert_eq!(P8::delay(8), Err(Error::CapacityExceeded("shift")));
        assert_eq!(P8::difference().unwrap().coeffs(), &[1.0, -1.0]);
        let b = P8::from_slice(&[0.0, 0.0, 0.0, 0.0078, 0.0529, -0.0212]).unwrap();
        assert_eq!(b.pure_delay(), 3);
        assert_eq!(b.degree(), 5);
    }

    #[test]
    fn degrees_are_nominal() {
        let p = P8::from_slice(&[1.0, 2.0, 0.0, 0.0]).unwrap();
        assert_eq!(p.degree(), 3);
        assert_eq!(p.trimmed().degree(), 1);
        assert_eq!(p.with_degree(1).unwrap().coeffs(), &[1.0, 2.0]);
        assert_eq!(p.with_degree(0), Err(Error::Inconsistent("degree")));
        assert_eq!(p.with_degree(5).unwrap().coeffs().len(), 6);
        let q: P8 = p.mul(&p).unwrap();
        assert_eq!(q.degree(), 6);
        let r: Result<Poly<f64, 6>, _> = p.mul(&p);
        assert_eq!(r, Err(Error::CapacityExceeded("product")));
        assert_eq!(
            p.shift(2).unwrap().coeffs(),
            &[0.0, 0.0, 1.0, 2.0, 0.0, 0.0]
        );
        assert_eq!(p.coeff(7), 0.0);
        assert_eq!(p.coeff(100), 0.0);
    }

    #[test]
    fn roots_of_delays_and_zeros() {
        // z^-1 (1 - 0.5 z^-1) z^0 ... = z^-1 - 0.5 z^-2 + 0 z^-3:
        // z^3 P = z^2 - 0.5 z + 0 -> roots 0.5 and 0 (the delay gives none).
        let p = P8::from_slice(&[0.0, 1.0, -0.5, 0.0]).unwrap();
        let mut r = [(0.0, 0.0); 4];
        let n = p.roots(&mut r).unwrap();
        assert_eq!(n, 2);
        assert!((r[0].0 - 0.5).abs() < 1e-14 && r[0].1.abs() < 1e-14);
        assert_eq!(r[1], (0.0, 0.0));
        assert_eq!(P8::one().roots(&mut r), Ok(0));
        assert_eq!(P8::zero().roots(&mut r), Err(Error::Inconsistent("poly")));
        let mut short = [(0.0, 0.0); 1];
        assert_eq!(p.roots(&mut short), Err(Error::BufferLength("roots")));
        // a double and a triple root
        let q = P8::from_roots(&[
            (0.5, 0.0),
            (0.5, 0.0),
            (-0.3, 0.0),
            (-0.3, 0.0),
            (-0.3, 0.0),
        ])
        .unwrap();
        assert_eq!(q.roots(&mut r), Err(Error::BufferLength("roots")));
        let mut r5 = [(0.0, 0.0); 5];
        assert_eq!(q.roots(&mut r5), Ok(5));
        for z in &r5[..2] {
            assert!((z.0 - 0.5).abs() < 1e-6 && z.1.abs() < 1e-6, "{z:?}");
        }
        for z in &r5[2..] {
            assert!((z.0 + 0.3).abs() < 1e-4 && z.1.abs() < 1e-4, "{z:?}");
        }
        assert!((q.max_root_modulus().unwrap() - 0.5).abs() < 1e-6);
    }

    #[test]
    fn from_roots_needs_conjugate_pairs() {
        let p = P8::from_roots(&[(0.3, 0.05), (0.3, -0.05)]).unwrap();
        // (1 - 0.6 z^-1 + 0.0925 z^-2)
        assert!((p.coeff(1) + 0.6).abs() < 1e-15 && (p.coeff(2) - 0.0925).abs() < 1e-15);
        assert_eq!(
            P8::from_roots(&[(0.3, 0.05)]),
            Err(Error::Inconsistent("roots"))
        );
    }

    #[test]
    fn f32_roots_and_evaluation() {
        let p = Poly::<f32, 6>::from_roots(&[(0.9, 0.2), (0.9, -0.2), (0.5, 0.0), (-0.7, 0.0)])
            .unwrap();
        let mut r = [(0.0f32, 0.0f32); 5];
        assert_eq!(p.roots(&mut r), Ok(4));
        assert!((p.max_root_modulus().unwrap() - 0.921_954_4).abs() < 1e-4);
        let (re, im) = p.eval_unit_circle(0.0);
        assert!((re - p.eval_at_one()).abs() < 1e-6 && im.abs() < 1e-6);
    }

    fn coeffs(max_len: usize) -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(-10.0f64..10.0, 1..=max_len)
    }

    proptest! {
        #[test]
        fn product_is_convolution(a in coeffs(8), b in coeffs(8)) {
            let pa = Poly::<f64, 8>::from_slice(&a).unwrap();
            let pb = Poly::<f64, 8>::from_slice(&b).unwrap();
            let p: Poly<f64, 16> = pa.mul(&pb).unwrap();
            let want = naive_conv(&a, &b);
            prop_assert_eq!(p.degree(), want.len() - 1);
            for (x, y) in p.coeffs().iter().zip(&want) {
                prop_assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()));
            }
            // commutative, and P(1) multiplies
            let q: Poly<f64, 16> = pb.mul(&pa).unwrap();
            prop_assert_eq!(q.degree(), p.degree());
            for (x, y) in p.coeffs().iter().zip(q.coeffs()) {
                prop_assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()));
            }
            let e = pa.eval_at_one() * pb.eval_at_one();
            prop_assert!((p.eval_at_one() - e).abs() <= 1e-9 * (1.0 + e.abs()));
        }

        #[test]
        fn add_sub_scale_shift(a in coeffs(6), b in coeffs(6), k in -3.0f64..3.0, s in 0usize..3) {
            let pa = Poly::<f64, 8>::from_slice(&a).unwrap();
            let pb = Poly::<f64, 8>::from_slice(&b).unwrap();
            let sum = pa.add(&pb);
            let diff = pa.sub(&pb);
            for i in 0..8 {
                let (x, y) = (a.get(i).copied().unwrap_or(0.0), b.get(i).copied().unwrap_or(0.0));
                prop_assert_eq!(sum.coeff(i), x + y);
                prop_assert_eq!(diff.coeff(i), x - y);
                prop_assert_eq!(pa.scale(k).coeff(i), k * x);
                let shifted = pa.shift(s).unwrap();
                prop_assert_eq!(shifted.coeff(i + s), x);
            }
            prop_assert_eq!(sum.degree(), a.len().max(b.len()) - 1);
        }

        #[test]
        fn unit_circle_matches_direct_sum(a in coeffs(12), omega in -4.0f64..4.0) {
            let p = Poly::<f64, 12>::from_slice(&a).unwrap();
            let (re, im) = p.eval_unit_circle(omega);
            let (mut dr, mut di) = (0.0, 0.0);
            for (k, c) in a.iter().enumerate() {
                dr += c * (k as f64 * omega).cos();
                di -= c * (k as f64 * omega).sin();
            }
            let scale: f64 = 1.0 + a.iter().map(|c| c.abs()).sum::<f64>();
            prop_assert!((re - dr).abs() < 1e-12 * scale && (im - di).abs() < 1e-12 * scale);
            // f32 agrees to single precision
            let a32: Vec<f32> = a.iter().map(|&c| c as f32).collect();
            let (r32, i32_) = Poly::<f32, 12>::from_slice(&a32).unwrap().eval_unit_circle(omega as f32);
            prop_assert!((r32 as f64 - dr).abs() < 1e-5 * scale && (i32_ as f64 - di).abs() < 1e-5 * scale);
        }

        #[test]
        fn roots_reconstruct_the_polynomial(a in coeffs(10)) {
            let p = Poly::<f64, 10>::from_slice(&a).unwrap();
            let mut r = [(0.0, 0.0); 10];
            let n = match p.roots(&mut r) {
                Ok(n) => n,
                Err(Error::Inconsistent(_)) => return Ok(()), // zero polynomial
                Err(e) => return Err(TestCaseError::fail(format!("{e:?} for {a:?}"))),
            };
            let d = p.pure_delay();
            prop_assert_eq!(n, a.len() - 1 - d);
            let lead = a[d];
            let rebuilt = from_z_roots(lead, &r[..n]);
            let scale: f64 = a.iter().map(|c| c.abs()).fold(0.0, f64::max);
            for (k, c) in rebuilt.iter().enumerate() {
                prop_assert!((c.0 - a[d + k]).abs() < 1e-8 * scale, "{:?} vs {:?}", rebuilt, a);
                prop_assert!(c.1.abs() < 1e-8 * scale);
            }
            // each root makes the polynomial (nearly) vanish
            for z in &r[..n] {
                let z = *z;
                let mut v = (0.0, 0.0);
                for c in &a[d..] {
                    v = c_mul(v, z);
                    v.0 += c;
                }
                let bound: f64 = a[d..].iter().enumerate()
                    .map(|(k, c)| c.abs() * c_abs(z).powi((a.len() - 1 - d - k) as i32)).sum();
                prop_assert!(c_abs(v) <= 1e-6 * bound.max(1e-300));
            }
        }

        #[test]
        fn roots_within_agrees_with_the_root_finder(a in coeffs(7), radius in 0.2f64..3.0) {
            let p = Poly::<f64, 8>::from_slice(&a).unwrap();
            prop_assume!(a[0] != 0.0);
            let m = p.max_root_modulus().unwrap();
            // (away from the boundary, where the root finder's own error decides)
            prop_assume!((m - radius).abs() > 1e-6 * (1.0 + m));
            prop_assert_eq!(p.roots_within(radius), m < radius, "max modulus {}, radius {}", m, radius);
        }

        #[test]
        fn from_roots_round_trip(re in proptest::collection::vec(-0.95f64..0.95, 0..3),
                                 pairs in proptest::collection::vec((0.05f64..0.95, 0.1f64..3.0), 0..3)) {
            let mut roots = vec![];
            for &x in &re { roots.push((x, 0.0)); }
            for &(m, a) in &pairs { roots.push((m * a.cos(), m * a.sin())); roots.push((m * a.cos(), -m * a.sin())); }
            let p = Poly::<f64, 12>::from_roots(&roots).unwrap();
            prop_assert_eq!(p.coeff(0), 1.0);
            prop_assert_eq!(p.degree(), roots.len());
            let want = from_z_roots(1.0, &roots);
            for (k, c) in want.iter().enumerate() {
                prop_assert!((p.coeff(k) - c.0).abs() < 1e-12);
            }
            let m = roots.iter().map(|z| c_abs(*z)).fold(0.0, f64::max);
            prop_assert!((p.max_root_modulus().unwrap() - m).abs() < 1e-5);
        }
    }
}
