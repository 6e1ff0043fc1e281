//! Adaptive pole placement (an explicit self-tuning regulator): seed 002's
//! elbow controller, with safeguards of our own.
//!
//! # The loop (seed 002, "Experimental Results", steps 1-4)
//!
//! Every sample `k` of [`AdaptivePolePlacement::step`]:
//!
//! 1. **Read** the position `y(k)` and the reference `r(k)` (volts in seed
//!    002).
//! 2. **Compute the command** `u(k)` with the current RST law of Fig. 5,
//!    integrator in the forward path, `(1 - z^-1) F u = H r - G y`, limited
//!    to `[u_min, u_max]` (the duty cycle 0..1) with the saturation-aware
//!    state of [`crate::control::rst`].
//! 3. **Update the model** `A y = B u + d` (eq. 11,
//!    [`ArxStructure::SEED002`](crate::estimate::identify::ArxStructure::SEED002): `na = 3`, `nb = 3`, delay 3, offset `d`)
//!    by RLS in UD form with seed 002's variable forgetting factor
//!    ([`crate::estimate::identify::Rls`]), from the regressor of past samples and
//!    `y(k)` (see *What the estimator sees* below).
//! 4. **Redesign**: solve `(1 - z^-1) A F + B G = Td` (eq. 17) for the new
//!    `A`, `B` and the fixed `Td` (eq. 16), minimum-order or high-order
//!    (`np`, eq. 20-23), `H = G(1)` (eq. 15), and swap the law into the
//!    controller keeping its signal histories. The new law acts from sample
//!    `k + 1` on.
//!
//! **The offset `d`** does not enter the design: for the loop it is a
//! constant input disturbance, which the integrator in the forward path
//! rejects exactly as it removes the steady-state error for constant
//! references. The initial model defaults to Table 3 ([`seed002_model`](crate::presets::seed002::seed002_model)),
//! the paper's starting point ("initialized using the values in Table 3 and
//! (22-24)"), and the initial law is designed from it.
//!
//! # What the estimator sees ([`Regressors`])
//!
//! * [`Regressors::Levels`], seed 002 as printed: `phi(k) = [-y(k-1..k-3),
//!   u(k-3..k-5), 1]`, target `y(k)`, the offset estimated alongside.
//! * [`Regressors::HighPass`] (ours, the default of
//!   [`AdaptiveConfig::seed002`]): `y` and the applied `u` both pass
//!   through `(1 - z^-1) / (1 - c z^-1)` (`c = 0.9`, about 10 samples)
//!   before the same regressor. Filtering both sides by one LTI filter
//!   leaves `A y_f = B u_f` exact and removes `d` (its filtered value decays
//!   to 0; the offset parameter starts at 0 and stays near it). `c = 0` is
//!   the plain increment model `A dy = B du` (Clarke's CARIMA form, which
//!   colours white equation noise and biases the estimate more than `c =
//!   0.9` does).
//!
//! Why the default departs from the paper: with levels, the regressor near
//! a set point is almost `[-y, -y, -y, u, u, u, 1]` with `y ~ 1 V`, so the
//! combination "scale `A(1)`, `B(1)` and `d` together" (which leaves the
//! static relation `A(1) y = B(1) u + d` intact) is barely excited and keeps
//! a large covariance. In our simulations of the Table 3 plant, a +30 % step
//! of `B` (the supply pressure 200 -> 300 kPa of Fig. 11) then drives the
//! estimate along that direction, the wrong way: `B(1)` fell from 0.040 to
//! about 0.006-0.012 while the plant's rose to 0.051 (for every `P(0)` from
//! 1 to 100 and noise from 0.2 to 1 mV; with `P(0) = 100` the loop lost
//! tracking). With the high-pass regressors the set-point level is gone from
//! `phi`; after the same step the model's response over 0.05-1 Hz moves
//! towards the new plant's (its error falls from 0.23 to 0.18 in 4 min,
//! slowly: seed 002's `lambda_max = 0.99999` remembers the old plant) with
//! the tracking error at the noise level (tests
//! `gain_step_keeps_tracking` and `levels_misread_a_gain_step`). From a
//! perturbed start both variants converge (test
//! `tracks_square_wave_from_a_perturbed_model`).
//!
//! # Safeguards (ours; the paper names none)
//!
//! An explicit self-tuner trusts its estimate each sample; these checks
//! decide when not to ([`Safeguards`]):
//!
//! * **Poor excitation freezes the estimator.** `x(k) = s x(k-1) + (1 - s)
//!   du(k)^2` tracks the mean square of the applied input increments
//!   (`s = excitation_smoothing`, about `1 / (1 - s)` samples). While
//!   `sqrt(x) < min_excitation` the RLS is not updated at all (no
//!   forgetting either, so the covariance cannot wind up over a quiet set
//!   point) and the controller stays. The regressor history still advances.
//! * **No new data, no new controller.** A redesign follows only an
//!   [`RlsOutcome::Updated`]; a frozen or rejected update, a regressor still
//!   filling, a non-finite reading keep the current law.
//! * **Projection of the design model's gain.** The design uses the estimate
//!   with `B` rescaled so that `B(1)` lies in `[gain_ratio_min,
//!   gain_ratio_max]` times the initial model's `B(1)` (the shape of `B`,
//!   hence its zeros, is kept; `H = G(1) = Td(1) / B(1)` stays bounded). An
//!   estimate whose `B(1)` has the wrong sign or is zero cannot be projected
//!   this way and keeps the law. The projection acts on the design model
//!   only: the RLS estimate itself is left alone (moving it would need a
//!   covariance-consistent projection, and [`crate::estimate::identify::Rls`] keeps
//!   its state private).
//! * **A plausible `A`.** An estimate whose `A` has a root of modulus at or
//!   above `max_pole_modulus` keeps the law (decided by the Schur-Cohn-Jury
//!   test, [`Poly::roots_within`], without computing the roots).
//!   The design itself would cope with an unstable `A`; a clearly unstable
//!   estimate of a plant known to be (nearly) stable is a bad estimate.
//! * **A well-posed design.** The Diophantine solver reports `(1 - z^-1) A`
//!   and `B` with a common root (to working precision) as an error; near-
//!   common roots show up as huge controller coefficients, so a law with a
//!   coefficient of `F` or `G` above `max_coefficient` in magnitude is
//!   refused, as is a non-finite one or one whose pole-placement residual
//!   `max |(1 - z^-1) A F + B G - Td|` exceeds `sqrt(eps) (1 + c)` (`c` the
//!   largest coefficient of `F`, `G`, `A`, `B`).
//! * **Command limits.** The command is clamped to `[u_min, u_max]`, and the
//!   controller remembers the applied value (anti-windup, [`crate::control::rst`]).
//!   The estimator is fed the applied value too, i.e. what the plant got.
//! * **Bad readings.** A non-finite `r` or `y` holds the last command, does
//!   not touch the estimate or the law, and restarts the regressor history
//!   (and the high-pass filters): the next `depth` samples only refill it.
//!
//! [`AdaptivePolePlacement::report`] says what the last step did, and
//! [`AdaptivePolePlacement::counters`] how often each outcome occurred.

