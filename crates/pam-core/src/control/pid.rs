//! Discrete PID with explicit sample time, filtered derivative, output
//! limits, anti-windup and bumpless transfer.
//!
//! The gains are unit-agnostic: the output unit per input unit (the
//! position loop of seed 000 uses bar per degree, its pressure loops volt
//! per bar). With error `e_k = r_k - y_k`, sample time `Ts` and derivative
//! filter time constant `Tf`, one update computes
//!
//! ```text
//! s_k = e_k            (derivative on error)   or   -y_k   (on measurement)
//! D_k = (Tf D_{k-1} + kd (s_k - s_{k-1})) / (Tf + Ts)      backward Euler of kd s/(Tf s + 1)
//! v_k = kp e_k + I_k + D_k
//! u_k = clamp(v_k, u_min, u_max)
//! I_{k+1} = clamp(I_k + ki Ts e_k, u_min, u_max)           clamping: skipped while v_k is beyond a
//!                                                          limit and e_k drives it further out
//! I_{k+1} = I_k + Ts (ki e_k + kt (u_k - v_k))             back-calculation, tracking gain kt (1/s)
//! ```
//!
//! On the first update after a reset `s_{k-1} = s_k`, so there is no
//! derivative kick. This is the textbook positional form (Astrom & Murray,
//! *Feedback Systems*, 2nd ed., section 11.5), written out here because the
//! numpy reference in `tests/` implements exactly these lines.

use crate::error::{finite, non_negative, positive, Error};
use crate::pipeline::finite_all;
use crate::real::Real;

/// What the derivative term differentiates.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum DerivativeOn {
    /// The error: reacts to set-point changes too (a velocity feed-forward
    /// on ramps; kicks on steps).
    Error,
    /// The negated measurement: no kick on set-point steps.
    Measurement,
}

/// How the integrator is kept from winding up against the output limits.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum AntiWindup<T> {
    /// Conditional integration: hold the integrator while the output is
    /// saturated and the error pushes it further out.
    Clamping,
    /// Feed the saturation excess back into the integrator with
    /// `tracking_gain` (1/s).
    BackCalculation {
        /// Tracking gain `kt` (1/s), > 0.
        tracking_gain: T,
    },
}

/// Validated PID configuration. Build it with [`PidConfig::builder`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PidConfig<T> {
    kp: T,
    ki: T,
    kd: T,
    ts: T,
    derivative_filter: T,
    derivative_on: DerivativeOn,
    out_min: T,
    out_max: T,
    anti_windup: AntiWindup<T>,
    /// `Tf + Ts` and `ki Ts`, products the update would otherwise form
    /// each sample (set by [`PidBuilder::build`]; the same operations in
    /// the same order, so the outputs are bit for bit those of the
    /// formulas above).
    tf_plus_ts: T,
    ki_ts: T,
    /// No derivative term (`kd = 0`, no filter): `D_k` is zero whatever
    /// `D_{k-1}`, so the update sets it without the arithmetic.
    no_derivative: bool,
}

/// Builder for [`PidConfig`]; every setter is checked in [`PidBuilder::build`].
#[derive(Copy, Clone, Debug)]
pub struct PidBuilder<T> {
    cfg: PidConfig<T>,
}

impl<T: Real> PidConfig<T> {
    /// Starts a configuration with sample time `ts` (s): all gains zero, no
    /// derivative filter, derivative on measurement, unlimited output,
    /// clamping anti-windup.
    pub fn builder(ts: T) -> PidBuilder<T> {
        PidBuilder {
            cfg: PidConfig {
                kp: T::zero(),
                ki: T::zero(),
                kd: T::zero(),
                ts,
                derivative_filter: T::zero(),
                derivative_on: DerivativeOn::Measurement,
                out_min: T::lit(f64::NEG_INFINITY),
                out_max: T::lit(f64::INFINITY),
                anti_windup: AntiWindup::Clamping,
                tf_plus_ts: ts,
                ki_ts: T::zero(),
                no_derivative: true,
            },
        }
    }
    /// Proportional gain.
    pub fn kp(&self) -> T {
        self.kp
    }
    /// Integral gain (per second).
    pub fn ki(&self) -> T {
        self.ki
    }
    /// Derivative gain (seconds).
    pub fn kd(&self) -> T {
        self.kd
    }
    /// Sample time (s).
    pub fn ts(&self) -> T {
        self.ts
    }
    /// Derivative filter time constant (s).
    pub fn derivative_filter(&self) -> T {
        self.derivative_filter
    }
    /// What the derivative acts on.
    pub fn derivative_on(&self) -> DerivativeOn {
        self.derivative_on
    }
    /// Output limits `(min, max)`.
    pub fn limits(&self) -> (T, T) {
        (self.out_min, self.out_max)
    }
    /// The anti-windup scheme.
    pub fn anti_windup(&self) -> AntiWindup<T> {
        self.anti_windup
    }
}

