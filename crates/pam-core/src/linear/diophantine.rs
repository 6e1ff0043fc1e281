//! Pole placement: the Diophantine (Bezout) equation `A F + B G = T` in
//! `z^-1`, solved without allocation.
//!
//! Seed 002 (Caldwell et al. 1995) designs its controller
//! `u = (H r - G y) / ((1 - z^-1) F)` (Fig. 5, eq. 12-15) from
//!
//! ```text
//! (1 - z^-1) A(z^-1) F(z^-1) + B(z^-1) G(z^-1) = Td(z^-1)          eq. (17)
//! ```
//!
//! Here `A` is *whatever multiplies `F`*: for seed 002 the caller passes
//! `(1 - z^-1) A`, the integrator included ([`Poly::difference`] times the
//! model's `A`). `B` carries its pure delay as leading zero coefficients
//! (seed 002: `B = z^-3 (b_0 + b_1 z^-1 + b_2 z^-2)` is the degree-5
//! polynomial `[0, 0, 0, b_0, b_1, b_2]`), so the delay enters the Sylvester
//! system through `B`'s nominal degree and needs no special case.
//!
//! **Minimum-order solution** ([`Diophantine::min_order`], seed 002 eq.
//! 18-19). With `na = deg A`, `nb = deg B` (nominal degrees, see
//! [`crate::linear::poly`]) and `nt` the degree of `T`'s last non-zero coefficient:
//!
//! ```text
//! deg G = na - 1,     deg F = max(nb, nt + 1 - na) - 1
//! ```
//!
//! which for `nt < na + nb` is the classical `deg F = nb - 1` (Astrom &
//! Wittenmark, *Computer-Controlled Systems*, 3rd ed., section 10.3). The
//! coefficients of `A F + B G` are linear in the `(nf + 1) + na` unknowns,
//! as many as there are equations: the Sylvester matrix
//!
//! ```text
//! column j       (j <= nf):  A shifted down by j rows     (multiplies f_j)
//! column nf+1+j  (j <  na):  B shifted down by j rows     (multiplies g_j)
//! ```
//!
//! It is regular exactly when `A` and `B` are coprime (no common z-plane
//! root; a common `z^-1` factor of both counts as one). Its `F` and `G`
//! columns are scaled by `1 / max|a_i|` and `1 / max|b_i|` (seed 002's `B`
//! is 100 times smaller than its `A`), and it is solved by Gaussian
//! elimination with partial pivoting that uses its band: column `j` has
//! non-zeros in rows `j..=j + deg` only, so until the elimination reaches
//! the `G` columns each step touches `deg A + 1` rows, not all of them,
//! and, column by column, a later column with a zero in the pivot row is
//! skipped (9 unknowns for seed 002: 112 multiply-adds with the right-hand
//! side, where the row-wise band elimination did 160 and a dense LU 204;
//! no 16 x 16 padding; `docs/performance-adaptive.md`). A pivot below `16 eps` times
//! the largest one means "not coprime" and is reported as
//! `Inconsistent("b")` rather than returned as a meaningless huge solution.
//! So is a *nearly* common root, which leaves the pivots regular but the
//! system so ill-conditioned that the solution does not solve it: `A` with
//! a root at 0.5 and `B` with one at `0.5 + 1e-13` give `G` of order 1e12
//! and `|A F + B G - T|` of 4e-4. The solution is accepted only when that
//! residual is below `sqrt(eps) max|t_i|` (1.5e-8 at `f64`, 3.5e-4 at
//! `f32`): at least half the digits of `T` are met.
//!
//! **High-order family** ([`Diophantine::high_order`], seed 002 eq. 20-23).
//! Every `F = F0 + B P`, `G = G0 - A P` solves the same equation. For a
//! chosen `np`, `P = p_0 + ... + p_np z^-np` is the linear least-squares
//! solution minimising the sum of squares of `G`'s coefficients,
//! `|| G0 - conv(A) p ||^2`, which the paper (citing Mustafa &
//! Medrano-Cerda 1989) uses to lower the loop gain at high frequency. It is
//! solved by Householder QR of the `(na + np + 1) x (np + 1)` convolution
//! matrix (its active size only), not by the normal equations, whose
//! condition number the integrator's unit-circle root would square.
//!
//! **H** ([`Solution::h`], eq. 15 and 24) is `G(1)`; because the left
//! factor `(1 - z^-1)` vanishes at `z = 1`, `B(1) G(1) = T(1)` for every
//! member of the family, which gives the closed loop unit static gain.

use crate::error::Error;
use crate::linear::poly::Poly;
use crate::real::Real;

/// Largest Sylvester system (`deg F + 1 + deg A` unknowns) and largest
/// high-order `np + 1` the solver handles. Seed 002 needs 9 (`(1 - z^-1) A`
/// of degree 4, `B` of degree 5); the fixed 16 x 16 array costs 2 KiB of
/// stack at `f64`, 1 KiB at `f32`, and only its leading block is used.
pub const SYLVESTER_CAPACITY: usize = 16;

const S: usize = SYLVESTER_CAPACITY;

/// A solution `(F, G)` of `A F + B G = T`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Solution<T, const N: usize> {
    /// `F(z^-1)` (seed 002 eq. 13), the polynomial that multiplies `A`.
    pub f: Poly<T, N>,
    /// `G(z^-1)` (seed 002 eq. 14), the feedback polynomial.
    pub g: Poly<T, N>,
}

impl<T: Real, const N: usize> Solution<T, N> {
    /// `H = G(1)` (seed 002 eq. 15): the reference gain that gives the
    /// closed loop `H B / T` unit static gain.
    pub fn h(&self) -> T {
        self.g.eval_at_one()
    }
}

/// The validated equation `A F + B G = T`. Build with
/// [`Diophantine::new`]; solving never changes it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Diophantine<T, const N: usize> {
    a: Poly<T, N>,
    b: Poly<T, N>,
    t: Poly<T, N>,
    /// Number of coefficients of the minimum-order `F`.
    f_len: usize,
}

