//! Torque and force estimation without a torque sensor (seed 000 section 4,
//! eq. 4-6).
//!
//! Two estimates of the torque the muscle pair puts on the arm, both in the
//! lifting sense of eq. (9) (positive holds the arm up, against gravity):
//! - `tau_pres`, eq. (4): the estimator's own static muscle model (eq. 2-3,
//!   no hysteresis) at the measured pressures and angle. Right whenever the
//!   model is; the hysteresis it ignores makes it wrong in free motion.
//! - `tau_newt`, eq. (5): Newton's law for the free arm,
//!   `tau_newt = S(theta) - I theta'' - b omega`, with `S` the static term of
//!   eq. (15), velocity and acceleration from a filtered differentiator of
//!   the encoder. Right in free motion, blind to an obstacle's reaction.
//!
//! The seed prints eq. (5) as `m g L sin(theta - beta) - N m_p g L_p
//! sin(theta - beta_p) + theta'' I_o`; eq. (9), (12) and (15) give the tip
//! mass the same sign as the arm and the inertia term the opposite sign of
//! gravity, so we read those two signs of eq. (5) as typos and use the form
//! above (docs/interaction.md). The viscous pivot friction `b omega` is our
//! addition: the plant has it, so the estimator's model does too.
//!
//! A contact observer watches the residual `tau_newt - tau_pres`, which is
//! the obstacle's push when the arm is blocked and only the model error
//! otherwise, and the hybrid estimate cross-fades from `tau_newt` (free) to
//! `tau_pres` (contact). The tip force is eq. (6) applied to the part of the
//! actuator torque that is not holding the arm up:
//! `F_est = (S(theta) - tau_est) / l`, the force the arm exerts at distance
//! `l` from the pivot (positive pushing toward the lower stop).

use crate::error::{in_range, positive, Error};
use crate::pipeline::{Measurements, MusclePair, Report};
use crate::plant::muscle::MuscleModel;
use crate::plant::rig::{gravity_torque_of, ArmConfig, JointGeometry};
use crate::real::Real;

/// Configuration of the filtered differentiator.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct DifferentiatorConfig<T> {
    /// Sample time (s).
    pub ts: T,
    /// Natural frequency of the filter (Hz).
    pub cutoff_hz: T,
    /// Damping ratio of the filter.
    pub damping: T,
}

impl<T: Real> DifferentiatorConfig<T> {
    /// Checks every field. With `a = w Ts` the update's characteristic
    /// polynomial is `l^2 - (2 - a^2 - 2 z a) l + (1 - 2 z a)`, stable (Jury)
    /// iff `2 z a + a^2 / 2 < 2`; we also ask `a <= 1`, so that the filter
    /// is a fair discretisation of the continuous one. A cutoff that breaks
    /// either is reported as `cutoff_hz`.
    pub fn validated(self) -> Result<Self, Error> {
        positive("ts", self.ts)?;
        positive("cutoff_hz", self.cutoff_hz)?;
        in_range("damping", self.damping, T::lit(0.1), T::lit(10.0))?;
        let a = T::two_pi() * self.cutoff_hz * self.ts;
        let two = T::lit(2.0);
        if a > T::one() || two * self.damping * a + a * a / two >= two {
            return Err(Error::OutOfRange("cutoff_hz"));
        }
        Ok(self)
    }
}

/// A signal through the filter, with its first and second derivatives
/// (for the encoder: angle, velocity, acceleration).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Derivatives<T> {
    /// The filtered signal.
    pub value: T,
    /// Its first derivative (per second).
    pub first: T,
    /// Its second derivative (per second squared).
    pub second: T,
}

/// A second-order state-variable filter used as a differentiator (a
/// standard construction, e.g. Astrom & Murray, *Feedback Systems*, on
/// filtering derivatives; the paper only asks for a filtered derivative):
/// `x1' = x2`, `x2' = w^2 (theta - x1) - 2 z w x2`, so that `x1`, `x2` and
/// `x2'` are the angle, velocity and acceleration through the same
/// low-pass. Discretised by semi-implicit Euler:
///
/// ```text
/// a_k = w^2 (theta_k - x1_k) - 2 z w x2_k
/// x2_{k+1} = x2_k + Ts a_k
/// x1_{k+1} = x1_k + Ts x2_{k+1}
/// ```
///
/// and returns `(x1_k, x2_k, a_k)`. The first sample primes it at rest at
/// that value, so a start does not read as an acceleration. The hybrid
/// estimator runs a second one on `tau_pres`, so that the contact residual
/// compares two torques that went through the same low-pass.
#[derive(Copy, Clone, Debug)]
pub struct Differentiator<T> {
    config: DifferentiatorConfig<T>,
    /// `w^2` and `2 z w` (1/s^2, 1/s), formed once: the update's products
    /// in the same order, so the same bits.
    omega_squared: T,
    two_zeta_omega: T,
    value: T,
    rate: T,
    primed: bool,
}

