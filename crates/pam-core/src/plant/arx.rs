//! Discrete ARX plants with noise: the published linear models of seed 002
//! (Caldwell et al., eq. 11 / Table 3) and seed 001 (Richardson et al.,
//! eq. 1) as simulators, with noise from [`crate::sim::noise::WhiteNoise`].
//!
//! # Model
//!
//! ```text
//! y(k) = -a1 y(k-1) - ... - a_na y(k-na)
//!        + b0 u(k-delay) + ... + b_{nb-1} u(k-delay-nb+1) + d + e(k)
//! y_meas(k) = y(k) + v(k)
//! ```
//!
//! with the regressor layout and time convention of [`crate::estimate::identify`]:
//! sample `k` pairs the measurement `y(k)` with the input `u(k)` computed
//! from it, and `u(k)` first acts on `y(k + delay)`. So the plant needs
//! `delay >= 1`: [`ArxPlant::output`] is `y_meas(k)`, [`ArxPlant::step`]
//! takes `u(k)` and returns `y_meas(k + 1)`. Recording `(u(k), y_meas(k))`
//! pairs and feeding them to [`crate::estimate::identify::identify_arx`] recovers the
//! model (a test checks it).
//!
//! Two noises, both white Gaussian from seeded [`WhiteNoise`] generators
//! (runs are bit-reproducible):
//! * `e(k)`, the **equation error** of the ARX form (seed 002's `n(k)` in
//!   eq. 11): it enters the recursion, so it is filtered by `1/A` (seed
//!   001's `A` has a root at 1, so `e` makes `y` random-walk; seed 002's is
//!   close to it). This is the noise least squares is unbiased for.
//! * `v(k)`, **measurement noise** on the returned reading only (the
//!   potentiometers of seed 001, the position sensor of seed 002); it does
//!   not enter the recursion.
//!
//! Default noise levels are engineering estimates, not the papers':
//! [`SEED002_EQUATION_NOISE`](crate::presets::seed002::SEED002_EQUATION_NOISE) and [`SEED001_MEASUREMENT_NOISE`](crate::presets::seed001::SEED001_MEASUREMENT_NOISE).

use crate::error::{finite, Error};
use crate::estimate::identify::ArxModel;
use crate::real::Real;
use crate::sim::noise::WhiteNoise;

/// Noise levels and seed of an [`ArxPlant`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ArxNoise<T> {
    /// Standard deviation of the equation error `e(k)` (units of `y`).
    pub equation_std: T,
    /// Standard deviation of the measurement noise `v(k)` (units of `y`).
    pub measurement_std: T,
    /// Seed; the measurement generator uses a derived seed.
    pub seed: u64,
}

impl<T: Real> ArxNoise<T> {
    /// Noise-free.
    pub fn none() -> Self {
        Self {
            equation_std: T::zero(),
            measurement_std: T::zero(),
            seed: 0,
        }
    }

    /// Only an equation error of standard deviation `std`.
    pub fn equation(std: T, seed: u64) -> Self {
        Self {
            equation_std: std,
            measurement_std: T::zero(),
            seed,
        }
    }

    /// Only measurement noise of standard deviation `std`.
    pub fn measurement(std: T, seed: u64) -> Self {
        Self {
            equation_std: T::zero(),
            measurement_std: std,
            seed,
        }
    }
}

/// A discrete ARX plant with equation and measurement noise, `P`
/// parameters of capacity (as in [`ArxModel`]) and `H` past samples of
/// history (`H >= structure.depth()`, default 8).
#[derive(Copy, Clone, Debug)]
pub struct ArxPlant<T, const P: usize, const H: usize = 8> {
    model: ArxModel<T, P>,
    sample_time: T,
    input_limits: Option<(T, T)>,
    equation_noise: WhiteNoise<T>,
    measurement_noise: WhiteNoise<T>,
    /// `past_y[i] = y(k - i)`, noise-free of `v` (the recursion's own).
    past_y: [T; H],
    /// `past_u[i] = u(k - 1 - i)`, the inputs already applied.
    past_u: [T; H],
    initial_y: T,
    initial_u: T,
    measured: T,
}