impl<T: Real, const N: usize> Diophantine<T, N> {
    /// Checks and stores `A` (the factor of `F`; for seed 002 pass
    /// `(1 - z^-1) A`), `B` (with its delay as leading zeros) and `T`.
    ///
    /// Errors: `NonFinite("a" | "b" | "t")`; `Inconsistent("a" | "b")` for a
    /// zero polynomial; `CapacityExceeded("f")` if the minimum-order `F`
    /// does not fit in `N` coefficients; `CapacityExceeded("sylvester")` if
    /// the system has more than [`SYLVESTER_CAPACITY`] unknowns.
    pub fn new(a: Poly<T, N>, b: Poly<T, N>, t: Poly<T, N>) -> Result<Self, Error> {
        for (p, name) in [(&a, "a"), (&b, "b"), (&t, "t")] {
            if !p.is_finite() {
                return Err(Error::NonFinite(name));
            }
        }
        if a.is_zero() {
            return Err(Error::Inconsistent("a"));
        }
        if b.is_zero() {
            return Err(Error::Inconsistent("b"));
        }
        let na = a.degree();
        let nt = t.trimmed().degree();
        let f_len = b.degree().max((nt + 1).saturating_sub(na));
        if f_len > N {
            return Err(Error::CapacityExceeded("f"));
        }
        if f_len + na > S {
            return Err(Error::CapacityExceeded("sylvester"));
        }
        Ok(Self { a, b, t, f_len })
    }

    /// `A`, the polynomial multiplying `F`.
    pub fn a(&self) -> &Poly<T, N> {
        &self.a
    }

    /// `B`, the polynomial multiplying `G`.
    pub fn b(&self) -> &Poly<T, N> {
        &self.b
    }

    /// `T`, the desired characteristic polynomial.
    pub fn t(&self) -> &Poly<T, N> {
        &self.t
    }

    /// Size of the Sylvester system: `deg F + 1 + deg A` unknowns.
    pub fn unknowns(&self) -> usize {
        self.f_len + self.a.degree()
    }

    /// The minimum-order solution (module docs): `deg G = deg A - 1`,
    /// `deg F = max(deg B, deg T + 1 - deg A) - 1`.
    ///
    /// Errors: `Inconsistent("b")` if `A` and `B` are not coprime (to
    /// working precision) or so nearly share a root that the solution
    /// misses `T` (module docs); `NonFinite("f" | "g")` if the solution
    /// overflowed.
    pub fn min_order(&self) -> Result<Solution<T, N>, Error> {
        let (a, b) = (self.a.coeffs(), self.b.coeffs());
        let na = self.a.degree();
        let f_len = self.f_len;
        let n = f_len + na;
        let (sa, sb) = (scale_of(a), scale_of(b));
        // Column-major: `m[j]` is column j, its entry `i` the coefficient
        // of z^-i; `bottom[j]` is the last row with a non-zero entry in
        // columns 0..=j.
        let mut m = [[T::zero(); S]; S];
        let mut bottom = [0; S];
        // Each quotient computed once and copied into its columns (with the
        // zeros after it: whole arrays copy in fewer instructions).
        let (mut scaled_a, mut scaled_b) = ([T::zero(); S], [T::zero(); S]);
        for (e, c) in scaled_a.iter_mut().zip(a) {
            *e = *c / sa;
        }
        for (e, c) in scaled_b.iter_mut().zip(b) {
            *e = *c / sb;
        }
        let (f_columns, g_columns) = m.split_at_mut(f_len.min(S));
        let (f_bottom, g_bottom) = bottom.split_at_mut(f_len.min(S));
        for (shift, (column, last)) in f_columns.iter_mut().zip(f_bottom).enumerate() {
            let column = column.get_mut(shift..).unwrap_or(&mut []);
            for (e, c) in column.iter_mut().zip(&scaled_a) {
                *e = *c;
            }
            *last = shift + na;
        }
        // the last F column's bottom row (0 without F columns)
        let f_low = f_len.checked_sub(1).map_or(0, |j| j + na);
        let nb = self.b.degree();
        let g_columns = g_columns.iter_mut().zip(g_bottom).take(na);
        for (shift, (column, last)) in g_columns.enumerate() {
            let column = column.get_mut(shift..).unwrap_or(&mut []);
            for (e, c) in column.iter_mut().zip(&scaled_b) {
                *e = *c;
            }
            *last = f_low.max(shift + nb);
        }
        let mut x = [T::zero(); S];
        // (T's zero top coefficients, if any, land in x as zeros)
        for (slot, c) in x.iter_mut().zip(self.t.coeffs()) {
            *slot = *c;
        }
        let (smallest, largest) =
            banded_solve(&mut m, &mut x, &bottom, n).ok_or(Error::Inconsistent("b"))?;
        // (written so that a NaN pivot also counts as singular)
        let regular = smallest > T::lit(16.0) * T::default_epsilon() * largest;
        if !regular {
            return Err(Error::Inconsistent("b"));
        }
        let (xf, xg) = x.split_at_mut(f_len.min(S));
        for v in xf.iter_mut() {
            *v /= sa;
        }
        for v in xg.iter_mut().take(na) {
            *v /= sb;
        }
        let f = Poly::from_slice(xf).map_err(|e| e.renamed("f"))?;
        let g = Poly::from_slice(xg.get(..na).unwrap_or(&[])).map_err(|e| e.renamed("g"))?;
        let solution = Solution { f, g };
        let tolerance = T::default_epsilon().sqrt() * scale_of(self.t.coeffs());
        let residual = self.residual(&solution);
        if residual > tolerance || residual.is_nan() {
            return Err(Error::Inconsistent("b"));
        }
        Ok(solution)
    }

    /// Seed 002's high-order controller (eq. 20-23) of order `np`:
    /// [`Diophantine::min_order`], then [`Diophantine::high_order_from`].
    pub fn high_order(&self, np: usize) -> Result<Solution<T, N>, Error> {
        let base = self.min_order()?;
        self.high_order_from(&base, np)
    }

    /// `F = F0 + B P`, `G = G0 - A P` from any solution `base = (F0, G0)`,
    /// with `P` of degree `np` minimising the sum of squares of `G`'s
    /// coefficients (module docs). `deg G = max(deg G0, deg A + np)`,
    /// `deg F = max(deg F0, deg B + np)`.
    ///
    /// Errors: `CapacityExceeded("np")` for `np + 1 >` [`SYLVESTER_CAPACITY`],
    /// `CapacityExceeded("f" | "g")` if `F`
    /// or `G` does not fit in `N` coefficients, `NonFinite("f" | "g")` on
    /// overflow.
    pub fn high_order_from(
        &self,
        base: &Solution<T, N>,
        np: usize,
    ) -> Result<Solution<T, N>, Error> {
        let k = np.saturating_add(1);
        if k > S {
            return Err(Error::CapacityExceeded("np"));
        }
        let na = self.a.degree();
        let rows = (base.g.degree() + 1).max(na + k);
        if rows > N {
            return Err(Error::CapacityExceeded("g"));
        }
        if (base.f.degree() + 1).max(self.b.degree() + k) > N {
            return Err(Error::CapacityExceeded("f"));
        }
        let sa = scale_of(self.a.coeffs());
        // conv(A) / sa: column j is A / sa shifted down by j rows.
        let mut c = [[T::zero(); N]; S];
        for (j, column) in c.iter_mut().enumerate().take(k) {
            for (e, x) in column.iter_mut().skip(j).zip(self.a.coeffs()) {
                *e = *x / sa;
            }
        }
        let mut rhs = [T::zero(); N];
        for (e, g) in rhs.iter_mut().zip(base.g.coeffs()) {
            *e = *g;
        }
        // `conv(A)` has full column rank for A != 0, so R is regular.
        let y = least_squares(&mut c, &mut rhs, rows, k).ok_or(Error::Inconsistent("a"))?;
        let mut pc = [T::zero(); S];
        for (slot, v) in pc.iter_mut().zip(y.iter()).take(k) {
            *slot = *v / sa;
        }
        let p = Poly::<T, S>::from_slice(pc.get(..k).unwrap_or(&[])).map_err(|e| e.renamed("g"))?;
        let ap: Poly<T, N> = self.a.mul(&p).map_err(|e| e.renamed("g"))?;
        let bp: Poly<T, N> = self.b.mul(&p).map_err(|e| e.renamed("f"))?;
        let s = Solution {
            f: base.f.add(&bp),
            g: base.g.sub(&ap),
        };
        if !s.f.is_finite() {
            return Err(Error::NonFinite("f"));
        }
        if !s.g.is_finite() {
            return Err(Error::NonFinite("g"));
        }
        Ok(s)
    }

