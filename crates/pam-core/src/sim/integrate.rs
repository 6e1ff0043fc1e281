//! Continuous plants and their integrators: fixed-step RK4, and the
//! Dormand-Prince 5(4) pair whose embedded error estimate sizes the step.

use crate::pipeline::finite_all;
use crate::real::Real;
use core::ops::{Add, Mul};
use nalgebra::SMatrix;

/// A continuous-time plant: its state moves by `x' = f(x, u)`.
pub trait Plant<T: Real> {
    /// The state (a vector, or a matrix of per-joint columns): anything
    /// that adds and scales like a vector, which is all RK4 needs.
    type State: Copy + Add<Output = Self::State> + Mul<T, Output = Self::State>;
    /// What the plant is driven with (held constant over a step).
    type Input: Copy;
    /// State derivative `x' = f(x, u)`.
    fn derivatives(&self, state: &Self::State, input: &Self::Input) -> Self::State;
    /// Sets in `state` the components that have a closed form while the
    /// input is held and depend on no other component: their values `t`
    /// seconds after `from`; true when there are any. The default has
    /// none. The rig's valve spools, a first-order lag toward the held
    /// command, have one; [`dopri5_step`] then carries them exactly
    /// through every stage, and their error estimate is zero, so that
    /// the fastest and most linear part of the plant no longer sizes the
    /// steps. RK4 ignores it.
    fn closed_form(
        &self,
        _from: &Self::State,
        _input: &Self::Input,
        _t: T,
        _state: &mut Self::State,
    ) -> bool {
        false
    }
}

/// The largest `dt / tau` at which RK4 integrates a first-order lag of
/// time constant `tau` stably: its stability interval on the negative real
/// axis ends at `dt / tau = 2.785` (Hairer & Wanner, *Solving Ordinary
/// Differential Equations II*, section IV.2, the stability domain of the
/// classical 4th-order method); 2.5 keeps a margin. A plant faster than
/// this at its `plant_dt` diverges to NaN within a few steps.
pub const RK4_STABLE_STEP: f64 = 2.5;

/// One classical fourth-order Runge-Kutta step of `dt` seconds with the
/// input held (zero-order hold):
/// `x+ = x + dt/6 (k1 + 2 k2 + 2 k3 + k4)`.
pub fn rk4_step<T: Real, P: Plant<T>>(
    plant: &P,
    state: &P::State,
    input: &P::Input,
    dt: T,
) -> P::State {
    let half = dt * T::lit(0.5);
    let x = *state;
    let k1 = plant.derivatives(&x, input);
    let k2 = plant.derivatives(&(x + k1 * half), input);
    let k3 = plant.derivatives(&(x + k2 * half), input);
    let k4 = plant.derivatives(&(x + k3 * dt), input);
    x + (k1 + (k2 + k3) * T::lit(2.0) + k4) * (dt / T::lit(6.0))
}

/// A state whose integration error is measured component by component.
pub trait ErrorNorm<T> {
    /// `max_i |e_i| / (tol (1 + max(|a_i|, |b_i|)))` for the error
    /// estimate `self` of a step from `a` to `b`: each component is held to
    /// `tol` absolute below magnitude 1 and `tol` relative above (Hairer,
    /// Norsett & Wanner, *Solving Ordinary Differential Equations I*,
    /// section II.4, eq. (4.10) with `Atol = Rtol = tol`, in the max norm).
    /// A step is accepted at `<= 1`; NaN if any component is.
    fn scaled_error(&self, a: &Self, b: &Self, tol: T) -> T;
}

impl<T: Real, const R: usize, const C: usize> ErrorNorm<T> for SMatrix<T, R, C> {
    fn scaled_error(&self, a: &Self, b: &Self, tol: T) -> T {
        let mut worst = T::zero();
        for ((e, a), b) in self.iter().zip(a.iter()).zip(b.iter()) {
            let ratio = e.abs() / (tol * (T::one() + a.abs().max(b.abs())));
            if ratio.is_nan() {
                return ratio;
            }
            worst = worst.max(ratio);
        }
        worst
    }
}