impl<T: Real> Differentiator<T> {
    /// Validates `config`.
    pub fn new(config: DifferentiatorConfig<T>) -> Result<Self, Error> {
        let config = config.validated()?;
        let omega = T::two_pi() * config.cutoff_hz;
        Ok(Self {
            omega_squared: omega * omega,
            two_zeta_omega: T::lit(2.0) * config.damping * omega,
            config,
            value: T::zero(),
            rate: T::zero(),
            primed: false,
        })
    }

    /// One sample. A non-finite sample, or one so large that the state
    /// would overflow, leaves the state as it is.
    #[inline]
    pub fn update(&mut self, x: T) -> Derivatives<T> {
        if !x.is_finite() {
            return Derivatives {
                value: self.value,
                first: self.rate,
                second: T::zero(),
            };
        }
        if !self.primed {
            self.value = x;
            self.rate = T::zero();
            self.primed = true;
        }
        let out = Derivatives {
            value: self.value,
            first: self.rate,
            second: self.omega_squared * (x - self.value) - self.two_zeta_omega * self.rate,
        };
        let rate = self.rate + self.config.ts * out.second;
        let value = self.value + self.config.ts * rate;
        // A finite but absurd sample (1e36 rad in f32) overflows: report it
        // (the loops then latch a fault) but keep the state finite.
        if crate::pipeline::finite_all([rate, value]) {
            self.rate = rate;
            self.value = value;
        }
        out
    }

    /// Forgets the signal; the next sample primes it again.
    pub fn reset(&mut self) {
        self.primed = false;
        self.value = T::zero();
        self.rate = T::zero();
    }

    /// The configuration.
    pub fn config(&self) -> &DifferentiatorConfig<T> {
        &self.config
    }
}

/// The estimator's own model of the rig: the arm (with the tip mass it
/// believes in), the static muscle model and the lever geometry.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RigModel<T, M, G> {
    arm: ArmConfig<T>,
    muscle: M,
    geometry: G,
    lever: T,
    inertia: T,
    /// Eq. (15)'s moments `[G_s, G_c]` (N*m, [`ArmConfig::gravity_gains`]),
    /// formed once rather than at every tick's `S(theta)`.
    gravity: [T; 2],
}

impl<T: Real, M: MuscleModel<T>, G: JointGeometry<T>> RigModel<T, M, G> {
    /// A model from the arm, muscle and geometry, with eq. (6)'s distance
    /// `lever` (m) from the pivot to where the force is estimated.
    pub fn new(arm: ArmConfig<T>, muscle: M, geometry: G, lever: T) -> Result<Self, Error> {
        let arm = arm.validated()?;
        Ok(Self {
            inertia: arm.inertia(),
            gravity: arm.gravity_gains(),
            arm,
            muscle,
            geometry,
            lever: positive("lever", lever)?,
        })
    }

    /// The same model believing in `tip_mass` (kg) at the tip.
    pub fn with_tip_mass(&self, tip_mass: T) -> Result<Self, Error>
    where
        M: Copy,
        G: Copy,
    {
        let mut arm = self.arm;
        arm.tip_mass = tip_mass;
        Self::new(arm, self.muscle, self.geometry, self.lever)
    }

    /// The arm it believes in.
    pub fn arm(&self) -> &ArmConfig<T> {
        &self.arm
    }

    /// Inertia about the pivot (kg m^2), eq. (10)-(11).
    pub fn inertia(&self) -> T {
        self.inertia
    }

    /// Eq. (6)'s `l` (m).
    pub fn lever(&self) -> T {
        self.lever
    }

    /// Static term `S(theta)` of eq. (15) (N*m): the lifting torque that
    /// holds the arm still at `angle` (rad).
    pub fn static_torque(&self, angle: T) -> T {
        gravity_torque_of(self.gravity, angle.bounded_sin_cos())
    }