    /// The largest coefficient of `|A F + B G - T|` (0 for an exact
    /// solution, NaN if a coefficient is NaN): a check a caller can afford
    /// every redesign.
    pub fn residual(&self, s: &Solution<T, N>) -> T {
        bezout_residual(
            self.a.coeffs(),
            s.f.coeffs(),
            self.b.coeffs(),
            s.g.coeffs(),
            self.t.coeffs(),
        )
    }
}

/// Solves the leading `n x n` block of `m x = d` (`m` column-major: `m[j]`
/// is column `j`; `d` in `x`, overwritten with the solution) by
/// Gaussian elimination with partial (row) pivoting (Golub & Van Loan,
/// *Matrix Computations*, 4th ed., sections 3.4 and 4.3), using the
/// Sylvester matrix's lower band: `bottom[j]` is the last row with a
/// non-zero in columns `0..=j`, so eliminating column `j` (and its pivot
/// search) touches rows `j..=bottom[j]` only, and no fill-in reaches
/// below. Column by column, as LAPACK's band LU (`dgbtf2`): the
/// multipliers of step `j` are formed once in column `j`, and a later
/// column whose entry in the pivot row is zero (most of them, in a band)
/// is skipped. `m` is overwritten with `U` (upper part) and the
/// multipliers (lower part).
///
/// Returns the smallest and largest pivot magnitude, `None` for a zero
/// pivot (exactly singular). Every access is checked (the firmware's
/// panic-never link).
fn banded_solve<T: Real>(
    m: &mut [[T; S]; S],
    x: &mut [T; S],
    bottom: &[usize; S],
    n: usize,
) -> Option<(T, T)> {
    let n = n.min(S);
    let (mut smallest, mut largest) = (T::lit(f64::INFINITY), T::zero());
    for i in 0..n {
        let last = bottom.get(i).copied().unwrap_or(n).min(n - 1).max(i);
        let (column, rest) = m.get_mut(i..n)?.split_first_mut()?;
        let band = column.get_mut(i..=last)?;
        // pivot: the first largest |m_ri| of rows i..=last (p relative to i)
        let mut p = 0;
        let mut big = T::zero();
        for (r, v) in band.iter().enumerate() {
            let v = v.abs();
            if v > big {
                big = v;
                p = r;
            }
        }
        if big == T::zero() {
            return None;
        }
        if big < smallest {
            smallest = big;
        }
        if big > largest {
            largest = big;
        }
        swap(band, p);
        let (pivot, below) = band.split_first_mut()?;
        for l in below.iter_mut() {
            *l /= *pivot;
        }
        for c in rest.iter_mut() {
            eliminate(c.get_mut(i..=last)?, p, below);
        }
        eliminate(x.get_mut(i..=last)?, p, below);
    }
    for i in (0..n).rev() {
        let mut s = T::zero();
        for (c, v) in m.get(i + 1..n)?.iter().zip(x.get(i + 1..n)?) {
            s += *c.get(i)? * *v;
        }
        let d = *m.get(i)?.get(i)?;
        let xi = x.get_mut(i)?;
        *xi = (*xi - s) / d;
    }
    Some((smallest, largest))
}

/// The least-squares solution `y` (first `k` entries) of `C y = d` for the
/// `rows x k` matrix `C` (columns `c[..k]`, entries `..rows`) of full column
/// rank, by Householder QR (Golub & Van Loan, *Matrix Computations*, 4th
/// ed., section 5.3.3): `Q^T C = R`, then `R y = (Q^T d)[..k]`. `c` and `d`
/// are overwritten. `None` for a zero or non-finite diagonal of `R`. The
/// entries must be of order 1 (no overflow guard in the norms).
fn least_squares<T: Real, const N: usize>(
    c: &mut [[T; N]; S],
    d: &mut [T; N],
    rows: usize,
    k: usize,
) -> Option<[T; S]> {
    let mut diag = [T::zero(); S];
    for j in 0..k {
        let (column, rest) = c.get_mut(j..)?.split_first_mut()?;
        let v = column.get_mut(j..rows)?;
        let norm = v.iter().fold(T::zero(), |s, x| s + *x * *x).sqrt();
        let v0 = v.first_mut()?;
        // alpha = -sign(v0) |v|: v0 - alpha does not cancel.
        let alpha = if *v0 < T::zero() { norm } else { -norm };
        *v0 -= alpha;
        // H = I - v v^T / (-alpha v_0): x <- x + (v.x) / (alpha v_0) v.
        let tau = T::one() / (alpha * *v0);
        if !(tau.is_finite() && alpha != T::zero()) {
            return None;
        }
        let v = column.get(j..rows)?;
        for x in rest
            .iter_mut()
            .take(k - j - 1)
            .map(|col| col.get_mut(j..rows))
            .chain(core::iter::once(d.get_mut(j..rows)))
        {
            let x = x?;
            let s = v
                .iter()
                .zip(x.iter())
                .fold(T::zero(), |s, (a, b)| s + *a * *b)
                * tau;
            for (xi, vi) in x.iter_mut().zip(v) {
                *xi += s * *vi;
            }
        }
        *diag.get_mut(j)? = alpha;
    }
    // Back substitution on R (diagonal `diag`, above it `c[col][row]`).
    let mut y = [T::zero(); S];
    for i in (0..k).rev() {
        let mut s = *d.get(i)?;
        for col in i + 1..k {
            s -= *c.get(col)?.get(i)? * *y.get(col)?;
        }
        *y.get_mut(i)? = s / *diag.get(i)?;
    }
    Some(y)
}

