//! Closed-loop simulation, written once for every plant: the continuous
//! plant integrated with RK4 at a fixed `plant_dt` ([`Simulator::new`]) or
//! with the error-controlled Dormand-Prince 5(4) pair
//! ([`Simulator::error_controlled`]), the discrete loop ticking every `Ts`
//! with its command held in between (zero-order hold). Deterministic:
//! the same inputs give the same bits. Nothing is allocated: the caller owns
//! the trace buffer ([`Trace`]), which keeps every `k`-th tick.
//!
//! One tick, in order: the plant's true readings, the sensors' reading of
//! them, the next set-point, the loop's command, the trace row (if the tick
//! is kept: time and the loop's fault code first, [`fault_code`]), then
//! the plant held at that command over the tick: `Ts / plant_dt` RK4 steps,
//! or error-controlled steps that end exactly on the tick (none crosses
//! the moment the command changes), each accepted step followed by
//! [`Simulated::after_step`] (hysteresis commits).
//!
//! A `plant_dt` that RK4 cannot integrate stably at the plant's fastest
//! time constant ([`Simulated::fastest_time_constant`],
//! [`RK4_STABLE_STEP`]) is refused up front; a state that goes non-finite
//! all the same ends the run with `NonFinite("plant_state")`: the plant
//! diverged, which no loop should see as a sensor fault.

use crate::error::{in_range, positive, Error};
use crate::pipeline::{Drives, Fault, Loop, Readings};
use crate::real::{Finite, Real};
use crate::sim::integrate::{dopri5_step, rk4_step, ErrorNorm, Plant, RK4_STABLE_STEP};
use crate::sim::sensors::SensorModel;
use crate::sim::setpoint::Reference;
use crate::sim::trace::{Layout, Recorded, Row, Signal, Trace};

/// A plant the simulator can run: a continuous [`Plant`] that says what a
/// perfect sensor reads of it and what the trace records of it.
pub trait Simulated<T: Real>: Plant<T> {
    /// Its readings (noise-free here; a [`SensorModel`] adds the sensors).
    type Readings: Readings<T>;
    /// The true signals a trace records of it.
    const SIGNALS: &'static [Signal];
    /// What a perfect sensor reads in `state`.
    fn true_readings(&self, state: &Self::State) -> Self::Readings;
    /// Writes [`Simulated::SIGNALS`] for `state` (whose readings are `truth`).
    fn record(&self, state: &Self::State, truth: &Self::Readings, row: &mut Row<'_, T>);
    /// Called once, at the start of a simulator's first run: a plant with
    /// memory beyond its state (hysteresis) settles there.
    fn start(&mut self, _state: &Self::State) {}
    /// Called after every integration step: commits memory that the
    /// derivatives read but never change (hysteresis slide positions). The
    /// error-controlled stepping reuses the derivatives at a step's end
    /// as the next step's first stage, so a commit must leave them the
    /// same to rounding (a slide dragged along carries the force it
    /// clipped to).
    fn after_step(&mut self, _state: &Self::State) {}
    /// Where, as a fraction in `(EVENT_MARGIN, 1)` of a step of `dt`
    /// seconds from `from` to `to` (whose derivatives are `from_rate` and
    /// `to_rate`), the first event lies that a step should not straddle,
    /// if there is one; the error-controlled stepping ends a step there.
    /// Events: a displacement that [`Simulated::after_step`] commits to
    /// memory turns round (hysteresis slides follow it exactly only while
    /// it moves one way through a step), and a kink of the derivatives (a
    /// hysteresis element breaking away, a valve spool crossing its closed
    /// position), which the error estimate of a long step does not see.
    /// `None` (the default): no such event.
    fn event_within(
        &self,
        _from: &Self::State,
        _from_rate: &Self::State,
        _to: &Self::State,
        _to_rate: &Self::State,
        _dt: T,
    ) -> Option<T> {
        None
    }
    /// The plant's fastest first-order time constant (s) that the
    /// integrator must resolve (a valve's spool, a motor's torque lag), if
    /// it has one.
    fn fastest_time_constant(&self) -> Option<T> {
        None
    }
}

/// The largest `plant_dt` RK4 integrates `plant` stably at:
/// [`RK4_STABLE_STEP`] times its fastest time constant.
pub fn max_plant_dt<T: Real, P: Simulated<T>>(plant: &P) -> Option<T> {
    plant
        .fastest_time_constant()
        .map(|tau| T::lit(RK4_STABLE_STEP) * tau)
}

/// The first part of every simulation row: the time (s) and the fault the
/// loop holds after the tick ([`fault_code`]), so a trace shows when a
/// fault latched and when a reset cleared it.
pub const TICK: &[Signal] = &[Signal::scalar("time"), Signal::scalar("fault_code")];

/// A latched fault as a number for a trace: 0 for none, else the C ABI's
/// codes (`PAM_FAULT_*`, docs/safety.md): 1 non-finite measurement, 2
/// non-finite set-point, 3 non-finite command, 4 measurement out of range,
/// 5 angle jump, 6 frozen sensor.
pub const fn fault_code(fault: Option<Fault>) -> u8 {
    match fault {
        None => 0,
        Some(Fault::NonFiniteMeasurement) => 1,
        Some(Fault::NonFiniteSetpoint) => 2,
        Some(Fault::NonFiniteCommand) => 3,
        Some(Fault::MeasurementOutOfRange) => 4,
        Some(Fault::AngleJump) => 5,
        Some(Fault::FrozenSensor) => 6,
    }
}

/// How the plant is integrated over a tick.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Stepping<T> {
    /// Classical RK4 at this fixed step (s), a whole number per tick.
    Fixed(T),
    /// Dormand-Prince 5(4): each step's local error estimate within
    /// `tolerance` ([`ErrorNorm`]), steps at most `max_step` (s) and never
    /// across a tick.
    ErrorControlled {
        /// Local error bound per step: absolute below magnitude 1, relative above.
        tolerance: T,
        /// Longest step (s).
        max_step: T,
    },
}

