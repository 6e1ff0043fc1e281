//! The scalar type every block is generic over.

use nalgebra::RealField;

/// A signal the safety gate can check: true when every number in it is
/// finite (a scalar, a vector, a struct of readings or commands).
pub trait Finite {
    /// True when no number in `self` is NaN or infinite.
    fn all_finite(&self) -> bool;
}

impl Finite for f64 {
    #[inline]
    fn all_finite(&self) -> bool {
        self.is_finite()
    }
}

impl Finite for f32 {
    #[inline]
    fn all_finite(&self) -> bool {
        self.is_finite()
    }
}

impl<T: Real, const R: usize, const C: usize> Finite for nalgebra::SMatrix<T, R, C> {
    #[inline]
    fn all_finite(&self) -> bool {
        self.iter().all(|x| x.is_finite())
    }
}

/// A real scalar the kernel runs on: `f64` on the host, `f32` on a
/// single-precision FPU (Cortex-M4F).
pub trait Real: RealField + Copy + Finite {
    /// Converts a literal (a default parameter, a unit factor) to this type.
    fn lit(x: f64) -> Self;
    /// Widens to `f64` (for recording and reporting).
    fn as_f64(self) -> f64;
    /// True for NaN (infinities are not NaN).
    fn is_nan(self) -> bool;
    /// `(sin x, cos x)` of an angle `x` (rad) the loops and plants see:
    /// joint angles, half angles, root-finder start points.
    /// [`bounded_sin_cos_f64`] and [`bounded_sin_cos_f32`] (the firmware),
    /// correct for `|x| <=` [`BOUNDED_TRIG_RANGE`] and NaN beyond, so that
    /// the safety gate sees a non-finite value instead of a wrong one; no
    /// libm large-argument reduction for angles the loops never see.
    fn bounded_sin_cos(self) -> (Self, Self);
    /// `(sin x, cos x)` for periodic geometry that an integrator's trial
    /// stage may take anywhere (a step across a stiff stop before it is
    /// rejected): [`Real::bounded_sin_cos`], an angle beyond its range
    /// first reduced by whole turns, `x - 2 pi round(x / 2 pi)`. The
    /// reduction's rounding (within `pi + 1.5 |x| eps` of zero) moves the
    /// result only at such angles, which no accepted step reaches; finite
    /// for `|x| <= 2^61` at `f64` (`2^32` at `f32`), where that stays
    /// within the range, and NaN for an infinite or NaN `x`. No libm
    /// trigonometry, and no `fmod`.
    ///
    /// Always inlined, the reduction out of line: a plant's derivative
    /// calls it in every evaluation, and in range it costs the bounded
    /// evaluation and one test.
    #[inline(always)]
    fn periodic_sin_cos(self) -> (Self, Self) {
        let (s, c) = self.bounded_sin_cos();
        if s.is_nan() {
            reduced_sin_cos(self)
        } else {
            (s, c)
        }
    }
    /// `self` limited to `[lo, hi]`, NaN kept: `min(hi, self)`, then
    /// `max(lo, that)`, each written as the one comparison and select that
    /// a single x86 `minsd`/`maxsd` computes (NaN in the second operand
    /// passes). For `lo <= hi` it is the value of nalgebra's
    /// `RealField::clamp` for every `self`, zeros' signs included; that
    /// clamp's nested branches compile to nine instructions where this
    /// takes two. The kernel's one clamp (clippy refuses the other).
    #[inline(always)]
    fn clamped(self, lo: Self, hi: Self) -> Self {
        let below_hi = if hi < self { hi } else { self };
        if lo > below_hi {
            lo
        } else {
            below_hi
        }
    }
}

/// Largest `|x|` (rad, about 163 turns) [`bounded_sin_cos_f32`] and
/// [`bounded_sin_cos_f64`] evaluate; NaN beyond. Far above any joint
/// angle, and small enough that their two-constant reductions stay exact
/// (`|k| <= 652` quarter turns; the functions' docs).
pub const BOUNDED_TRIG_RANGE: f32 = 1024.0;

/// [`Real::periodic_sin_cos`] beyond the bounded range: `x` less its whole
/// turns, then the bounded evaluation (NaN again for an infinite or NaN
/// `x`).
#[cold]
#[inline(never)]
fn reduced_sin_cos<T: Real>(x: T) -> (T, T) {
    let turn = T::two_pi();
    (x - turn * (x / turn).round()).bounded_sin_cos()
}

