//! Cascade position control with inner pressure loops (seed 000 section
//! 5.1, Figure 7, eq. 7).
//!
//! Three stages: the outer position PID turns the angle error into a
//! pressure difference `dP`; co-contraction allocation (eq. 7) gives the
//! references `P_up = P0 - dP`, `P_down = P0 + dP`, clamped to the muscle's
//! rating; one PI per muscle drives its valve around the closed null
//! voltage. The paper states the gains in degrees, bar and volts, so the
//! PIDs run in those units; the stages take and give SI (rad, Pa) and
//! convert once at their edges.

use crate::control::pid::{AntiWindup, DerivativeOn, Pid, PidConfig};
use crate::error::{positive, Error};
use crate::pipeline::{
    finite_all, Actuation, Chain, ControlLoop, MeasurementLimits, Measurements, MusclePair,
    SafeState, Stage,
};
use crate::plant::pneumatics::{null_swing, ValveConfig, VALVE_MIN_VOLTS};
use crate::real::{Real, DEG_PER_RAD, PA_PER_BAR};

/// Outer position loop: set-point angle (rad) in, `dP` (Pa) out. Its PID
/// works in degrees in, bar out (seed 000 gains).
#[derive(Copy, Clone, Debug)]
pub struct PositionStage<T> {
    pid: Pid<T>,
}

impl<T: Real> PositionStage<T> {
    /// A position stage around a PID working in degrees in, bar out.
    pub fn new(config: PidConfig<T>) -> Self {
        Self {
            pid: Pid::new(config),
        }
    }
    /// The PID, for retuning and bumpless presets.
    pub fn pid_mut(&mut self) -> &mut Pid<T> {
        &mut self.pid
    }
    /// The PID.
    pub fn pid(&self) -> &Pid<T> {
        &self.pid
    }
}

impl<T: Real> Stage<T> for PositionStage<T> {
    type In = T;
    type Out = T;
    /// A set-point or angle that overflows in degrees yields NaN, which the
    /// [`ControlLoop`] gate latches as a non-finite command (the PID itself
    /// would only hold its output).
    #[inline]
    fn step(&mut self, setpoint: T, meas: &Measurements<T>) -> T {
        let deg = T::lit(DEG_PER_RAD);
        let (r, y) = (setpoint * deg, meas.angle * deg);
        if !finite_all([r, y]) {
            return T::lit(f64::NAN);
        }
        self.pid.update(r, y) * T::lit(PA_PER_BAR)
    }
    fn reset(&mut self) {
        self.pid.reset();
    }
}

/// Co-contraction allocation, seed 000 eq. (7): `P_up = P0 - dP`,
/// `P_down = P0 + dP` (gauge Pa), each clamped to `0..max_pressure`.
#[derive(Copy, Clone, Debug)]
pub struct CoContraction<T> {
    mean: T,
    max: T,
}

impl<T: Real> CoContraction<T> {
    /// Mean pressure `P0` and the rating `max_pressure` (gauge Pa).
    pub fn new(mean_pressure: T, max_pressure: T) -> Result<Self, Error> {
        positive("mean_pressure", mean_pressure)?;
        positive("max_pressure", max_pressure)?;
        if mean_pressure >= max_pressure {
            return Err(Error::Inconsistent("mean_pressure"));
        }
        Ok(Self {
            mean: mean_pressure,
            max: max_pressure,
        })
    }
    /// The references for a pressure difference `dp` (Pa).
    #[inline]
    pub fn allocate(&self, dp: T) -> MusclePair<T> {
        MusclePair {
            up: (self.mean - dp).clamped(T::zero(), self.max),
            down: (self.mean + dp).clamped(T::zero(), self.max),
        }
    }
    /// `P0` (Pa).
    pub fn mean_pressure(&self) -> T {
        self.mean
    }
}

impl<T: Real> Stage<T> for CoContraction<T> {
    type In = T;
    type Out = MusclePair<T>;
    #[inline]
    fn step(&mut self, dp: T, _meas: &Measurements<T>) -> MusclePair<T> {
        self.allocate(dp)
    }
    fn reset(&mut self) {}
}