impl<T: Real> PidBuilder<T> {
    /// Sets `kp`, `ki` (1/s) and `kd` (s).
    pub fn gains(mut self, kp: T, ki: T, kd: T) -> Self {
        self.cfg.kp = kp;
        self.cfg.ki = ki;
        self.cfg.kd = kd;
        self
    }
    /// Sets the derivative filter time constant `Tf` (s); 0 disables it.
    pub fn derivative_filter(mut self, tf: T) -> Self {
        self.cfg.derivative_filter = tf;
        self
    }
    /// Chooses what the derivative differentiates.
    pub fn derivative_on(mut self, on: DerivativeOn) -> Self {
        self.cfg.derivative_on = on;
        self
    }
    /// Sets the output limits.
    pub fn limits(mut self, min: T, max: T) -> Self {
        self.cfg.out_min = min;
        self.cfg.out_max = max;
        self
    }
    /// Chooses the anti-windup scheme.
    pub fn anti_windup(mut self, scheme: AntiWindup<T>) -> Self {
        self.cfg.anti_windup = scheme;
        self
    }
    /// Validates and returns the configuration. Gains must be finite and
    /// non-negative (a reverse-acting loop negates its error instead), the
    /// sample time positive, the limits ordered (infinite limits allowed).
    pub fn build(self) -> Result<PidConfig<T>, Error> {
        let mut c = self.cfg;
        positive("ts", c.ts)?;
        non_negative("kp", c.kp)?;
        non_negative("ki", c.ki)?;
        non_negative("kd", c.kd)?;
        non_negative("derivative_filter", c.derivative_filter)?;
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
        if let AntiWindup::BackCalculation { tracking_gain } = c.anti_windup {
            positive("tracking_gain", tracking_gain)?;
        }
        c.tf_plus_ts = c.derivative_filter + c.ts;
        c.ki_ts = c.ki * c.ts;
        c.no_derivative = c.kd == T::zero() && c.derivative_filter == T::zero();
        Ok(c)
    }
}

/// The PID's state: small, `Copy`, cleared by [`Pid::reset`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PidState<T> {
    /// Integrator `I_k` (output units).
    pub integral: T,
    /// Filtered derivative `D_{k-1}` (output units).
    pub derivative: T,
    /// Derivative source of the last update, `s_{k-1}`.
    pub previous_source: T,
    /// Error of the last update.
    pub previous_error: T,
    /// Last (limited) output.
    pub output: T,
    /// False until the first update after a reset.
    pub primed: bool,
}

impl<T: Real> PidState<T> {
    fn cleared() -> Self {
        Self {
            integral: T::zero(),
            derivative: T::zero(),
            previous_source: T::zero(),
            previous_error: T::zero(),
            output: T::zero(),
            primed: false,
        }
    }
}

/// A discrete PID controller.
#[derive(Copy, Clone, Debug)]
pub struct Pid<T> {
    config: PidConfig<T>,
    state: PidState<T>,
}

impl<T: Real> Pid<T> {
    /// A controller with cleared state.
    pub fn new(config: PidConfig<T>) -> Self {
        Self {
            config,
            state: PidState::cleared(),
        }
    }

    /// One sample: returns the limited output for set-point `r` and
    /// measurement `y`. A non-finite `r` or `y` leaves the state untouched
    /// and returns the last output, so NaN never enters the integrator.
    /// Always inlined: a cascade tick runs three or more, and a call with
    /// its spills costs about as much as the arithmetic, and inlined the
    /// compiler can fold a caller's own finiteness check of `r` and `y`
    /// into this one.
    #[inline(always)]
    pub fn update(&mut self, r: T, y: T) -> T {
        if !finite_all([r, y]) {
            return self.state.output;
        }
        self.update_finite(r, y)
    }

    /// [`Pid::update`] after its input check, for a caller that has checked
    /// `r` and `y` finite itself, once for several controllers
    /// ([`ScheduledForcePid`](crate::control::schedule::ScheduledForcePid),
    /// [`PressureLoops`](crate::control::cascade::PressureLoops)).
    #[inline(always)]
    pub(crate) fn update_finite(&mut self, r: T, y: T) -> T {
        let e = r - y;
        let source = match self.config.derivative_on {
            DerivativeOn::Error => e,
            DerivativeOn::Measurement => -y,
        };
        self.update_from(e, source)
    }