/// `(sin x, cos x)` from `(sin r, cos r)` of the reduced argument `r = x -
/// k pi/2`: the quadrant `k mod 4` picks and signs them.
#[inline]
fn by_quadrant<T: core::ops::Neg<Output = T>>(k: i32, sin: T, cos: T) -> (T, T) {
    match k & 3 {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    }
}

/// `(sin x, cos x)` in single precision without libm's large-argument
/// reduction (4.7 kB of code and a 2.8 kB table on the firmware for
/// angles the loops never see).
///
/// Reduction by `pi/2` with Cody & Waite's two-constant split (W. J. Cody
/// and W. Waite, *Software Manual for the Elementary Functions*, 1980,
/// chapter 8): `k = round(2 x / pi)`, `r = (x - k C1) - k C2` with `C1 =
/// 1.5703125` (8 significant bits, so `k C1` and `x - k C1` are exact for
/// `|k| < 2^16`) and `C2 = pi/2 - C1` rounded to `f32`; for `|x| <= 1024`
/// the reduction adds at most `652 |pi/2 - C1 - C2| = 1.7e-9` rad. Then the
/// minimax polynomials of Cephes' `sinf`/`cosf` (S. L. Moshier, *Methods
/// and Programs for Mathematical Functions*, 1989, section 6.2) on `|r| <=
/// pi/4`, and the quadrant `k mod 4` picks and signs them. Tested densely
/// against `f64` over the whole range: the absolute error stays below
/// `1e-7` (`9.4e-8` measured; an `f32` ulp of 0.5..1 is `6e-8`), and for
/// `|x| < 16` below 2 ulp of any result above `2^-10`
/// (`docs/performance-adaptive.md`).
///
/// `|x| > BOUNDED_TRIG_RANGE`, infinities and NaN give `(NaN, NaN)`.
pub fn bounded_sin_cos_f32(x: f32) -> (f32, f32) {
    const C1: f32 = 1.570_312_5;
    const C2: f32 = 4.838_268e-4;
    if x.is_nan() || x.abs() > BOUNDED_TRIG_RANGE {
        return (f32::NAN, f32::NAN);
    }
    let t = x * core::f32::consts::FRAC_2_PI;
    // round half away from zero; |t| <= 652, so the cast is exact
    let k = (t + 0.5f32.copysign(t)) as i32;
    let kf = k as f32;
    let r = (x - kf * C1) - kf * C2;
    let z = r * r;
    let sin = r + r * z * (-1.666_665_5e-1 + z * (8.332_161e-3 + z * -1.951_529_6e-4));
    let cos = 1.0 - 0.5 * z + z * z * (4.166_664_6e-2 + z * (-1.388_731_6e-3 + z * 2.443_315_7e-5));
    by_quadrant(k, sin, cos)
}

