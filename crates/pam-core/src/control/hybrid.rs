//! Hybrid position/force control of the seed 000 rig (section 5, Fig. 5).
//!
//! In free motion the position cascade of Fig. 7 runs; when the contact
//! observer of the hybrid estimator declares an impact, a supervisor hands
//! the pressure difference `dP` to the force PID scheduled over the impact
//! angle (Table 1), closed on the estimated tip force (eq. 6); at
//! separation it hands `dP` back. Both hand-overs are bumpless: the
//! incoming controller is preset to the `dP` the outgoing one last
//! commanded, so the commanded pressure difference is continuous, and the
//! force reference starts from 0 N at the impact and moves to the force
//! set-point at a bounded rate (the paper's "soft" switch made by the
//! supervisor together with the set-point generator, "the estimated force
//! increases smoothly until it reaches the set-point"; the ramp is ours).
//! The ramp must pass the observer's separation threshold before the
//! observer could declare separation, or the loop would let go of the
//! obstacle it just reached; `build` checks it. Contact is with an obstacle in the direction of increasing
//! `theta` (the lower stop, as in the paper): the supervisor also returns
//! to position control when the angle set-point is pulled back from the
//! arm by more than `retract_margin`, since a force loop pressing on the
//! obstacle keeps the observer in contact.
//!
//! The hand-over happens as soon as the observer declares contact. With
//! the default instant switch of the estimator to `tau_pres` the force PID
//! never sees the deceleration spike of `tau_newt` at the impact; a
//! cross-fade (`blend_time > 0`) lets that spike through as a disturbance
//! that pulls the arm back off the stop, which is the larger hybrid
//! rebound seed 000 section 7 reports "due to the commutation", and with
//! 4-6 kg makes the supervisor chatter (docs/interaction.md).
//!
//! The force set-point is a time function of the loop's own clock (seed
//! 000 section 7: 30 N for 5 s, then 50 N), a [`Setpoint`] ticked with the
//! loop.

use crate::control::cascade::{CascadeConfig, PositionStage, WithPressureLoops};
use crate::control::schedule::{ForceScheduleConfig, ScheduledForcePid};
use crate::error::{positive, Error};
use crate::estimate::estimator::{HybridEstimator, HybridEstimatorConfig};
use crate::pipeline::{ControlLoop, Measurements, Report, Stage};
use crate::plant::muscle::MuscleModel;
use crate::plant::rig::JointGeometry;
use crate::real::{Real, PA_PER_BAR};
use crate::sim::setpoint::Setpoint;

/// Steps a force set-point schedule may have.
pub const FORCE_STEPS: usize = 4;

/// A force set-point over time (N).
pub type ForceSetpoint<T> = Setpoint<T, FORCE_STEPS>;

/// Which controller drives `dP`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Position cascade (free motion).
    Position,
    /// Scheduled force PID (contact).
    Force,
}

/// Everything the hybrid loop is made of.
#[derive(Copy, Clone, Debug)]
pub struct HybridConfig<T, M, G> {
    /// Position cascade and pressure loops (seed 000 section 5.1).
    pub cascade: CascadeConfig<T>,
    /// The torque/force estimator and its contact observer (section 4).
    pub estimator: HybridEstimatorConfig<T, M, G>,
    /// The scheduled force PID (section 5.2, Table 1).
    pub force: ForceScheduleConfig<T>,
    /// The force set-point over the loop's time (N).
    pub force_setpoint: ForceSetpoint<T>,
    /// Fastest change of the force reference (N/s).
    pub force_slope: T,
    /// How far the angle set-point must lie back from the arm (rad, away
    /// from the obstacle) for the supervisor to return to position control
    /// while still in contact.
    pub retract_margin: T,
}

impl<T: Real, M: MuscleModel<T>, G: JointGeometry<T>> HybridConfig<T, M, G> {
    /// Validates and builds the loop.
    pub fn build(&self) -> Result<HybridLoop<T, M, G>, Error>
    where
        M: Copy,
        G: Copy,
    {
        let c = &self.cascade;
        c.check_sample_time("estimator.ts", self.estimator.differentiator.ts)?;
        c.check_sample_time("force.ts", self.force.ts)?;
        c.check_sample_time("force_setpoint.ts", self.force_setpoint.ts())?;
        check_push(&self.force_setpoint)?;
        let observer = &self.estimator.observer;
        let release_time = T::lit(f64::from(observer.leave_samples)) * c.ts;
        if positive("force_slope", self.force_slope)? * release_time <= observer.leave_force {
            return Err(Error::Inconsistent("force_slope"));
        }
        // The force PID hands dP to the same co-contraction as the
        // position PID: it must not ask for more than P0 either.
        if self.force.output_limit > c.mean_pressure_bar {
            return Err(Error::Inconsistent("force.output_limit"));
        }
        let stage = HybridStage {
            position: PositionStage::new(c.position_pid()?),
            force: ScheduledForcePid::new(self.force)?,
            estimator: HybridEstimator::new(self.estimator)?,
            force_setpoint: self.force_setpoint,
            force_step: positive("force_slope", self.force_slope)? * c.ts,
            retract_margin: crate::error::non_negative("retract_margin", self.retract_margin)?,
            force_reference: T::zero(),
            mode: Mode::Position,
            last_dp: T::zero(),
            report: Report::none(),
        };
        c.with_pressure_loops(stage)
    }
}