use crate::control::rst::{DesignOrder, RstConfig, RstController, RstLaw};
use crate::error::{non_negative, positive, Error};
use crate::estimate::identify::{ArxModel, ArxRegressor, Rls, RlsConfig, RlsOutcome};
use crate::linear::diophantine::{bezout_residual, max_abs};
use crate::linear::poly::Poly;
use crate::real::Real;
use nalgebra::SVector;

/// When the adaptive loop does not trust its estimate (module docs).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Safeguards<T> {
    /// Lower bound on the design model's `B(1)`, as a fraction of the
    /// initial model's (`0 < gain_ratio_min < gain_ratio_max`).
    pub gain_ratio_min: T,
    /// Upper bound on the design model's `B(1)`, same units.
    pub gain_ratio_max: T,
    /// Largest modulus of a root of the estimated `A` for which the loop
    /// redesigns (`> 0`).
    pub max_pole_modulus: T,
    /// Largest magnitude of a coefficient of a new `F` or `G` (`> 0`).
    pub max_coefficient: T,
    /// RMS input increment (command units) below which the estimator is
    /// frozen (`>= 0`; 0 never freezes).
    pub min_excitation: T,
    /// Smoothing `0 <= s < 1` of the mean-square increment.
    pub excitation_smoothing: T,
}

impl<T: Real> Safeguards<T> {
    fn validate(&self) -> Result<(), Error> {
        positive("gain_ratio_min", self.gain_ratio_min)?;
        positive("gain_ratio_max", self.gain_ratio_max)?;
        if self.gain_ratio_min >= self.gain_ratio_max {
            return Err(Error::Inconsistent("gain_ratio_min"));
        }
        positive("max_pole_modulus", self.max_pole_modulus)?;
        positive("max_coefficient", self.max_coefficient)?;
        non_negative("min_excitation", self.min_excitation)?;
        let s = non_negative("excitation_smoothing", self.excitation_smoothing)?;
        if s >= T::one() {
            return Err(Error::OutOfRange("excitation_smoothing"));
        }
        Ok(())
    }
}

/// Validated configuration of the adaptive loop. Build it with
/// [`AdaptiveConfig::builder`] or take [`AdaptiveConfig::seed002`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct AdaptiveConfig<T, const N: usize> {
    ts: T,
    td: Poly<T, N>,
    order: DesignOrder,
    regressors: Regressors<T>,
    rls: RlsConfig<T>,
    out_min: T,
    out_max: T,
    safeguards: Safeguards<T>,
}

/// What the estimator is fed (module docs).
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Regressors<T> {
    /// Seed 002 as printed: `y` and `u` themselves, the offset `d`
    /// estimated alongside (eq. 11).
    Levels,
    /// Ours: `y` and `u` both through `(1 - z^-1) / (1 - pole z^-1)`
    /// (`0 <= pole < 1`) before the regressor; the model `A y = B u + d`
    /// holds for the filtered signals with `d` removed.
    HighPass {
        /// The filter pole `c` (0: plain increments).
        pole: T,
    },
}

/// Builder for [`AdaptiveConfig`]; checked in [`AdaptiveBuilder::build`].
#[derive(Copy, Clone, Debug)]
pub struct AdaptiveBuilder<T, const N: usize> {
    cfg: AdaptiveConfig<T, N>,
}

impl<T: Real, const N: usize> AdaptiveConfig<T, N> {
    /// Starts a configuration: sample time `ts` (s), desired closed-loop
    /// polynomial `td` (monic), estimator `rls` (for the model's
    /// `n_params()`), seed 002's high-order design (`np = 2`), unlimited
    /// command, [`Safeguards::seed002`].
    pub fn builder(ts: T, td: Poly<T, N>, rls: RlsConfig<T>) -> AdaptiveBuilder<T, N> {
        AdaptiveBuilder {
            cfg: AdaptiveConfig {
                ts,
                td,
                order: DesignOrder::High { np: 2 },
                regressors: Regressors::Levels,
                rls,
                out_min: T::lit(f64::NEG_INFINITY),
                out_max: T::lit(f64::INFINITY),
                safeguards: Safeguards::seed002(),
            },
        }
    }

    /// Sample time (s).
    pub fn ts(&self) -> T {
        self.ts
    }
    /// The desired closed-loop polynomial `Td`.
    pub fn td(&self) -> &Poly<T, N> {
        &self.td
    }
    /// The design order.
    pub fn order(&self) -> DesignOrder {
        self.order
    }
    /// The estimator configuration.
    pub fn rls(&self) -> &RlsConfig<T> {
        &self.rls
    }
    /// Command limits `(min, max)`.
    pub fn limits(&self) -> (T, T) {
        (self.out_min, self.out_max)
    }
    /// What the estimator is fed.
    pub fn regressors(&self) -> Regressors<T> {
        self.regressors
    }
    /// The safeguards.
    pub fn safeguards(&self) -> &Safeguards<T> {
        &self.safeguards
    }
}

impl<T: Real, const N: usize> AdaptiveBuilder<T, N> {
    /// Chooses the minimum-order or high-order design.
    pub fn order(mut self, order: DesignOrder) -> Self {
        self.cfg.order = order;
        self
    }
    /// Sets the command limits (seed 002: the duty cycle, 0..1).
    pub fn limits(mut self, min: T, max: T) -> Self {
        self.cfg.out_min = min;
        self.cfg.out_max = max;
        self
    }
    /// Chooses what the estimator is fed.
    pub fn regressors(mut self, r: Regressors<T>) -> Self {
        self.cfg.regressors = r;
        self
    }
    /// Replaces the safeguards.
    pub fn safeguards(mut self, s: Safeguards<T>) -> Self {
        self.cfg.safeguards = s;
        self
    }
    /// Validates: `ts > 0`; `Td` finite (`NonFinite("td")`) and monic
    /// (`Inconsistent("td")`); limits finite-or-infinite and ordered (as
    /// [`RstConfig`]); the safeguards.
    pub fn build(self) -> Result<AdaptiveConfig<T, N>, Error> {
        let c = self.cfg;
        positive("ts", c.ts)?;
        if !c.td.is_finite() {
            return Err(Error::NonFinite("td"));
        }
        if c.td.coeff(0) != T::one() {
            return Err(Error::Inconsistent("td"));
        }
        // the limits follow the RST controller's (and the PID's) rules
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
        c.safeguards.validate()?;
        if let Regressors::HighPass { pole } = c.regressors {
            if non_negative("pole", pole)? >= T::one() {
                return Err(Error::OutOfRange("pole"));
            }
        }
        Ok(c)
    }
}