impl<T: Real, const P: usize, const H: usize> ArxPlant<T, P, H> {
    /// A plant running `model` every `sample_time` seconds (only recorded
    /// for the caller; the recursion has no time in it), its history at
    /// zero. Errors: `OutOfRange("delay")` for `delay = 0` (see the module
    /// documentation), `CapacityExceeded("delay")` if the history `H` is
    /// shorter than `structure.depth()`, noise errors as named.
    pub fn new(model: ArxModel<T, P>, sample_time: T, noise: ArxNoise<T>) -> Result<Self, Error> {
        let s = model.structure();
        if s.delay() == 0 {
            return Err(Error::OutOfRange("delay"));
        }
        if s.depth() > H {
            return Err(Error::CapacityExceeded("delay"));
        }
        crate::error::positive("sample_time", sample_time)?;
        let equation_noise = WhiteNoise::new(noise.equation_std, noise.seed)
            .map_err(|e| e.renamed("equation_std"))?;
        let measurement_noise =
            WhiteNoise::new(noise.measurement_std, noise.seed ^ 0x5DEE_CE66_D1CE_F00D)
                .map_err(|e| e.renamed("measurement_std"))?;
        let mut plant = Self {
            model,
            sample_time,
            input_limits: None,
            equation_noise,
            measurement_noise,
            past_y: [T::zero(); H],
            past_u: [T::zero(); H],
            initial_y: T::zero(),
            initial_u: T::zero(),
            measured: T::zero(),
        };
        plant.reset();
        Ok(plant)
    }

    /// Inputs are clamped to `[lo, hi]` before they enter the model (a duty
    /// cycle cannot leave 0..1).
    pub fn with_input_limits(mut self, lo: T, hi: T) -> Result<Self, Error> {
        finite("input_min", lo)?;
        finite("input_max", hi)?;
        if lo > hi {
            return Err(Error::Inconsistent("input_min"));
        }
        self.input_limits = Some((lo, hi));
        Ok(self)
    }

    /// The model.
    pub fn model(&self) -> &ArxModel<T, P> {
        &self.model
    }

    /// The sample time (s).
    pub fn sample_time(&self) -> T {
        self.sample_time
    }

    /// The input limits, if any.
    pub fn input_limits(&self) -> Option<(T, T)> {
        self.input_limits
    }

    /// The measured output `y_meas(k)` (what the controller reads now).
    pub fn output(&self) -> T {
        self.measured
    }

    /// The output without measurement noise, `y(k)`.
    pub fn true_output(&self) -> T {
        self.past_y.first().copied().unwrap_or_else(T::zero)
    }

    /// The input a noise-free plant needs to rest at `y0`:
    /// `u0 = (A(1) y0 - d) / B(1)`; `None` if `B(1) = 0` or the result is
    /// not finite.
    pub fn equilibrium_input(&self, y0: T) -> Option<T> {
        let a1 = self.model.a().iter().fold(T::one(), |s, &a| s + a);
        let b1 = self.model.b().iter().fold(T::zero(), |s, &b| s + b);
        if b1 == T::zero() {
            return None;
        }
        let u0 = (a1 * y0 - self.model.offset()) / b1;
        u0.is_finite().then_some(u0)
    }

    /// Sets the history [`ArxPlant::reset`] returns to: every past output
    /// `y0`, every past input `u0` (a steady state only if `u0` is the
    /// [`ArxPlant::equilibrium_input`] of `y0`), then resets.
    pub fn set_initial(&mut self, y0: T, u0: T) -> Result<(), Error> {
        self.initial_y = finite("y0", y0)?;
        self.initial_u = finite("u0", u0)?;
        self.reset();
        Ok(())
    }