/// The supervisor with its two controllers and the estimator: angle
/// set-point (rad) in, `dP` (Pa) out.
#[derive(Copy, Clone, Debug)]
pub struct HybridStage<T, M, G> {
    position: PositionStage<T>,
    force: ScheduledForcePid<T>,
    estimator: HybridEstimator<T, M, G>,
    force_setpoint: ForceSetpoint<T>,
    force_step: T,
    retract_margin: T,
    force_reference: T,
    mode: Mode,
    /// Last commanded `dP` (bar).
    last_dp: T,
    report: Report<T>,
}

impl<T: Real, M, G> HybridStage<T, M, G> {
    /// The controller in charge.
    pub fn mode(&self) -> Mode {
        self.mode
    }
}

impl<T: Real, M: MuscleModel<T>, G: JointGeometry<T>> Stage<T> for HybridStage<T, M, G> {
    type In = T;
    type Out = T;

    #[inline]
    fn step(&mut self, setpoint: T, meas: &Measurements<T>) -> T {
        let est = self.estimator.update(meas);
        let target = self.force_setpoint.next_value();
        // An overflowing reading: let the gate latch a fault. The force is
        // `(S - tau) / l` with `l` finite: finite only if the torque is.
        if !est.force.is_finite() {
            return T::lit(f64::NAN);
        }
        // A set-point more than the margin back from the arm asks to leave
        // the obstacle: position control, whatever the observer says.
        let retracting = setpoint < meas.angle - self.retract_margin;
        let deg = T::lit(crate::real::DEG_PER_RAD);
        match (self.mode, est.contact && !retracting) {
            // Finite arguments (checked above), so neither hand-over fails.
            (Mode::Position, true)
                if self
                    .force
                    .engage(meas.angle, self.last_dp, T::zero(), est.force)
                    .is_ok() =>
            {
                self.force_reference = T::zero();
                self.mode = Mode::Force;
            }
            (Mode::Force, false)
                if self
                    .position
                    .pid_mut()
                    .take_over(self.last_dp, setpoint * deg, meas.angle * deg)
                    .is_ok() =>
            {
                self.mode = Mode::Position;
            }
            _ => {}
        }
        // Stored before the controller runs, which frees the estimate's
        // registers for it (the same values: the update reads, not writes,
        // the reference).
        self.report = est.report(match self.mode {
            Mode::Force => self.force_reference,
            Mode::Position => T::lit(f64::NAN),
        });
        let dp_bar = match self.mode {
            Mode::Position => self.position.step(setpoint, meas) / T::lit(PA_PER_BAR),
            Mode::Force => self.force.update(self.force_reference, est.force),
        };
        self.last_dp = dp_bar;
        // The reference for the next tick moves toward the set-point.
        self.force_reference +=
            (target - self.force_reference).clamped(-self.force_step, self.force_step);
        dp_bar * T::lit(PA_PER_BAR)
    }

    fn reset(&mut self) {
        self.position.reset();
        self.force.reset();
        self.estimator.reset();
        self.force_setpoint.reset();
        self.force_reference = T::zero();
        self.mode = Mode::Position;
        self.last_dp = T::zero();
        self.report = Report::none();
    }

    fn report(&self) -> Option<Report<T>> {
        Some(self.report)
    }
}

/// The hybrid stages in order.
pub type HybridStages<T, M, G> = WithPressureLoops<HybridStage<T, M, G>, T>;

/// The hybrid position/force loop behind the safety gate.
pub type HybridLoop<T, M, G> = ControlLoop<T, HybridStages<T, M, G>>;

impl<T: Real, M: MuscleModel<T>, G: JointGeometry<T>> ControlLoop<T, HybridStages<T, M, G>> {
    /// Bumpless start: the position PID outputs `dp` (Pa) for zero error.
    pub fn preset_pressure_difference(&mut self, dp: T) -> Result<(), Error> {
        let stage = self.stages_mut().first_mut().first_mut();
        let pid = stage.position.pid_mut();
        pid.set_output(crate::error::finite("dp", dp)? / T::lit(PA_PER_BAR))?;
        stage.last_dp = pid.output();
        Ok(())
    }