/// Why a step kept the current law.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Keep {
    /// The estimate did not move (regressor filling, RLS frozen or
    /// rejected).
    NoUpdate,
    /// Poor excitation: the estimator was frozen.
    PoorExcitation,
    /// A non-finite reference or measurement.
    BadInput,
    /// The estimated `B(1)` is zero or has the wrong sign.
    GainSign,
    /// A root of the estimated `A` lies at or beyond `max_pole_modulus`
    /// (or its coefficients are not finite).
    PoleModulus,
    /// The pole-placement design failed (common factor, capacity).
    Design(Error),
    /// The new law has a coefficient beyond `max_coefficient`, a non-finite
    /// one, or too large a residual.
    IllConditioned,
}

/// What the redesign of one step did.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Redesign {
    /// A new law is in place; `projected` says the design model's `B(1)`
    /// was brought back into its bounds.
    Done {
        /// The gain projection was active.
        projected: bool,
    },
    /// The law was kept, for this reason.
    Kept(Keep),
}

/// What one [`AdaptivePolePlacement::step`] did.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct StepReport<T> {
    /// The estimator's outcome; `None` if it was not run (regressor
    /// filling, poor excitation, bad input).
    pub rls: Option<RlsOutcome<T>>,
    /// The RMS input increment the excitation check saw.
    pub excitation: T,
    /// The redesign.
    pub redesign: Redesign,
}

/// How often each outcome occurred since construction or reset.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Steps.
    pub steps: u64,
    /// New laws put in place.
    pub redesigns: u64,
    /// Of those, with the gain projection active.
    pub projections: u64,
    /// Steps with the estimator frozen for poor excitation.
    pub frozen: u64,
    /// Updates whose law was refused by a safeguard (gain sign, pole
    /// modulus, design failure, ill-conditioning).
    pub refused: u64,
}

/// Seed 002's adaptive pole-placement loop (module docs): `N` is the
/// polynomial capacity (seed 002's high-order `F` has degree 7, so
/// `(1 - z^-1) F` needs `N >= 9`), `P >= n_params` the estimator's and `H >=
/// depth` the regressor history's capacity.
#[derive(Copy, Clone, Debug)]
pub struct AdaptivePolePlacement<T, const N: usize, const P: usize, const H: usize> {
    config: AdaptiveConfig<T, N>,
    initial_model: ArxModel<T, P>,
    initial_law: RstLaw<T, N>,
    initial_gain: T,
    regressor: ArxRegressor<T, P, H>,
    rls: Rls<T, P>,
    controller: RstController<T, N>,
    design_model: ArxModel<T, P>,
    mean_square_du: T,
    last_u: T,
    previous_y: Option<T>,
    filtered_y: T,
    filtered_u: T,
    report: StepReport<T>,
    counters: Counters,
}

impl<T: Real, const N: usize, const P: usize, const H: usize> AdaptivePolePlacement<T, N, P, H> {
    /// The loop starting from `initial` (its structure fixes the
    /// regressor; its law is designed at once), at rest at `u = 0` (use
    /// [`AdaptivePolePlacement::preset`] for a bumpless start).
    ///
    /// Errors: `Inconsistent("n")` if the RLS is not configured for
    /// `initial.structure().n_params()` parameters; capacity errors of the
    /// regressor, the estimator and the polynomials; the design's errors
    /// for the initial model (renamed `"initial"` if the model fails a
    /// safeguard: wrong-signed or zero `B(1)`, ill-conditioned law).
    pub fn new(config: AdaptiveConfig<T, N>, initial: &ArxModel<T, P>) -> Result<Self, Error> {
        let structure = initial.structure();
        if config.rls.n() != structure.n_params() {
            return Err(Error::Inconsistent("n"));
        }
        let regressor = ArxRegressor::new(structure)?;
        let mut theta0 = *initial.theta();
        if let (Regressors::HighPass { .. }, true) = (config.regressors, structure.offset()) {
            // the filtered equation has no offset
            if let Some(d) = theta0.get_mut(structure.na() + structure.nb()) {
                *d = T::zero();
            }
        }
        let rls = Rls::new(config.rls, &theta0)?;
        let (a, b) = polynomials::<T, N, P>(initial)?;
        let initial_gain = b.eval_at_one();
        if initial_gain == T::zero() {
            return Err(Error::Inconsistent("initial"));
        }
        let initial_law = RstLaw::from_design(&a, &b, &config.td, config.order, true)?;
        if !well_conditioned(&initial_law, &a, &b, &config.td, &config.safeguards) {
            return Err(Error::Inconsistent("initial"));
        }
        let rst = RstConfig::builder(config.ts, initial_law)
            .limits(config.out_min, config.out_max)
            .build()?;
        Ok(Self {
            config,
            initial_model: *initial,
            initial_law,
            initial_gain,
            regressor,
            rls,
            controller: RstController::new(rst),
            design_model: *initial,
            mean_square_du: T::zero(),
            last_u: T::zero(),
            previous_y: None,
            filtered_y: T::zero(),
            filtered_u: T::zero(),
            report: StepReport {
                rls: None,
                excitation: T::zero(),
                redesign: Redesign::Kept(Keep::NoUpdate),
            },
            counters: Counters::default(),
        })
    }

    /// One sample, seed 002's steps 1-4 (module docs): returns the limited
    /// command `u(k)` for reference `r(k)` and measurement `y(k)`.
    pub fn step(&mut self, r: T, y: T) -> T {
        self.counters.steps = self.counters.steps.saturating_add(1);
        // Step 1: read.
        if !(r.is_finite() && y.is_finite()) {
            let held = self.controller.output();
            // restarts the regressor history (keeps the lags aligned) and
            // the high-pass filters
            self.regressor.reset();
            self.restart_filters();
            self.report = StepReport {
                rls: None,
                excitation: self.mean_square_du.sqrt(),
                redesign: Redesign::Kept(Keep::BadInput),
            };
            return held;
        }
        // Step 2: compute the command.
        let u = self.controller.step(r, y);
        let sg = self.config.safeguards;
        let du = u - self.last_u;
        self.last_u = u;
        let s = sg.excitation_smoothing;
        self.mean_square_du = s * self.mean_square_du + (T::one() - s) * du * du;
        let excitation = self.mean_square_du.sqrt();
        // Step 3: update the model.
        let phi = match self.config.regressors {
            Regressors::Levels => self.regressor.advance(u, y).map(|p| (p, y)),
            Regressors::HighPass { pole } => match self.previous_y.replace(y) {
                Some(py) => {
                    self.filtered_y = pole * self.filtered_y + (y - py);
                    self.filtered_u = pole * self.filtered_u + du;
                    let yf = self.filtered_y;
                    self.regressor.advance(self.filtered_u, yf).map(|p| (p, yf))
                }
                None => None,
            },
        };
        let (rls, redesign) = match phi {
            None => (None, Redesign::Kept(Keep::NoUpdate)),
            Some(_) if excitation < sg.min_excitation => {
                self.counters.frozen = self.counters.frozen.saturating_add(1);
                (None, Redesign::Kept(Keep::PoorExcitation))
            }
            Some((phi, target)) => {
                let outcome = self.rls.update(&phi, target);
                // Step 4: redesign.
                let redesign = if outcome.is_updated() {
                    self.redesign()
                } else {
                    Redesign::Kept(Keep::NoUpdate)
                };
                (Some(outcome), redesign)
            }
        };
        match redesign {
            Redesign::Done { projected } => {
                self.counters.redesigns = self.counters.redesigns.saturating_add(1);
                if projected {
                    self.counters.projections = self.counters.projections.saturating_add(1);
                }
            }
            Redesign::Kept(
                Keep::GainSign | Keep::PoleModulus | Keep::Design(_) | Keep::IllConditioned,
            ) => {
                self.counters.refused = self.counters.refused.saturating_add(1);
            }
            Redesign::Kept(_) => {}
        }
        self.report = StepReport {
            rls,
            excitation,
            redesign,
        };
        u
    }

