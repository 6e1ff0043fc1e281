//! Continuous plants and the fixed-step RK4 integrator.

use crate::real::Real;
use core::ops::{Add, Mul};

/// A continuous-time plant: its state moves by `x' = f(x, u)`.
pub trait Plant<T: Real> {
    /// The state (a vector, or a matrix of per-joint columns): anything
    /// that adds and scales like a vector, which is all RK4 needs.
    type State: Copy + Add<Output = Self::State> + Mul<T, Output = Self::State>;
    /// What the plant is driven with (held constant over a step).
    type Input: Copy;
    /// State derivative `x' = f(x, u)`.
    fn derivatives(&self, state: &Self::State, input: &Self::Input) -> Self::State;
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
}