/// One PI pressure loop per muscle: reference and measured gauge pressure
/// (Pa) in, valve voltage out. The PIs work in bar in, volt out (seed 000:
/// Kp = 4, Ki = 4) around the valve's closed null voltage; their output
/// limits keep every command inside the valve's 0..10 V input
/// ([`null_swing`]), the one place valve commands of the PI loops are
/// bounded (clamping anti-windup, so the integrators do not wind up beyond
/// a rail).
#[derive(Copy, Clone, Debug)]
pub struct PressureLoops<T> {
    up: Pid<T>,
    down: Pid<T>,
    null_voltage: T,
    safe_state: SafeState,
    /// The last finite references, which [`SafeState::HoldPressure`] holds.
    last: Option<MusclePair<T>>,
}

impl<T: Real> PressureLoops<T> {
    /// Both muscles with `config`; `null_voltage` (V) is added to the PI
    /// output. The PI's output limits must lie within `+/- null_swing`
    /// (V, [`null_swing`]), so that no command leaves the valve's input
    /// range; wider limits are `Inconsistent("null_voltage")`. With
    /// `safe_state` [`SafeState::HoldPressure`] the loops hold their last
    /// references while a fault is latched ([`Stage::hold`]).
    pub fn new(
        config: PidConfig<T>,
        null_voltage: T,
        safe_state: SafeState,
    ) -> Result<Self, Error> {
        let swing = null_swing(null_voltage)?;
        let (lo, hi) = config.limits();
        if lo < -swing || hi > swing {
            return Err(Error::Inconsistent("null_voltage"));
        }
        Ok(Self {
            up: Pid::new(config),
            down: Pid::new(config),
            null_voltage,
            safe_state,
            last: None,
        })
    }
    /// The valves' closed voltage (V).
    pub fn null_voltage(&self) -> T {
        self.null_voltage
    }
    /// True when a fault makes these loops hold their last references
    /// ([`SafeState::HoldPressure`]).
    pub fn holds_pressure(&self) -> bool {
        self.safe_state == SafeState::HoldPressure
    }

    /// The PIs' update when an input is not finite: each PI holds on its
    /// own non-finite input, and the hold keeps finite references only.
    /// Out of line: no tick of a healthy loop comes here.
    #[cold]
    #[inline(never)]
    fn update_checked(
        &mut self,
        reference: MusclePair<T>,
        r: MusclePair<T>,
        y: MusclePair<T>,
    ) -> (T, T) {
        if finite_all([reference.up, reference.down]) {
            self.last = Some(reference);
        }
        (self.up.update(r.up, y.up), self.down.update(r.down, y.down))
    }
}

impl<T: Real> Stage<T> for PressureLoops<T> {
    type In = MusclePair<T>;
    type Out = Actuation<T>;
    /// Always inlined: one call site per loop (and the cold hold), and
    /// the call's spills of the two PIs' state cost as much as a PI.
    #[inline(always)]
    fn step(&mut self, reference: MusclePair<T>, meas: &Measurements<T>) -> Actuation<T> {
        let bar = T::lit(PA_PER_BAR);
        let r = MusclePair {
            up: reference.up / bar,
            down: reference.down / bar,
        };
        let y = MusclePair {
            up: meas.pressure_up / bar,
            down: meas.pressure_down / bar,
        };
        // Every input finite, as in each tick: one check for both PIs and
        // the hold's copy (a quotient by 1e5 is finite when its dividend
        // is); otherwise each asks its own, out of line.
        let (up, down) = if finite_all([r.up, r.down, y.up, y.down]) {
            self.last = Some(reference);
            (
                self.up.update_finite(r.up, y.up),
                self.down.update_finite(r.down, y.down),
            )
        } else {
            self.update_checked(reference, r, y)
        };
        Actuation {
            valve: MusclePair {
                up: self.null_voltage + up,
                down: self.null_voltage + down,
            },
            pressure_ref: reference,
        }
    }
    fn reset(&mut self) {
        self.up.reset();
        self.down.reset();
        self.last = None;
    }
    /// [`SafeState::HoldPressure`]: the PIs on the last finite references.
    fn hold(&mut self, meas: &Measurements<T>) -> Option<Actuation<T>> {
        let reference = match self.safe_state {
            SafeState::HoldPressure => self.last?,
            SafeState::HoldClosed | SafeState::Vent => return None,
        };
        Some(self.step(reference, meas))
    }
}