/// A plant with its sensors, integrated by its [`Stepping`].
///
/// A plant with memory (muscle hysteresis) is settled at the initial state
/// of the simulator's first [`Simulator::run`]; later runs continue from
/// where the last one left off, so nothing jumps between runs (nor does the
/// error-controlled step, which carries its next step over).
#[derive(Copy, Clone, Debug)]
pub struct Simulator<T, P, S> {
    plant: P,
    sensors: S,
    stepping: Stepping<T>,
    /// The error-controlled step the next tick starts with (s).
    next_step: T,
    /// True until the first run has started the plant.
    fresh: bool,
}

/// Default plant integration step (s) of fixed-step RK4: 0.1 ms.
pub const DEFAULT_PLANT_DT: f64 = 1e-4;

/// The local error bound of the error-controlled stepping that `pam`'s
/// Python `simulate` uses by default on the one-joint rigs: measured on
/// seed 000's flagship and collision, with muscle hysteresis, against an
/// RK4 run at 1 us (docs/performance-sim.md), it is closer to that
/// reference than RK4 at [`DEFAULT_PLANT_DT`] on every angle and pressure
/// figure, for fewer instructions.
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

/// The step-size controller of the error-controlled stepping (Hairer,
/// Norsett & Wanner, *Solving ODEs I*, section II.4, eq. (4.13)): the next
/// step is `h 0.9 err^(-1/5)`, by a factor within `[1/5, 5]`, never
/// growing after a rejection.
const SAFETY: f64 = 0.9;
const SHRINK_MOST: f64 = 0.2;
const GROW_MOST: f64 = 5.0;

/// The share of a step at whose start an event ([`Simulated::event_within`])
/// is taken as the step's start: the step before it ended at the event, to
/// the root's accuracy, so cutting again would only add a sliver of a step.
pub const EVENT_MARGIN: f64 = 0.01;

/// Most plant steps per control tick: far finer than any stiffness here
/// needs, and a bound that keeps a mistyped `plant_dt` from running for
/// hours.
pub const MAX_SUBSTEPS: usize = 10_000;

impl<T: Real, P: Simulated<T>, S: SensorModel<P::Readings>> Simulator<T, P, S> {
    /// A simulator stepping the plant every `plant_dt` seconds.
    ///
    /// Errors: `OutOfRange("plant_dt")` beyond [`max_plant_dt`].
    pub fn new(plant: P, sensors: S, plant_dt: T) -> Result<Self, Error> {
        let plant_dt = positive("plant_dt", plant_dt)?;
        if max_plant_dt(&plant).is_some_and(|max| plant_dt > max) {
            return Err(Error::OutOfRange("plant_dt"));
        }
        Ok(Self {
            plant,
            sensors,
            stepping: Stepping::Fixed(plant_dt),
            next_step: plant_dt,
            fresh: true,
        })
    }

    /// A simulator stepping the plant by Dormand-Prince 5(4) with each
    /// step's local error within `tolerance` and steps of at most
    /// `max_step` seconds (infinity: one tick). The same inputs give the
    /// same steps and bits.
    ///
    /// Errors: `OutOfRange("tolerance")` outside `[100 eps, 0.01]` (eps:
    /// the scalar's precision), `NotPositive("max_step")` for a step not above zero.
    pub fn error_controlled(
        plant: P,
        sensors: S,
        tolerance: T,
        max_step: T,
    ) -> Result<Self, Error> {
        let tolerance = in_range(
            "tolerance",
            tolerance,
            T::default_epsilon() * T::lit(100.0),
            T::lit(0.01),
        )?;
        if max_step.is_nan() || max_step <= T::zero() {
            return Err(Error::NotPositive("max_step"));
        }
        Ok(Self {
            plant,
            sensors,
            stepping: Stepping::ErrorControlled {
                tolerance,
                max_step,
            },
            next_step: max_step,
            fresh: true,
        })
    }