    /// [`Pid::update_finite`] for a caller that knows what the derivative
    /// acts on: the error `e` and the derivative's source `source` (`e` or
    /// `-y`, as configured), both finite.
    #[inline(always)]
    pub(crate) fn update_from(&mut self, e: T, source: T) -> T {
        let c = &self.config;
        let s = &mut self.state;
        if !s.primed {
            s.previous_source = source;
            s.primed = true;
        }
        // (Tf D + kd ds) / (Tf + Ts) with Tf = kd = 0 is a zero (its sign
        // aside, which no output keeps: v + 0 = v but for v = -0)
        s.derivative = if c.no_derivative {
            T::zero()
        } else {
            (c.derivative_filter * s.derivative + c.kd * (source - s.previous_source))
                / c.tf_plus_ts
        };
        s.previous_source = source;
        let v = c.kp * e + s.integral + s.derivative;
        let u = v.clamped(c.out_min, c.out_max);
        match c.anti_windup {
            AntiWindup::Clamping => {
                let pushing_out = if v > c.out_max {
                    e > T::zero()
                } else {
                    v < c.out_min && e < T::zero()
                };
                if !pushing_out {
                    s.integral = (s.integral + c.ki_ts * e).clamped(c.out_min, c.out_max);
                }
            }
            AntiWindup::BackCalculation { tracking_gain } => {
                s.integral += c.ts * (c.ki * e + tracking_gain * (u - v));
            }
        }
        s.previous_error = e;
        s.output = u;
        u
    }

    /// Bumpless transfer into this controller: sets the integrator so that
    /// the next output, for unchanged set-point and measurement, equals `u`
    /// (limited). The derivative term then decays by `Tf / (Tf + Ts)`,
    /// which the integrator absorbs. Returns `Err` if `u` is not finite.
    pub fn set_output(&mut self, u: T) -> Result<(), Error> {
        let c = &self.config;
        let u = finite("output", u)?.clamped(c.out_min, c.out_max);
        let s = &mut self.state;
        let next_derivative = c.derivative_filter * s.derivative / c.tf_plus_ts;
        s.integral = u - c.kp * s.previous_error - next_derivative;
        s.output = u;
        Ok(())
    }

    /// Bumpless hand-over to this controller from another one: sets the
    /// state as if the last update had seen set-point `r` and measurement
    /// `y` at rest and output `u` (limited), so that the next update for
    /// the same `r` and `y` outputs `u` exactly, whatever this controller
    /// did before. Our construction (not from a paper): with clamping
    /// anti-windup the integrator must stay inside the output limits, so
    /// when `u - kp e` lies outside them the excess is parked in the
    /// derivative state and decays over the filter time `Tf` (without a
    /// filter it is gone after one tick). Returns `Err` naming the first
    /// non-finite argument.
    pub fn take_over(&mut self, u: T, r: T, y: T) -> Result<(), Error> {
        let c = &self.config;
        let u = finite("output", u)?.clamped(c.out_min, c.out_max);
        let e = finite("setpoint", r)? - finite("measurement", y)?;
        let wanted = u - c.kp * e;
        let integral = match c.anti_windup {
            AntiWindup::Clamping => wanted.clamped(c.out_min, c.out_max),
            AntiWindup::BackCalculation { .. } => wanted,
        };
        // The next update first decays the derivative by Tf / (Tf + Ts).
        let excess = wanted - integral;
        let derivative = if c.derivative_filter > T::zero() {
            excess * c.tf_plus_ts / c.derivative_filter
        } else {
            excess
        };
        self.state = PidState {
            integral,
            derivative,
            previous_source: match c.derivative_on {
                DerivativeOn::Error => e,
                DerivativeOn::Measurement => -y,
            },
            previous_error: e,
            output: u,
            primed: true,
        };
        Ok(())
    }

    /// Bumpless retune: swaps the configuration and re-seats the integrator
    /// so the output does not jump for an unchanged error.
    pub fn retune(&mut self, config: PidConfig<T>) {
        let held = self.state.output;
        self.config = config;
        // `held` is finite: it is the output of a finite update or preset.
        let _ = self.set_output(held);
    }

    /// Clears the state; the configuration stays.
    pub fn reset(&mut self) {
        self.state = PidState::cleared();
    }

    /// The configuration.
    pub fn config(&self) -> &PidConfig<T> {
        &self.config
    }

    /// The state.
    pub fn state(&self) -> &PidState<T> {
        &self.state
    }

