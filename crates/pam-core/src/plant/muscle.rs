//! Muscle models: static force and inner volume as functions of gauge
//! pressure and contraction.
//!
//! Contraction is `q = (L0 - L) / L0` (dimensionless, 0 at rest length).
//! Models sit behind [`MuscleModel`] so that other models (Caldwell's
//! braided-muscle model of seed 002, models with hysteresis state) plug in
//! beside the DMSP-20 one without touching the rig.

use crate::error::{in_range, positive, Error};
use crate::real::{Real, PA_PER_BAR};

/// A pneumatic muscle's static characteristic.
pub trait MuscleModel<T: Real> {
    /// Pulling force (N, >= 0) at gauge pressure `pressure` (Pa) and
    /// contraction `q`.
    fn force(&self, pressure: T, q: T) -> T;
    /// Inner volume (m^3) at contraction `q`.
    fn volume(&self, q: T) -> T;
    /// Derivative of the inner volume with respect to contraction, dV/dq (m^3).
    fn volume_slope(&self, q: T) -> T;
    /// Active (rest) length `L0` (m).
    fn rest_length(&self) -> T;
}

/// A muscle whose static force is affine in its pressure wherever it pulls,
/// `F = a(h) p + b(h)` (seed 003 section 1; seed 000 eq. 2-3 has this form
/// with `a = D1 + D2 q + D3 q^2`, `b = phi(q)`): what the torque-to-pressure
/// inversion of a muscle joint needs.
pub trait AffineMuscle<T: Real>: MuscleModel<T> {
    /// `a(h)`: force per gauge pressure (N/Pa) at contraction `q`.
    fn force_gain(&self, q: T) -> T;
    /// `b(h)`: the force at zero gauge pressure before the clamp at zero (N).
    fn force_offset(&self, q: T) -> T;
}

/// Coefficients of seed 000 eq. (2)-(3):
/// `F = (D1 + D2 q + D3 q^2) P + phi(q)`, `phi(q) = a + b q + c q^2 + d q^3 + e q^4`,
/// with `P` in bar and `F` in N.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ForceCoefficients {
    /// `[D1, D2, D3]` (N/bar).
    pub d: [f64; 3],
    /// `[a, b, c, d, e]` (N).
    pub phi: [f64; 5],
}

/// Eq. (2)-(3) fitted by least squares to the measured DMSP-20-300 force
/// map (Martens & Boblan 2017, Appendix A1; the project's shared
/// `data/dmsp20_300_force_map.csv`)
/// on its 60 points with force > 0. RMS error 3.0 N, max 8.5 N. Re-derived
/// by `scripts/fit_force_map.py`, which `tests/test_force_fit.py` re-runs.
/// Valid for `0 <= q <= 0.20`.
pub const DMSP20_FORCE: ForceCoefficients = ForceCoefficients {
    d: [261.963_514_7, -990.589_578_3, 633.092_947_1],
    phi: [
        -112.239_574_3,
        -7_115.071_923,
        85_057.440_2,
        -394_453.969_3,
        588_125.678_6,
    ],
};

/// Braid geometry of a McKibben muscle (Chou & Hannaford 1996):
/// `L = b cos(theta)`, `D = b sin(theta) / (n pi)`,
/// `V = b^3 sin^2(theta) cos(theta) / (4 pi n^2)`, with thread length `b`,
/// `n` turns, and `cos(theta) = (1 - q) cos(theta0)` as the muscle contracts.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct BraidGeometry<T> {
    /// `b^3 / (4 pi n^2)` (m^3), the constant factor of the volume.
    scale: T,
    cos_angle0: T,
    rest_length: T,
}

impl<T: Real> BraidGeometry<T> {
    /// From rest length `L0` (m), rest diameter `D0` (m) and rest braid
    /// angle `theta0` (rad, from the muscle axis).
    pub fn new(rest_length: T, rest_diameter: T, braid_angle: T) -> Result<Self, Error> {
        positive("rest_length", rest_length)?;
        positive("rest_diameter", rest_diameter)?;
        in_range("braid_angle", braid_angle, T::lit(0.01), T::lit(1.5))?;
        let b = rest_length / braid_angle.cos();
        let turns = b * braid_angle.sin() / (T::pi() * rest_diameter);
        Ok(Self {
            scale: b * b * b / (T::lit(4.0) * T::pi() * turns * turns),
            cos_angle0: braid_angle.cos(),
            rest_length,
        })
    }

    /// Volume (m^3) at contraction `q`.
    pub fn volume(&self, q: T) -> T {
        let c = (T::one() - q) * self.cos_angle0;
        self.scale * (T::one() - c * c) * c
    }

    /// dV/dq (m^3): `-cos(theta0) b^3 (1 - 3 cos^2 theta) / (4 pi n^2)`.
    pub fn volume_slope(&self, q: T) -> T {
        let c = (T::one() - q) * self.cos_angle0;
        -self.cos_angle0 * self.scale * (T::one() - T::lit(3.0) * c * c)
    }
}

/// Festo DMSP-20 muscle: force by seed 000 eq. (2)-(3), volume by the braid
/// model.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Dmsp20<T> {
    d: [T; 3],
    phi: [T; 5],
    braid: BraidGeometry<T>,
}

/// DMSP-20 rest diameter (m): the "20" of its type name.
pub const DMSP20_REST_DIAMETER: f64 = 0.020;
/// DMSP-20 rest braid angle (deg), chosen so that the braid model gives
/// about 63 cm^3 at q = 0 and 112 cm^3 at q = 0.2 for 200 mm (gap fill, docs/model.md).
pub const DMSP20_BRAID_ANGLE_DEG: f64 = 28.5;