    /// The plant.
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// The plant, to change its load between runs (e.g. an arm's external
    /// wrench).
    pub fn plant_mut(&mut self) -> &mut P {
        &mut self.plant
    }

    /// The sensors, to inject a fault between runs (e.g. a reading that
    /// dies from some tick on).
    pub fn sensors_mut(&mut self) -> &mut S {
        &mut self.sensors
    }

    /// The plant step (s): the fixed step, or the longest error-controlled one.
    pub fn plant_dt(&self) -> T {
        match self.stepping {
            Stepping::Fixed(dt) => dt,
            Stepping::ErrorControlled { max_step, .. } => max_step,
        }
    }

    /// How the plant is integrated.
    pub fn stepping(&self) -> Stepping<T> {
        self.stepping
    }

    /// Starts the plant at `state` now (a new simulator does this itself at
    /// the start of its first run): unloads its hysteresis there.
    pub fn start_at(&mut self, state: &P::State) {
        self.plant.start(state);
        self.fresh = false;
    }

    /// Plant steps per control tick; `ts` must be a whole multiple of
    /// `plant_dt` (to one part in 10^4), at most [`MAX_SUBSTEPS`] of them.
    /// Under error control, the most steps a tick may try.
    pub fn substeps(&self, ts: T) -> Result<usize, Error> {
        let Stepping::Fixed(plant_dt) = self.stepping else {
            return Ok(MAX_SUBSTEPS);
        };
        let ratio = ts / plant_dt;
        let n = ratio.round();
        if n > T::lit(MAX_SUBSTEPS as f64) {
            return Err(Error::OutOfRange("plant_dt"));
        }
        if n < T::one() || (ratio - n).abs() > T::lit(1e-4) * n {
            return Err(Error::Inconsistent("plant_dt"));
        }
        Ok(n.as_f64() as usize)
    }

    /// The row layout of a run of `control` on `reference`: time and the
    /// fault code ([`TICK`]), the set-point, the plant's true signals, what the loop read, what it
    /// commanded, what it reported.
    pub fn layout<L, R>(&self, _control: &L, _reference: &R) -> Layout
    where
        L: Loop<T, Measurements = P::Readings>,
        L::Command: Recorded<T>,
        R: Reference<T>,
    {
        Layout::new([
            TICK,
            R::SIGNALS,
            P::SIGNALS,
            <P::Readings as Recorded<T>>::SIGNALS,
            <L::Command as Recorded<T>>::SIGNALS,
            <<P::Readings as Readings<T>>::Report as Recorded<T>>::SIGNALS,
        ])
    }

    /// Runs `control` against the plant from `state` for `ticks` ticks,
    /// reading the set-points from `reference`, keeping every
    /// `trace.every()`-th tick in `trace` (laid out by
    /// [`Simulator::layout`]). On return `state` is the state after the last
    /// tick's hold.
    pub fn run<L, R>(
        &mut self,
        control: &mut L,
        reference: &mut R,
        state: &mut P::State,
        trace: &mut Trace<'_, T>,
        ticks: usize,
    ) -> Result<(), Error>
    where
        L: Loop<T, Measurements = P::Readings, Setpoint = R::Value>,
        L::Command: Drives<P::Input> + Recorded<T>,
        R: Reference<T>,
        P::State: Finite + ErrorNorm<T>,
    {
        self.run_from(control, reference, state, trace, 0, ticks)
    }