    /// [`ArxPlant::set_initial`] at the steady state of `y0`. Errors with
    /// `Inconsistent("y0")` if no input holds it (`B(1) = 0`) or the input
    /// lies outside the input limits.
    pub fn start_at_equilibrium(&mut self, y0: T) -> Result<T, Error> {
        finite("y0", y0)?;
        let u0 = self
            .equilibrium_input(y0)
            .ok_or(Error::Inconsistent("y0"))?;
        if let Some((lo, hi)) = self.input_limits {
            if u0 < lo || u0 > hi {
                return Err(Error::Inconsistent("y0"));
            }
        }
        self.set_initial(y0, u0)?;
        Ok(u0)
    }

    /// Back to the initial history; both noise sequences restart. The
    /// first reading carries no noise.
    pub fn reset(&mut self) {
        self.past_y = [self.initial_y; H];
        self.past_u = [self.initial_u; H];
        self.equation_noise.reset();
        self.measurement_noise.reset();
        self.measured = self.initial_y;
    }

    /// Applies `u(k)` (clamped to the input limits; a non-finite input
    /// counts as 0, valve or amplifier off) and returns `y_meas(k + 1)`.
    pub fn step(&mut self, u: T) -> T {
        let mut u = if u.is_finite() { u } else { T::zero() };
        if let Some((lo, hi)) = self.input_limits {
            u = u.clamped(lo, hi);
        }
        self.past_u.rotate_right(1);
        if let Some(first) = self.past_u.first_mut() {
            *first = u;
        }
        // Now past_u[i] = u(k - i) and past_y[i] = y(k - i); y(k + 1) needs
        // y(k + 1 - i) = past_y[i - 1] and u(k + 1 - delay - j) = past_u[delay - 1 + j].
        let s = self.model.structure();
        let mut y = self.model.offset();
        for (a, yy) in self.model.a().iter().zip(self.past_y.iter()) {
            y -= *a * *yy;
        }
        let lagged_u = self.past_u.iter().skip(s.delay() - 1);
        for (b, uu) in self.model.b().iter().zip(lagged_u) {
            y += *b * *uu;
        }
        y += self.equation_noise.sample();
        self.past_y.rotate_right(1);
        if let Some(first) = self.past_y.first_mut() {
            *first = y;
        }
        self.measured = y + self.measurement_noise.sample();
        self.measured
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::identify::identify_arx;
    use crate::estimate::identify::ArxStructure;
    use crate::presets::seed001::Seed001Arx;
    use crate::presets::seed001::SEED001_MEASUREMENT_NOISE;
    use crate::presets::seed002::Seed002Arx;
    use crate::presets::seed002::SEED002_A;
    use crate::presets::seed002::SEED002_B;
    use crate::presets::seed002::SEED002_D;
    use crate::presets::seed002::SEED002_EQUATION_NOISE;

    #[test]
    fn white_noise_has_its_moments_and_repeats() {
        let mut n = WhiteNoise::<f64>::new(0.5, 7).unwrap();
        let k = 40_000;
        let xs: Vec<f64> = (0..k).map(|_| n.sample()).collect();
        let mean = xs.iter().sum::<f64>() / k as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / k as f64;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var.sqrt() - 0.5).abs() < 0.01, "{}", var.sqrt());
        // lag-1 correlation ~ 0 (the Box-Muller pair members are independent)
        let c1 = xs.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / k as f64 / var;
        assert!(c1.abs() < 0.02, "{c1}");
        n.reset();
        assert_eq!(n.sample(), xs[0]);
        assert_eq!(n.sample(), xs[1]);
        let mut z = WhiteNoise::<f32>::new(0.0, 1).unwrap();
        assert_eq!(z.sample(), 0.0);
        assert_eq!(
            WhiteNoise::<f64>::new(-1.0, 1),
            Err(Error::Negative("noise_std"))
        );
        let mut g = WhiteNoise::<f32>::new(1.0, 3).unwrap();
        assert!((0..1000).map(|_| g.sample()).all(f32::is_finite));
    }

    #[test]
    fn seed002_matches_the_difference_equation() {
        let mut plant = Seed002Arx::<f64>::seed002(ArxNoise::none()).unwrap();
        let u0 = plant.equilibrium_input(1.0).unwrap();
        assert!((u0 - (0.0036 + 0.0237) / 0.0395).abs() < 1e-9, "{u0}");
        assert_eq!(plant.output(), 1.0);
        // Held at u0 it stays put.
        for _ in 0..50 {
            assert!((plant.step(u0) - 1.0).abs() < 1e-12);
        }
        // A step to u0 + 0.05 at k = 0 first shows in y(3), and the response
        // equals the written-out recursion.
        plant.reset();
        let (a, b, d) = (SEED002_A, SEED002_B, SEED002_D);
        let mut y = vec![1.0; 6];
        let mut u = vec![u0; 6];
        for k in 0..60 {
            let uk = u0 + 0.05;
            u.push(uk);
            let n = y.len();
            let next = -a[0] * y[n - 1] - a[1] * y[n - 2] - a[2] * y[n - 3]
                + b[0] * u[n - 2]
                + b[1] * u[n - 3]
                + b[2] * u[n - 4]
                + d;
            y.push(next);
            let got = plant.step(uk);
            assert!((got - next).abs() < 1e-12, "k={k}");
            if k < 2 {
                assert!((got - 1.0).abs() < 1e-12, "moved before the delay at k={k}");
            }
            if k == 2 {
                assert!((got - 1.0 - 0.05 * 0.0078).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn seed002_input_is_a_duty_cycle() {
        let mut a = Seed002Arx::<f64>::seed002(ArxNoise::none()).unwrap();
        let mut b = a;
        for _ in 0..10 {
            assert_eq!(a.step(7.0), b.step(1.0));
            assert_eq!(a.step(f64::NAN), b.step(0.0));
        }
        assert_eq!(a.input_limits(), Some((0.0, 1.0)));
        assert_eq!(a.start_at_equilibrium(30.0), Err(Error::Inconsistent("y0")));
    }

    #[test]
    fn seed001_is_an_integrator_with_a_lag() {
        let mut p = Seed001Arx::<f64>::seed001(ArxNoise::none()).unwrap();
        assert_eq!(p.sample_time(), 0.01);
        let mut last = 0.0;
        let mut y = 0.0;
        for k in 0..200 {
            last = y;
            y = p.step(0.1);
            if k == 0 {
                assert_eq!(y, 0.0);
            }
            if k == 1 {
                assert!((y - 0.00845).abs() < 1e-15);
            }
        }
        let slope = (y - last) / 0.1;
        assert!((slope - 0.0845 / 0.24).abs() < 1e-9, "{slope}");
        assert!(p.equilibrium_input(0.3).unwrap().abs() < 1e-15);
    }

    #[test]
    fn identification_recovers_table_3_from_plant_data() {
        let mut plant =
            Seed002Arx::<f64>::seed002(ArxNoise::equation(SEED002_EQUATION_NOISE, 11)).unwrap();
        let u0 = plant.start_at_equilibrium(1.0).unwrap();
        let (mut us, mut ys) = (Vec::new(), Vec::new());
        let mut rng = WhiteNoise::<f64>::new(1.0, 99).unwrap();
        let mut level = 0.0;
        for k in 0..4000 {
            if k % 2 == 0 {
                level = if rng.standard_normal() > 0.0 {
                    0.1
                } else {
                    -0.1
                };
            }
            let u = u0 + level;
            ys.push(plant.output());
            us.push(u);
            plant.step(u);
        }
        let fit = identify_arx::<f64, 7>(ArxStructure::SEED002, &us, &ys, 1.0).unwrap();
        let truth = [
            SEED002_A[0],
            SEED002_A[1],
            SEED002_A[2],
            SEED002_B[0],
            SEED002_B[1],
            SEED002_B[2],
            SEED002_D,
        ];
        let err = fit
            .model
            .theta()
            .iter()
            .zip(truth)
            .map(|(x, t)| (x - t).abs())
            .fold(0.0, f64::max);
        assert!(err < 0.01, "max parameter error {err}");
        assert!((fit.rms_residual() - SEED002_EQUATION_NOISE).abs() < 3e-4);
    }

    #[test]
    fn measurement_noise_stays_out_of_the_recursion() {
        let mut clean = Seed001Arx::<f64>::seed001(ArxNoise::none()).unwrap();
        let mut noisy =
            Seed001Arx::<f64>::seed001(ArxNoise::measurement(SEED001_MEASUREMENT_NOISE, 5))
                .unwrap();
        let mut dev2 = 0.0;
        for k in 0..5000 {
            let u = if (k / 50) % 2 == 0 { 0.05 } else { -0.05 };
            let a = clean.step(u);
            let b = noisy.step(u);
            assert_eq!(a, noisy.true_output());
            dev2 += (b - a) * (b - a);
        }
        let rms = (dev2 / 5000.0f64).sqrt();
        assert!((rms - SEED001_MEASUREMENT_NOISE).abs() < 1e-4, "{rms}");
        // Same seed, same bits; reset restarts.
        noisy.reset();
        let first: Vec<f64> = (0..20).map(|_| noisy.step(0.01)).collect();
        noisy.reset();
        let again: Vec<f64> = (0..20).map(|_| noisy.step(0.01)).collect();
        assert_eq!(first, again);
    }

    #[test]
    fn f32_tracks_f64() {
        let mut a = Seed002Arx::<f64>::seed002(ArxNoise::none()).unwrap();
        let mut b = Seed002Arx::<f32>::seed002(ArxNoise::none()).unwrap();
        let u0 = a.equilibrium_input(1.0).unwrap();
        for k in 0..400 {
            let u = u0 + if (k / 40) % 2 == 0 { 0.02 } else { -0.02 };
            let ya = a.step(u);
            let yb = b.step(u as f32) as f64;
            assert!((ya - yb).abs() < 2e-3, "k={k}: {ya} vs {yb}");
        }
    }

    #[test]
    fn bad_configurations_are_named() {
        let zero_delay = ArxStructure::new(2, 1, 0, false).unwrap();
        let m =
            ArxModel::<f64, 3>::from_coefficients(zero_delay, &[0.1, 0.0], &[1.0], 0.0).unwrap();
        assert_eq!(
            ArxPlant::<f64, 3>::new(m, 0.01, ArxNoise::none()).err(),
            Some(Error::OutOfRange("delay"))
        );
        let deep = ArxStructure::new(2, 1, 9, false).unwrap();
        let m = ArxModel::<f64, 3>::from_coefficients(deep, &[0.1, 0.0], &[1.0], 0.0).unwrap();
        assert_eq!(
            ArxPlant::<f64, 3>::new(m, 0.01, ArxNoise::none()).err(),
            Some(Error::CapacityExceeded("delay"))
        );
        assert!(ArxPlant::<f64, 3, 16>::new(m, 0.01, ArxNoise::none()).is_ok());
        assert_eq!(
            Seed001Arx::<f64>::seed001(ArxNoise::equation(-1.0, 0)).err(),
            Some(Error::Negative("equation_std"))
        );
        assert_eq!(
            Seed001Arx::<f64>::seed001(ArxNoise::measurement(f64::NAN, 0)).err(),
            Some(Error::NonFinite("measurement_std"))
        );
        let p = Seed001Arx::<f64>::seed001(ArxNoise::none()).unwrap();
        assert_eq!(
            p.with_input_limits(1.0, 0.0).err(),
            Some(Error::Inconsistent("input_min"))
        );
    }
}