/// Contraction range the force polynomial is evaluated on; outside it `q`
/// is clamped. The fitted points (force > 0) reach q = 0.20, so 0.20..0.25
/// (Festo allows up to 25 %) is extrapolation.
pub const FORCE_FIT_CONTRACTION_MAX: f64 = 0.25;

impl<T: Real> Dmsp20<T> {
    /// A DMSP-20 of active length `rest_length` (m) with the fitted force
    /// coefficients, 20 mm diameter and a 28.5 deg rest braid angle (gap fill, docs/model.md:
    /// about 63 cm^3 at q = 0 and 112 cm^3 at q = 0.2 for 200 mm).
    pub fn new(rest_length: T) -> Result<Self, Error> {
        Self::with_coefficients(
            rest_length,
            &DMSP20_FORCE,
            BraidGeometry::new(
                rest_length,
                T::lit(DMSP20_REST_DIAMETER),
                T::lit(DMSP20_BRAID_ANGLE_DEG.to_radians()),
            )?,
        )
    }

    /// A muscle with custom force coefficients and braid geometry.
    pub fn with_coefficients(
        rest_length: T,
        coefficients: &ForceCoefficients,
        braid: BraidGeometry<T>,
    ) -> Result<Self, Error> {
        positive("rest_length", rest_length)?;
        if coefficients
            .d
            .iter()
            .chain(coefficients.phi.iter())
            .any(|c| !c.is_finite())
        {
            return Err(Error::NonFinite("coefficients"));
        }
        let [d1, d2, d3] = coefficients.d;
        let [a, b, c, d, e] = coefficients.phi;
        Ok(Self {
            d: [T::lit(d1), T::lit(d2), T::lit(d3)],
            phi: [T::lit(a), T::lit(b), T::lit(c), T::lit(d), T::lit(e)],
            braid,
        })
    }
}

impl<T: Real> MuscleModel<T> for Dmsp20<T> {
    /// Seed 000 eq. (2)-(3), pressure converted to bar once here. Negative
    /// gauge pressure counts as zero; `q` is clamped to
    /// `[0, FORCE_FIT_CONTRACTION_MAX]`; the result is clamped at >= 0
    /// because a muscle cannot push.
    fn force(&self, pressure: T, q: T) -> T {
        let q = q.clamped(T::zero(), T::lit(FORCE_FIT_CONTRACTION_MAX));
        let p_bar = pressure.max(T::zero()) / T::lit(PA_PER_BAR);
        let [d1, d2, d3] = self.d;
        let [a, b, c, d, e] = self.phi;
        let gain = d1 + q * (d2 + q * d3);
        let phi = a + q * (b + q * (c + q * (d + q * e)));
        (gain * p_bar + phi).max(T::zero())
    }
    fn volume(&self, q: T) -> T {
        self.braid.volume(q)
    }
    fn volume_slope(&self, q: T) -> T {
        self.braid.volume_slope(q)
    }
    fn rest_length(&self) -> T {
        self.braid.rest_length
    }
}

/// Seed 000 eq. (2)-(3) read as `F = a(q) p + b(q)`, `q` clamped as in
/// [`MuscleModel::force`].
impl<T: Real> AffineMuscle<T> for Dmsp20<T> {
    fn force_gain(&self, q: T) -> T {
        let q = q.clamped(T::zero(), T::lit(FORCE_FIT_CONTRACTION_MAX));
        let [d1, d2, d3] = self.d;
        (d1 + q * (d2 + q * d3)) / T::lit(PA_PER_BAR)
    }
    fn force_offset(&self, q: T) -> T {
        let q = q.clamped(T::zero(), T::lit(FORCE_FIT_CONTRACTION_MAX));
        let [a, b, c, d, e] = self.phi;
        a + q * (b + q * (c + q * (d + q * e)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn volume_matches_spec_check_values() {
        let m = Dmsp20::<f64>::new(0.2).unwrap();
        assert!((m.volume(0.0) * 1e6 - 63.0).abs() < 1.0);
        assert!((m.volume(0.2) * 1e6 - 112.0).abs() < 1.0);
    }

    #[test]
    fn force_is_never_negative_and_grows_with_pressure() {
        let m = Dmsp20::<f32>::new(0.2).unwrap();
        assert_eq!(m.force(0.0, 0.15), 0.0);
        assert!(m.force(6e5, 0.05) > m.force(3e5, 0.05));
        assert_eq!(m.force(-1e5, 0.0), 0.0);
    }

    proptest! {
        #[test]
        fn volume_slope_is_the_derivative(q in 0.0f64..0.25) {
            let m = Dmsp20::<f64>::new(0.2).unwrap();
            let h = 1e-6;
            let fd = (m.volume(q + h) - m.volume(q - h)) / (2.0 * h);
            prop_assert!((fd - m.volume_slope(q)).abs() < 1e-9);
        }

        #[test]
        fn f32_force_tracks_f64(p in 0.0f64..6e5, q in 0.0f64..0.2) {
            let a = Dmsp20::<f64>::new(0.2).unwrap().force(p, q);
            let b = Dmsp20::<f32>::new(0.2).unwrap().force(p as f32, q as f32) as f64;
            prop_assert!((a - b).abs() < 0.05 + 1e-4 * a);
        }
    }
}