/// `(sin x, cos x)` in double precision for `|x| <=` [`BOUNDED_TRIG_RANGE`]:
/// [`bounded_sin_cos_f32`]'s method at `f64`, about half of libm's
/// `sincos` in instructions (`docs/performance-sim.md`).
///
/// Reduction by `pi/2` with Cody & Waite's two-constant split (W. J. Cody
/// and W. Waite, *Software Manual for the Elementary Functions*, 1980,
/// chapter 8): `k = round(2 x / pi)`, `r = (x - k C1) - k C2`, with `C1`
/// fdlibm's `pio2_1` (pi/2 cut to 33 bits, 31 significant: `k C1` is exact
/// for `|k| < 2^22`) and `C2` its tail `pi/2 - C1` rounded to `f64`
/// (`pio2_1t`). `x - k C1` is exact (Sterbenz: `x` lies within a factor
/// of 2 of `k C1` for `k != 0`), and for `|x| <= 1024` (`|k| <= 652`) the
/// split adds at most `652 |pi/2 - C1 - C2| = 2.3e-24` rad: `r` is the
/// reduced argument to within half its ulp. Then the minimax polynomials of Cephes'
/// double `sin`/`cos` (S. L. Moshier, *Methods and Programs for
/// Mathematical Functions*, 1989, section 6.2; `sin.c`'s `sincof`,
/// `coscof`) on `|r| <= pi/4`: `sin r = r + r z P(z)`, `cos r = 1 - z/2 +
/// z^2 Q(z)`, `z = r^2`, 2.2e-16 relative there by Moshier's figures; the
/// cosine summed as `1 - (z/2 - z^2 Q)`, one rounding at the result
/// instead of two (2 ulp from `std` at `x = 2.356` the other way).
/// Tested densely against `std`'s `sin_cos` over the whole range
/// (`bounded_sin_cos_f64_is_accurate_over_its_range`): within 1 ulp of it
/// for `|x| < 16`.
///
/// `|x| > BOUNDED_TRIG_RANGE`, infinities and NaN give `(NaN, NaN)`.
#[inline]
pub fn bounded_sin_cos_f64(x: f64) -> (f64, f64) {
    const C1: f64 = 1.570_796_326_734_125_6;
    const C2: f64 = 6.077_100_506_506_192e-11;
    const S: [f64; 6] = [
        1.589_623_015_765_465_6e-10,
        -2.505_074_776_285_780_7e-8,
        2.755_731_362_138_572_2e-6,
        -1.984_126_982_958_954e-4,
        8.333_333_333_322_118e-3,
        -1.666_666_666_666_663e-1,
    ];
    const C: [f64; 6] = [
        -1.135_853_652_138_768_2e-11,
        2.087_570_084_197_473e-9,
        -2.755_731_417_929_674e-7,
        2.480_158_728_885_170_4e-5,
        -1.388_888_888_887_305_6e-3,
        4.166_666_666_666_659_5e-2,
    ];
    if x.is_nan() || x.abs() > BOUNDED_TRIG_RANGE as f64 {
        return (f64::NAN, f64::NAN);
    }
    // adding 1.5 * 2^52 rounds |t| < 2^51 to the nearest integer, which the
    // sum holds in its low bits
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let shifted = x * core::f64::consts::FRAC_2_PI + ROUND;
    let kf = shifted - ROUND;
    let k = shifted.to_bits() as i32;
    let r = (x - kf * C1) - kf * C2;
    let z = r * r;
    let p = ((((S[0] * z + S[1]) * z + S[2]) * z + S[3]) * z + S[4]) * z + S[5];
    let q = ((((C[0] * z + C[1]) * z + C[2]) * z + C[3]) * z + C[4]) * z + C[5];
    by_quadrant(k, r + r * z * p, 1.0 - (0.5 * z - z * z * q))
}

impl Real for f64 {
    #[inline]
    fn lit(x: f64) -> Self {
        x
    }
    #[inline]
    fn as_f64(self) -> f64 {
        self
    }
    #[inline]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
    #[inline]
    fn bounded_sin_cos(self) -> (Self, Self) {
        bounded_sin_cos_f64(self)
    }
}