    /// Step 4 with the safeguards: designs from the current estimate and
    /// swaps the law in, or says why not.
    fn redesign(&mut self) -> Redesign {
        let sg = self.config.safeguards;
        let Ok(model) = ArxModel::new(self.initial_model.structure(), self.rls.theta()) else {
            return Redesign::Kept(Keep::IllConditioned);
        };
        let Ok((a, b)) = polynomials::<T, N, P>(&model) else {
            return Redesign::Kept(Keep::Design(Error::CapacityExceeded("b")));
        };
        // Projection of B(1) into [ratio_min, ratio_max] * B0(1).
        let b1 = b.eval_at_one();
        let g0 = self.initial_gain;
        // (a NaN product also fails the sign test)
        if b1 * g0 <= T::zero() || !(b1 * g0).is_finite() {
            return Redesign::Kept(Keep::GainSign);
        }
        let ratio = b1 / g0;
        let target = ratio.clamped(sg.gain_ratio_min, sg.gain_ratio_max);
        let projected = target != ratio;
        let (b, model) = if projected {
            let k = target / ratio;
            let mut theta: SVector<T, P> = *model.theta();
            let s = model.structure();
            for i in s.na()..s.na() + s.nb() {
                if let Some(x) = theta.get_mut(i) {
                    *x *= k;
                }
            }
            match ArxModel::new(s, &theta) {
                Ok(m) => (b.scale(k), m),
                Err(_) => return Redesign::Kept(Keep::IllConditioned),
            }
        } else {
            (b, model)
        };
        if !a.roots_within(sg.max_pole_modulus) {
            return Redesign::Kept(Keep::PoleModulus);
        }
        match RstLaw::from_design(&a, &b, &self.config.td, self.config.order, true) {
            Err(e) => return Redesign::Kept(Keep::Design(e)),
            Ok(law) if !well_conditioned(&law, &a, &b, &self.config.td, &sg) => {
                return Redesign::Kept(Keep::IllConditioned)
            }
            // (moved straight from the design's result into the controller)
            Ok(law) => self.controller.retune(law),
        }
        self.design_model = model;
        Redesign::Done { projected }
    }

    fn restart_filters(&mut self) {
        self.previous_y = None;
        self.filtered_y = T::zero();
        self.filtered_u = T::zero();
    }

    /// Bumpless start at command `u` (limited): the controller is preset
    /// (see [`RstController::preset`]: with `r = y` the next command is
    /// `u`), and the excitation check starts from rest.
    /// `NonFinite("output")` if `u` is not finite.
    pub fn preset(&mut self, u: T) -> Result<(), Error> {
        self.controller.preset(u)?;
        self.last_u = self.controller.output();
        self.mean_square_du = T::zero();
        Ok(())
    }

    /// Back to the initial model and law, empty histories, at rest at
    /// `u = 0`, counters cleared; the configuration stays.
    pub fn reset(&mut self) {
        self.regressor.reset();
        self.rls.reset();
        self.controller.retune(self.initial_law);
        self.controller.reset();
        self.restart_filters();
        self.design_model = self.initial_model;
        self.mean_square_du = T::zero();
        self.last_u = T::zero();
        self.report = StepReport {
            rls: None,
            excitation: T::zero(),
            redesign: Redesign::Kept(Keep::NoUpdate),
        };
        self.counters = Counters::default();
    }

    /// The current RLS estimate.
    pub fn model(&self) -> ArxModel<T, P> {
        // The estimate is finite (the RLS rejects non-finite updates) and
        // has the initial structure, so this cannot fail; fall back to the
        // design model rather than panic.
        ArxModel::new(self.initial_model.structure(), self.rls.theta()).unwrap_or(self.design_model)
    }
    /// The model the current law was designed from (after projection).
    pub fn design_model(&self) -> &ArxModel<T, P> {
        &self.design_model
    }
    /// The current law.
    pub fn law(&self) -> &RstLaw<T, N> {
        self.controller.config().law()
    }
    /// The RST controller.
    pub fn controller(&self) -> &RstController<T, N> {
        &self.controller
    }
    /// The estimator.
    pub fn rls(&self) -> &Rls<T, P> {
        &self.rls
    }
    /// The configuration.
    pub fn config(&self) -> &AdaptiveConfig<T, N> {
        &self.config
    }
    /// What the last step did.
    pub fn report(&self) -> &StepReport<T> {
        &self.report
    }
    /// Outcome counts since construction or reset.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    /// The last command.
    pub fn output(&self) -> T {
        self.controller.output()
    }
}

/// `A = 1 + a1 z^-1 + ...` and `B = z^-delay (b0 + b1 z^-1 + ...)` of a
/// model, in capacity `N`.
fn polynomials<T: Real, const N: usize, const P: usize>(
    model: &ArxModel<T, P>,
) -> Result<(Poly<T, N>, Poly<T, N>), Error> {
    let s = model.structure();
    let mut ac = [T::zero(); N];
    let na = s.na();
    if na + 1 > N {
        return Err(Error::CapacityExceeded("na"));
    }
    if let Some(c) = ac.first_mut() {
        *c = T::one();
    }
    for (slot, x) in ac.iter_mut().skip(1).zip(model.a()) {
        *slot = *x;
    }
    let nb_len = s.delay() + s.nb();
    if nb_len > N {
        return Err(Error::CapacityExceeded("delay"));
    }
    let mut bc = [T::zero(); N];
    for (slot, x) in bc.iter_mut().skip(s.delay()).zip(model.b()) {
        *slot = *x;
    }
    let a = Poly::from_slice(ac.get(..na + 1).unwrap_or(&[])).map_err(|e| e.renamed("a"))?;
    let b = Poly::from_slice(bc.get(..nb_len).unwrap_or(&[])).map_err(|e| e.renamed("b"))?;
    Ok((a, b))
}