    /// `tau_pres`, eq. (4) (N*m, lifting): muscle forces from eq. (2)-(3)
    /// at the measured gauge pressures (Pa) and the contractions of the
    /// measured angle, through the geometry it was given: for the pulley
    /// `r (F_up - F_down)`, for seed 000's lever eq. (4)'s angle-dependent
    /// moment arms. Give it the plant's geometry.
    pub fn pressure_torque(&self, meas: &Measurements<T>) -> T {
        let q = self.geometry.contractions(meas.angle);
        let force = MusclePair {
            up: self.muscle.force(meas.pressure_up, q.up),
            down: self.muscle.force(meas.pressure_down, q.down),
        };
        self.geometry.lifting_torque(meas.angle, force)
    }

    /// `tau_newt`, eq. (5) with the signs of eq. (9)/(15) (N*m, lifting):
    /// `S(theta) - I theta'' - b omega` for angle (rad), velocity (rad/s)
    /// and acceleration (rad/s^2).
    pub fn newton_torque(&self, angle: T, velocity: T, acceleration: T) -> T {
        self.newton_given(self.static_torque(angle), velocity, acceleration)
    }

    /// Eq. (6) on the torque not spent holding the arm: the tip force (N,
    /// positive toward the lower stop) when the actuator gives `torque`
    /// (N*m, lifting) at `angle` (rad).
    pub fn tip_force(&self, angle: T, torque: T) -> T {
        self.force_given(self.static_torque(angle), torque)
    }

    /// [`RigModel::newton_torque`] for an already evaluated `S(theta)`.
    fn newton_given(&self, static_torque: T, velocity: T, acceleration: T) -> T {
        static_torque - self.inertia * acceleration - self.arm.friction * velocity
    }

    /// [`RigModel::tip_force`] for an already evaluated `S(theta)`.
    fn force_given(&self, static_torque: T, torque: T) -> T {
        (static_torque - torque) / self.lever
    }
}

/// Thresholds of the contact observer, on the residual force
/// `(tau_newt - LP tau_pres) / l` (N).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ContactObserverConfig<T> {
    /// Residual force above which contact is declared (N).
    pub enter_force: T,
    /// Residual force below which separation is declared (N), below
    /// `enter_force` (hysteresis).
    pub leave_force: T,
    /// Consecutive samples above `enter_force` needed to declare contact.
    pub enter_samples: u32,
    /// Consecutive samples below `leave_force` needed to declare separation.
    pub leave_samples: u32,
}

impl<T: Real> ContactObserverConfig<T> {
    /// Checks every field.
    pub fn validated(self) -> Result<Self, Error> {
        positive("enter_force", self.enter_force)?;
        positive("leave_force", self.leave_force)?;
        if self.leave_force > self.enter_force {
            return Err(Error::Inconsistent("leave_force"));
        }
        if self.enter_samples == 0 {
            return Err(Error::NotPositive("enter_samples"));
        }
        if self.leave_samples == 0 {
            return Err(Error::NotPositive("leave_samples"));
        }
        Ok(self)
    }
}

/// Decides contact from a residual force with two thresholds and
/// debouncing: the state changes only after the residual has stayed past
/// the other state's threshold for the configured number of samples. The
/// paper asks for "some kind of observer" without saying which; this one
/// is ours (docs/interaction.md §2).
#[derive(Copy, Clone, Debug)]
pub struct ContactObserver<T> {
    config: ContactObserverConfig<T>,
    contact: bool,
    count: u32,
}

impl<T: Real> ContactObserver<T> {
    /// Validates `config`; starts in free motion.
    pub fn new(config: ContactObserverConfig<T>) -> Result<Self, Error> {
        Ok(Self {
            config: config.validated()?,
            contact: false,
            count: 0,
        })
    }

    /// One residual sample (N); returns the contact state. NaN is no
    /// evidence for a change: it restarts the debouncing count.
    #[inline]
    pub fn update(&mut self, residual_force: T) -> bool {
        let c = &self.config;
        let (crossing, needed) = if self.contact {
            (residual_force < c.leave_force, c.leave_samples)
        } else {
            (residual_force > c.enter_force, c.enter_samples)
        };
        if crossing {
            self.count = self.count.saturating_add(1);
            if self.count >= needed {
                self.contact = !self.contact;
                self.count = 0;
            }
        } else {
            self.count = 0;
        }
        self.contact
    }

    /// Back to free motion.
    pub fn reset(&mut self) {
        self.contact = false;
        self.count = 0;
    }
}