    /// The last output.
    pub fn output(&self) -> T {
        self.state.output
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn pi<T: Real>(kp: f64, ki: f64) -> Pid<T> {
        Pid::new(
            PidConfig::builder(T::lit(0.01))
                .gains(T::lit(kp), T::lit(ki), T::zero())
                .limits(T::lit(-1.0), T::lit(1.0))
                .build()
                .unwrap(),
        )
    }

    fn first_step_is_proportional<T: Real>() {
        let mut p = pi::<T>(2.0, 5.0);
        let u = p.update(T::lit(0.25), T::zero());
        assert!((u - T::lit(0.5)).abs() < T::lit(1e-6));
    }

    #[test]
    fn first_step_is_proportional_f64_f32() {
        first_step_is_proportional::<f64>();
        first_step_is_proportional::<f32>();
    }

    fn integrator_ramps<T: Real>() {
        let mut p = pi::<T>(0.0, 10.0);
        let mut u = T::zero();
        for _ in 0..5 {
            u = p.update(T::lit(0.1), T::zero());
        }
        // outputs lag one sample: I_k is used, then incremented.
        assert!((u - T::lit(4.0 * 10.0 * 0.01 * 0.1)).abs() < T::lit(1e-6));
    }

    #[test]
    fn integrator_ramps_f64_f32() {
        integrator_ramps::<f64>();
        integrator_ramps::<f32>();
    }

    #[test]
    fn clamping_stops_windup() {
        let mut p = pi::<f64>(0.5, 100.0);
        for _ in 0..1000 {
            p.update(1.0, 0.0);
        }
        assert!(p.state().integral <= 1.0);
        // reversing the error brings the output off the limit at once
        let u = p.update(-1.0, 0.0);
        assert!(u < 1.0);
    }

    #[test]
    fn back_calculation_tracks_the_limit() {
        let cfg = PidConfig::builder(0.01f64)
            .gains(0.0, 100.0, 0.0)
            .limits(-1.0, 1.0)
            .anti_windup(AntiWindup::BackCalculation {
                tracking_gain: 50.0,
            })
            .build()
            .unwrap();
        let mut p = Pid::new(cfg);
        for _ in 0..2000 {
            p.update(1.0, 0.0);
        }
        // equilibrium of I' = ki e + kt (1 - I): I = 1 + ki/kt = 3
        assert!((p.state().integral - 3.0).abs() < 1e-6);
    }

    #[test]
    fn non_finite_input_holds_the_output() {
        let mut p = pi::<f64>(1.0, 10.0);
        let u = p.update(0.3, 0.0);
        let state = *p.state();
        assert_eq!(p.update(f64::NAN, 0.0), u);
        assert_eq!(p.update(0.0, f64::INFINITY), u);
        assert_eq!(*p.state(), state);
    }

    #[test]
    fn no_derivative_kick_on_measurement() {
        let cfg = PidConfig::builder(0.01)
            .gains(0.0, 0.0, 1.0)
            .build()
            .unwrap();
        let mut p = Pid::new(cfg);
        p.update(0.0, 0.0);
        assert_eq!(p.update(5.0, 0.0), 0.0);
    }

    #[test]
    fn builder_rejects_bad_values() {
        let b = PidConfig::builder(0.01);
        assert_eq!(
            b.gains(f64::NAN, 0.0, 0.0).build(),
            Err(Error::NonFinite("kp"))
        );
        assert_eq!(b.gains(0.0, -1.0, 0.0).build(), Err(Error::Negative("ki")));
        assert_eq!(
            b.gains(0.0, 0.0, f64::INFINITY).build(),
            Err(Error::NonFinite("kd"))
        );
        assert_eq!(
            PidConfig::builder(0.0).build(),
            Err(Error::NotPositive("ts"))
        );
        assert_eq!(
            PidConfig::builder(-1.0f32).build(),
            Err(Error::NotPositive("ts"))
        );
        assert_eq!(
            b.limits(1.0, -1.0).build(),
            Err(Error::Inconsistent("out_min"))
        );
        assert_eq!(
            b.anti_windup(AntiWindup::BackCalculation { tracking_gain: 0.0 })
                .build(),
            Err(Error::NotPositive("tracking_gain"))
        );
    }

    proptest! {
        #[test]
        fn take_over_past_the_limits_decays_without_a_step(u in -2.0f64..2.0, e in 15.0f64..40.0) {
            // kp e far beyond the limits: the first output is u, and the
            // output then moves toward the limit without jumping past it
            let mut pid = Pid::new(PidConfig::builder(0.002).gains(0.21, 1.2, 0.04).derivative_filter(0.01)
                .derivative_on(DerivativeOn::Error).limits(-3.0, 3.0).build().unwrap());
            pid.take_over(u, 30.0, 30.0 + e).unwrap();
            prop_assert!((pid.update(30.0, 30.0 + e) - u).abs() < 1e-9);
            // the parked excess decays by Ts / (Tf + Ts) a tick, the
            // integrator moves by ki Ts e
            let excess = (u + 0.21 * e - 3.0).max(0.0);
            let largest_step = excess * 0.002 / 0.012 + 1.2 * 0.002 * e + 1e-9;
            let mut previous = u;
            for _ in 0..100 {
                let out = pid.update(30.0, 30.0 + e);
                prop_assert!(out <= previous + 1e-12 && previous - out <= largest_step);
                previous = out;
            }
            prop_assert!((previous + 3.0).abs() < 1e-9);
        }

        #[test]
        fn take_over_outputs_the_handed_value(kp in 0.0f64..5.0, ki in 0.0f64..5.0, kd in 0.0f64..1.0,
                                              u in -2.0f64..2.0, r in -10.0f64..10.0, y in -10.0f64..10.0,
                                              history in proptest::collection::vec(-10.0f64..10.0, 0..20)) {
            for on in [DerivativeOn::Error, DerivativeOn::Measurement] {
                let mut pid = Pid::new(PidConfig::builder(0.002).gains(kp, ki, kd).derivative_filter(0.01)
                    .derivative_on(on).limits(-3.0, 3.0).build().unwrap());
                for &h in &history {
                    pid.update(h, -h);
                }
                pid.take_over(u, r, y).unwrap();
                prop_assert!((pid.update(r, y) - u).abs() < 1e-12);
            }
        }

        #[test]
        fn output_respects_limits(errs in proptest::collection::vec(-1e3f64..1e3, 1..200)) {
            let mut p = Pid::new(PidConfig::builder(0.002).gains(3.0, 40.0, 0.1)
                .derivative_filter(0.01).limits(-2.0, 5.0).build().unwrap());
            for e in errs {
                let u = p.update(e, 0.0);
                prop_assert!((-2.0..=5.0).contains(&u));
            }
        }

        #[test]
        fn set_output_is_bumpless(errs in proptest::collection::vec(-10f64..10.0, 1..50), u0 in -4.0f64..4.0,
            kd in 0.0f64..0.5, on_error in proptest::bool::ANY) {
            let on = if on_error { DerivativeOn::Error } else { DerivativeOn::Measurement };
            let mut p = Pid::new(PidConfig::builder(0.002).gains(0.7, 3.0, kd).derivative_filter(0.01)
                .derivative_on(on).limits(-5.0, 5.0).build().unwrap());
            let mut last = 0.0;
            for e in &errs { p.update(*e, 0.0); last = *e; }
            p.set_output(u0).unwrap();
            let u = p.update(last, 0.0);
            prop_assert!((u - u0).abs() < 1e-9);
        }

        #[test]
        fn retune_is_bumpless(errs in proptest::collection::vec(-1f64..1.0, 1..50), kp in 0.0f64..5.0, ki in 0.0f64..5.0, kd in 0.0f64..0.2) {
            let mut p = Pid::new(PidConfig::builder(0.002).gains(1.0, 1.0, 0.05).derivative_filter(0.01)
                .limits(-5.0, 5.0).build().unwrap());
            let mut last = 0.0;
            for e in &errs { p.update(*e, 0.0); last = *e; }
            let before = p.output();
            p.retune(PidConfig::builder(0.002).gains(kp, ki, kd).derivative_filter(0.01).limits(-5.0, 5.0).build().unwrap());
            let after = p.update(last, 0.0);
            prop_assert!((after - before).abs() < 1e-9);
        }

        #[test]
        fn f32_tracks_f64(errs in proptest::collection::vec(-1f64..1.0, 1..300)) {
            let mk = |_: ()| PidConfig::builder(0.002).gains(0.21, 1.2, 0.04).derivative_filter(0.01)
                .derivative_on(DerivativeOn::Error).limits(-3.0, 3.0);
            let mut a = Pid::new(mk(()).build().unwrap());
            let c = mk(()).build().unwrap();
            let mut b = Pid::new(PidConfig::builder(0.002f32).gains(c.kp() as f32, c.ki() as f32, c.kd() as f32)
                .derivative_filter(0.01).derivative_on(DerivativeOn::Error).limits(-3.0, 3.0).build().unwrap());
            for e in errs {
                let ua = a.update(e, 0.0);
                let ub = b.update(e as f32, 0.0);
                prop_assert!((ua - ub as f64).abs() < 1e-3);
            }
        }
    }
}