/// The law's coefficients are finite and within `max_coefficient`, and it
/// solves `A R + B G = Td` to `sqrt(eps) (1 + c)`.
fn well_conditioned<T: Real, const N: usize>(
    law: &RstLaw<T, N>,
    a: &Poly<T, N>,
    b: &Poly<T, N>,
    td: &Poly<T, N>,
    sg: &Safeguards<T>,
) -> bool {
    let (f, g, r) = (law.f().coeffs(), law.g().coeffs(), law.r().coeffs());
    let c = max_abs(f).max(max_abs(g));
    if !c.is_finite() || c > sg.max_coefficient || !law.h().is_finite() {
        return false;
    }
    let scale = T::one() + c.max(max_abs(a.coeffs())).max(max_abs(b.coeffs()));
    let tol = T::default_epsilon().sqrt() * scale;
    bezout_residual(a.coeffs(), r, b.coeffs(), g, td.coeffs()) <= tol
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::identify::ArxStructure;
    use crate::presets::seed002::seed002_model;
    use crate::presets::seed002::Seed002Adaptive;
    use crate::presets::seed002::SEED002_A;
    use crate::presets::seed002::SEED002_B;
    use crate::presets::seed002::SEED002_D;
    use crate::presets::seed002::SEED002_P0;
    use crate::presets::seed002::SEED002_SAMPLE_TIME;
    use crate::presets::seed002::SEED002_TD;

    use crate::sim::noise::WhiteNoise;

    /// Seed 002's Table 3 model as the plant (always f64), eq. (11) written
    /// out: `y(k) = -a1 y(k-1) - a2 y(k-2) - a3 y(k-3) + b0 u(k-3) +
    /// b1 u(k-4) + b2 u(k-5) + d + n(k)`, `n` white with std `sigma` V
    /// (equation error). `output()` gives `y(k)`, `apply(u)` stores `u(k)`.
    struct ArxPlant {
        a: [f64; 3],
        b: [f64; 3],
        d: f64,
        past_y: [f64; 3],
        past_u: [f64; 5],
        sigma: f64,
        rng: WhiteNoise<f64>,
    }

    impl ArxPlant {
        /// At rest at output `y0` (its steady duty cycle in the history).
        fn table3(y0: f64, sigma: f64, seed: u64) -> Self {
            let mut p = Self {
                a: SEED002_A,
                b: SEED002_B,
                d: SEED002_D,
                past_y: [y0; 3],
                past_u: [0.0; 5],
                sigma,
                rng: WhiteNoise::new(1.0, seed).unwrap(),
            };
            p.past_u = [p.steady_duty(y0); 5];
            p
        }
        fn steady_duty(&self, y: f64) -> f64 {
            ((1.0 + self.a.iter().sum::<f64>()) * y - self.d) / self.b.iter().sum::<f64>()
        }
        fn output(&mut self) -> f64 {
            let (a, b, y, u) = (self.a, self.b, self.past_y, self.past_u);
            let v = -a[0] * y[0] - a[1] * y[1] - a[2] * y[2]
                + b[0] * u[2]
                + b[1] * u[3]
                + b[2] * u[4]
                + self.d
                + self.sigma * self.rng.sample();
            self.past_y.rotate_right(1);
            self.past_y[0] = v;
            v
        }
        fn apply(&mut self, u: f64) {
            self.past_u.rotate_right(1);
            self.past_u[0] = u;
        }
        fn gain(&self) -> f64 {
            self.b.iter().sum()
        }
    }

    /// `B / A` at `f` Hz (Ts = 25 ms, delay 3) as (magnitude, phase).
    fn response(a: &[f64], b: &[f64], f: f64) -> (f64, f64) {
        let w = 2.0 * core::f64::consts::PI * f * SEED002_SAMPLE_TIME;
        let (mut num, mut den) = ((0.0, 0.0), (1.0, 0.0));
        for (i, ai) in a.iter().enumerate() {
            let t = -w * (i as f64 + 1.0);
            den = (den.0 + ai * t.cos(), den.1 + ai * t.sin());
        }
        for (i, bi) in b.iter().enumerate() {
            let t = -w * (i as f64 + 3.0);
            num = (num.0 + bi * t.cos(), num.1 + bi * t.sin());
        }
        (
            num.0.hypot(num.1) / den.0.hypot(den.1),
            num.1.atan2(num.0) - den.1.atan2(den.0),
        )
    }

    /// Worst relative error of the model's frequency response against the
    /// plant's over 0.05 .. 1 Hz (the closed loop's band: Td's time
    /// constant is 0.7 s).
    fn response_error(m: &ArxModel<f64, 7>, plant: &ArxPlant) -> f64 {
        [0.05, 0.1, 0.2, 0.5, 1.0]
            .iter()
            .map(|&f| {
                let (mt, pt) = response(&plant.a, &plant.b, f);
                let (me, pe) = response(m.a(), m.b(), f);
                let (xt, yt) = (mt * pt.cos(), mt * pt.sin());
                let (xe, ye) = (me * pe.cos(), me * pe.sin());
                (xe - xt).hypot(ye - yt) / mt
            })
            .fold(0.0, f64::max)
    }

    /// Square wave 0.7 <-> 1.3 V (Fig. 7's range) with period 10 s (400
    /// samples): each half period is seven closed-loop time constants, so
    /// the steady state is reached.
    const PERIOD: usize = 400;
    fn square(k: usize) -> f64 {
        if (k / (PERIOD / 2)) % 2 == 0 {
            0.7
        } else {
            1.3
        }
    }

    /// Table 3 with `B` scaled by 0.6, `A` off by up to 0.08 per
    /// coefficient and `d = 0`: a model from other conditions.
    fn perturbed_model<T: Real>() -> ArxModel<T, 7> {
        ArxModel::from_coefficients(
            ArxStructure::SEED002,
            &[-2.40, 1.92, -0.515].map(T::lit),
            &SEED002_B.map(|b| T::lit(0.6 * b)),
            T::zero(),
        )
        .unwrap()
    }

    /// Per-run record: the mean signed error `r - y` over the last second
    /// of each half period (steady state), the largest |u| excursion and
    /// the a-priori prediction errors.
    #[derive(Default)]
    struct Run {
        steady_errors: Vec<f64>,
        u_min: f64,
        u_max: f64,
        worst_late_error: f64,
        prediction_errors: Vec<f64>,
    }

    /// Runs `c` on `plant` for `n` samples from rest at 0.7 V; `change` is
    /// called at every sample with `k` (to step the plant).
    fn run<T: Real>(
        c: &mut Seed002Adaptive<T>,
        plant: &mut ArxPlant,
        n: usize,
        mut change: impl FnMut(usize, &mut ArxPlant),
    ) -> Run {
        c.preset(T::lit(plant.steady_duty(0.7))).unwrap();
        let mut out = Run {
            u_min: f64::INFINITY,
            u_max: f64::NEG_INFINITY,
            ..Run::default()
        };
        let mut acc = 0.0;
        for k in 0..n {
            change(k, plant);
            let y = plant.output();
            let r = square(k);
            let u = c.step(T::lit(r), T::lit(y)).as_f64();
            plant.apply(u);
            out.u_min = out.u_min.min(u);
            out.u_max = out.u_max.max(u);
            let phase = k % (PERIOD / 2);
            if phase >= PERIOD / 2 - 40 {
                acc += r - y;
            }
            if phase == PERIOD / 2 - 1 {
                out.steady_errors.push(acc / 40.0);
                acc = 0.0;
            }
            // after 3 s of a half period the loop must be close
            if phase >= 120 {
                out.worst_late_error = out.worst_late_error.max((r - y).abs());
            }
            if let Some(e) = c.report().rls.and_then(|o| o.error()) {
                out.prediction_errors.push(e.as_f64());
            }
        }
        out
    }

    fn rms(x: &[f64]) -> f64 {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
    }

    fn with_p0(p0: f64, regressors: Regressors<f64>) -> AdaptiveConfig<f64, 12> {
        let base = AdaptiveConfig::<f64, 12>::seed002().unwrap();
        let rls = RlsConfig::builder(7).p0(p0).build().unwrap();
        AdaptiveConfig::builder(SEED002_SAMPLE_TIME, *base.td(), rls)
            .regressors(regressors)
            .limits(0.0, 1.0)
            .build()
            .unwrap()
    }

    /// Largest |steady error| over the half periods from `from` on.
    fn worst(errors: &[f64], from: usize) -> f64 {
        errors[from..].iter().fold(0.0f64, |m, e| m.max(e.abs()))
    }

    fn mean(errors: &[f64], from: usize) -> f64 {
        errors[from..].iter().sum::<f64>() / (errors.len() - from) as f64
    }

    #[test]
    fn seed002_start_is_eq_22_24() {
        let c = Seed002Adaptive::<f64>::seed002().unwrap();
        let law = c.law();
        assert!(law.integrator());
        assert_eq!(law.f().degree(), 7);
        assert_eq!(law.g().degree(), 6);
        assert_eq!((law.reference_gain() * 1e4).round() / 1e4, 0.0425);
        assert!((law.g().coeff(0) - 1.6653).abs() < 0.005);
        assert_eq!(c.model().a(), &SEED002_A);
        assert_eq!(c.model().b(), &SEED002_B);
        // high-pass regressors: the filtered equation has no offset
        assert_eq!(c.model().offset(), 0.0);
        assert_eq!(c.design_model().offset(), SEED002_D);
        assert_eq!(c.config().regressors(), Regressors::HighPass { pole: 0.9 });
        assert_eq!(c.config().limits(), (0.0, 1.0));
        // Table 3's largest pole, quoted in Safeguards::seed002
        let (a, _) = polynomials::<f64, 12, 7>(&seed002_model().unwrap()).unwrap();
        assert!((a.max_root_modulus().unwrap() - 0.9598).abs() < 1e-4);
    }

    /// From a perturbed model (B 40 % low, A off, d = 0) on the Table 3
    /// plant, 4 min of the 0.1 Hz square wave, with both regressor choices:
    /// noise-free, zero steady-state error (< 1e-4 V at the end of every
    /// half period after the first minute); with 0.2 mV equation noise, the
    /// estimate converges (frequency response over 0.05-1 Hz within 5 %,
    /// B(1) within 15 %, a-priori prediction error at the noise level) and
    /// the steady-state error is noise only (mean over half periods ~ 0).
    #[test]
    fn tracks_square_wave_from_a_perturbed_model() {
        for (name, cfg) in [
            ("default", AdaptiveConfig::<f64, 12>::seed002().unwrap()),
            ("levels", with_p0(100.0, Regressors::Levels)),
        ] {
            for sigma in [0.0, 2e-4] {
                let mut plant = ArxPlant::table3(0.7, sigma, 11);
                let mut c = Seed002Adaptive::<f64>::new(cfg, &perturbed_model()).unwrap();
                let before = response_error(&c.model(), &plant);
                let out = run(&mut c, &mut plant, 9600, |_, _| {});
                let after = response_error(&c.model(), &plant);
                let pe = rms(&out.prediction_errors[out.prediction_errors.len() - 2000..]);
                let b1: f64 = c.model().b().iter().sum();
                let (w, m) = (worst(&out.steady_errors, 6), mean(&out.steady_errors, 6));
                println!(
                    "perturbed start ({name}, noise {sigma:.0e} V): steady error worst {w:.1e} V, mean {m:.1e} V; \
                     response error {before:.2} -> {after:.3}; B(1) {b1:.4} (plant {:.4}); \
                     prediction rms {pe:.2e}; u in [{:.3}, {:.3}]; {:?}",
                    plant.gain(),
                    out.u_min,
                    out.u_max,
                    c.counters()
                );
                assert!(before > 0.3);
                assert!(out.u_min > 0.0 && out.u_max < 1.0);
                assert!(out.worst_late_error < 0.05);
                assert!(after < 0.05, "{after}");
                assert!((b1 / plant.gain() - 1.0).abs() < 0.15, "{b1}");
                assert_eq!(c.counters().refused, 0);
                if sigma == 0.0 {
                    assert!(w < 1e-4, "{:?}", out.steady_errors);
                } else {
                    assert!(m.abs() < 1e-3 && w < 1e-2, "{:?}", out.steady_errors);
                    assert!(pe < 1.2 * sigma, "{pe}");
                }
            }
        }
    }

    /// Seed 002 Fig. 11: the supply pressure steps 200 -> 300 kPa. Here
    /// the plant's B grows by 30 % at 2 min; the default loop (started from
    /// Table 3) stays stable with zero steady-state error (noise-free:
    /// < 1e-4 V) and its model moves towards the new plant (the frequency
    /// response error to the new plant, 0.23 for Table 3, falls; slowly,
    /// since seed 002's forgetting remembers about 1e5 samples unless the
    /// prediction error exceeds 10 mV).
    #[test]
    fn gain_step_keeps_tracking() {
        let step_at = 4800;
        let step = |k: usize, p: &mut ArxPlant| {
            if k == step_at {
                for b in p.b.iter_mut() {
                    *b *= 1.3;
                }
            }
        };
        for sigma in [0.0, 2e-4] {
            let mut plant = ArxPlant::table3(0.7, sigma, 5);
            let mut c = Seed002Adaptive::<f64>::seed002().unwrap();
            let out = run(&mut c, &mut plant, 14400, step);
            let table3 = response_error(&seed002_model().unwrap(), &plant);
            let after = response_error(&c.model(), &plant);
            let from = step_at / 200 + 2;
            let (w, m) = (
                worst(&out.steady_errors, from),
                mean(&out.steady_errors, from),
            );
            println!(
                "gain step (noise {sigma:.0e} V): steady error after it worst {w:.1e} V, mean {m:.1e} V; \
                 response error to the new plant {table3:.3} (Table 3) -> {after:.3}; \
                 worst late error {:.3} V; u in [{:.3}, {:.3}]; {:?}",
                out.worst_late_error,
                out.u_min,
                out.u_max,
                c.counters()
            );
            assert!((table3 - 0.23).abs() < 0.01);
            assert!(after < 0.9 * table3, "{after}");
            assert!(out.u_min > 0.0 && out.u_max < 1.0);
            if sigma == 0.0 {
                assert!(w < 1e-4, "{:?}", out.steady_errors);
            } else {
                assert!(m.abs() < 1e-3 && w < 1e-2, "{:?}", out.steady_errors);
            }
        }
    }

    /// Why the default feeds the estimator high-passed signals (module
    /// docs): after the same +30 % gain step, seed 002's level regressors
    /// pull the estimate the wrong way (B(1) falls to an eighth, the
    /// model's response moves away from the new plant's) while the loop
    /// still holds its set points; the high-pass estimate moves towards it.
    #[test]
    fn levels_misread_a_gain_step() {
        let step = |k: usize, p: &mut ArxPlant| {
            if k == 4800 {
                for b in p.b.iter_mut() {
                    *b *= 1.3;
                }
            }
        };
        let sigma = 2e-4;
        let table3_gain: f64 = SEED002_B.iter().sum();
        let mut results = Vec::new();
        for (name, regressors) in [
            ("levels", Regressors::Levels),
            ("high-pass", Regressors::HighPass { pole: 0.9 }),
        ] {
            let mut plant = ArxPlant::table3(0.7, sigma, 5);
            let mut c = Seed002Adaptive::<f64>::new(
                with_p0(SEED002_P0, regressors),
                &seed002_model().unwrap(),
            )
            .unwrap();
            let out = run(&mut c, &mut plant, 14400, step);
            let b1: f64 = c.model().b().iter().sum();
            let err = response_error(&c.model(), &plant);
            println!(
                "after the gain step ({name}): B(1) {b1:.4} (plant {:.4}), response error {err:.3}, \
                 worst steady error {:.1e} V",
                plant.gain(),
                worst(&out.steady_errors, 26)
            );
            results.push((b1, err));
        }
        let (levels, high_pass) = (results[0], results[1]);
        assert!(levels.0 < 0.6 * table3_gain, "{levels:?}");
        assert!(levels.1 > 0.5, "{levels:?}");
        assert!(high_pass.1 < 0.9 * 0.231, "{high_pass:?}");
    }

    #[test]
    fn f32_tracks_and_converges() {
        let sigma = 2e-4;
        let mut plant = ArxPlant::table3(0.7, sigma, 11);
        let mut c = Seed002Adaptive::<f32>::new(
            AdaptiveConfig::seed002().unwrap(),
            &perturbed_model::<f32>(),
        )
        .unwrap();
        let out = run(&mut c, &mut plant, 9600, |_, _| {});
        let m = c.model();
        let theta = SVector::<f64, 7>::from_iterator(m.theta().iter().map(|x| x.as_f64()));
        let m64 = ArxModel::new(m.structure(), &theta).unwrap();
        let after = response_error(&m64, &plant);
        let (w, mn) = (worst(&out.steady_errors, 6), mean(&out.steady_errors, 6));
        println!(
            "f32 perturbed start: steady error worst {w:.1e} V, mean {mn:.1e} V; response error {after:.3}; {:?}",
            c.counters()
        );
        assert!(out.u_min > 0.0 && out.u_max < 1.0);
        assert!(mn.abs() < 1e-3 && w < 1e-2);
        assert!(after < 0.1, "{after}");
        assert!(c.counters().redesigns > 9000);
    }

    #[test]
    fn poor_excitation_freezes_the_estimator() {
        // noise-free plant resting on its set point: nothing to learn
        let mut plant = ArxPlant::table3(0.7, 0.0, 1);
        let mut c = Seed002Adaptive::<f64>::seed002().unwrap();
        c.preset(plant.steady_duty(0.7)).unwrap();
        let theta = *c.rls().theta();
        let law = *c.law();
        for _ in 0..400 {
            let y = plant.output();
            let u = c.step(0.7, y);
            plant.apply(u);
        }
        assert_eq!(c.report().redesign, Redesign::Kept(Keep::PoorExcitation));
        assert_eq!(c.report().rls, None);
        assert!(c.counters().frozen > 390, "{:?}", c.counters());
        assert_eq!(c.counters().redesigns, 0);
        assert_eq!(*c.rls().theta(), theta);
        assert_eq!(*c.law(), law);
        // a reference step excites at once
        let y = plant.output();
        let u = c.step(1.0, y);
        plant.apply(u);
        assert!(c.report().excitation > 1e-3);
        assert!(
            matches!(c.report().redesign, Redesign::Done { .. }),
            "{:?}",
            c.report()
        );
    }

    #[test]
    fn gain_projection_bounds_the_design_model() {
        // the perturbed model's B(1) is 0.6 of the plant's; allowing only
        // +-2 % around it forces the projection as the estimate grows
        let cfg = AdaptiveConfig::builder(
            SEED002_SAMPLE_TIME,
            *AdaptiveConfig::<f64, 12>::seed002().unwrap().td(),
            RlsConfig::builder(7).p0(SEED002_P0).build().unwrap(),
        )
        .regressors(Regressors::HighPass { pole: 0.9 })
        .limits(0.0, 1.0)
        .safeguards(Safeguards {
            gain_ratio_min: 0.98,
            gain_ratio_max: 1.02,
            ..Safeguards::seed002()
        })
        .build()
        .unwrap();
        let start = perturbed_model::<f64>();
        let b0: f64 = start.b().iter().sum();
        let mut plant = ArxPlant::table3(0.7, 2e-4, 3);
        let mut c = Seed002Adaptive::<f64>::new(cfg, &start).unwrap();
        let out = run(&mut c, &mut plant, 4800, |_, _| {});
        let estimated: f64 = c.model().b().iter().sum();
        let designed: f64 = c.design_model().b().iter().sum();
        println!(
            "projection: estimate B(1) {estimated:.4}, design model {designed:.4} (bounds {:.4}..{:.4}); {:?}",
            0.98 * b0,
            1.02 * b0,
            c.counters()
        );
        assert!(estimated > 1.02 * b0);
        assert!(designed <= 1.02 * b0 * (1.0 + 1e-12) && designed >= 0.98 * b0 * (1.0 - 1e-12));
        assert!(c.counters().projections > 1000);
        // H = G(1) = Td(1) / B(1) of the projected model
        let td1: f64 = SEED002_TD.iter().sum();
        assert!((c.law().reference_gain() - td1 / designed).abs() < 1e-9);
        // the loop still tracks (more slowly, with the too-high gain)
        assert!(out.u_min > 0.0 && out.u_max < 1.0);
        assert!(mean(&out.steady_errors, 6).abs() < 2e-3);
    }

    #[test]
    fn pole_bound_refuses_redesigns() {
        // Table 3's A has a root at 0.96: a bound of 0.9 refuses every law
        let cfg = AdaptiveConfig::builder(
            SEED002_SAMPLE_TIME,
            *AdaptiveConfig::<f64, 12>::seed002().unwrap().td(),
            RlsConfig::builder(7).p0(SEED002_P0).build().unwrap(),
        )
        .regressors(Regressors::HighPass { pole: 0.9 })
        .limits(0.0, 1.0)
        .safeguards(Safeguards {
            max_pole_modulus: 0.9,
            ..Safeguards::seed002()
        })
        .build()
        .unwrap();
        let mut c = Seed002Adaptive::<f64>::new(cfg, &seed002_model().unwrap()).unwrap();
        let law = *c.law();
        let mut plant = ArxPlant::table3(0.7, 2e-4, 9);
        let out = run(&mut c, &mut plant, 2000, |_, _| {});
        assert_eq!(c.counters().redesigns, 0);
        assert!(c.counters().refused > 1000);
        assert_eq!(*c.law(), law);
        assert_eq!(c.report().redesign, Redesign::Kept(Keep::PoleModulus));
        // the fixed Table 3 controller tracks anyway
        assert!(mean(&out.steady_errors, 2).abs() < 2e-3);
    }

    #[test]
    fn construction_validates() {
        let cfg = AdaptiveConfig::<f64, 12>::seed002().unwrap();
        // a law with |g_0| = 1.67 > 1 is "ill-conditioned" by this bound
        let tight = AdaptiveConfig::builder(cfg.ts(), *cfg.td(), *cfg.rls())
            .safeguards(Safeguards {
                max_coefficient: 1.0,
                ..Safeguards::seed002()
            })
            .build()
            .unwrap();
        let table3 = seed002_model::<f64, 7>().unwrap();
        assert_eq!(
            Seed002Adaptive::<f64>::new(tight, &table3).err(),
            Some(Error::Inconsistent("initial"))
        );
        // B(1) = 0
        let flat = ArxModel::from_coefficients(
            ArxStructure::SEED002,
            &SEED002_A,
            &[0.01, -0.02, 0.01],
            0.0,
        )
        .unwrap();
        assert_eq!(
            Seed002Adaptive::<f64>::new(cfg, &flat).err(),
            Some(Error::Inconsistent("initial"))
        );
        // the RLS must match the structure
        let wrong =
            AdaptiveConfig::builder(cfg.ts(), *cfg.td(), RlsConfig::builder(6).build().unwrap())
                .build()
                .unwrap();
        assert_eq!(
            Seed002Adaptive::<f64>::new(wrong, &table3).err(),
            Some(Error::Inconsistent("n"))
        );
        // F of degree 7 needs (1 - z^-1) F in N = 9 coefficients; N = 8 fails
        let small = AdaptiveConfig::<f64, 8>::seed002().unwrap();
        assert!(AdaptivePolePlacement::<f64, 8, 7, 8>::new(small, &table3).is_err());
        let minimum = AdaptiveConfig::builder(small.ts(), *small.td(), *small.rls())
            .order(DesignOrder::Minimum)
            .limits(0.0, 1.0)
            .build()
            .unwrap();
        assert!(AdaptivePolePlacement::<f64, 8, 7, 8>::new(minimum, &table3).is_ok());
    }

    #[test]
    fn builder_validates() {
        let cfg = AdaptiveConfig::<f64, 12>::seed002().unwrap();
        let b = AdaptiveConfig::builder(cfg.ts(), *cfg.td(), *cfg.rls());
        assert!(b.build().is_ok());
        assert_eq!(
            AdaptiveConfig::builder(0.0, *cfg.td(), *cfg.rls()).build(),
            Err(Error::NotPositive("ts"))
        );
        let not_monic = Poly::<f64, 12>::from_slice(&[2.0, -1.0]).unwrap();
        assert_eq!(
            AdaptiveConfig::builder(cfg.ts(), not_monic, *cfg.rls()).build(),
            Err(Error::Inconsistent("td"))
        );
        assert_eq!(
            b.limits(1.0, 0.0).build(),
            Err(Error::Inconsistent("out_min"))
        );
        assert_eq!(
            b.limits(f64::NAN, 1.0).build(),
            Err(Error::NonFinite("out_min"))
        );
        assert_eq!(
            b.regressors(Regressors::HighPass { pole: 1.0 }).build(),
            Err(Error::OutOfRange("pole"))
        );
        assert_eq!(
            b.regressors(Regressors::HighPass { pole: -0.1 }).build(),
            Err(Error::Negative("pole"))
        );
        let sg = Safeguards::<f64>::seed002();
        for (bad, err) in [
            (
                Safeguards {
                    gain_ratio_min: 5.0,
                    ..sg
                },
                Error::Inconsistent("gain_ratio_min"),
            ),
            (
                Safeguards {
                    gain_ratio_min: 0.0,
                    ..sg
                },
                Error::NotPositive("gain_ratio_min"),
            ),
            (
                Safeguards {
                    max_pole_modulus: f64::NAN,
                    ..sg
                },
                Error::NonFinite("max_pole_modulus"),
            ),
            (
                Safeguards {
                    max_coefficient: -1.0,
                    ..sg
                },
                Error::NotPositive("max_coefficient"),
            ),
            (
                Safeguards {
                    min_excitation: -1.0,
                    ..sg
                },
                Error::Negative("min_excitation"),
            ),
            (
                Safeguards {
                    excitation_smoothing: 1.0,
                    ..sg
                },
                Error::OutOfRange("excitation_smoothing"),
            ),
        ] {
            assert_eq!(b.safeguards(bad).build(), Err(err));
        }
    }

    #[test]
    fn bad_readings_hold_the_command() {
        let mut plant = ArxPlant::table3(0.7, 2e-4, 4);
        let mut c = Seed002Adaptive::<f64>::seed002().unwrap();
        let _ = run(&mut c, &mut plant, 250, |_, _| {});
        let u = c.output();
        let theta = *c.rls().theta();
        let law = *c.law();
        assert_eq!(c.step(f64::NAN, 0.8), u);
        assert_eq!(c.report().redesign, Redesign::Kept(Keep::BadInput));
        assert_eq!(c.step(1.3, f64::INFINITY), u);
        assert_eq!(*c.rls().theta(), theta);
        assert_eq!(*c.law(), law);
        // the regressor (and the high-pass filters) restart: one sample to
        // seed the filter, then depth = 5 samples to fill the history
        for _ in 0..6 {
            let y = plant.output();
            let v = c.step(1.3, y);
            plant.apply(v);
            assert_eq!(c.report().redesign, Redesign::Kept(Keep::NoUpdate));
            assert!(v.is_finite());
        }
        let y = plant.output();
        c.step(1.3, y);
        assert!(c.report().rls.is_some());
    }

    #[test]
    fn preset_and_reset() {
        let mut c = Seed002Adaptive::<f64>::seed002().unwrap();
        c.preset(0.664).unwrap();
        // on the set point: the first command is the preset one
        assert!((c.step(0.7, 0.7) - 0.664).abs() < 1e-12);
        assert_eq!(c.preset(f64::NAN), Err(Error::NonFinite("output")));
        let mut plant = ArxPlant::table3(0.7, 2e-4, 8);
        let _ = run(&mut c, &mut plant, 1000, |_, _| {});
        assert!(c.counters().redesigns > 0);
        let fresh = Seed002Adaptive::<f64>::seed002().unwrap();
        c.reset();
        assert_eq!(*c.counters(), Counters::default());
        assert_eq!(c.law(), fresh.law());
        assert_eq!(c.rls().theta(), fresh.rls().theta());
        assert_eq!(c.output(), 0.0);
    }
}