impl Real for f32 {
    #[inline]
    fn lit(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn as_f64(self) -> f64 {
        self as f64
    }
    #[inline]
    fn is_nan(self) -> bool {
        f32::is_nan(self)
    }
    #[inline]
    fn bounded_sin_cos(self) -> (Self, Self) {
        bounded_sin_cos_f32(self)
    }
}

/// Degrees per radian, for the blocks whose paper gains are in degrees.
pub const DEG_PER_RAD: f64 = 180.0 / core::f64::consts::PI;
/// Pascal per bar, for the blocks whose paper gains are in bar.
pub const PA_PER_BAR: f64 = 1.0e5;

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Every 211th `f32` of `[-1024, 1024]` (about 10 million, every
    /// binade), against `f64`'s `sin`/`cos` of the same value: the largest
    /// absolute error, and for `|x| < 16` the error in ulps of results
    /// above 2^-10 (near a zero of a large argument the reduction's
    /// absolute error dominates any ulp figure).
    #[test]
    fn bounded_sin_cos_is_accurate_over_its_range() {
        let (mut abs, mut ulps) = (0.0f64, 0.0f64);
        let top = BOUNDED_TRIG_RANGE.to_bits();
        for bits in (0..=top).step_by(211).chain([top]) {
            for x in [f32::from_bits(bits), -f32::from_bits(bits)] {
                let (s, c) = bounded_sin_cos_f32(x);
                let (ws, wc) = (x as f64).sin_cos();
                for (got, want) in [(s, ws), (c, wc)] {
                    let e = (got as f64 - want).abs();
                    abs = abs.max(e);
                    if want.abs() > 1.0 / 1024.0 && x.abs() < 16.0 {
                        let ulp = f32::EPSILON as f64 * 2f64.powi(want.abs().log2().floor() as i32);
                        ulps = ulps.max(e / ulp);
                    }
                }
            }
        }
        assert!(abs < 1e-7, "max abs error {abs:e}");
        assert!(ulps < 2.0, "max error {ulps} ulp");
        assert!(abs > 1e-9, "suspiciously exact: {abs:e}");
    }

    /// Against `std`'s `f64` `sin_cos`: every `2^44`th `f64` of `[0, 1024]`
    /// (about 260 000, every binade) and a uniform grid of 2^21 + 1 points
    /// on `[-1024, 1024]` (every quarter turn, at 3 200 points each), both
    /// signs: the largest absolute error, and for `|x| < 16` the error in
    /// ulps of results above 2^-10 (as for `f32`: near a zero of a large
    /// argument the reduction's absolute error dominates any ulp figure).
    /// `std`'s own error (under an ulp) is in these figures. Measured: 1.1e-16
    /// absolute, 1 ulp.
    #[test]
    fn bounded_sin_cos_f64_is_accurate_over_its_range() {
        let (mut abs, mut ulps) = (0.0f64, 0.0f64);
        let range = BOUNDED_TRIG_RANGE as f64;
        let top = range.to_bits();
        let binades = (0..=top).step_by(1 << 44).map(f64::from_bits);
        let grid = (0..=1u32 << 21).map(|i| i as f64 * (range / (1u32 << 21) as f64));
        for x in binades.chain(grid).flat_map(|x| [x, -x]) {
            let (s, c) = bounded_sin_cos_f64(x);
            let (ws, wc) = x.sin_cos();
            for (got, want) in [(s, ws), (c, wc)] {
                let e = (got - want).abs();
                abs = abs.max(e);
                if want.abs() > 1.0 / 1024.0 && x.abs() < 16.0 {
                    let ulp = f64::EPSILON * 2f64.powi(want.abs().log2().floor() as i32);
                    ulps = ulps.max(e / ulp);
                }
            }
        }
        // an ulp of a result in 0.5..1; the reduction adds under 3e-24
        assert!(abs <= f64::EPSILON / 2.0, "max abs error {abs:e}");
        assert!(ulps <= 1.0, "max error {ulps} ulp");
        assert!(abs > 0.0, "suspiciously exact: {abs:e}");
    }

    /// Values of every class: zeros of both signs, subnormals, the
    /// extremes, infinities, NaN, any `f64`, and ordinary magnitudes.
    pub(crate) fn special() -> impl proptest::strategy::Strategy<Value = f64> {
        use proptest::prelude::*;
        prop_oneof![
            Just(0.0),
            Just(-0.0),
            Just(f64::MIN_POSITIVE / 4.0),
            Just(-f64::MIN_POSITIVE / 4.0),
            Just(f64::MAX),
            Just(f64::MIN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(f64::NAN),
            any::<f64>(),
            -2.0f64..2.0,
        ]
    }

    proptest::proptest! {
        /// `periodic_sin_cos` is the bounded evaluation within its range,
        /// bit for bit, and beyond it `std`'s `sin_cos` within the error of
        /// the reduction: `k` turns of `|2 pi - TAU|` (half an ulp of `TAU`
        /// each), the product `k TAU` and the difference rounded (an ulp
        /// of `x` each), and the bounded evaluation's own error.
        #[test]
        fn periodic_sin_cos_is_sin_cos_at_any_angle(
            x in proptest::prop_oneof![-1100.0f64..1100.0, -1e9f64..1e9],
            y in proptest::prop_oneof![-1100.0f32..1100.0, -1e5f32..1e5],
        ) {
            let range = BOUNDED_TRIG_RANGE as f64;
            if x.abs() <= range {
                let (a, b) = (x.periodic_sin_cos(), x.bounded_sin_cos());
                proptest::prop_assert_eq!((a.0.to_bits(), a.1.to_bits()), (b.0.to_bits(), b.1.to_bits()));
            }
            let turns = (x / core::f64::consts::TAU).abs();
            let (s, c) = x.periodic_sin_cos();
            let (ws, wc) = x.sin_cos();
            let bound = turns * 4.5e-16 + 2.0 * f64::EPSILON * x.abs() + 2.3e-16;
            proptest::prop_assert!((s - ws).abs() <= bound && (c - wc).abs() <= bound, "{x}: {s} {c}");
            if y.abs() <= BOUNDED_TRIG_RANGE {
                let (a, b) = (y.periodic_sin_cos(), y.bounded_sin_cos());
                proptest::prop_assert_eq!((a.0.to_bits(), a.1.to_bits()), (b.0.to_bits(), b.1.to_bits()));
            }
            let turns = (y / core::f32::consts::TAU).abs() as f64;
            let (s, c) = y.periodic_sin_cos();
            let (ws, wc) = (y as f64).sin_cos();
            let bound = turns * 2.5e-7 + 2.0 * f32::EPSILON as f64 * y.abs() as f64 + 1e-7;
            proptest::prop_assert!(
                (s as f64 - ws).abs() <= bound && (c as f64 - wc).abs() <= bound,
                "{y}: {s} {c}"
            );
        }
    }

    #[test]
    fn periodic_sin_cos_is_finite_to_its_reach_and_nan_for_non_finite_angles() {
        for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let (s, c) = x.periodic_sin_cos();
            assert!(s.is_nan() && c.is_nan());
            let (s, c) = (x as f32).periodic_sin_cos();
            assert!(s.is_nan() && c.is_nan());
        }
        for x in [2f64.powi(61), -2f64.powi(61), 3.1e18, 1e15] {
            let (s, c) = x.periodic_sin_cos();
            assert!(s.is_finite() && c.is_finite(), "{x}");
        }
        for x in [2f32.powi(32), -2f32.powi(32), 5.6e9, 1e7] {
            let (s, c) = x.periodic_sin_cos();
            assert!(s.is_finite() && c.is_finite(), "{x}");
        }
    }

    proptest::proptest! {
        /// `clamped` gives nalgebra's `RealField::clamp`, bit for bit (NaN
        /// as NaN), whenever `lo <= hi`, at both precisions.
        #[test]
        #[allow(clippy::disallowed_methods)] // the reference
        fn clamped_is_the_clamp_it_replaces(x in special(), a in special(), b in special()) {
            let (lo, hi) = (a.min(b), a.max(b));
            proptest::prop_assume!(lo <= hi);
            let same = |got: f64, want: f64| got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan());
            proptest::prop_assert!(same(x.clamped(lo, hi), nalgebra::RealField::clamp(x, lo, hi)), "{x} in [{lo}, {hi}]");
            let (x, lo, hi) = (x as f32, lo as f32, hi as f32);
            let same = |got: f32, want: f32| got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan());
            proptest::prop_assert!(same(x.clamped(lo, hi), nalgebra::RealField::clamp(x, lo, hi)), "{x} in [{lo}, {hi}]");
        }
    }

    #[test]
    fn beyond_the_range_is_nan() {
        for x in [
            1024.001f32,
            -2000.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ] {
            let (s, c) = bounded_sin_cos_f32(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
        let (s, c) = bounded_sin_cos_f32(BOUNDED_TRIG_RANGE);
        assert!((s as f64 - 1024f64.sin()).abs() < 1e-7 && (c as f64 - 1024f64.cos()).abs() < 1e-7);
        let top = BOUNDED_TRIG_RANGE as f64;
        for x in [
            f64::from_bits(top.to_bits() + 1),
            -2000.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            let (s, c) = bounded_sin_cos_f64(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
        let (s, c) = bounded_sin_cos_f64(top);
        assert!((s - top.sin()).abs() <= f64::EPSILON && (c - top.cos()).abs() <= f64::EPSILON);
        // each precision's Real::bounded_sin_cos is its bounded function
        assert_eq!(1.3f64.bounded_sin_cos(), bounded_sin_cos_f64(1.3));
        assert_eq!(1.3f32.bounded_sin_cos(), bounded_sin_cos_f32(1.3));
    }
}