    /// [`Simulator::run`] with its ticks numbered from `first_tick`: tick
    /// `k` of the run is recorded at time `(first_tick + k) ts`, in the
    /// trace row of that tick. A run split into parts, the plant's load
    /// changed between them, so fills one trace as one run would.
    pub fn run_from<L, R>(
        &mut self,
        control: &mut L,
        reference: &mut R,
        state: &mut P::State,
        trace: &mut Trace<'_, T>,
        first_tick: usize,
        ticks: usize,
    ) -> Result<(), Error>
    where
        L: Loop<T, Measurements = P::Readings, Setpoint = R::Value>,
        L::Command: Drives<P::Input> + Recorded<T>,
        R: Reference<T>,
        P::State: Finite + ErrorNorm<T>,
    {
        if *trace.layout() != self.layout(control, reference) {
            return Err(Error::Inconsistent("trace"));
        }
        let last = first_tick
            .checked_add(ticks)
            .ok_or(Error::BufferLength("trace"))?;
        let every = trace.every();
        let kept = Trace::<T>::rows_for(first_tick, every)..Trace::<T>::rows_for(last, every);
        if kept.start < trace.first_row() || trace.first_row() + trace.rows() < kept.end {
            return Err(Error::BufferLength("trace"));
        }
        let ts = control.sample_time();
        if (reference.ts() - ts).abs() > T::lit(1e-9) * ts {
            return Err(Error::Inconsistent("setpoint.ts"));
        }
        let substeps = self.substeps(ts)?;
        if !state.all_finite() {
            return Err(Error::NonFinite("initial_state"));
        }
        if self.fresh {
            self.start_at(state);
        }
        for k in first_tick..last {
            let truth = self.plant.true_readings(state);
            let measured = self.sensors.read(&truth);
            let r = reference.next_value();
            let command = control.tick(r, &measured);
            if let Some(mut row) = trace.row_for_tick(k) {
                row.push(T::lit(k as f64) * ts);
                row.push(T::lit(f64::from(fault_code(control.fault()))));
                R::record(&r, &mut row);
                self.plant.record(state, &truth, &mut row);
                measured.record(&mut row);
                command.record(&mut row);
                control.report().record(&mut row);
            }
            let input = command.plant_input();
            match self.stepping {
                Stepping::Fixed(dt) => {
                    for _ in 0..substeps {
                        *state = rk4_step(&self.plant, state, &input, dt);
                        self.plant.after_step(state);
                    }
                }
                Stepping::ErrorControlled {
                    tolerance,
                    max_step,
                } => self.hold(state, &input, ts, tolerance, max_step)?,
            }
            if !state.all_finite() {
                return Err(Error::NonFinite("plant_state"));
            }
        }
        Ok(())
    }