/// Co-contraction and the pressure loops, the end of every seed 000 loop,
/// with the command they hold on a fault.
#[derive(Copy, Clone, Debug)]
pub struct PressureTail<T> {
    /// Seed 000 eq. (7): `P_up = P0 - dP`, `P_down = P0 + dP`.
    pub allocation: CoContraction<T>,
    /// One PI per muscle.
    pub pressure: PressureLoops<T>,
    /// The fixed safe command: both valves at the null voltage, the
    /// references at `P0` ([`SafeState::HoldClosed`], and
    /// [`SafeState::HoldPressure`]'s fallback); both at 0 V, the references
    /// at zero ([`SafeState::Vent`]).
    pub safe: Actuation<T>,
}

/// An outer stage giving `dP` (Pa) followed by co-contraction and the
/// pressure loops: the shape of every seed 000 loop.
pub type WithPressureLoops<S, T> = Chain<Chain<S, CoContraction<T>>, PressureLoops<T>>;

/// The three cascade stages in order.
pub type CascadeStages<T> = WithPressureLoops<PositionStage<T>, T>;

/// The cascade position loop of seed 000 Figure 7 behind the safety gate.
pub type CascadePositionLoop<T> = ControlLoop<T, CascadeStages<T>>;

/// Configuration of [`CascadePositionLoop`]; paper units (deg, bar, V) as
/// in seed 000 section 5.1.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CascadeConfig<T> {
    /// Sample time (s); seed 000 section 7: 2 ms.
    pub ts: T,
    /// Position PID gains `(kp bar/deg, ki bar/(deg s), kd bar s/deg)`.
    pub position_gains: (T, T, T),
    /// Position PID derivative filter time constant (s).
    pub position_derivative_filter: T,
    /// What the position derivative acts on.
    pub position_derivative_on: DerivativeOn,
    /// Pressure PI gains `(kp V/bar, ki V/(bar s))`.
    pub pressure_gains: (T, T),
    /// Mean co-contraction pressure `P0` (bar, gauge).
    pub mean_pressure_bar: T,
    /// Highest pressure reference (bar, gauge): the muscle rating.
    pub max_pressure_bar: T,
    /// Valve null (closed) voltage (V), strictly inside the valve's 0..10 V
    /// input and equal to the driven valve's null (a loop holding another
    /// voltage would open the valve it means to close); the PI output
    /// swings `+/- min(null, 10 V - null)` ([`null_swing`]).
    pub null_voltage: T,
    /// What the safety gate accepts as readings and its watchdogs' bounds.
    pub limits: MeasurementLimits<T>,
    /// What the loop does while a fault is latched (docs/safety.md).
    pub safe_state: SafeState,
}

impl<T: Real> CascadeConfig<T> {
    /// Validates and builds the loop. The position PID's output is limited
    /// to `+/- P0` so both references stay inside `0..2 P0` (clamping
    /// anti-windup); the pressure PIs to `+/- min(null, 10 V - null)`, so
    /// the valve commands stay inside 0..10 V.
    pub fn build(&self) -> Result<CascadePositionLoop<T>, Error> {
        let position = PositionStage::new(self.position_pid()?);
        self.with_pressure_loops(position)
    }

    /// The position PID's configuration (bar out per degree in).
    pub fn position_pid(&self) -> Result<PidConfig<T>, Error> {
        let (kp, ki, kd) = self.position_gains;
        let p0 = self.checked_mean_pressure()?;
        PidConfig::builder(self.ts)
            .gains(kp, ki, kd)
            .derivative_filter(self.position_derivative_filter)
            .derivative_on(self.position_derivative_on)
            .limits(-p0, p0)
            .anti_windup(AntiWindup::Clamping)
            .build()
            .map_err(|e| e.renamed(position_name(e.parameter())))
    }