/// The Dormand-Prince 5(4) tableau (Dormand & Prince, *A family of
/// embedded Runge-Kutta formulae*, J. Comp. Appl. Math. 6, 1980, table 2;
/// Hairer, Norsett & Wanner, *Solving ODEs I*, table II.5.2): the stage
/// coefficients `a_ij`; the last row is also the fifth-order solution's
/// weights (its stage is the new state, first same as last).
mod dp {
    pub const A21: f64 = 1.0 / 5.0;
    pub const A31: f64 = 3.0 / 40.0;
    pub const A32: f64 = 9.0 / 40.0;
    pub const A41: f64 = 44.0 / 45.0;
    pub const A42: f64 = -56.0 / 15.0;
    pub const A43: f64 = 32.0 / 9.0;
    pub const A51: f64 = 19372.0 / 6561.0;
    pub const A52: f64 = -25360.0 / 2187.0;
    pub const A53: f64 = 64448.0 / 6561.0;
    pub const A54: f64 = -212.0 / 729.0;
    pub const A61: f64 = 9017.0 / 3168.0;
    pub const A62: f64 = -355.0 / 33.0;
    pub const A63: f64 = 46732.0 / 5247.0;
    pub const A64: f64 = 49.0 / 176.0;
    pub const A65: f64 = -5103.0 / 18656.0;
    /// The stages' times as fractions of the step, `c_i = sum_j a_ij`
    /// (`c_6 = c_7 = 1`).
    pub const C2: f64 = 1.0 / 5.0;
    pub const C3: f64 = 3.0 / 10.0;
    pub const C4: f64 = 4.0 / 5.0;
    pub const C5: f64 = 8.0 / 9.0;
    pub const B1: f64 = 35.0 / 384.0;
    pub const B3: f64 = 500.0 / 1113.0;
    pub const B4: f64 = 125.0 / 192.0;
    pub const B5: f64 = -2187.0 / 6784.0;
    pub const B6: f64 = 11.0 / 84.0;
    /// The fifth-order weights minus the embedded fourth-order ones (same
    /// source): the local error estimate of a step (`E2 = 0`).
    pub const E1: f64 = 71.0 / 57600.0;
    pub const E3: f64 = -71.0 / 16695.0;
    pub const E4: f64 = 71.0 / 1920.0;
    pub const E5: f64 = -17253.0 / 339200.0;
    pub const E6: f64 = 22.0 / 525.0;
    pub const E7: f64 = -1.0 / 40.0;
}

/// One Dormand-Prince 5(4) step.
pub struct Dopri5Step<S> {
    /// The fifth-order state at the step's end (local extrapolation).
    pub state: S,
    /// The estimate of its local error: the difference to the embedded
    /// fourth-order solution.
    pub error: S,
    /// The derivatives at the step's end, with the same input: the next
    /// step's first stage (first same as last, FSAL).
    pub rate: S,
}