    /// The supervisor stage (mode, estimator).
    pub fn supervisor(&self) -> &HybridStage<T, M, G> {
        self.stages().first().first()
    }

    /// Replaces the force set-point schedule at run time; its clock starts
    /// at the next tick. The force reference keeps moving toward it at the
    /// configured slope, so the change is as soft as a scheduled step.
    /// Errors if `schedule` runs at another sample time.
    pub fn set_force_setpoint(&mut self, schedule: ForceSetpoint<T>) -> Result<(), Error> {
        let ts = crate::pipeline::Loop::sample_time(self);
        if (schedule.ts() - ts).abs() > T::lit(1e-6) * ts {
            return Err(Error::Inconsistent("force_setpoint.ts"));
        }
        check_push(&schedule)?;
        let stage = self.stages_mut().first_mut().first_mut();
        stage.force_setpoint = schedule;
        stage.force_setpoint.reset();
        Ok(())
    }
}

/// Checks that every force of `schedule` is a push (N, >= 0): the force
/// estimate is the push on the obstacle (docs/interaction.md §1, eq. 6 as
/// pam reads it) and a muscle rig can push on the stop but not pull on it.
fn check_push<T: Real>(schedule: &ForceSetpoint<T>) -> Result<(), Error> {
    if schedule.values().any(|f| f < T::zero()) {
        return Err(Error::Negative("force_setpoint"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::estimator::RigModel;
    use crate::pipeline::Loop;
    use crate::plant::muscle::Dmsp20;
    use crate::plant::rig::PulleyGeometry;

    type Model<T> = RigModel<T, Dmsp20<T>, PulleyGeometry<T>>;

    fn model<T: Real>() -> Model<T> {
        RigModel::seed000(T::lit(3.0)).unwrap()
    }

    fn meas<T: Real>(angle_deg: f64, p_up: f64, p_down: f64) -> Measurements<T> {
        Measurements {
            angle: T::lit(angle_deg.to_radians()),
            pressure_up: T::lit(p_up),
            pressure_down: T::lit(p_down),
            contact_force: T::zero(),
        }
    }

    /// Reliability issue, defect 2: a pulling force set-point was accepted.
    #[test]
    fn a_pulling_force_setpoint_is_rejected() {
        let mut cfg =
            HybridConfig::seed000(HybridEstimatorConfig::seed000(model::<f64>())).unwrap();
        let ts = cfg.cascade.ts;
        let pull = ForceSetpoint::new(30.0, ts)
            .unwrap()
            .then_at(5.0, -30.0)
            .unwrap();
        let mut l = cfg.build().unwrap();
        assert_eq!(
            l.set_force_setpoint(pull),
            Err(Error::Negative("force_setpoint"))
        );
        cfg.force_setpoint = pull;
        assert_eq!(cfg.build().err(), Some(Error::Negative("force_setpoint")));
        cfg.force_setpoint = ForceSetpoint::new(-30.0, ts).unwrap();
        assert_eq!(cfg.build().err(), Some(Error::Negative("force_setpoint")));
        cfg.force_setpoint = ForceSetpoint::new(0.0, ts).unwrap();
        assert!(cfg.build().is_ok());
    }

    fn switches_without_a_bump<T: Real>() {
        let cfg = HybridConfig::seed000(HybridEstimatorConfig::seed000(model::<T>())).unwrap();
        let mut l = cfg.build().unwrap();
        let a: f64 = 61.5;
        l.preset_pressure_difference(T::lit(0.2e5)).unwrap();
        // free: hold the set-point with balanced readings
        let first = l.tick(T::lit(a.to_radians()), &meas(a, 3e5, 3e5));
        assert_eq!(l.supervisor().mode(), Mode::Position);
        let mut prev = first.pressure_ref.down - first.pressure_ref.up;
        // blocked arm pushing hard: the observer fires, the force PID takes over
        let mut switched = false;
        for _ in 0..80 {
            let act = l.tick(T::lit(a.to_radians()), &meas(a, 1.5e5, 4.5e5));
            let dp = act.pressure_ref.down - act.pressure_ref.up;
            if l.supervisor().mode() == Mode::Force && !switched {
                switched = true;
                // commanded dP moves by one ordinary controller step only
                assert!(
                    (dp - prev).abs() < T::lit(0.05e5),
                    "jump {}",
                    (dp - prev).as_f64()
                );
            }
            prev = dp;
        }
        assert!(switched);
        let r = l.report();
        assert!(r.contact && r.force_reference.is_finite());
    }

    #[test]
    fn switch_is_bumpless_f64_f32() {
        switches_without_a_bump::<f64>();
        switches_without_a_bump::<f32>();
    }

    #[test]
    fn a_retracted_set_point_hands_back_to_position_control() {
        let cfg = HybridConfig::seed000(HybridEstimatorConfig::seed000(model::<f64>())).unwrap();
        let mut l = cfg.build().unwrap();
        let a: f64 = 61.5;
        let pushing = meas::<f64>(a, 1.5e5, 4.5e5);
        for _ in 0..80 {
            l.tick((a + 3.0).to_radians(), &pushing);
        }
        assert_eq!(l.supervisor().mode(), Mode::Force);
        // still pressing (the observer says contact), but the set-point is
        // now 2 deg back from the arm
        let before = l.tick((a + 3.0).to_radians(), &pushing);
        let after = l.tick((a - 2.0).to_radians(), &pushing);
        assert_eq!(l.supervisor().mode(), Mode::Position);
        assert!(l.report().contact);
        let dp = |x: &crate::pipeline::Actuation<f64>| x.pressure_ref.down - x.pressure_ref.up;
        assert!((dp(&after) - dp(&before)).abs() < 0.05e5);
        // a set-point within the margin keeps force control
        let mut l = cfg.build().unwrap();
        for _ in 0..80 {
            l.tick((a - 0.5).to_radians(), &pushing);
        }
        assert_eq!(l.supervisor().mode(), Mode::Force);
    }

    #[test]
    fn force_setpoint_changes_at_run_time_through_the_ramp() {
        let cfg = HybridConfig::seed000(HybridEstimatorConfig::seed000(model::<f64>())).unwrap();
        let mut l = cfg.build().unwrap();
        let a: f64 = 61.5;
        let pushing = meas::<f64>(a, 1.5e5, 4.5e5);
        for _ in 0..400 {
            l.tick((a + 3.0).to_radians(), &pushing);
        }
        assert!((l.report().force_reference - 30.0).abs() < 1e-9);
        l.set_force_setpoint(Setpoint::new(40.0, 0.002).unwrap())
            .unwrap();
        l.tick((a + 3.0).to_radians(), &pushing);
        let first = l.report().force_reference;
        assert!((first - 30.0).abs() < 1e-9, "{first}"); // moves from the next tick
        for _ in 0..100 {
            l.tick((a + 3.0).to_radians(), &pushing);
        }
        assert!((l.report().force_reference - 40.0).abs() < 1e-9);
        assert_eq!(
            l.set_force_setpoint(Setpoint::new(40.0, 0.001).unwrap())
                .err(),
            Some(Error::Inconsistent("force_setpoint.ts"))
        );
    }

    #[test]
    fn nan_reading_in_contact_holds_the_valves_closed() {
        let cfg = HybridConfig::seed000(HybridEstimatorConfig::seed000(model::<f32>())).unwrap();
        let mut l = cfg.build().unwrap();
        let a: f64 = 61.5;
        for _ in 0..80 {
            l.tick((a as f32).to_radians(), &meas(a, 1.5e5, 4.5e5));
        }
        assert_eq!(l.supervisor().mode(), Mode::Force);
        let mut bad = meas::<f32>(a, 1.5e5, 4.5e5);
        bad.pressure_up = f32::NAN;
        let act = l.tick((a as f32).to_radians(), &bad);
        assert_eq!((act.valve.up, act.valve.down), (5.0, 5.0));
        assert_eq!(
            l.fault(),
            Some(crate::pipeline::Fault::NonFiniteMeasurement)
        );
        let act = l.tick((a as f32).to_radians(), &meas(a, 1.5e5, 4.5e5));
        assert_eq!((act.valve.up, act.valve.down), (5.0, 5.0));
        l.reset();
        assert_eq!((l.fault(), l.supervisor().mode()), (None, Mode::Position));
    }

    #[test]
    fn sample_times_must_agree() {
        let mut cfg =
            HybridConfig::seed000(HybridEstimatorConfig::seed000(model::<f64>())).unwrap();
        cfg.force.ts = 0.001;
        assert_eq!(cfg.build().err(), Some(Error::Inconsistent("force.ts")));
        let mut cfg =
            HybridConfig::seed000(HybridEstimatorConfig::seed000(model::<f64>())).unwrap();
        cfg.force_slope = 0.0;
        assert_eq!(cfg.build().err(), Some(Error::NotPositive("force_slope")));
        // 50 N/s reaches the 8 N separation threshold after 160 ms, later
        // than the observer's 100 ms: it would let go of the obstacle
        cfg.force_slope = 50.0;
        assert_eq!(cfg.build().err(), Some(Error::Inconsistent("force_slope")));
        let mut cfg =
            HybridConfig::seed000(HybridEstimatorConfig::seed000(model::<f64>())).unwrap();
        cfg.force.output_limit = 3.5;
        assert_eq!(
            cfg.build().err(),
            Some(Error::Inconsistent("force.output_limit"))
        );
    }
}