    /// The plant held at `input` over one tick of `ts` seconds by
    /// error-controlled Dormand-Prince 5(4) steps, the last one ending on
    /// the tick. An accepted step over which the plant has an event
    /// ([`Simulated::event_within`]: its memory turns round, or its
    /// derivatives have a kink) is taken again up to the event, so that
    /// the memory is committed there and no step straddles a kink. A state that goes non-finite is
    /// `NonFinite("plant_state")`; a tick that needs more than
    /// [`MAX_SUBSTEPS`] tries is `OutOfRange("tolerance")` (too tight for
    /// the scalar's precision).
    fn hold(
        &mut self,
        state: &mut P::State,
        input: &P::Input,
        ts: T,
        tolerance: T,
        max_step: T,
    ) -> Result<(), Error>
    where
        P::State: ErrorNorm<T>,
    {
        let mut t = T::zero();
        let mut h = self.next_step.min(max_step);
        let mut rejected = false;
        // the step the controller asked for before a step was cut at an event
        let mut resume = None;
        let mut rate = self.plant.derivatives(state, input);
        for _ in 0..MAX_SUBSTEPS {
            let remaining = ts - t;
            let last = h >= remaining;
            let dt = if last { remaining } else { h };
            let step = dopri5_step(&self.plant, state, &rate, input, dt);
            let err = step.error.scaled_error(state, &step.state, tolerance);
            if err.is_nan() {
                return Err(Error::NonFinite("plant_state"));
            }
            let factor = if err == T::zero() {
                T::lit(GROW_MOST)
            } else {
                (T::lit(SAFETY) * err.powf(T::lit(-0.2)))
                    .clamped(T::lit(SHRINK_MOST), T::lit(GROW_MOST))
            };
            if err > T::one() {
                h = dt * factor.min(T::one());
                rejected = true;
                continue;
            }
            let grown = if rejected { dt } else { dt * factor };
            if resume.is_none() {
                let event = self
                    .plant
                    .event_within(state, &rate, &step.state, &step.rate, dt);
                if let Some(theta) = event {
                    resume = Some(grown);
                    h = dt * theta;
                    continue;
                }
            }
            *state = step.state;
            rate = step.rate;
            self.plant.after_step(state);
            let grown = resume.take().map_or(grown, |asked: T| asked.max(grown));
            if last {
                // a step cut short by the tick says nothing against h
                self.next_step = h.max(grown).min(max_step);
                return Ok(());
            }
            t += dt;
            h = grown.min(max_step);
            rejected = false;
        }
        Err(Error::OutOfRange("tolerance"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::cascade::CascadeConfig;
    use crate::pipeline::{Fault, Loop, Measurements, SafeState};
    use crate::plant::hysteresis::MaxwellSlipConfig;
    use crate::plant::muscle::Dmsp20;
    use crate::plant::rig::{RigConfig, RigGeometry};
    use crate::presets::seed000::Seed000Rig;
    use crate::sim::sensors::SensorModel;
    use crate::sim::sensors::{SensorConfig, Sensors};
    use crate::sim::setpoint::Setpoint;

    fn flagship<T: Real>(every: usize) -> (Vec<f64>, f64) {
        flagship_by::<T>(every, Stepping::Fixed(T::lit(DEFAULT_PLANT_DT)))
    }

    fn flagship_by<T: Real>(every: usize, stepping: Stepping<T>) -> (Vec<f64>, f64) {
        flagship_on(RigConfig::seed000(T::lit(3.0)).unwrap(), every, stepping)
    }
    fn flagship_on<T: Real>(
        config: RigConfig<T, Dmsp20<T>, RigGeometry<T>>,
        every: usize,
        stepping: Stepping<T>,
    ) -> (Vec<f64>, f64) {
        let rig = Seed000Rig::new(config).unwrap();
        let sensors = Sensors::new(SensorConfig::seed000()).unwrap();
        let mut sim = match stepping {
            Stepping::Fixed(dt) => Simulator::new(rig, sensors, dt),
            Stepping::ErrorControlled {
                tolerance,
                max_step,
            } => Simulator::error_controlled(rig, sensors, tolerance, max_step),
        }
        .unwrap();
        let cfg = CascadeConfig::<T>::seed000();
        let mut control = cfg.build().unwrap();
        let start = T::lit(30f64.to_radians());
        let (mut x, dp) = sim.plant().equilibrium(start, T::lit(3e5)).unwrap();
        control.preset_pressure_difference(dp).unwrap();
        let mut sp: Setpoint<T, 2> = Setpoint::new(start, cfg.ts)
            .unwrap()
            .with_slope(T::lit(20f64.to_radians()))
            .unwrap()
            .then_at(T::lit(0.5), T::lit(40f64.to_radians()))
            .unwrap();
        const TICKS: usize = 2000;
        let layout = sim.layout(&control, &sp);
        assert_eq!(layout.width(), 20);
        let mut data = vec![T::zero(); layout.width() * Trace::<T>::rows_for(TICKS, every)];
        let mut trace = Trace::new(&mut data, layout, every).unwrap();
        sim.run(&mut control, &mut sp, &mut x, &mut trace, TICKS)
            .unwrap();
        let valves_ok = ["valve_up", "valve_down"]
            .iter()
            .all(|v| trace.column(v, 0).unwrap().all(|u| u.as_f64().is_finite()));
        assert!(valves_ok);
        let angle = trace
            .column("angle", 0)
            .unwrap()
            .map(|a| a.as_f64().to_degrees())
            .collect();
        let t_end = trace.column("time", 0).unwrap().last().unwrap().as_f64();
        (angle, t_end)
    }

    /// The seed 000 sensors, with one reading dying (NaN) after `at` ticks.
    struct Dies {
        sensors: Sensors<f64>,
        ticks: usize,
        at: usize,
        pressure: bool,
    }

    impl SensorModel<Measurements<f64>> for Dies {
        fn read(&mut self, truth: &Measurements<f64>) -> Measurements<f64> {
            let mut m = self.sensors.read(truth);
            self.ticks += 1;
            if self.ticks > self.at {
                if self.pressure {
                    m.pressure_up = f64::NAN;
                } else {
                    m.angle = f64::NAN;
                }
            }
            m
        }
    }

    /// The true angle (deg) at the fault and 10 s later, and the latched
    /// fault, for the seed 000 cascade holding 40 deg with 3 kg when its
    /// encoder (or its upper pressure sensor) dies after 1 s.
    fn sag(safe_state: SafeState, pressure: bool) -> (f64, f64, Option<Fault>) {
        let rig = Seed000Rig::new(RigConfig::seed000(3.0).unwrap()).unwrap();
        let sensors = Dies {
            sensors: Sensors::new(SensorConfig::seed000()).unwrap(),
            ticks: 0,
            at: 500,
            pressure,
        };
        let mut sim = Simulator::new(rig, sensors, DEFAULT_PLANT_DT).unwrap();
        let cfg = CascadeConfig {
            safe_state,
            ..CascadeConfig::<f64>::seed000()
        };
        let mut control = cfg.build().unwrap();
        let start = 40f64.to_radians();
        let (mut x, dp) = sim.plant().equilibrium(start, 3e5).unwrap();
        control.preset_pressure_difference(dp).unwrap();
        let mut sp: Setpoint<f64, 2> = Setpoint::new(start, cfg.ts).unwrap();
        const TICKS: usize = 5500;
        let every = 500;
        let layout = sim.layout(&control, &sp);
        let mut data = vec![0.0; layout.width() * Trace::<f64>::rows_for(TICKS, every)];
        let mut trace = Trace::new(&mut data, layout, every).unwrap();
        sim.run(&mut control, &mut sp, &mut x, &mut trace, TICKS)
            .unwrap();
        let angle: Vec<f64> = trace
            .column("angle", 0)
            .unwrap()
            .map(f64::to_degrees)
            .collect();
        let valves_ok = ["valve_up", "valve_down"].iter().all(|v| {
            trace
                .column(v, 0)
                .unwrap()
                .all(|u| (0.0..=10.0).contains(&u))
        });
        assert!(valves_ok);
        (angle[1], angle[angle.len() - 1], control.fault())
    }

    /// Reliability issue, defect 3: the closed hold leaks. Each safe state
    /// over the 10 s after the encoder dies (docs/safety.md's numbers).
    #[test]
    fn each_safe_state_over_ten_seconds() {
        let dead = Some(Fault::NonFiniteMeasurement);
        // closed: the valves' leak lets the loaded arm sag, 8.9 deg
        let (at, end, fault) = sag(SafeState::HoldClosed, false);
        assert!((at - 40.0).abs() < 0.05 && fault == dead);
        assert!((end - at - 8.9).abs() < 0.5, "closed: {at} -> {end}");
        // vented: the arm drops onto its lower stop (65 deg)
        let (_, end, _) = sag(SafeState::Vent, false);
        assert!((end - 65.0).abs() < 0.5, "vent: {end}");
        // pressures held: 0.1 deg
        let (at, end, fault) = sag(SafeState::HoldPressure, false);
        assert!(
            (end - at).abs() < 0.3 && fault == dead,
            "hold: {at} -> {end}"
        );
        // a dead pressure sensor: held closed instead
        let closed = sag(SafeState::HoldClosed, false).1;
        let (_, end, _) = sag(SafeState::HoldPressure, true);
        assert_eq!(end, closed);
    }

    #[test]
    fn flagship_settles_f64_and_f32() {
        let (angle, t_end) = flagship::<f64>(1);
        let (last, peak) = (
            angle[angle.len() - 1],
            angle.iter().copied().fold(f64::MIN, f64::max),
        );
        assert!((t_end - 3.998).abs() < 1e-9);
        assert!((last - 40.0).abs() < 0.1, "final angle {last}");
        assert!(peak - 40.0 < 1.0, "peak {peak}");
        let (angle32, _) = flagship::<f32>(1);
        let (last32, peak32) = (
            angle32[angle32.len() - 1],
            angle32.iter().copied().fold(f64::MIN, f64::max),
        );
        assert!((last32 - 40.0).abs() < 0.1, "f32 final angle {last32}");
        assert!(peak32 - 40.0 < 1.0, "f32 peak {peak32}");
    }

    /// The flagship by DP5(4) at 1e-9 against RK4 at 1 us: closer than
    /// RK4 at 0.1 ms (docs/performance-sim.md), and converging.
    #[test]
    fn with_hysteresis_steps_end_where_the_arm_turns_so_error_control_converges() {
        // the slides are committed at step ends; a step that ends at each
        // turn of the arm lets them see every extremum of the angle, so
        // the error falls with the tolerance as without hysteresis
        // (docs/performance-sim.md: before, it stalled near 1e-8 rad)
        let config = RigConfig::seed000(3.0)
            .unwrap()
            .with_hysteresis(MaxwellSlipConfig::seed000());
        let reference = flagship_on(config, 1, Stepping::Fixed(1e-6)).0;
        let error = |stepping| {
            let (angle, _) = flagship_on(config, 1, stepping);
            angle
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs().to_radians())
                .fold(0.0, f64::max)
        };
        let controlled = |tolerance| {
            error(Stepping::ErrorControlled {
                tolerance,
                max_step: f64::INFINITY,
            })
        };
        let rk4 = error(Stepping::Fixed(DEFAULT_PLANT_DT));
        let (default, tight) = (controlled(DEFAULT_TOLERANCE), controlled(1e-12));
        assert!(default < rk4, "{default} vs {rk4} rad");
        assert!(tight < default / 10.0, "{tight} vs {default} rad");
    }

    #[test]
    fn error_controlled_steps_converge_to_the_fine_rk4_run() {
        let reference = flagship_by::<f64>(1, Stepping::Fixed(1e-6)).0;
        let error = |stepping| {
            let (angle, _) = flagship_by::<f64>(1, stepping);
            angle
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        let controlled = |tolerance| Stepping::ErrorControlled {
            tolerance,
            max_step: f64::INFINITY,
        };
        let rk4 = error(Stepping::Fixed(DEFAULT_PLANT_DT));
        let (loose, tight) = (error(controlled(1e-9)), error(controlled(1e-11)));
        assert!(tight < loose && loose < rk4, "{tight} {loose} {rk4} deg");
        // a capped step changes the steps, not the answer beyond the tolerance
        let capped = error(Stepping::ErrorControlled {
            tolerance: 1e-11,
            max_step: 3e-4,
        });
        assert!(capped < 10.0 * tight.max(1e-9), "{capped} vs {tight}");
        // f32 runs at a tolerance its precision allows
        let (angle32, _) = flagship_by::<f32>(
            1,
            Stepping::ErrorControlled {
                tolerance: 1e-4,
                max_step: f32::INFINITY,
            },
        );
        assert!((angle32[angle32.len() - 1] - 40.0).abs() < 0.1);
        assert_eq!(
            Simulator::error_controlled(
                Seed000Rig::new(RigConfig::seed000(3.0).unwrap()).unwrap(),
                Sensors::new(SensorConfig::seed000()).unwrap(),
                1e-15,
                1.0
            )
            .err(),
            Some(Error::OutOfRange("tolerance"))
        );
    }

    #[test]
    fn a_run_through_trace_windows_keeps_the_rows_of_one_trace() {
        let rig = Seed000Rig::new(RigConfig::seed000(3.0).unwrap()).unwrap();
        let sensors = Sensors::new(SensorConfig::seed000()).unwrap();
        let run = |parts: &[usize], windowed: bool| {
            let mut sim = Simulator::error_controlled(rig, sensors, 1e-9, f64::INFINITY).unwrap();
            let mut control = CascadeConfig::seed000().build().unwrap();
            let mut sp: Setpoint<f64, 1> = Setpoint::new(0.5, 0.002)
                .unwrap()
                .then_at(0.1, 0.6)
                .unwrap();
            let (mut x, _) = sim.plant().equilibrium(0.5, 3e5).unwrap();
            let layout = sim.layout(&control, &sp);
            let (every, width) = (3, layout.width());
            let mut rows = Vec::new();
            let mut whole = vec![0.0; width * 34];
            let mut first = 0;
            for &ticks in parts {
                let first_row = Trace::<f64>::rows_for(first, every);
                let n = Trace::<f64>::rows_for(first + ticks, every) - first_row;
                let mut window = vec![0.0; width * n];
                let mut trace = if windowed {
                    Trace::window(&mut window, layout, every, first_row).unwrap()
                } else {
                    Trace::new(&mut whole, layout, every).unwrap()
                };
                sim.run_from(&mut control, &mut sp, &mut x, &mut trace, first, ticks)
                    .unwrap();
                if windowed {
                    // a window that starts after the part's first kept row is refused
                    let mut late = Trace::window(&mut [], layout, every, first_row + 1).unwrap();
                    assert_eq!(
                        sim.clone().run_from(
                            &mut control.clone(),
                            &mut sp.clone(),
                            &mut x.clone(),
                            &mut late,
                            first,
                            1
                        ),
                        Err(Error::BufferLength("trace"))
                    );
                }
                rows.extend(window.iter().map(|v| v.to_bits()));
                first += ticks;
            }
            if windowed {
                rows
            } else {
                whole.iter().map(|v| v.to_bits()).collect()
            }
        };
        assert_eq!(run(&[37, 40, 23], true), run(&[100], false));
    }

    #[test]
    fn a_decimated_trace_keeps_every_kth_tick_of_the_same_run() {
        let (full, _) = flagship::<f64>(1);
        let (every7, t_end) = flagship::<f64>(7);
        assert_eq!(every7.len(), 2000usize.div_ceil(7));
        assert!((t_end - 1995.0 * 0.002).abs() < 1e-9);
        let kept: Vec<f64> = full.iter().copied().step_by(7).collect();
        assert_eq!(every7, kept);
    }

    #[test]
    fn a_run_in_parts_fills_the_trace_of_one_run() {
        let rig = Seed000Rig::new(RigConfig::seed000(3.0).unwrap()).unwrap();
        let sensors = Sensors::new(SensorConfig::seed000()).unwrap();
        let run = |parts: &[usize]| {
            let mut sim = Simulator::new(rig, sensors, 1e-4).unwrap();
            let mut control = CascadeConfig::seed000().build().unwrap();
            let mut sp: Setpoint<f64, 1> = Setpoint::new(0.5, 0.002)
                .unwrap()
                .then_at(0.1, 0.6)
                .unwrap();
            let (mut x, _) = sim.plant().equilibrium(0.5, 3e5).unwrap();
            let layout = sim.layout(&control, &sp);
            let mut data = vec![0.0; layout.width() * 50];
            let mut trace = Trace::new(&mut data, layout, 2).unwrap();
            let mut first = 0;
            for &ticks in parts {
                sim.run_from(&mut control, &mut sp, &mut x, &mut trace, first, ticks)
                    .unwrap();
                first += ticks;
            }
            assert_eq!(
                sim.run_from(&mut control, &mut sp, &mut x, &mut trace, first, 1),
                Err(Error::BufferLength("trace"))
            );
            // the report is NaN (no estimator): compare the bits
            data.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        };
        let whole = run(&[100]);
        assert_eq!(run(&[37, 40, 23]), whole);
        let width = whole.len() / 50;
        assert_eq!(f64::from_bits(whole[width * 49]), 98.0 * 0.002);
    }

    #[test]
    fn mismatched_buffers_are_named() {
        let rig = Seed000Rig::new(RigConfig::seed000(3.0).unwrap()).unwrap();
        let mut sim =
            Simulator::new(rig, Sensors::new(SensorConfig::seed000()).unwrap(), 1e-4).unwrap();
        let mut control = CascadeConfig::seed000().build().unwrap();
        let mut sp: Setpoint<f64, 1> = Setpoint::new(0.5, 0.002).unwrap();
        let (mut x, _) = sim.plant().equilibrium(0.5, 3e5).unwrap();
        let layout = sim.layout(&control, &sp);
        let mut data = vec![0.0; layout.width() * 3];
        let mut trace = Trace::new(&mut data, layout, 1).unwrap();
        assert_eq!(
            sim.run(&mut control, &mut sp, &mut x, &mut trace, 4),
            Err(Error::BufferLength("trace"))
        );
        let other = Layout::new([crate::sim::trace::TIME, &[], &[], &[], &[], &[]]);
        let mut data = vec![0.0; 3];
        let mut trace = Trace::new(&mut data, other, 1).unwrap();
        assert_eq!(
            sim.run(&mut control, &mut sp, &mut x, &mut trace, 3),
            Err(Error::Inconsistent("trace"))
        );
        assert_eq!(
            Simulator::new(rig, Sensors::new(SensorConfig::seed000()).unwrap(), 3e-4)
                .unwrap()
                .substeps(0.002),
            Err(Error::Inconsistent("plant_dt"))
        );
        assert_eq!(
            Simulator::new(rig, Sensors::new(SensorConfig::seed000()).unwrap(), 1e-300)
                .unwrap()
                .substeps(0.002),
            Err(Error::OutOfRange("plant_dt"))
        );
    }

    #[test]
    fn a_plant_dt_rk4_cannot_resolve_is_refused_and_a_divergence_is_named() {
        // a 30 us spool at 0.1 ms: dt / tau = 3.3, beyond RK4's 2.785
        let mut cfg = RigConfig::seed000(3.0).unwrap();
        cfg.valve.spool_time_constant = 3e-5;
        let fast = Seed000Rig::new(cfg).unwrap();
        let sensors = || Sensors::new(SensorConfig::seed000()).unwrap();
        assert_eq!(max_plant_dt(&fast), Some(2.5 * 3e-5));
        assert_eq!(
            Simulator::new(fast, sensors(), 1e-4).err(),
            Some(Error::OutOfRange("plant_dt"))
        );
        assert!(Simulator::new(fast, sensors(), 5e-5).is_ok());
        // stops stiffer than RK4 at 0.1 ms resolves: the run ends with the
        // plant named, not a NaN reading handed to the loop
        let mut cfg = RigConfig::seed000(3.0).unwrap();
        cfg.stops.stiffness = 1e13;
        cfg.stops.damping = 0.0;
        cfg.stops.lower = 40f64.to_radians();
        let stiff = Seed000Rig::new(cfg).unwrap();
        let mut sim = Simulator::new(stiff, sensors(), 1e-4).unwrap();
        let mut control = CascadeConfig::seed000().build().unwrap();
        let start = 30f64.to_radians();
        let (mut x, dp) = sim.plant().equilibrium(start, 3e5).unwrap();
        control.preset_pressure_difference(dp).unwrap();
        let mut sp: Setpoint<f64, 1> = Setpoint::new(start, 0.002)
            .unwrap()
            .then_at(0.1, 50f64.to_radians())
            .unwrap();
        let layout = sim.layout(&control, &sp);
        let mut data = vec![0.0; layout.width() * 750];
        let mut trace = Trace::new(&mut data, layout, 1).unwrap();
        assert_eq!(
            sim.run(&mut control, &mut sp, &mut x, &mut trace, 750),
            Err(Error::NonFinite("plant_state"))
        );
        assert_eq!(control.fault(), None);
    }
}