/// One Dormand-Prince 5(4) step of `dt` seconds with the input held, from
/// `state` whose derivatives are `rate` (the last step's
/// [`Dopri5Step::rate`], or evaluated afresh when the input changed): six
/// evaluations of the derivatives, the last one at the new state. The
/// plant's [`Plant::closed_form`] components are set exactly at each
/// stage's time and at the end, and the error estimate is zero there:
/// the other components are integrated with those as known functions of
/// time, which keeps the pair's order.
pub fn dopri5_step<T: Real, P: Plant<T>>(
    plant: &P,
    state: &P::State,
    rate: &P::State,
    input: &P::Input,
    dt: T,
) -> Dopri5Step<P::State> {
    let w = |c: f64| dt * T::lit(c);
    let x = *state;
    let stage = |mut y: P::State, c: f64| {
        plant.closed_form(&x, input, w(c), &mut y);
        plant.derivatives(&y, input)
    };
    let k1 = *rate;
    let k2 = stage(x + k1 * w(dp::A21), dp::C2);
    let k3 = stage(x + k1 * w(dp::A31) + k2 * w(dp::A32), dp::C3);
    let k4 = stage(
        x + k1 * w(dp::A41) + k2 * w(dp::A42) + k3 * w(dp::A43),
        dp::C4,
    );
    let k5 = stage(
        x + k1 * w(dp::A51) + k2 * w(dp::A52) + k3 * w(dp::A53) + k4 * w(dp::A54),
        dp::C5,
    );
    let k6 = stage(
        x + k1 * w(dp::A61) + k2 * w(dp::A62) + k3 * w(dp::A63) + k4 * w(dp::A64) + k5 * w(dp::A65),
        1.0,
    );
    let mut high =
        x + k1 * w(dp::B1) + k3 * w(dp::B3) + k4 * w(dp::B4) + k5 * w(dp::B5) + k6 * w(dp::B6);
    let error = |k7: P::State| {
        k1 * w(dp::E1)
            + k3 * w(dp::E3)
            + k4 * w(dp::E4)
            + k5 * w(dp::E5)
            + k6 * w(dp::E6)
            + k7 * w(dp::E7)
    };
    let mut low = high;
    if plant.closed_form(&x, input, dt, &mut high) {
        // the embedded solution with the same exact components: the
        // error estimate is zero on them
        let k7 = plant.derivatives(&high, input);
        low = low + error(k7) * T::lit(-1.0);
        plant.closed_form(&x, input, dt, &mut low);
        return Dopri5Step {
            state: high,
            error: high + low * T::lit(-1.0),
            rate: k7,
        };
    }
    let k7 = plant.derivatives(&high, input);
    Dopri5Step {
        state: high,
        error: error(k7),
        rate: k7,
    }
}