/// One step of [`banded_solve`] on a later column (or the right-hand
/// side), `c` its rows `i..=last`: swaps rows `i` and `i + p`, then
/// subtracts `c_i` times the multipliers `l` (rows `i + 1..=last`), unless
/// `c_i` is zero.
fn eliminate<T: Real>(c: &mut [T], p: usize, l: &[T]) {
    if let Some((u, entries)) = c.split_first_mut() {
        swap_first(u, entries, p);
        if *u != T::zero() {
            for (e, l) in entries.iter_mut().zip(l) {
                *e -= *l * *u;
            }
        }
    }
}

/// Swaps entries `0` and `p` of `x` (nothing for `p = 0` or out of range).
fn swap<E>(x: &mut [E], p: usize) {
    if let Some((a, rest)) = x.split_first_mut() {
        swap_first(a, rest, p);
    }
}

/// Swaps `first` with entry `p` of the slice `[first, rest...]`.
fn swap_first<E>(first: &mut E, rest: &mut [E], p: usize) {
    if let Some(b) = p.checked_sub(1).and_then(|k| rest.get_mut(k)) {
        core::mem::swap(first, b);
    }
}

/// `max |x_i|` (0 for an empty or all-zero slice; a NaN entry is passed
/// over).
pub(crate) fn max_abs<T: Real>(x: &[T]) -> T {
    x.iter()
        .fold(T::zero(), |m, c| if c.abs() > m { c.abs() } else { m })
}

/// [`max_abs`], or 1 for an all-zero slice: a neutral scale.
fn scale_of<T: Real>(x: &[T]) -> T {
    let m = max_abs(x);
    if m > T::zero() {
        m
    } else {
        T::one()
    }
}

/// `max_k |(x1 y1 + x2 y2 - t)_k|` for coefficient slices (products by
/// convolution): the largest coefficient of the error of a Bezout identity
/// such as `A F + B G = T`, NaN if one is NaN (so that a `<=` test
/// against a tolerance fails). The products are accumulated row by row
/// into windows of [`RESIDUAL_WINDOW`] coefficients (one window for every
/// polynomial of capacity up to [`SYLVESTER_CAPACITY`]); each coefficient
/// is summed in increasing index of `x`, from zero.
pub(crate) fn bezout_residual<T: Real>(x1: &[T], y1: &[T], x2: &[T], y2: &[T], t: &[T]) -> T {
    let len = (x1.len() + y1.len())
        .max(x2.len() + y2.len())
        .saturating_sub(1)
        .max(t.len());
    let mut worst = T::zero();
    for k0 in (0..len).step_by(RESIDUAL_WINDOW) {
        let mut p = [T::zero(); RESIDUAL_WINDOW];
        let mut q = [T::zero(); RESIDUAL_WINDOW];
        accumulate(&mut p, x1, y1, k0);
        accumulate(&mut q, x2, y2, k0);
        let mut r = [T::zero(); RESIDUAL_WINDOW];
        for (slot, c) in r.iter_mut().zip(t.get(k0..).unwrap_or(&[])) {
            *slot = *c;
        }
        for ((p, q), r) in p.iter().zip(&q).zip(&r).take(len - k0) {
            let e = (*p + *q - *r).abs();
            if e > worst || e.is_nan() {
                worst = e;
            }
        }
    }
    worst
}

/// Coefficients per window of [`bezout_residual`].
const RESIDUAL_WINDOW: usize = 2 * S;