    /// `P0` (bar) after checking it against the rating.
    pub fn checked_mean_pressure(&self) -> Result<T, Error> {
        let p0 = positive("mean_pressure_bar", self.mean_pressure_bar)?;
        let p_max = positive("max_pressure_bar", self.max_pressure_bar)?;
        if p0 >= p_max {
            return Err(Error::Inconsistent("mean_pressure_bar"));
        }
        Ok(p0)
    }

    /// The two stages every seed 000 loop ends with, co-contraction (eq. 7)
    /// and the pressure PIs, with their safe command: both valves at the
    /// null voltage, the references at `P0`.
    pub fn pressure_stages(&self) -> Result<PressureTail<T>, Error> {
        let p0 = self.checked_mean_pressure()?;
        let (pkp, pki) = self.pressure_gains;
        let null = self.null_voltage;
        let swing = null_swing(null)?;
        let pressure = PidConfig::builder(self.ts)
            .gains(pkp, pki, T::zero())
            .limits(-swing, swing)
            .anti_windup(AntiWindup::Clamping)
            .build()
            .map_err(|e| e.renamed(pressure_name(e.parameter())))?;
        let bar = T::lit(PA_PER_BAR);
        // Huge but finite bar values overflow in Pa: name them as given.
        let allocation =
            CoContraction::new(p0 * bar, self.max_pressure_bar * bar).map_err(|e| {
                e.renamed(match e.parameter() {
                    "mean_pressure" => "mean_pressure_bar",
                    _ => "max_pressure_bar",
                })
            })?;
        let safe = match self.safe_state {
            SafeState::HoldClosed | SafeState::HoldPressure => Actuation {
                valve: MusclePair::both(null),
                pressure_ref: MusclePair::both(p0 * bar),
            },
            SafeState::Vent => Actuation {
                valve: MusclePair::both(T::lit(VALVE_MIN_VOLTS)),
                pressure_ref: MusclePair::both(T::zero()),
            },
        };
        Ok(PressureTail {
            allocation,
            pressure: PressureLoops::new(pressure, null, self.safe_state)?,
            safe,
        })
    }

    /// Puts `outer` (a stage from the angle set-point to a pressure
    /// difference `dP` in Pa: the position PID, or the hybrid, impedance or
    /// calibration stages) in front of the [`CascadeConfig::pressure_stages`],
    /// behind the safety gate with this configuration's sample time and safe
    /// command.
    pub fn with_pressure_loops<S: Stage<T, In = T, Out = T>>(
        &self,
        outer: S,
    ) -> Result<ControlLoop<T, WithPressureLoops<S, T>>, Error> {
        let tail = self.pressure_stages()?;
        let stages = Chain::new(Chain::new(outer, tail.allocation), tail.pressure);
        ControlLoop::new(stages, self.ts, tail.safe)?.with_measurement_limits(self.limits)
    }

    /// Checks that this loop drives `valve`: its null voltage must be the
    /// valve's, or the safe hold at the loop's null would open the valve
    /// (`Inconsistent("null_voltage")`).
    pub fn check_valve(&self, valve: &ValveConfig<T>) -> Result<(), Error> {
        if self.null_voltage != valve.null_voltage {
            return Err(Error::Inconsistent("null_voltage"));
        }
        Ok(())
    }

    /// Checks that a block configured for sample time `ts` (s) would run at
    /// this loop's (to 1 ppm, as the set-point generator, so that f32
    /// values a rounding apart agree); names `parameter` otherwise.
    pub fn check_sample_time(&self, parameter: &'static str, ts: T) -> Result<(), Error> {
        if (ts - self.ts).abs() > T::lit(1e-6) * self.ts {
            return Err(Error::Inconsistent(parameter));
        }
        Ok(())
    }
}