/// Where a quantity first changes sign within a step, as a fraction
/// `theta` of the step in `(0, 1)`: the first sign change of its cubic
/// Hermite interpolant through `from` (`p0`) and `to` (`p1`) with slopes
/// `from_slope` (`m0`) and `to_slope` (`m1`) per unit `theta` (the rate
/// times the step),
/// `p(theta) = (2t^3 - 3t^2 + 1) p0 + (t^3 - 2t^2 + t) m0 + (3t^2 - 2t^3) p1 + (t^3 - t^2) m1`
/// (Hairer, Norsett & Wanner, *Solving ODEs I*, section II.6, Hermite
/// interpolation; third-order accurate in the step). The cubic is
/// monotone between its stationary points (the roots of `p'`, a
/// quadratic), so the first of those pieces whose ends have strictly
/// opposite signs holds the first sign change, found by 24 bisections (to
/// 6e-8 of the step): a quantity that goes through zero and back within
/// one step is seen, as long as its cubic does. `None` when the cubic
/// keeps its sign, or for non-finite arguments.
pub fn sign_change_within<T: Real>(from: T, from_slope: T, to: T, to_slope: T) -> Option<T> {
    if !finite_all([from, from_slope, to, to_slope]) {
        return None;
    }
    let (two, three) = (T::lit(2.0), T::lit(3.0));
    // p = a t^3 + b t^2 + m0 t + p0
    let a = two * (from - to) + from_slope + to_slope;
    let b = three * (to - from) - two * from_slope - to_slope;
    let at = |t: T| ((a * t + b) * t + from_slope) * t + from;
    // p' = 3 a t^2 + 2 b t + m0: its roots in (0, 1), in order
    let (mut first, mut second) = (T::one(), T::one());
    if a != T::zero() {
        let discriminant = b * b - three * a * from_slope;
        if discriminant > T::zero() {
            let root = discriminant.sqrt();
            let (r1, r2) = ((-b - root) / (three * a), (-b + root) / (three * a));
            (first, second) = (r1.min(r2), r1.max(r2));
        }
    } else if b != T::zero() {
        first = -from_slope / (two * b);
    }
    let inside = |t: T| {
        if t > T::zero() && t < T::one() {
            t
        } else {
            T::one()
        }
    };
    let (first, second) = (
        inside(first).min(inside(second)),
        inside(first).max(inside(second)),
    );
    let mut low = T::zero();
    for high in [first, second, T::one()] {
        let (p_low, p_high) = (at(low), at(high));
        if p_low * p_high < T::zero() {
            let (mut low, mut high) = (low, high);
            for _ in 0..24 {
                let mid = (low + high) * T::lit(0.5);
                if (at(mid) < T::zero()) == (p_low < T::zero()) {
                    low = mid;
                } else {
                    high = mid;
                }
            }
            return Some((low + high) * T::lit(0.5));
        }
        low = high;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    struct Decay;
    impl Plant<f64> for Decay {
        type State = SVector<f64, 1>;
        type Input = f64;
        fn derivatives(&self, x: &SVector<f64, 1>, rate: &f64) -> SVector<f64, 1> {
            x * -*rate
        }
    }

    #[test]
    fn rk4_is_fourth_order() {
        let err = |dt: f64| {
            let mut x = SVector::<f64, 1>::new(1.0);
            let n = (1.0 / dt).round() as usize;
            for _ in 0..n {
                x = rk4_step(&Decay, &x, &1.0, dt);
            }
            (x[0] - (-1.0f64).exp()).abs()
        };
        let ratio = err(0.1) / err(0.05);
        assert!((ratio - 16.0).abs() < 1.0, "{ratio}");
    }

    #[test]
    fn dopri5_is_fifth_order_and_its_estimate_fourth() {
        let run = |dt: f64| {
            let (mut x, mut estimate) = (SVector::<f64, 1>::new(1.0), 0.0f64);
            let n = (1.0 / dt).round() as usize;
            for _ in 0..n {
                let rate = Decay.derivatives(&x, &1.0);
                let step = dopri5_step(&Decay, &x, &rate, &1.0, dt);
                estimate = estimate.max(step.error[0].abs());
                assert_eq!(step.rate, Decay.derivatives(&step.state, &1.0));
                x = step.state;
            }
            ((x[0] - (-1.0f64).exp()).abs(), estimate)
        };
        let ((e1, est1), (e2, est2)) = (run(0.1), run(0.05));
        // global error 5th order (h^5), local estimate of the embedded
        // 4th-order solution's error h^5 too
        let order = |a: f64, b: f64| (a / b).log2();
        assert!((order(e1, e2) - 5.0).abs() < 0.3, "{}", order(e1, e2));
        assert!(
            (order(est1, est2) - 5.0).abs() < 0.3,
            "{}",
            order(est1, est2)
        );
        assert!(e1 < est1);
    }

    /// `s' = (c - s) / tau` (a lag toward the held input `c`, with a
    /// closed form) driving `y' = s`.
    struct Lag {
        exact: bool,
    }
    const TAU: f64 = 2.5e-3;
    impl Plant<f64> for Lag {
        type State = SVector<f64, 2>;
        type Input = f64;
        fn derivatives(&self, x: &SVector<f64, 2>, c: &f64) -> SVector<f64, 2> {
            SVector::<f64, 2>::new(x[1], (c - x[1]) / TAU)
        }
        fn closed_form(&self, from: &Self::State, c: &f64, t: f64, x: &mut Self::State) -> bool {
            if self.exact {
                x[1] = c + (from[1] - c) * (-t / TAU).exp();
            }
            self.exact
        }
    }

    /// `y(t) = y0 + c t + (s0 - c) tau (1 - e^(-t/tau))`, `s(t)` the lag's.
    fn lag_solution(y0: f64, s0: f64, c: f64, t: f64) -> SVector<f64, 2> {
        let decay = (-t / TAU).exp();
        SVector::<f64, 2>::new(
            y0 + c * t + (s0 - c) * TAU * (1.0 - decay),
            c + (s0 - c) * decay,
        )
    }

    #[test]
    fn closed_form_components_are_exact_with_no_error_and_the_rest_keeps_fifth_order() {
        let (x0, c) = (SVector::<f64, 2>::new(0.1, -0.4), 0.7);
        let step = |plant: &Lag, dt: f64| {
            let rate = plant.derivatives(&x0, &c);
            dopri5_step(plant, &x0, &rate, &c, dt)
        };
        let exact = Lag { exact: true };
        for dt in [1e-4, 1e-3, 5e-3] {
            let s = step(&exact, dt);
            let want = lag_solution(x0[0], x0[1], c, dt);
            assert_eq!(s.state[1], want[1], "the closed form, bit for bit");
            assert_eq!(s.error[1], 0.0);
            assert_eq!(
                s.rate,
                exact.derivatives(&s.state, &c),
                "FSAL at the exact state"
            );
            assert!(s.error[0] != 0.0);
        }
        // local error of y: O(dt^6) with the exact lag as its input
        let local =
            |dt: f64| (step(&exact, dt).state[0] - lag_solution(x0[0], x0[1], c, dt)[0]).abs();
        let order = (local(2e-3) / local(1e-3)).log2();
        assert!((order - 6.0).abs() < 0.5, "local order {order}");
        // ... and far smaller than the numeric lag's at a step past its time constant
        let numeric = (step(&Lag { exact: false }, 5e-3).state[0]
            - lag_solution(x0[0], x0[1], c, 5e-3)[0])
            .abs();
        assert!(local(5e-3) < numeric / 10.0, "{} vs {numeric}", local(5e-3));
    }

    #[test]
    fn a_sign_change_is_found_where_the_cubic_crosses_zero() {
        // v(t) = cos(t) over [1, 2] crosses zero at pi/2; the cubic
        // Hermite through the ends is within 1e-3 of it
        let (t0, h) = (1.0f64, 1.0);
        let theta = sign_change_within(t0.cos(), -t0.sin() * h, 2.0f64.cos(), -2.0f64.sin() * h);
        let root = t0 + theta.map_or(f64::NAN, |th| th * h);
        assert!((root - core::f64::consts::FRAC_PI_2).abs() < 1e-3, "{root}");
        // a cubic the interpolant reproduces exactly: v = (theta - 0.3)
        let exact = sign_change_within(-0.3, 1.0, 0.7, 1.0).unwrap_or(f64::NAN);
        assert!((exact - 0.3).abs() < 1e-7, "{exact}");
        // through zero and back within the step: v = (theta - 0.3)(theta - 0.6),
        // both ends positive; the first crossing
        let twice = sign_change_within(0.18, -0.9, 0.28, 1.1).unwrap_or(f64::NAN);
        assert!((twice - 0.3).abs() < 1e-7, "{twice}");
        // ... and the same seen from the other sign, a cubic with three roots
        // v = -(theta - 0.2)(theta - 0.5)(theta - 0.9): v(0) = 0.09 > 0
        let thrice = sign_change_within(0.09, -0.73, -0.04, -0.53).unwrap_or(f64::NAN);
        assert!((thrice - 0.2).abs() < 1e-7, "{thrice}");
        assert_eq!(sign_change_within(1.0, -1.0, 0.5, -1.0), None);
        // a cubic that dips toward zero without reaching it
        assert_eq!(sign_change_within(0.21, -0.9, 0.31, 1.1), None);
        assert_eq!(sign_change_within(0.0, 1.0, 1.0, 1.0), None);
        assert_eq!(sign_change_within(-1.0, f64::NAN, 1.0, 1.0), None);
    }

    #[test]
    fn the_error_norm_is_absolute_below_one_and_relative_above() {
        let e = SVector::<f64, 2>::new(1e-9, 1e-9);
        let small = SVector::<f64, 2>::new(0.0, 1e5);
        assert!((e.scaled_error(&small, &small, 1e-9) - 1.0).abs() < 1e-12);
        let big = SVector::<f64, 2>::new(1e5, 1e5);
        assert!((e.scaled_error(&big, &big, 1e-9) - 1.0 / (1.0 + 1e5)).abs() < 1e-12);
        let nan = SVector::<f64, 2>::new(f64::NAN, 0.0);
        assert!(nan.scaled_error(&small, &small, 1e-9).is_nan());
    }
}