/// Adds coefficients `k0..k0 + RESIDUAL_WINDOW` of the product `x y` into
/// `e` (coefficient `k` at `e[k - k0]`).
fn accumulate<T: Real>(e: &mut [T; RESIDUAL_WINDOW], x: &[T], y: &[T], k0: usize) {
    for (i, xi) in x.iter().enumerate() {
        // the first y_j with i + j >= k0 lands in slot i + j - k0
        let j = k0.saturating_sub(i);
        if let (Some(slots), Some(ys)) = (e.get_mut(i + j - k0..), y.get(j..)) {
            for (slot, yj) in slots.iter_mut().zip(ys) {
                *slot += *xi * *yj;
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Seed 002, Table 3 and eq. (16), as `((1 - z^-1) A, B, Td)`.
    pub(crate) fn seed002<T: Real, const N: usize>() -> Diophantine<T, N> {
        let a = Poly::<T, N>::from_slice(&[1.0, -2.4463, 2.0028, -0.5529].map(T::lit)).unwrap();
        let a_int: Poly<T, N> = Poly::<T, N>::difference().unwrap().mul(&a).unwrap();
        let b = Poly::from_slice(&[0.0, 0.0, 0.0, 0.0078, 0.0529, -0.0212].map(T::lit)).unwrap();
        let td = Poly::from_slice(&[1.0, -2.64, 2.3228, -0.68112].map(T::lit)).unwrap();
        Diophantine::new(a_int, b, td).unwrap()
    }

    const F0: [f64; 5] = [1.0, 0.8063, 0.6525, 0.4321, -0.3403];
    const G0: [f64; 4] = [13.3012, -34.5306, 30.1477, -8.8757];
    const F_HIGH: [f64; 8] = [
        1.0, 0.8063, 0.6525, 0.5229, 0.3253, 0.1086, -0.0286, -0.04335,
    ];
    const G_HIGH: [f64; 7] = [1.6653, -0.8472, -1.5356, -0.6826, 0.9102, 1.6601, -1.1279];

    fn round4(x: f64) -> f64 {
        (x * 1e4).round() / 1e4
    }

    /// Seed 002 eq. (18)-(19): the minimum-order controller, exactly as
    /// printed to 4 decimals, from Table 3 and Td of eq. (16) as printed
    /// (`Td = 1 - 2.64 z^-1 + 2.3228 z^-2 - 0.68112 z^-3`; the OCR'd text
    /// reads "2.642-'", "2 . 3 2 2 8 ~", "0.68112~-~", and these digits are
    /// confirmed by F0 and G0 coming out to every printed digit).
    #[test]
    fn seed002_minimum_order_matches_eq_18_19() {
        let d = seed002::<f64, 12>();
        assert_eq!(d.unknowns(), 9);
        let s = d.min_order().unwrap();
        assert_eq!(s.f.degree(), 4);
        assert_eq!(s.g.degree(), 3);
        for (x, want) in s.f.coeffs().iter().zip(F0) {
            assert_eq!(round4(*x), want, "F0 {:?}", s.f.coeffs());
        }
        for (x, want) in s.g.coeffs().iter().zip(G0) {
            assert_eq!(round4(*x), want, "G0 {:?}", s.g.coeffs());
        }
        assert!(d.residual(&s) < 1e-12);
        // eq. (24): H = G0(1) = Td(1) / B(1) = 0.00168 / 0.0395 = 0.042532
        assert_eq!(round4(s.h()), 0.0425);
        assert!((s.h() - 0.00168 / 0.0395).abs() < 1e-12);
    }

    /// Seed 002 eq. (22)-(24): the high-order controller, np = 2.
    ///
    /// Every coefficient is within 0.005 of print; the largest gaps are
    /// 0.0017 (g_0: 1.66362 vs 1.6653) and 0.0013 (f_7: -0.04322 vs
    /// -0.04335). Why: the computed P = 11.63753 + 6.42226 z^-1 + 2.03846
    /// z^-2 is the exact minimiser (sum of squares of G = 11.15236, where
    /// the printed G gives 11.17154), and fitting `G0 - G_printed = A P`
    /// by least squares returns the same P to 4e-5. The printed G is this G
    /// scaled by about 1.0009 (g_0 1.00101, g_2 1.00087, g_5 1.00077, g_6
    /// 1.00074): a component outside the family the identity (17) barely
    /// sees, because B is small (the printed F, G satisfy (17) to 3e-4).
    /// The printed G also sums to 0.0423, not to the H = 0.0425 printed
    /// for *both* controllers, while any member of the family has
    /// G(1) = G0(1) = 0.04253 exactly. So the paper's G carries a small
    /// error of its own (in its 1995 C/MATLAB computation or rounding);
    /// we do not fit it. The tolerance stays the one asked for, 0.005.
    #[test]
    fn seed002_high_order_matches_eq_22_24() {
        let d = seed002::<f64, 12>();
        let s0 = d.min_order().unwrap();
        let s = d.high_order(2).unwrap();
        assert_eq!(s.f.degree(), 7);
        assert_eq!(s.g.degree(), 6);
        for (x, want) in s.f.coeffs().iter().zip(F_HIGH) {
            assert!((x - want).abs() < 0.005, "F {:?}", s.f.coeffs());
        }
        for (x, want) in s.g.coeffs().iter().zip(G_HIGH) {
            assert!((x - want).abs() < 0.005, "G {:?}", s.g.coeffs());
        }
        // the evidence quoted above
        let worst_g =
            s.g.coeffs()
                .iter()
                .zip(G_HIGH)
                .fold(0.0f64, |m, (x, w)| m.max((x - w).abs()));
        assert!(worst_g > 0.0015 && worst_g < 0.0018, "{worst_g}");
        let printed_ss: f64 = G_HIGH.iter().map(|g| g * g).sum();
        assert!((s.g.sum_of_squares() - 11.15236).abs() < 1e-4);
        assert!((printed_ss - 11.17154).abs() < 1e-4);
        assert!((G_HIGH.iter().sum::<f64>() - 0.0423).abs() < 1e-9);
        // p_0 = g0_0 - g_0 since A(0) = 1; p_2 = -g_6 / a_4
        assert!((s0.g.coeff(0) - s.g.coeff(0) - 11.63753).abs() < 1e-4);
        assert!((-s.g.coeff(6) / d.a().coeff(4) - 2.03846).abs() < 1e-4);
        // same pole-placement equation, same H
        assert!(d.residual(&s) < 1e-12);
        assert!((s.h() - s0.h()).abs() < 1e-12);
        assert_eq!(round4(s.h()), 0.0425);
        // F0's leading coefficients survive: B P starts at z^-3
        for k in 0..3 {
            assert_eq!(s.f.coeff(k), s0.f.coeff(k));
        }
        // and the sum of squares really is minimal: perturbing P raises it
        for (k, dp) in [(0, 1e-3), (1, -1e-3), (2, 1e-3)] {
            let bump = Poly::<f64, 12>::delay(k).unwrap().scale(dp);
            let ab: Poly<f64, 12> = d.a().mul(&bump).unwrap();
            assert!(s.g.sub(&ab).sum_of_squares() > s.g.sum_of_squares());
        }
    }

    #[test]
    fn seed002_at_f32() {
        let d = seed002::<f32, 12>();
        let s0 = d.min_order().unwrap();
        // single precision keeps the printed 4 decimals to within 3e-4
        // (computed: G0 = 13.301136, f64 13.301151; F0_3 = 0.4320654)
        for (x, want) in s0.f.coeffs().iter().zip(F0) {
            assert!((*x as f64 - want).abs() < 3e-4, "F0 {:?}", s0.f.coeffs());
        }
        for (x, want) in s0.g.coeffs().iter().zip(G0) {
            assert!((*x as f64 - want).abs() < 3e-4, "G0 {:?}", s0.g.coeffs());
        }
        let s = d.high_order(2).unwrap();
        for (x, want) in s.f.coeffs().iter().zip(F_HIGH) {
            assert!((*x as f64 - want).abs() < 0.005, "F {:?}", s.f.coeffs());
        }
        for (x, want) in s.g.coeffs().iter().zip(G_HIGH) {
            assert!((*x as f64 - want).abs() < 0.005, "G {:?}", s.g.coeffs());
        }
        // H = Td(1) / B(1) cancels to 0.00168 / 0.0395: f32 keeps ~4 digits
        assert!((s.h() - 0.0425316).abs() < 5e-5);
        assert!(d.residual(&s) < 1e-4);
    }

    #[test]
    fn seed002_closed_loop_poles_are_td_roots() {
        // (1 - z^-1) A F + B G for both controllers has Td's roots plus
        // roots at z = 0 (its higher coefficients vanish).
        let d = seed002::<f64, 12>();
        let mut want = [(0.0, 0.0); 3];
        assert_eq!(d.t().roots(&mut want), Ok(3));
        // eq. (16) factors as (1 - 0.90 z^-1)(1 - 0.88 z^-1)(1 - 0.86 z^-1)
        for (z, p) in want.iter().zip([0.90, 0.88, 0.86]) {
            assert!((z.0 - p).abs() < 1e-9 && z.1.abs() < 1e-9, "{want:?}");
        }
        for s in [d.min_order().unwrap(), d.high_order(2).unwrap()] {
            let af: Poly<f64, 16> = d.a().mul(&s.f).unwrap();
            let bg: Poly<f64, 16> = d.b().mul(&s.g).unwrap();
            let cl = af.add(&bg.with_degree(af.degree()).unwrap());
            let mut r = [(0.0, 0.0); 16];
            let n = cl.roots(&mut r).unwrap();
            assert_eq!(n, af.degree());
            // the three largest are Td's, the rest ~ 0 (rounding-level
            // coefficients of z^-9.. give roots of modulus ~1e-3)
            for (z, w) in r[..3].iter().zip(&want) {
                assert!((z.0 - w.0).abs() < 1e-4 && (z.1.abs() - w.1.abs()).abs() < 1e-4);
            }
            assert!(r[3..n]
                .iter()
                .all(|z| crate::linear::poly::c_abs(*z) < 0.05));
        }
    }

    #[test]
    fn a_nearly_common_root_is_rejected() {
        // A's root 0.5 and B's 0.5 + 1e-13: the pivots stay regular, G
        // comes out of order 1e12 and A F + B G misses T by 4e-4
        let a = Poly::<f64, 8>::from_roots(&[(0.5, 0.0), (0.3, 0.0)]).unwrap();
        let b = Poly::from_slice(&[0.0, 1.0, -(0.5 + 1e-13)]).unwrap();
        let t = Poly::from_roots(&[(0.2, 0.0), (0.1, 0.0), (0.05, 0.0)]).unwrap();
        let d = Diophantine::new(a, b, t).unwrap();
        assert_eq!(d.min_order(), Err(Error::Inconsistent("b")));
        assert_eq!(d.high_order(2), Err(Error::Inconsistent("b")));
        // 1e-3 apart the problem is well posed and solved to rounding
        let b = Poly::from_slice(&[0.0, 1.0, -0.501]).unwrap();
        let d = Diophantine::new(a, b, t).unwrap();
        let s = d.min_order().unwrap();
        assert!(d.residual(&s) < 1e-12, "{}", d.residual(&s));
    }

    #[test]
    fn common_factor_is_rejected() {
        // A = (1 - 0.5 z^-1)(1 + 0.2 z^-1), B = z^-1 (1 - 0.5 z^-1)
        let a = Poly::<f64, 8>::from_roots(&[(0.5, 0.0), (-0.2, 0.0)]).unwrap();
        let b = Poly::from_slice(&[0.0, 1.0, -0.5]).unwrap();
        let t = Poly::from_slice(&[1.0, -0.4]).unwrap();
        let d = Diophantine::new(a, b, t).unwrap();
        assert_eq!(d.min_order(), Err(Error::Inconsistent("b")));
        // both with a z^-1 factor
        let a2 = Poly::from_slice(&[0.0, 1.0, -0.3]).unwrap();
        let d2 = Diophantine::new(a2, b, t).unwrap();
        assert_eq!(d2.min_order(), Err(Error::Inconsistent("b")));
    }

    #[test]
    fn new_validates() {
        let p = Poly::<f64, 8>::from_slice(&[1.0, -0.5]).unwrap();
        let z = Poly::<f64, 8>::zero();
        assert_eq!(Diophantine::new(z, p, p), Err(Error::Inconsistent("a")));
        assert_eq!(Diophantine::new(p, z, p), Err(Error::Inconsistent("b")));
        // deg T = 7, deg A = 1: F needs 7 coefficients (fits) ...
        let t = Poly::from_slice(&[1.0; 8]).unwrap();
        assert!(Diophantine::new(p, p, t).is_ok());
        // ... with A of degree 0 it needs 8 + 0, still fine; a 9-unknown
        // system in N = 4 does not fit F
        let a4 = Poly::<f64, 4>::from_slice(&[1.0, 0.1]).unwrap();
        let b4 = Poly::<f64, 4>::from_slice(&[0.0, 0.0, 0.0, 1.0]).unwrap();
        let t4 = Poly::<f64, 4>::one();
        assert!(Diophantine::new(a4, b4, t4).is_ok());
        let big = Poly::<f64, 20>::from_slice(&[1.0; 10]).unwrap();
        assert_eq!(
            Diophantine::new(big, big, big),
            Err(Error::CapacityExceeded("sylvester"))
        );
        let d = seed002::<f64, 8>();
        assert_eq!(d.high_order(1), Ok(d.high_order(1).unwrap()));
        // np = 3: G needs 4 + 4 = 8 coefficients (fits), F 5 + 4 = 9 (not)
        assert_eq!(d.high_order(3), Err(Error::CapacityExceeded("f")));
        assert_eq!(
            seed002::<f64, 12>().high_order(16),
            Err(Error::CapacityExceeded("np"))
        );
    }

    #[test]
    fn np_zero_family_and_static_cases() {
        // np = 0 still solves the equation and lowers ||G||^2
        let d = seed002::<f64, 12>();
        let s0 = d.min_order().unwrap();
        let s = d.high_order(0).unwrap();
        assert!(d.residual(&s) < 1e-12);
        assert!(s.g.sum_of_squares() < s0.g.sum_of_squares());
        // A constant: F = T / a0, G empty (zero)
        let a = Poly::<f64, 8>::from_slice(&[2.0]).unwrap();
        let b = Poly::from_slice(&[0.0, 1.0]).unwrap();
        let t = Poly::from_slice(&[1.0, 0.5]).unwrap();
        let d = Diophantine::new(a, b, t).unwrap();
        let s = d.min_order().unwrap();
        assert_eq!(s.f.coeffs(), &[0.5, 0.25]);
        assert!(s.g.is_zero());
    }

    /// A random stable monic polynomial of degree `re.len() + 2 pairs.len()`
    /// from roots inside the unit circle.
    fn stable(re: &[f64], pairs: &[(f64, f64)]) -> Vec<(f64, f64)> {
        let mut roots: Vec<(f64, f64)> = re.iter().map(|&x| (x, 0.0)).collect();
        for &(m, a) in pairs {
            roots.push((m * a.cos(), m * a.sin()));
            roots.push((m * a.cos(), -m * a.sin()));
        }
        roots
    }

    fn check_identity<T: Real>(
        a: &[f64],
        b: &[f64],
        delay: usize,
        t_roots: &[(f64, f64)],
        tol: f64,
        relative: bool,
        np: usize,
    ) -> Result<(), TestCaseError> {
        let mut ac = vec![1.0];
        ac.extend_from_slice(a);
        let mut bc = vec![0.0; delay];
        bc.extend_from_slice(b);
        let lit = |v: &[f64]| v.iter().map(|&x| T::lit(x)).collect::<Vec<T>>();
        let pa = Poly::<T, 16>::from_slice(&lit(&ac)).unwrap();
        let pb = Poly::<T, 16>::from_slice(&lit(&bc)).unwrap();
        let tr: Vec<(T, T)> = t_roots
            .iter()
            .map(|&(x, y)| (T::lit(x), T::lit(y)))
            .collect();
        let pt = Poly::<T, 16>::from_roots(&tr).unwrap();
        let d = Diophantine::new(pa, pb, pt).unwrap();
        let s = match d.min_order() {
            Ok(s) => s,
            Err(Error::Inconsistent("b")) => return Err(TestCaseError::reject("not coprime")),
            Err(e) => return Err(TestCaseError::fail(format!("{e:?}"))),
        };
        prop_assert_eq!(s.g.degree(), pa.degree() - 1);
        // deg F = nb - 1 (the classical minimum order) unless T's degree
        // reaches na + nb, then deg T - na (T's last non-zero coefficient:
        // a root at 0 leaves a zero top coefficient)
        let nf = pb
            .degree()
            .max((pt.trimmed().degree() + 1).saturating_sub(pa.degree()))
            - 1;
        prop_assert_eq!(s.f.degree(), nf);
        // `relative`: the residual is measured against the size of the
        // solution, `1 + max |f_i|, |g_i|` (backward error); otherwise
        // absolute. Both precisions use it: random draws include nearly
        // degenerate systems, e.g. A = 1 - 2.3e-4 z^-1, B = -0.05 z^-1 and
        // a degree-4 T, where deg T >= deg A + deg B puts the tiny a_1
        // alone on F's top equation and G comes out near 1e9 (residual
        // 7e-9, i.e. 1e-17 relative). Well-conditioned draws stay below
        // 1e-9 absolute at f64.
        let size = |s: &Solution<T, 16>| {
            1.0 + s
                .f
                .coeffs()
                .iter()
                .chain(s.g.coeffs())
                .fold(0.0f64, |m, c| m.max(c.as_f64().abs()))
        };
        let h = d.high_order(np).unwrap();
        let allowed = if relative {
            tol * size(&s).max(size(&h))
        } else {
            tol
        };
        let r = d.residual(&s).as_f64();
        prop_assert!(r < allowed, "residual {r}, allowed {allowed}");
        let r = d.residual(&h).as_f64();
        prop_assert!(r < allowed, "high-order residual {r}, allowed {allowed}");
        prop_assert!(h.g.sum_of_squares().as_f64() <= s.g.sum_of_squares().as_f64() * (1.0 + 1e-5));
        Ok(())
    }

    /// The dense solver this module used before the banded one (kept as
    /// the reference): the Sylvester matrix padded to 16 x 16 with the
    /// identity, nalgebra's full-pivot LU, then the `np` least squares by
    /// nalgebra's Householder QR of the 32 x 16 identity-padded `conv(A)`.
    /// Returns the minimum-order and the high-order solution and the 2-norm
    /// condition numbers of the two matrices (active blocks, as solved).
    fn dense_reference(d: &Diophantine<f64, 16>, np: usize) -> [(Solution<f64, 16>, f64); 2] {
        use nalgebra::{SMatrix, SVector};
        let (a, b) = (d.a().coeffs(), d.b().coeffs());
        let (na, nf) = (d.a().degree(), d.f_len);
        let n = nf + na;
        let (sa, sb) = (scale_of(a), scale_of(b));
        let mut m = SMatrix::<f64, S, S>::identity();
        for j in 0..n {
            m[(j, j)] = 0.0;
        }
        for j in 0..nf {
            for (i, c) in a.iter().enumerate() {
                m[(i + j, j)] = c / sa;
            }
        }
        for j in 0..na {
            for (i, c) in b.iter().enumerate() {
                m[(i + j, nf + j)] = c / sb;
            }
        }
        let mut rhs = SVector::<f64, S>::zeros();
        for (k, c) in d.t().trimmed().coeffs().iter().enumerate() {
            rhs[k] = *c;
        }
        let x = m.full_piv_lu().solve(&rhs).unwrap();
        // 2-norm condition of an active block of `size` columns, from the
        // matrix with everything else zero (the other singular values 0)
        let cond = |sv: &[f64], size: usize| {
            let mut sv = sv.to_vec();
            sv.sort_by(|x, y| y.total_cmp(x));
            sv[0] / sv[size - 1]
        };
        let mut block = m;
        for j in n..S {
            block[(j, j)] = 0.0;
        }
        let cond_m = cond(block.singular_values().as_slice(), n);
        let f = Poly::from_slice(
            &x.as_slice()[..nf]
                .iter()
                .map(|v| v / sa)
                .collect::<Vec<_>>(),
        )
        .unwrap();
        let g = Poly::from_slice(
            &x.as_slice()[nf..n]
                .iter()
                .map(|v| v / sb)
                .collect::<Vec<_>>(),
        )
        .unwrap();
        let base = Solution { f, g };
        let k = np + 1;
        let rows = (base.g.degree() + 1).max(na + k);
        let mut c = SMatrix::<f64, { 2 * S }, S>::zeros();
        for j in 0..k {
            for (i, x) in a.iter().enumerate() {
                c[(i + j, j)] = x / sa;
            }
        }
        let cond_c = cond(c.singular_values().as_slice(), k);
        for j in k..S {
            c[(rows + j - k, j)] = 1.0;
        }
        let mut rhs = SVector::<f64, { 2 * S }>::zeros();
        for (i, g) in base.g.coeffs().iter().enumerate() {
            rhs[i] = *g;
        }
        let qr = c.qr();
        qr.q_tr_mul(&mut rhs);
        let top: SVector<f64, S> = rhs.fixed_rows::<S>(0).into_owned();
        let y = qr.r().solve_upper_triangular(&top).unwrap();
        let p = Poly::<f64, 16>::from_slice(
            &y.as_slice()[..k].iter().map(|v| v / sa).collect::<Vec<_>>(),
        )
        .unwrap();
        let ap: Poly<f64, 16> = d.a().mul(&p).unwrap();
        let bp: Poly<f64, 16> = d.b().mul(&p).unwrap();
        let s = Solution {
            f: base.f.add(&bp),
            g: base.g.sub(&ap),
        };
        [(base, cond_m), (s, cond_m + cond_c)]
    }

    /// The banded solve and the small QR against [`dense_reference`]:
    /// every coefficient of `F0`, `G0` within `32 eps cond(M) (1 + max
    /// |coefficient|)`, of the high-order `F`, `G` within the same with
    /// `cond(M) + cond(C)` (`C = conv(A)`).
    fn matches_dense(
        a: &[f64],
        b: &[f64],
        delay: usize,
        t_roots: &[(f64, f64)],
        np: usize,
    ) -> Result<(), TestCaseError> {
        let mut ac = vec![1.0];
        ac.extend_from_slice(a);
        let mut bc = vec![0.0; delay];
        bc.extend_from_slice(b);
        let Ok(d) = Diophantine::new(
            Poly::<f64, 16>::from_slice(&ac).unwrap(),
            Poly::from_slice(&bc).unwrap(),
            Poly::from_roots(t_roots).unwrap(),
        ) else {
            return Err(TestCaseError::reject("zero polynomial"));
        };
        let (s0, h) = match (d.min_order(), d.high_order(np)) {
            (Ok(s0), Ok(h)) => (s0, h),
            _ => return Err(TestCaseError::reject("not coprime")),
        };
        let [(want0, cond_m), (want, cond)] = dense_reference(&d, np);
        prop_assume!(cond_m < 1e8);
        for (got, want, cond) in [(&s0, &want0, cond_m), (&h, &want, cond)] {
            let size = 1.0
                + want
                    .f
                    .coeffs()
                    .iter()
                    .chain(want.g.coeffs())
                    .fold(0.0f64, |m, c| m.max(c.abs()));
            let tol = 32.0 * f64::EPSILON * cond * size;
            for (got, want) in [(&got.f, &want.f), (&got.g, &want.g)] {
                prop_assert_eq!(got.degree(), want.degree());
                for (x, y) in got.coeffs().iter().zip(want.coeffs()) {
                    prop_assert!(
                        (x - y).abs() <= tol,
                        "{} vs {} (tolerance {:e}, cond {:e})",
                        x,
                        y,
                        tol,
                        cond
                    );
                }
            }
        }
        Ok(())
    }

    /// `bezout_residual` against the convolutions written out, with
    /// products long enough to need two windows.
    fn direct_residual(x1: &[f64], y1: &[f64], x2: &[f64], y2: &[f64], t: &[f64]) -> f64 {
        let conv = |x: &[f64], y: &[f64], k: usize| {
            (0..x.len())
                .filter(|&i| i <= k && k - i < y.len())
                .fold(0.0, |s, i| s + x[i] * y[k - i])
        };
        let len = (x1.len() + y1.len() - 1)
            .max(x2.len() + y2.len() - 1)
            .max(t.len());
        (0..len)
            .map(|k| (conv(x1, y1, k) + conv(x2, y2, k) - t.get(k).copied().unwrap_or(0.0)).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn bezout_residual_propagates_nan() {
        let r = bezout_residual(&[1.0, f64::NAN], &[1.0], &[0.0], &[1.0], &[1.0, 3.0]);
        assert!(r.is_nan());
        // NaN in the first coefficient, a larger error after it
        let r = bezout_residual(&[f64::NAN, 1.0], &[1.0], &[0.0], &[1.0], &[0.0, -5.0]);
        assert!(r.is_nan());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        #[test]
        fn bezout_residual_matches_the_direct_sums(x1 in proptest::collection::vec(-2.0f64..2.0, 1..30),
                                                   y1 in proptest::collection::vec(-2.0f64..2.0, 1..30),
                                                   x2 in proptest::collection::vec(-2.0f64..2.0, 1..30),
                                                   y2 in proptest::collection::vec(-2.0f64..2.0, 1..30),
                                                   t in proptest::collection::vec(-2.0f64..2.0, 0..60)) {
            // the same sums in the same order: equal to the last bit
            prop_assert_eq!(
                bezout_residual(&x1, &y1, &x2, &y2, &t),
                direct_residual(&x1, &y1, &x2, &y2, &t)
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        #[test]
        fn banded_solve_matches_the_dense_one(a in proptest::collection::vec(-1.5f64..1.5, 1..5),
                                              b in proptest::collection::vec(0.05f64..1.0, 1..4),
                                              signs in proptest::collection::vec(proptest::bool::ANY, 4),
                                              delay in 1usize..4,
                                              re in proptest::collection::vec(-0.95f64..0.95, 0..3),
                                              pairs in proptest::collection::vec((0.05f64..0.95, 0.05f64..3.1), 0..2),
                                              np in 0usize..4) {
            let b: Vec<f64> = b.iter().zip(&signs).map(|(x, s)| if *s { *x } else { -*x }).collect();
            matches_dense(&a, &b, delay, &stable(&re, &pairs), np)?;
        }

        #[test]
        fn identity_holds_f64(a in proptest::collection::vec(-1.5f64..1.5, 1..5),
                              b in proptest::collection::vec(0.05f64..1.0, 1..4),
                              signs in proptest::collection::vec(proptest::bool::ANY, 4),
                              delay in 1usize..4,
                              re in proptest::collection::vec(-0.95f64..0.95, 0..3),
                              pairs in proptest::collection::vec((0.05f64..0.95, 0.05f64..3.1), 0..2),
                              np in 0usize..4) {
            let b: Vec<f64> = b.iter().zip(&signs).map(|(x, s)| if *s { *x } else { -*x }).collect();
            check_identity::<f64>(&a, &b, delay, &stable(&re, &pairs), 1e-9, true, np)?;
        }

        #[test]
        fn identity_holds_f32(a in proptest::collection::vec(-1.5f64..1.5, 1..4),
                              b in proptest::collection::vec(0.05f64..1.0, 1..3),
                              delay in 1usize..3,
                              re in proptest::collection::vec(-0.9f64..0.9, 0..2),
                              pairs in proptest::collection::vec((0.05f64..0.9, 0.05f64..3.1), 0..2),
                              np in 0usize..3) {
            check_identity::<f32>(&a, &b, delay, &stable(&re, &pairs), 1e-4, true, np)?;
        }

        #[test]
        fn f32_solution_tracks_f64(a in proptest::collection::vec(-1.0f64..1.0, 2..4),
                                   b in proptest::collection::vec(0.2f64..1.0, 2..3)) {
            let mut ac = vec![1.0];
            ac.extend_from_slice(&a);
            let mut bc = vec![0.0];
            bc.extend_from_slice(&b);
            let t = [1.0, -1.2, 0.36];
            let d64 = Diophantine::new(
                Poly::<f64, 8>::from_slice(&ac).unwrap(),
                Poly::from_slice(&bc).unwrap(),
                Poly::from_slice(&t).unwrap()).unwrap();
            let s64 = match d64.min_order() { Ok(s) => s, Err(_) => return Err(TestCaseError::reject("singular")) };
            let scale = s64.f.coeffs().iter().chain(s64.g.coeffs()).fold(1.0f64, |m, c| m.max(c.abs()));
            prop_assume!(scale < 100.0);
            let c32 = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
            let d32 = Diophantine::new(
                Poly::<f32, 8>::from_slice(&c32(&ac)).unwrap(),
                Poly::from_slice(&c32(&bc)).unwrap(),
                Poly::from_slice(&c32(&t)).unwrap()).unwrap();
            let s32 = d32.min_order().unwrap();
            for (x, y) in s32.f.coeffs().iter().zip(s64.f.coeffs()).chain(s32.g.coeffs().iter().zip(s64.g.coeffs())) {
                prop_assert!((*x as f64 - y).abs() < 1e-3 * scale * scale);
            }
        }
    }
}