/// Everything the hybrid estimator is made of.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct HybridEstimatorConfig<T, M, G> {
    /// The estimator's model of the rig.
    pub model: RigModel<T, M, G>,
    /// The encoder differentiator.
    pub differentiator: DifferentiatorConfig<T>,
    /// The contact observer.
    pub observer: ContactObserverConfig<T>,
    /// Time to cross-fade between `tau_newt` and `tau_pres` after the
    /// observer switches (s); 0 switches at once.
    pub blend_time: T,
}

/// One sample of the hybrid estimator.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Estimate<T> {
    /// Static term `S(theta)` of eq. (15) at the measured angle (N*m),
    /// evaluated once per sample for the estimator and the loops.
    pub static_torque: T,
    /// Filtered velocity (rad/s).
    pub velocity: T,
    /// Filtered acceleration (rad/s^2).
    pub acceleration: T,
    /// `tau_pres` (N*m, lifting), eq. (4).
    pub pressure: T,
    /// `tau_newt` (N*m, lifting), eq. (5).
    pub newton: T,
    /// The hybrid estimate (N*m, lifting): `tau_newt` free, `tau_pres` in
    /// contact, cross-faded in between.
    pub torque: T,
    /// Tip force from the hybrid estimate (N), eq. (6).
    pub force: T,
    /// The observer's residual `(tau_newt - LP tau_pres) / l` (N).
    pub residual_force: T,
    /// The observer's contact state.
    pub contact: bool,
}

/// The hybrid torque estimator of seed 000 section 4: `tau_newt` in free
/// motion, `tau_pres` in contact, switched by a contact observer.
/// The hybrid value is always a convex combination of the two, so a switch
/// never moves it further than their disagreement.
#[derive(Copy, Clone, Debug)]
pub struct HybridEstimator<T, M, G> {
    model: RigModel<T, M, G>,
    differentiator: Differentiator<T>,
    pressure_filter: Differentiator<T>,
    observer: ContactObserver<T>,
    blend_step: T,
    /// 0 = all `tau_newt`, 1 = all `tau_pres`.
    blend: T,
}

impl<T: Real, M: MuscleModel<T>, G: JointGeometry<T>> HybridEstimator<T, M, G> {
    /// Validates `config`.
    pub fn new(config: HybridEstimatorConfig<T, M, G>) -> Result<Self, Error> {
        let differentiator = Differentiator::new(config.differentiator)?;
        let ts = config.differentiator.ts;
        let blend_time = crate::error::non_negative("blend_time", config.blend_time)?;
        Ok(Self {
            model: config.model,
            differentiator,
            pressure_filter: differentiator,
            observer: ContactObserver::new(config.observer)?,
            blend_step: if blend_time > T::zero() {
                (ts / blend_time).min(T::one())
            } else {
                T::one()
            },
            blend: T::zero(),
        })
    }

    /// One sample. Always inlined: one call site per loop, which reads
    /// only part of the [`Estimate`], so the rest is never stored.
    #[inline(always)]
    pub fn update(&mut self, meas: &Measurements<T>) -> Estimate<T> {
        let d = self.differentiator.update(meas.angle);
        let m = &self.model;
        let static_torque = m.static_torque(meas.angle);
        let pressure = m.pressure_torque(meas);
        let newton = m.newton_given(static_torque, d.first, d.second);
        // tau_newt sees the acceleration through the filter; compare it
        // with tau_pres through the same filter, so fast torque changes in
        // free motion do not read as contact.
        let residual_force = (newton - self.pressure_filter.update(pressure).value) / m.lever;
        let contact = self.observer.update(residual_force);
        let target = if contact { T::one() } else { T::zero() };
        self.blend += (target - self.blend).clamped(-self.blend_step, self.blend_step);
        let torque = (T::one() - self.blend) * newton + self.blend * pressure;
        Estimate {
            static_torque,
            velocity: d.first,
            acceleration: d.second,
            pressure,
            newton,
            torque,
            force: m.force_given(static_torque, torque),
            residual_force,
            contact,
        }
    }

    /// Clears the differentiator, the observer and the cross-fade.
    pub fn reset(&mut self) {
        self.differentiator.reset();
        self.pressure_filter.reset();
        self.observer.reset();
        self.blend = T::zero();
    }

    /// The model it estimates with.
    pub fn model(&self) -> &RigModel<T, M, G> {
        &self.model
    }

