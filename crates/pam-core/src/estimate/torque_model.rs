//! A muscle joint's torque model calibrated on the joint: seed 003's
//! "locally calibrated" model (Kastner et al., section 1 and Fig. 2: the
//! torque `Q = A(q) p1 - B(q) p2 + C(q)` "can be calculated from the single
//! muscle characteristics or identified pointwise on the real system").
//!
//! In this crate's names `Q = A(q) p_down - B(q) p_up + C(q)` (gauge Pa, N m,
//! `+q`), as [`MuscleJoint::torque_coefficients`] gives it from the muscle
//! model. The calibration identifies `A, B, C` at `K` angles evenly spread
//! over `min..max` from samples `(q, p_up, p_down, Q)`: at grid angle `q_k`
//! a local-linear weighted least-squares fit over the samples within one
//! grid spacing `h`, each weighted by the hat function `1 - |q - q_k| / h`,
//! of `Q = (A + A' d) p_down - (B + B' d) p_up + (C + C' d)` with
//! `d = q - q_k`; `A, B, C` are the fit's values at `d = 0` (a local
//! average of `A, B, C` alone would be biased where they curve, at the ends
//! of the range most). Between the grid angles the coefficients are
//! interpolated linearly, outside they are held. The samples must vary the pressures at each grid angle (several
//! co-contraction levels): a 3-parameter fit needs three independent
//! pressure pairs, and only where the muscles pull (a slack muscle's force
//! is clamped at zero and is not affine).
//!
//! [`MuscleJoint::torque_coefficients`]: crate::plant::actuator::MuscleJoint::torque_coefficients

use crate::error::{finite, Error};
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// One calibration sample.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct TorqueSample<T> {
    /// Joint angle (rad).
    pub angle: T,
    /// Gauge pressure of the `up` muscle (Pa).
    pub pressure_up: T,
    /// Gauge pressure of the `down` muscle (Pa).
    pub pressure_down: T,
    /// The joint torque there (N m, `+q`), measured or inferred.
    pub torque: T,
}

/// `A, B, C` at `K` grid angles (module docs).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CalibratedTorque<T, const K: usize> {
    min: T,
    max: T,
    coefficients: [(T, T, T); K],
}

impl<T: Real, const K: usize> CalibratedTorque<T, K> {
    /// Fits the model on `min..max` (rad, `K >= 2` grid angles) to
    /// `samples`. `Inconsistent("samples")` when a grid angle's samples do
    /// not determine its three coefficients (too few, or all at one
    /// pressure pair); `OutOfRange("min")` for `min >= max` or `K < 2`.
    pub fn fit(
        min: T,
        max: T,
        samples: impl IntoIterator<Item = TorqueSample<T>>,
    ) -> Result<Self, Error> {
        finite("min", min)?;
        finite("max", max)?;
        if min >= max || K < 2 {
            return Err(Error::OutOfRange("min"));
        }
        let h = (max - min) / T::lit((K - 1) as f64);
        let mut normal = [SMatrix::<T, 6, 6>::zeros(); K];
        let mut rhs = [SVector::<T, 6>::zeros(); K];
        let mut weights = [T::zero(); K];
        // pressures in bar and the angle offset in grid spacings keep the
        // normal equations well scaled
        let bar = T::lit(crate::real::PA_PER_BAR);
        for s in samples {
            if !(s.angle.is_finite()
                && s.pressure_up.is_finite()
                && s.pressure_down.is_finite()
                && s.torque.is_finite())
            {
                continue;
            }
            let (pd, pu) = (s.pressure_down / bar, -s.pressure_up / bar);
            for (k, ((n, r), w)) in normal
                .iter_mut()
                .zip(rhs.iter_mut())
                .zip(weights.iter_mut())
                .enumerate()
            {
                let d = (s.angle - (min + h * T::lit(k as f64))) / h;
                let weight = T::one() - d.abs();
                if weight > T::zero() {
                    let phi = SVector::<T, 6>::from([pd, pu, T::one(), pd * d, pu * d, d]);
                    *n += phi * phi.transpose() * weight;
                    *r += phi * (s.torque * weight);
                    *w += weight;
                }
            }
        }
        let mut coefficients = [(T::zero(), T::zero(), T::zero()); K];
        for (((out, n), r), &w) in coefficients
            .iter_mut()
            .zip(normal.iter())
            .zip(rhs.iter())
            .zip(weights.iter())
        {
            if w <= T::zero() {
                return Err(Error::Inconsistent("samples"));
            }
            // a pivot far below the matrix's scale: the pressures did not vary
            let scale = n.trace();
            let theta = n
                .cholesky()
                .filter(|c| {
                    c.l_dirty()
                        .diagonal()
                        .iter()
                        .all(|d| *d * *d > T::lit(1e-9) * scale)
                })
                .map(|c| c.solve(r))
                .ok_or(Error::Inconsistent("samples"))?;
            let [a, b, c, _, _, _]: [T; 6] = theta.into();
            *out = (a / bar, b / bar, c);
        }
        Ok(Self {
            min,
            max,
            coefficients,
        })
    }