/// The cascade's name for a position-PID parameter.
fn position_name(pid_name: &'static str) -> &'static str {
    match pid_name {
        "kp" => "position_kp",
        "ki" => "position_ki",
        "kd" => "position_kd",
        "derivative_filter" => "position_derivative_filter",
        other => other,
    }
}

/// The cascade's name for a pressure-PI parameter.
fn pressure_name(pid_name: &'static str) -> &'static str {
    match pid_name {
        "kp" => "pressure_kp",
        "ki" => "pressure_ki",
        other => other,
    }
}

impl<T: Real> ControlLoop<T, CascadeStages<T>> {
    /// Bumpless start: presets the position PID so that it outputs `dp`
    /// (Pa) for zero error, e.g. the equilibrium pressure difference of
    /// the rig at its starting angle.
    pub fn preset_pressure_difference(&mut self, dp: T) -> Result<(), Error> {
        self.stages_mut()
            .first_mut()
            .first_mut()
            .pid_mut()
            .set_output(dp / T::lit(PA_PER_BAR))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::{Fault, Loop, SafeState, Saturation};

    fn meas<T: Real>(angle_deg: f64, p_up_bar: f64, p_down_bar: f64) -> Measurements<T> {
        Measurements {
            angle: T::lit(angle_deg.to_radians()),
            pressure_up: T::lit(p_up_bar * 1e5),
            pressure_down: T::lit(p_down_bar * 1e5),
            contact_force: T::zero(),
        }
    }

    fn first_tick_matches_hand_computation<T: Real>() {
        let mut l = CascadeConfig::<T>::seed000().build().unwrap();
        // 1 deg error: dP = 0.21 bar (+ D on error: 0.04 * 1 / (0.01 + 0.002) ... but no kick on the first tick)
        let a = l.tick(T::lit(31f64.to_radians()), &meas(30.0, 3.0, 3.0));
        let dp = 0.21;
        assert!((a.pressure_ref.up - T::lit((3.0 - dp) * 1e5)).abs() < T::lit(1.0));
        assert!((a.pressure_ref.down - T::lit((3.0 + dp) * 1e5)).abs() < T::lit(1.0));
        // pressure PI: 4 V/bar * -dp around 5 V
        assert!((a.valve.up - T::lit(5.0 - 4.0 * dp)).abs() < T::lit(1e-4));
        assert!((a.valve.down - T::lit(5.0 + 4.0 * dp)).abs() < T::lit(1e-4));
    }

    #[test]
    fn first_tick_f64_f32() {
        first_tick_matches_hand_computation::<f64>();
        first_tick_matches_hand_computation::<f32>();
    }

    #[test]
    fn nan_measurement_holds_the_valves_closed() {
        let mut l = CascadeConfig::<f32>::seed000().build().unwrap();
        let mut m = meas::<f32>(30.0, 3.0, 3.0);
        m.pressure_down = f32::NAN;
        let a = l.tick(0.5, &m);
        assert_eq!(a.valve, MusclePair::both(5.0));
        assert_eq!(l.fault(), Some(Fault::NonFiniteMeasurement));
        // latched until reset
        let a = l.tick(0.6, &meas(30.0, 3.0, 3.0));
        assert_eq!(a.valve.up, 5.0);
        l.reset();
        assert_eq!(l.fault(), None);
        assert_eq!(l.tick(f32::INFINITY, &meas(30.0, 3.0, 3.0)).valve.down, 5.0);
        assert_eq!(l.fault(), Some(Fault::NonFiniteSetpoint));
    }

    #[test]
    fn absurd_angle_latches_a_range_fault_and_overflow_a_command_fault() {
        let mut l = CascadeConfig::<f32>::seed000().build().unwrap();
        let mut m = meas::<f32>(30.0, 3.0, 3.0);
        m.angle = 1e38;
        let a = l.tick(0.5, &m);
        assert_eq!(a.valve, MusclePair::both(5.0));
        assert_eq!(l.fault(), Some(Fault::MeasurementOutOfRange));
        // a set-point that overflows in degrees: caught on the command
        l.reset();
        let a = l.tick(1e38, &meas(30.0, 3.0, 3.0));
        assert_eq!(a.valve, MusclePair::both(5.0));
        assert_eq!(l.fault(), Some(Fault::NonFiniteCommand));
        // pressures beyond any sensor, and a custom limit
        l.reset();
        l.tick(0.5, &meas(30.0, 20.0, 3.0));
        assert_eq!(l.fault(), Some(Fault::MeasurementOutOfRange));
        let mut limits = crate::pipeline::MeasurementLimits::plausible();
        limits.pressure_max = 7e5;
        let mut l = CascadeConfig::<f32>::seed000()
            .build()
            .unwrap()
            .with_measurement_limits(limits)
            .unwrap();
        l.tick(0.5, &meas(30.0, 8.0, 3.0));
        assert_eq!(l.fault(), Some(Fault::MeasurementOutOfRange));
        limits.pressure_min = 8e5;
        assert_eq!(
            l.with_measurement_limits(limits).err(),
            Some(Error::Inconsistent("pressure_min"))
        );
    }

    #[test]
    fn references_stay_within_the_rating() {
        let mut l = CascadeConfig::<f64>::seed000().build().unwrap();
        for k in 0..500 {
            let a = l.tick(1.0, &meas(10.0 + k as f64 * 0.01, 2.0, 4.0));
            assert!((0.0..=6e5).contains(&a.pressure_ref.up));
            assert!((0.0..=6e5).contains(&a.pressure_ref.down));
            assert!((0.0..=10.0).contains(&a.valve.up) && (0.0..=10.0).contains(&a.valve.down));
        }
    }

    /// Reliability issue, defect 1: with a 9 V null the pressure PI swung
    /// +/- 9 V and a 6 bar error commanded 18 V, no fault.
    #[test]
    fn valve_commands_stay_inside_zero_to_ten_volts() {
        let mut c = CascadeConfig::<f64>::seed000();
        c.null_voltage = 9.0;
        let mut l = c.build().unwrap();
        let a = l.tick(60f64.to_radians(), &meas(30.0, 6.0, 0.0));
        assert_eq!(l.fault(), None);
        assert_eq!(a.valve.down, 10.0);
        assert!((0.0..=10.0).contains(&a.valve.up));
        // at the seed 000 null the PIs keep their +/- 5 V
        let mut l = CascadeConfig::<f64>::seed000().build().unwrap();
        let a = l.tick(60f64.to_radians(), &meas(30.0, 6.0, 0.0));
        assert_eq!((a.valve.up, a.valve.down), (0.0, 10.0));
    }

    #[test]
    fn nonsense_null_voltages_are_rejected() {
        for null in [1e300, 10.0, 0.0, -1.0, 12.0] {
            let mut c = CascadeConfig::<f64>::seed000();
            c.null_voltage = null;
            assert_eq!(c.build().err(), Some(Error::OutOfRange("null_voltage")));
        }
        let mut c = CascadeConfig::<f64>::seed000();
        c.null_voltage = f64::NAN;
        assert_eq!(c.build().err(), Some(Error::NonFinite("null_voltage")));
        // PI limits wider than the valve's range around the null
        let wide = PidConfig::builder(0.002)
            .gains(4.0, 4.0, 0.0)
            .limits(-6.0, 6.0)
            .build()
            .unwrap();
        assert_eq!(
            PressureLoops::new(wide, 5.0, SafeState::HoldClosed).err(),
            Some(Error::Inconsistent("null_voltage"))
        );
    }

    /// The safe hold closes the valve only at the valve's own null.
    #[test]
    fn a_loop_null_must_be_the_valves() {
        let valve = ValveConfig::<f64>::mpye_5_1_8_hf().unwrap();
        let c = CascadeConfig::<f64>::seed000();
        assert_eq!(c.check_valve(&valve), Ok(()));
        let hold = c.build().unwrap().safe_command().valve;
        assert_eq!(valve.spool_command(hold.up), 0.0);
        assert_eq!(valve.spool_command(hold.down), 0.0);
        let mut c = CascadeConfig::<f64>::seed000();
        c.null_voltage = 9.0;
        assert_eq!(
            c.check_valve(&valve),
            Err(Error::Inconsistent("null_voltage"))
        );
    }

    /// Reliability issue, defect 2: -1.4 bar gauge (below vacuum) passed.
    #[test]
    fn a_pressure_below_vacuum_is_a_range_fault() {
        let mut l = CascadeConfig::<f64>::seed000().build().unwrap();
        l.tick(0.5, &meas(30.0, 3.0, -1.0));
        assert_eq!(l.fault(), None);
        l.tick(0.5, &meas(30.0, 3.0, -1.4));
        assert_eq!(l.fault(), Some(Fault::MeasurementOutOfRange));
        let mut limits = crate::pipeline::MeasurementLimits::plausible();
        limits.pressure_min = -1.5e5;
        assert_eq!(
            l.with_measurement_limits(limits).err(),
            Some(Error::OutOfRange("pressure_min"))
        );
    }

    /// Reliability issue, defect 2: a 90 deg encoder jump in one tick passed.
    #[test]
    fn a_ninety_degree_jump_in_one_tick_is_a_fault() {
        let mut l = CascadeConfig::<f64>::seed000().build().unwrap();
        // 20 rad/s for 2 ms: 2.3 deg a tick is still plausible
        l.tick(0.5, &meas(30.0, 3.0, 3.0));
        l.tick(0.5, &meas(32.2, 3.0, 3.0));
        assert_eq!(l.fault(), None);
        let a = l.tick(0.5, &meas(122.2, 3.0, 3.0));
        assert_eq!(l.fault(), Some(Fault::AngleJump));
        // the default safe state holds the pressures of the last good tick
        assert_eq!(
            a.pressure_ref,
            l.tick(0.5, &meas(30.0, 3.0, 3.0)).pressure_ref
        );
        // a reset forgets the last reading
        l.reset();
        l.tick(0.5, &meas(30.0, 3.0, 3.0));
        assert_eq!(l.fault(), None);
    }

    /// Reliability issue, defect 2: a frozen encoder under saturated valves
    /// drove the arm into its stop. 0.25 s at 2 ms is 125 ticks.
    #[test]
    fn a_frozen_encoder_under_railed_valves_latches_a_fault() {
        let mut l = CascadeConfig::<f64>::seed000().build().unwrap();
        // 30 deg short of the set-point, empty lower muscle: rails at once
        for k in 0..125 {
            let a = l.tick(60f64.to_radians(), &meas(30.0, 3.0, 0.0));
            assert!(a.railed(0));
            assert_eq!(l.fault(), None, "tick {k}");
        }
        l.tick(60f64.to_radians(), &meas(30.0, 3.0, 0.0));
        assert_eq!(l.fault(), Some(Fault::FrozenSensor));
        // an angle that moves more than a quantum a tick keeps it running
        l.reset();
        for k in 0..500 {
            l.tick(60f64.to_radians(), &meas(30.0 + 0.01 * k as f64, 3.0, 0.0));
        }
        assert_eq!(l.fault(), None);
        // and so do still readings under a command off the rails
        l.reset();
        for _ in 0..500 {
            l.tick(30f64.to_radians(), &meas(30.0, 3.0, 3.0));
        }
        assert_eq!(l.fault(), None);
    }

    /// Reliability issue, defect 3: each safe state on the ticks.
    #[test]
    fn each_safe_state_on_the_ticks() {
        let build = |safe_state| {
            CascadeConfig::<f64> {
                safe_state,
                ..CascadeConfig::seed000()
            }
            .build()
            .unwrap()
        };
        let good = meas::<f64>(30.0, 4.0, 2.0);
        let mut closed = build(SafeState::HoldClosed);
        closed.tick(0.6, &good);
        assert_eq!(closed.tick(f64::NAN, &good).valve, MusclePair::both(5.0));
        let mut vent = build(SafeState::Vent);
        vent.tick(0.6, &good);
        assert_eq!(vent.tick(f64::NAN, &good).valve, MusclePair::both(0.0));
        // held pressures: the PIs keep tracking the last good references
        let mut hold = build(SafeState::HoldPressure);
        let last = hold.tick(0.6, &good).pressure_ref;
        let a = hold.tick(f64::NAN, &good);
        assert_eq!(hold.fault(), Some(Fault::NonFiniteSetpoint));
        assert_eq!(a.pressure_ref, last);
        // the upper muscle is above its reference: it exhausts
        assert!(a.valve.up < 5.0 && a.valve.down > 5.0);
        // a bad pressure reading closes the valves, for good
        let mut m = good;
        m.pressure_up = -2e5;
        assert_eq!(hold.tick(0.6, &m).valve, MusclePair::both(5.0));
        assert_eq!(hold.tick(0.6, &good).valve, MusclePair::both(5.0));
        // a frozen encoder's references are of no use: closed
        let mut hold = build(SafeState::HoldPressure);
        while hold.fault().is_none() {
            hold.tick(60f64.to_radians(), &meas(30.0, 3.0, 0.0));
        }
        assert_eq!(hold.fault(), Some(Fault::FrozenSensor));
        assert_eq!(hold.tick(0.6, &good).valve, MusclePair::both(5.0));
    }

    #[test]
    fn preset_is_bumpless() {
        let mut l = CascadeConfig::<f64>::seed000().build().unwrap();
        l.preset_pressure_difference(0.7e5).unwrap();
        let a = l.tick(0.5, &meas(0.5f64.to_degrees(), 2.3, 3.7));
        assert!((a.pressure_ref.up - 2.3e5).abs() < 1e-6);
        assert!((a.pressure_ref.down - 3.7e5).abs() < 1e-6);
    }

    #[test]
    fn bad_gains_are_named() {
        let mut c = CascadeConfig::<f64>::seed000();
        c.position_gains.1 = f64::NAN;
        assert_eq!(c.build().err(), Some(Error::NonFinite("position_ki")));
        let mut c = CascadeConfig::<f64>::seed000();
        c.pressure_gains.0 = -4.0;
        assert_eq!(c.build().err(), Some(Error::Negative("pressure_kp")));
        let mut c = CascadeConfig::<f64>::seed000();
        c.ts = 0.0;
        assert_eq!(c.build().err(), Some(Error::NotPositive("ts")));
        let mut c = CascadeConfig::<f64>::seed000();
        c.mean_pressure_bar = 7.0;
        assert_eq!(
            c.build().err(),
            Some(Error::Inconsistent("mean_pressure_bar"))
        );
        // finite in bar, infinite in Pa
        let mut c = CascadeConfig::<f64>::seed000();
        c.max_pressure_bar = 1e304;
        assert_eq!(c.build().err(), Some(Error::NonFinite("max_pressure_bar")));
    }

    /// A reading or reference: mostly plausible (bar), sometimes not finite.
    fn sometimes_bad() -> impl proptest::strategy::Strategy<Value = f64> {
        proptest::prop_oneof![
            8 => 0.0f64..8.0,
            1 => proptest::prelude::Just(f64::NAN),
            1 => proptest::prelude::Just(f64::INFINITY),
        ]
    }

    proptest::proptest! {
        /// The pair's one check of its four inputs changes nothing: each PI
        /// gives, bit for bit, what a lone PID given its chamber's inputs
        /// gives, holding on a non-finite one, and the hold keeps the last
        /// finite references.
        #[test]
        fn pressure_loops_are_two_lone_pids(
            ticks in proptest::collection::vec(
                (sometimes_bad(), sometimes_bad(), sometimes_bad(), sometimes_bad()), 1..40),
        ) {
            let config = PidConfig::builder(0.002)
                .gains(4.0, 20.0, 0.0)
                .limits(-4.5, 4.5)
                .build()
                .unwrap();
            let mut pair = PressureLoops::new(config, 5.0, SafeState::HoldPressure).unwrap();
            let (mut up, mut down) = (Pid::new(config), Pid::new(config));
            let mut last = None;
            for (r_up, r_down, p_up, p_down) in ticks {
                let reference = MusclePair { up: r_up * 1e5, down: r_down * 1e5 };
                let m = Measurements {
                    pressure_up: p_up * 1e5,
                    pressure_down: p_down * 1e5,
                    ..meas::<f64>(30.0, 0.0, 0.0)
                };
                let got = pair.step(reference, &m).valve;
                let want_up = 5.0 + up.update(reference.up / 1e5, m.pressure_up / 1e5);
                let want_down = 5.0 + down.update(reference.down / 1e5, m.pressure_down / 1e5);
                proptest::prop_assert_eq!(got.up.to_bits(), want_up.to_bits());
                proptest::prop_assert_eq!(got.down.to_bits(), want_down.to_bits());
                if reference.up.is_finite() && reference.down.is_finite() {
                    last = Some(reference);
                }
                let good = meas::<f64>(30.0, 3.0, 3.0);
                let held = pair.clone().hold(&good).map(|a| a.pressure_ref);
                proptest::prop_assert_eq!(held, last);
            }
        }
    }
}