    /// Sample time (s).
    pub fn ts(&self) -> T {
        self.differentiator.config().ts
    }
}

impl<T: Real> Estimate<T> {
    /// The estimate as a loop report, with the force reference the loop
    /// tracks (NaN for none).
    pub fn report(&self, force_reference: T) -> Report<T> {
        Report {
            torque_pressure: self.pressure,
            torque_newton: self.newton,
            torque_estimate: self.torque,
            force_estimate: self.force,
            force_reference,
            contact: self.contact,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::muscle::Dmsp20;
    use crate::plant::rig::PulleyGeometry;
    use proptest::prelude::*;

    fn model<T: Real>(tip: f64) -> RigModel<T, Dmsp20<T>, PulleyGeometry<T>> {
        RigModel::seed000(T::lit(tip)).unwrap()
    }

    #[test]
    fn differentiator_recovers_a_parabola() {
        // theta = 0.5 + 0.1 t + 0.3 t^2: after the transient, v = 0.1 + 0.6 t
        // lagged by 2z/w, a = 0.6.
        let mut d = Differentiator::new(DifferentiatorConfig::<f64>::seed000()).unwrap();
        let ts = 0.002;
        let mut last = None;
        for k in 0..1000 {
            let t = k as f64 * ts;
            last = Some((t, d.update(0.5 + 0.1 * t + 0.3 * t * t)));
        }
        let (t, out) = last.unwrap();
        assert!((out.second - 0.6).abs() < 1e-3, "{out:?}");
        let lag = 2.0 / (2.0 * core::f64::consts::PI * 10.0);
        assert!(
            (out.first - (0.1 + 0.6 * (t - lag))).abs() < 2e-3,
            "{out:?}"
        );
    }

    #[test]
    fn differentiator_primes_at_rest_and_holds_on_nan() {
        let mut d = Differentiator::new(DifferentiatorConfig::<f32>::seed000()).unwrap();
        let first = d.update(0.7);
        assert_eq!((first.value, first.first, first.second), (0.7, 0.0, 0.0));
        let held = d.update(f32::NAN);
        assert_eq!(held.second, 0.0);
        assert!(held.value.is_finite() && held.first.is_finite());
    }

    #[test]
    fn differentiator_rejects_a_cutoff_it_cannot_integrate() {
        let mut c = DifferentiatorConfig::<f64>::seed000();
        c.cutoff_hz = 200.0;
        assert_eq!(
            Differentiator::new(c).err(),
            Some(Error::OutOfRange("cutoff_hz"))
        );
        c.cutoff_hz = f64::NAN;
        assert_eq!(
            Differentiator::new(c).err(),
            Some(Error::NonFinite("cutoff_hz"))
        );
        // w Ts = 0.23 <= 1 but 2 z w Ts = 4.6: unstable, refused
        c.cutoff_hz = 18.4;
        c.damping = 10.0;
        assert_eq!(
            Differentiator::new(c).err(),
            Some(Error::OutOfRange("cutoff_hz"))
        );
    }

    #[test]
    fn newton_torque_balances_gravity_at_rest() {
        let m = model::<f64>(3.0);
        let a = 50f64.to_radians();
        assert_eq!(m.newton_torque(a, 0.0, 0.0), m.static_torque(a));
        assert!((m.tip_force(a, m.static_torque(a))).abs() < 1e-12);
        // pushing 10 N at the tip takes 10 N * l less lifting torque
        let t = m.static_torque(a) - 10.0 * 0.367;
        assert!((m.tip_force(a, t) - 10.0).abs() < 1e-12);
    }

    #[test]
    fn observer_debounces_and_has_hysteresis() {
        let mut o = ContactObserver::new(ContactObserverConfig::<f64>::seed000()).unwrap();
        assert!(!o.update(20.0) && !o.update(20.0));
        assert!(!o.update(14.0)); // run broken: starts over
        assert!(!o.update(20.0) && !o.update(20.0) && o.update(20.0));
        for _ in 0..100 {
            assert!(o.update(10.0)); // between thresholds: stays
        }
        // NaN is no evidence: it breaks a run of low samples
        for _ in 0..49 {
            assert!(o.update(0.0));
        }
        assert!(o.update(f64::NAN));
        for _ in 0..49 {
            assert!(o.update(0.0));
        }
        assert!(!o.update(0.0)); // the 50th low sample in a row
    }

    #[test]
    fn observer_thresholds_are_checked() {
        let mut c = ContactObserverConfig::<f64>::seed000();
        c.leave_force = 20.0;
        assert_eq!(
            ContactObserver::new(c).err(),
            Some(Error::Inconsistent("leave_force"))
        );
        let mut c = ContactObserverConfig::<f64>::seed000();
        c.enter_samples = 0;
        assert_eq!(
            ContactObserver::new(c).err(),
            Some(Error::NotPositive("enter_samples"))
        );
    }

    fn meas<T: Real>(angle: f64, p_up: f64, p_down: f64) -> Measurements<T> {
        Measurements {
            angle: T::lit(angle),
            pressure_up: T::lit(p_up),
            pressure_down: T::lit(p_down),
            contact_force: T::zero(),
        }
    }

    #[test]
    fn hybrid_switches_to_pressure_in_contact_and_back() {
        let m = model::<f64>(3.0);
        // with a 20 ms (10-sample) cross-fade
        let mut config = HybridEstimatorConfig::seed000(m);
        config.blend_time = 0.02;
        let mut e = HybridEstimator::new(config).unwrap();
        let a = 61.5f64.to_radians();
        // blocked arm, muscles pushing: tau_pres well below S
        let blocked = meas::<f64>(a, 1.5e5, 4.5e5);
        let tau_p = m.pressure_torque(&blocked);
        assert!((m.static_torque(a) - tau_p) / 0.367 > 30.0);
        let mut estimates = [None; 40];
        for slot in estimates.iter_mut() {
            *slot = Some(e.update(&blocked));
        }
        let last = estimates[39].unwrap();
        assert!(last.contact);
        assert_eq!(last.torque, last.pressure);
        for w in estimates.windows(2) {
            let (p, n) = (w[0].unwrap(), w[1].unwrap());
            let lo = n.pressure.min(n.newton);
            let hi = n.pressure.max(n.newton);
            assert!(n.torque >= lo - 1e-9 && n.torque <= hi + 1e-9);
            assert!((n.torque - p.torque).abs() <= (n.pressure - n.newton).abs() / 10.0 + 1e-9);
        }
        // released: the pressures now balance gravity, residual ~0
        let free = e.update(&meas(a, 3.0e5, 3.0e5));
        assert!(free.contact);
        let mut out = free;
        for _ in 0..120 {
            let p = m.static_torque(a);
            // pressures giving tau_pres = S: search the up pressure
            let (mut lo, mut hi) = (0.0, 6e5);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if m.pressure_torque(&meas(a, mid, 3.0e5)) < p {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            out = e.update(&meas(a, lo, 3.0e5));
        }
        assert!(!out.contact);
        assert!((out.torque - out.newton).abs() < 1e-9);
        // the default switches at once: the estimate is one source or the other
        let mut e = HybridEstimator::new(HybridEstimatorConfig::seed000(m)).unwrap();
        for _ in 0..40 {
            let out = e.update(&blocked);
            assert!(
                out.torque
                    == if out.contact {
                        out.pressure
                    } else {
                        out.newton
                    }
            );
        }
        assert!(e.update(&blocked).contact);
    }

    proptest! {
        #[test]
        fn hybrid_estimate_stays_between_its_sources(
            angles in proptest::collection::vec(0.1f64..1.1, 1..60),
            p_up in 0.0f64..6e5,
            p_down in 0.0f64..6e5,
        ) {
            let mut e = HybridEstimator::new(HybridEstimatorConfig::seed000(model::<f64>(2.0))).unwrap();
            for a in angles {
                let out = e.update(&meas(a, p_up, p_down));
                let lo = out.pressure.min(out.newton);
                let hi = out.pressure.max(out.newton);
                prop_assert!(out.torque >= lo - 1e-9 * hi.abs().max(1.0));
                prop_assert!(out.torque <= hi + 1e-9 * hi.abs().max(1.0));
            }
        }

        #[test]
        fn f32_pressure_torque_tracks_f64(a in 0.1f64..1.1, p_up in 0.0f64..6e5, p_down in 0.0f64..6e5) {
            let t64 = model::<f64>(3.0).pressure_torque(&meas(a, p_up, p_down));
            let t32 = model::<f32>(3.0).pressure_torque(&meas(a, p_up, p_down)) as f64;
            prop_assert!((t64 - t32).abs() < 1e-3 + 1e-5 * t64.abs());
        }
    }
}