    /// `(A, B, C)` at `angle` (A and B in N m/Pa, C in N m): linear
    /// between the grid angles, held outside.
    pub fn coefficients(&self, angle: T) -> (T, T, T) {
        let h = (self.max - self.min) / T::lit((K - 1) as f64);
        let x = ((angle.clamped(self.min, self.max) - self.min) / h).max(T::zero());
        let last = K.saturating_sub(1);
        let i = (x.floor().as_f64() as usize).min(last.saturating_sub(1));
        let f = x - T::lit(i as f64);
        let at = |k: usize| {
            self.coefficients
                .get(k)
                .copied()
                .unwrap_or((T::zero(), T::zero(), T::zero()))
        };
        let (a0, b0, c0) = at(i);
        let (a1, b1, c1) = at(i + 1);
        (a0 + (a1 - a0) * f, b0 + (b1 - b0) * f, c0 + (c1 - c0) * f)
    }

    /// The calibrated torque (N m) at `angle` and gauge pressures (Pa).
    pub fn torque(&self, angle: T, pressure_up: T, pressure_down: T) -> T {
        let (a, b, c) = self.coefficients(angle);
        a * pressure_down - b * pressure_up + c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::actuator::allocate;
    use crate::presets::seed003::seed003_muscle;

    #[test]
    fn the_calibration_recovers_an_affine_plant() {
        // samples of the nominal model itself at three co-contraction
        // levels: the fit reproduces A, B, C at the grid angles, and the
        // interpolation between them is close
        let j = seed003_muscle::<f64>(0.2, 0.03).unwrap();
        let mut samples = Vec::new();
        for k in 0..=200 {
            let q = -0.6 + 1.2 * k as f64 / 200.0;
            for (mean, dp) in [(2e5, -0.4e5), (3e5, 0.3e5), (4e5, 0.1e5), (3.5e5, -0.8e5)] {
                let (a, b, c) = j.torque_coefficients(q);
                let (pu, pd) = (mean - dp, mean + dp);
                samples.push(TorqueSample {
                    angle: q,
                    pressure_up: pu,
                    pressure_down: pd,
                    torque: a * pd - b * pu + c,
                });
            }
        }
        let model = CalibratedTorque::<f64, 13>::fit(-0.6, 0.6, samples).unwrap();
        for q in [-0.6, -0.1, 0.0, 0.3, 0.6] {
            let (a, b, c) = j.torque_coefficients(q);
            let (fa, fb, fc) = model.coefficients(q);
            // the coefficients are polynomials in q: the hat-weighted fit
            // is close, not exact, between the samples' angles
            assert!(
                (fa - a).abs() < 2e-3 * a.abs() && (fb - b).abs() < 2e-3 * b.abs(),
                "{q}: {fa} {a}, {fb} {b}"
            );
            assert!((fc - c).abs() < 0.05, "{q}: {fc} {c}");
        }
        let got = model.torque(0.25, 2.5e5, 3.4e5);
        let (a, b, c) = j.torque_coefficients(0.25);
        // between grid angles: linear interpolation of curved
        // coefficients, within 0.5 % of the muscles' torques
        let exact = a * 3.4e5 - b * 2.5e5 + c;
        let scale = a * 3.4e5 + b * 2.5e5;
        assert!((got - exact).abs() < 5e-3 * scale, "{got} vs {exact}");
        // the calibrated model serves the allocation
        let x = allocate(model.coefficients(0.25), 5.0, 3e5, 6e5);
        assert!((model.torque(0.25, x.pressures.up, x.pressures.down) - 5.0).abs() < 1e-9);
    }

    #[test]
    fn one_pressure_pair_per_angle_does_not_determine_the_model() {
        let samples = (0..100).map(|k| TorqueSample {
            angle: -0.5 + k as f64 * 0.01,
            pressure_up: 3e5,
            pressure_down: 3e5,
            torque: 1.0,
        });
        assert_eq!(
            CalibratedTorque::<f64, 5>::fit(-0.5, 0.5, samples).err(),
            Some(Error::Inconsistent("samples"))
        );
        assert_eq!(
            CalibratedTorque::<f64, 5>::fit(0.5, 0.5, core::iter::empty()).err(),
            Some(Error::OutOfRange("min"))
        );
    }
}
