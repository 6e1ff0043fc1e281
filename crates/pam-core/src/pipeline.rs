//! The `Loop` pipeline: stages that compose statically into a control tick.
//!
//! A tick maps the sensor readings and a set-point to actuator commands.
//! Each stage is a [`Stage`]: it receives the signal of the stage before it
//! plus a read-only view of this tick's readings (the pressure loops need
//! the measured pressures, the position controller the angle). [`Chain`]
//! joins two stages at compile time, and the compiler checks that the first
//! one's output type is the second one's input type; there is no `dyn`.
//! [`ControlLoop`] wraps a complete chain with the safety gate every
//! actuator-facing loop needs (seed-independent, docs/architecture.md).
//!
//! The readings are a type parameter: [`Measurements`] for the 1-DoF rig of
//! seed 000 (the default, so its stages write `Stage<T>`), the per-joint
//! readings of an arm for the multi-joint loops. A [`Readings`] type says
//! how the gate checks it and what a loop reading it reports; set-points and
//! commands only need to be [`Finite`]-checkable.

use crate::error::{positive, Error};
use crate::real::{Finite, Real};
use crate::sim::trace::{Recorded, Row, Signal};
use core::fmt::Debug;
use nalgebra::{SVector, Vector3};

/// Bounds on a kind of readings beyond which a reading is a sensor fault.
pub trait ReadingLimits: Copy + Debug {
    /// Checks the bounds themselves.
    fn validated(self) -> Result<Self, Error>;
}

/// What a loop reads each tick, as the safety gate sees it: the checks
/// before any stage runs, and what a loop reading it reports.
pub trait Readings<T: Real>: Finite + Recorded<T> + Copy + Debug {
    /// The widest readings a loop accepts.
    type Limits: ReadingLimits;
    /// What a loop on these readings knows beyond its command (estimates,
    /// mode), for traces and telemetry.
    type Report: Recorded<T> + Copy + Debug;
    /// Limits loose enough for any working sensor.
    fn plausible_limits() -> Self::Limits;
    /// True when every reading lies inside `limits`; false for any NaN or
    /// infinite reading (the limits are finite), so that the gate checks
    /// finiteness only once a reading is out.
    fn within(&self, limits: &Self::Limits) -> bool;
    /// Every joint's readings, for the gate's per-joint watchdogs.
    fn joints(&self) -> &[Measurements<T>];
    /// The per-joint part of `limits`.
    fn joint_limits(limits: &Self::Limits) -> &MeasurementLimits<T>;
    /// The report of a loop with nothing to report (NaN estimates).
    fn no_report() -> Self::Report;
    /// The gate's watchdog state, one [`JointWatch`] per joint.
    type Watch: AsMut<[JointWatch<T>]> + Copy + Debug;
    /// The watchdogs before the first tick: no angle seen, no joint at a
    /// rail.
    fn unwatched() -> Self::Watch;
}

/// What the gate's per-joint watchdogs remember between ticks: the last
/// angle only (for the rate check; not the whole readings), and while the
/// joint's command is at a rail, the angle (rad) it is compared with and
/// the ticks it has stayed within a quantum of it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct JointWatch<T> {
    /// The angle of the last checked tick (rad); NaN before the first,
    /// which no jump exceeds.
    pub last_angle: T,
    /// The frozen-sensor watchdog: anchor angle (rad) and ticks at a rail.
    pub rail: Option<(T, u32)>,
}

impl<T: Real> JointWatch<T> {
    /// No angle seen, not at a rail.
    pub fn unwatched() -> Self {
        Self {
            last_angle: T::lit(f64::NAN),
            rail: None,
        }
    }
}

/// True when every one of `xs` is finite, in one comparison: `x - x` is
/// `+0` for a finite `x` and NaN for NaN and either infinity (IEEE 754),
/// and a sum of zeros is zero while any NaN makes it NaN. About half the
/// instructions of `is_finite` on each (the bit mask and compare per
/// value), for the checks every tick makes.
#[inline(always)]
#[allow(clippy::eq_op)] // x - x is the test, not a slip
pub fn finite_all<T: Real, const N: usize>(xs: [T; N]) -> bool {
    let mut rest = xs.iter();
    let first = rest.next().map_or(T::zero(), |&x| x - x);
    rest.fold(first, |sum, &x| sum + (x - x)) == T::zero()
}

/// What the controller reads in one tick. SI units.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Measurements<T> {
    /// Joint angle from the vertical (rad), as the encoder reports it.
    pub angle: T,
    /// Gauge pressure in the upper muscle (Pa).
    pub pressure_up: T,
    /// Gauge pressure in the lower muscle (Pa).
    pub pressure_down: T,
    /// Force on the load cell of the lower stop (N, >= 0).
    pub contact_force: T,
}

impl<T: Real> Measurements<T> {
    /// All readings zero (a starting value to fill in).
    pub fn zero() -> Self {
        Self {
            angle: T::zero(),
            pressure_up: T::zero(),
            pressure_down: T::zero(),
            contact_force: T::zero(),
        }
    }
}

impl<T: Real> Finite for Measurements<T> {
    fn all_finite(&self) -> bool {
        finite_all([
            self.angle,
            self.pressure_up,
            self.pressure_down,
            self.contact_force,
        ])
    }
}

/// The trace keeps the angle the controller read (the encoder's).
impl<T: Real> Recorded<T> for Measurements<T> {
    const SIGNALS: &'static [Signal] = &[Signal::scalar("measured_angle")];
    fn record(&self, row: &mut Row<'_, T>) {
        row.push(self.angle);
    }
}

impl<T: Real> Readings<T> for Measurements<T> {
    type Limits = MeasurementLimits<T>;
    type Report = Report<T>;
    fn plausible_limits() -> MeasurementLimits<T> {
        MeasurementLimits::plausible()
    }
    fn within(&self, limits: &MeasurementLimits<T>) -> bool {
        limits.contain(self)
    }
    fn joints(&self) -> &[Measurements<T>] {
        core::slice::from_ref(self)
    }
    fn joint_limits(limits: &MeasurementLimits<T>) -> &MeasurementLimits<T> {
        limits
    }
    fn no_report() -> Report<T> {
        Report::none()
    }
    type Watch = [JointWatch<T>; 1];
    fn unwatched() -> Self::Watch {
        [JointWatch::unwatched()]
    }
}

/// A value per muscle of the antagonistic pair. On the seed 000 rig `up`
/// lifts the arm (pulls the angle down) and `down` pulls it up; on any
/// muscle joint `up` pulls toward `-q` and `down` toward `+q`
/// ([`crate::plant::actuator`]).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MusclePair<T> {
    /// The upper muscle (its pull lowers the angle, lifting the arm).
    pub up: T,
    /// The lower muscle (its pull raises the angle).
    pub down: T,
}

impl<T: Copy> MusclePair<T> {
    /// The same value for both muscles.
    pub fn both(value: T) -> Self {
        Self {
            up: value,
            down: value,
        }
    }
}

/// What a loop commands in one tick.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Actuation<T> {
    /// Valve command voltages (V, 0..10, 5 = closed).
    pub valve: MusclePair<T>,
    /// Gauge pressure references the pressure loops track (Pa).
    pub pressure_ref: MusclePair<T>,
}

impl<T: Real> Finite for Actuation<T> {
    fn all_finite(&self) -> bool {
        finite_all([
            self.valve.up,
            self.valve.down,
            self.pressure_ref.up,
            self.pressure_ref.down,
        ])
    }
}

impl<T: Real> Recorded<T> for Actuation<T> {
    const SIGNALS: &'static [Signal] = &[
        Signal::scalar("valve_up"),
        Signal::scalar("valve_down"),
        Signal::scalar("pressure_ref_up"),
        Signal::scalar("pressure_ref_down"),
    ];
    fn record(&self, row: &mut Row<'_, T>) {
        row.extend([
            self.valve.up,
            self.valve.down,
            self.pressure_ref.up,
            self.pressure_ref.down,
        ]);
    }
}

/// A command as the gate's frozen-sensor watchdog sees it.
pub trait Saturation {
    /// True when the command drives a valve of joint `joint` at a rail of
    /// its input.
    fn railed(&self, joint: usize) -> bool;
}

/// A valve command at 0 V or 10 V ([`crate::plant::pneumatics::VALVE_MIN_VOLTS`],
/// [`crate::plant::pneumatics::VALVE_MAX_VOLTS`]) is at a rail.
impl<T: Real> Actuation<T> {
    fn at_rail(&self) -> bool {
        let (lo, hi) = (
            T::lit(crate::plant::pneumatics::VALVE_MIN_VOLTS),
            T::lit(crate::plant::pneumatics::VALVE_MAX_VOLTS),
        );
        [self.valve.up, self.valve.down]
            .iter()
            .any(|&v| v <= lo || v >= hi)
    }
}

/// The one joint of a seed 000 loop is railed when a valve is at 0 or 10 V.
impl<T: Real> Saturation for Actuation<T> {
    fn railed(&self, joint: usize) -> bool {
        joint == 0 && self.at_rail()
    }
}

/// What drives a plant: the part of a loop's command the plant obeys (the
/// valve voltages of an [`Actuation`]; the pressure references are for the
/// record).
pub trait Drives<I> {
    /// The plant input this command gives.
    fn plant_input(&self) -> I;
}

impl<T: Copy> Drives<MusclePair<T>> for Actuation<T> {
    #[inline]
    fn plant_input(&self) -> MusclePair<T> {
        self.valve
    }
}

/// One block of a control tick on readings `M`.
pub trait Stage<T: Real, M: Readings<T> = Measurements<T>> {
    /// The signal this stage consumes.
    type In: Copy + Debug;
    /// The signal this stage produces.
    type Out: Copy + Debug;
    /// Advances one sample.
    fn step(&mut self, input: Self::In, meas: &M) -> Self::Out;
    /// Clears the state (integrators, filters); the configuration stays.
    fn reset(&mut self);
    /// What the stage estimated in its last step, if it estimates anything.
    fn report(&self) -> Option<M::Report> {
        None
    }
    /// The command while a fault is latched, if this stage holds by
    /// control ([`SafeState::HoldPressure`]: the pressure loops on their
    /// last references); `None` holds the loop's fixed safe command.
    fn hold(&mut self, _meas: &M) -> Option<Self::Out> {
        None
    }
}

/// What a loop does while a fault is latched (docs/safety.md).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum SafeState {
    /// Both valves at their null: closed, but the valves leak, so a loaded
    /// arm sags (8.9 deg in 10 s on the simulated seed 000 rig with 3 kg,
    /// docs/safety.md).
    HoldClosed,
    /// Both valves to exhaust (0 V): the muscles deflate and the arm drops
    /// to where gravity and the empty muscles balance.
    Vent,
    /// The pressure loops keep tracking the last good pressure references
    /// while the pressure readings are valid; [`SafeState::HoldClosed`]
    /// once a pressure reading is not, or when the references came from a
    /// frozen encoder ([`Fault::FrozenSensor`]).
    HoldPressure,
}

/// Two stages in series; `B` consumes what `A` produces.
#[derive(Copy, Clone, Debug)]
pub struct Chain<A, B> {
    first: A,
    second: B,
}

impl<A, B> Chain<A, B> {
    /// Joins `first` and `second`.
    pub fn new(first: A, second: B) -> Self {
        Self { first, second }
    }
    /// The upstream stage.
    pub fn first(&self) -> &A {
        &self.first
    }
    /// The upstream stage, mutably (retuning, bumpless presets).
    pub fn first_mut(&mut self) -> &mut A {
        &mut self.first
    }
    /// The downstream stage.
    pub fn second(&self) -> &B {
        &self.second
    }
    /// The downstream stage, mutably.
    pub fn second_mut(&mut self) -> &mut B {
        &mut self.second
    }
}

impl<T: Real, M: Readings<T>, A: Stage<T, M>, B: Stage<T, M, In = A::Out>> Stage<T, M>
    for Chain<A, B>
{
    type In = A::In;
    type Out = B::Out;
    /// Always inlined: a chain is glue, and out of line it costs a call
    /// frame and the spills of its stages' state. LLVM's own choice
    /// depends on how many callers the binary has (a second one cost the
    /// seed 000 cascade tick 13 instructions).
    #[inline(always)]
    fn step(&mut self, input: A::In, meas: &M) -> B::Out {
        let mid = self.first.step(input, meas);
        self.second.step(mid, meas)
    }
    fn reset(&mut self) {
        self.first.reset();
        self.second.reset();
    }
    fn report(&self) -> Option<M::Report> {
        self.first.report().or_else(|| self.second.report())
    }
    /// The last stage gives the command, so it holds.
    fn hold(&mut self, meas: &M) -> Option<B::Out> {
        self.second.hold(meas)
    }
}

/// Why a loop is holding its safe command.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Fault {
    /// A sensor reading was NaN or infinite.
    NonFiniteMeasurement,
    /// The set-point was NaN or infinite.
    NonFiniteSetpoint,
    /// The controller computed a non-finite command.
    NonFiniteCommand,
    /// A reading was finite but outside any range a sensor of the rig can
    /// report ([`MeasurementLimits`]): a broken sensor or a corrupted word.
    MeasurementOutOfRange,
    /// An angle moved further in one tick than the fastest joint can
    /// ([`MeasurementLimits::speed`]): an encoder glitch or a lost count.
    AngleJump,
    /// A joint's valves sat at a rail while its angle did not move by more
    /// than one encoder quantum for [`MeasurementLimits::frozen_time`]: the
    /// encoder is frozen and the loop would drive the joint into its stop.
    FrozenSensor,
}

/// The widest readings a loop accepts; anything beyond is a sensor fault,
/// not a state of the rig. Deliberately loose: it catches garbage (a
/// corrupted bus word, an overflowed counter), not a rig out of bounds.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MeasurementLimits<T> {
    /// Largest |angle| (rad).
    pub angle: T,
    /// Lowest gauge pressure (Pa): below vacuum, [`VACUUM_GAUGE_PA`], is
    /// impossible, and a limit below it is rejected.
    pub pressure_min: T,
    /// Highest gauge pressure (Pa).
    pub pressure_max: T,
    /// Largest |load-cell force| (N).
    pub contact_force: T,
    /// Fastest plausible joint speed (rad/s): an angle changing by more than
    /// `speed * Ts` in one tick is [`Fault::AngleJump`].
    pub speed: T,
    /// How long (s) the valves may sit at a rail with the angle still (within
    /// `quantum`) before [`Fault::FrozenSensor`]; rounded up to whole ticks.
    pub frozen_time: T,
    /// One encoder quantum (rad): a change of the angle by at most this much
    /// is no change.
    pub quantum: T,
}

/// Vacuum in gauge pressure (Pa): minus the rig's atmosphere, 1.013 bar
/// absolute (`Pneumatics::standard`, docs/model.md §7). No pressure sensor
/// of a working rig reads below it.
pub const VACUUM_GAUGE_PA: f64 = -1.013e5;

/// Fastest plausible joint speed by default (rad/s): 20 rad/s, the bound
/// the rig's reliability issue sets (the seed 000 arm falls from stop to
/// stop, 60 deg, in no less than about 0.2 s, well below 20 rad/s).
pub const MAX_JOINT_SPEED: f64 = 20.0;

/// How long (s) a rail with a still angle is tolerated by default: 0.25 s,
/// the reliability issue's bound (docs/safety.md).
pub const FROZEN_TIME: f64 = 0.25;

/// One quantum of the seed 000 encoder (rad): 180 000 pulses per turn
/// (seed 000 section 2).
pub const ENCODER_QUANTUM: f64 = core::f64::consts::TAU / 180_000.0;

impl<T: Real> ReadingLimits for MeasurementLimits<T> {
    /// Checks every field.
    fn validated(self) -> Result<Self, Error> {
        positive("angle_limit", self.angle)?;
        positive("pressure_max", self.pressure_max)?;
        crate::error::finite("pressure_min", self.pressure_min)?;
        if self.pressure_min < T::lit(VACUUM_GAUGE_PA) {
            return Err(Error::OutOfRange("pressure_min"));
        }
        if self.pressure_min >= self.pressure_max {
            return Err(Error::Inconsistent("pressure_min"));
        }
        positive("contact_force_limit", self.contact_force)?;
        positive("max_joint_speed", self.speed)?;
        positive("frozen_time", self.frozen_time)?;
        positive("encoder_quantum", self.quantum)?;
        Ok(self)
    }
}

impl<T: Real> MeasurementLimits<T> {
    /// |angle| <= 2 pi, gauge pressure within vacuum (-1.013 bar) .. 15
    /// bar (every pressure sensor on a 7 bar supply reads inside), |load
    /// cell| <= 1e5 N; [`MAX_JOINT_SPEED`], [`FROZEN_TIME`] and
    /// [`ENCODER_QUANTUM`] for the watchdogs.
    pub fn plausible() -> Self {
        Self {
            angle: T::two_pi(),
            pressure_min: T::lit(VACUUM_GAUGE_PA),
            pressure_max: T::lit(1.5e6),
            contact_force: T::lit(1.0e5),
            speed: T::lit(MAX_JOINT_SPEED),
            frozen_time: T::lit(FROZEN_TIME),
            quantum: T::lit(ENCODER_QUANTUM),
        }
    }

    /// True when every reading lies inside the limits.
    pub fn contain(&self, meas: &Measurements<T>) -> bool {
        let pressure = |p: T| p >= self.pressure_min && p <= self.pressure_max;
        meas.angle.abs() <= self.angle
            && pressure(meas.pressure_up)
            && pressure(meas.pressure_down)
            && meas.contact_force.abs() <= self.contact_force
    }
}

/// What a loop knows beyond its command, for traces and telemetry: its
/// torque/force estimates and its mode (seed 000 sections 4-6). Loops
/// without an estimator report NaN estimates ([`Report::none`]); a report
/// never feeds an actuator.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Report<T> {
    /// Pressure-based actuator torque estimate `tau_pres` (N*m, lifting).
    pub torque_pressure: T,
    /// Newton-based actuator torque estimate `tau_newt` (N*m, lifting).
    pub torque_newton: T,
    /// The torque estimate the loop uses (N*m, lifting).
    pub torque_estimate: T,
    /// Estimated force at the tip against the environment (N), eq. (6).
    pub force_estimate: T,
    /// Force reference the loop tracks (N); NaN when it tracks none.
    pub force_reference: T,
    /// True while the loop considers the arm in contact.
    pub contact: bool,
}

impl<T: Real> Recorded<T> for Report<T> {
    const SIGNALS: &'static [Signal] = &[
        Signal::scalar("torque_pressure"),
        Signal::scalar("torque_newton"),
        Signal::scalar("torque_estimate"),
        Signal::scalar("force_estimate"),
        Signal::scalar("force_reference"),
        Signal::scalar("contact"),
    ];
    fn record(&self, row: &mut Row<'_, T>) {
        let contact = if self.contact { T::one() } else { T::zero() };
        row.extend([
            self.torque_pressure,
            self.torque_newton,
            self.torque_estimate,
            self.force_estimate,
            self.force_reference,
            contact,
        ]);
    }
}

impl<T: Real> Report<T> {
    /// The report of a loop with no estimator.
    pub fn none() -> Self {
        let nan = T::lit(f64::NAN);
        Self {
            torque_pressure: nan,
            torque_newton: nan,
            torque_estimate: nan,
            force_estimate: nan,
            force_reference: nan,
            contact: false,
        }
    }
}

// ---------------------------------------------------------------------------
// The signals of an N-joint arm: per joint the seed 000 types, plus the
// arm's force/torque sensors and motor commands.

/// Most 6-axis force/torque sensors an arm carries (seed 004 fuses three:
/// upper arm, forearm, hand).
pub const MAX_FORCE_SENSORS: usize = 3;

/// A wrench `[force (N); moment (N m)]`, base-frame axes.
pub type Wrench<T> = SVector<T, 6>;

/// What an arm's loop reads in one tick. Per joint a seed 000
/// [`Measurements`]: the encoder angle (rad, or m for a prismatic joint) and
/// the gauge pressures of its muscles (Pa; zero on a motor joint); its load
/// cell is unused (zero). Plus one wrench per force/torque sensor site (zero
/// where the arm has no sensor).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ArmMeasurements<T, const N: usize> {
    /// Per-joint readings.
    pub joints: [Measurements<T>; N],
    /// The force/torque sensors' readings.
    pub wrenches: [Wrench<T>; MAX_FORCE_SENSORS],
}

impl<T: Real, const N: usize> ArmMeasurements<T, N> {
    /// The joint angles (rad).
    pub fn angles(&self) -> SVector<T, N> {
        SVector::from_iterator(self.joints.iter().map(|m| m.angle))
    }
}

impl<T: Real, const N: usize> Finite for ArmMeasurements<T, N> {
    fn all_finite(&self) -> bool {
        self.joints.iter().all(Finite::all_finite) && self.wrenches.iter().all(Finite::all_finite)
    }
}

/// The trace keeps the joint angles the controller read.
impl<T: Real, const N: usize> Recorded<T> for ArmMeasurements<T, N> {
    const SIGNALS: &'static [Signal] = &[Signal::per_joint("measured_angle", N)];
    fn record(&self, row: &mut Row<'_, T>) {
        row.extend(self.joints.iter().map(|m| m.angle));
    }
}

/// The widest readings an arm's loop accepts: every joint's within the
/// seed 000 limits, every wrench component within `wrench`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ArmLimits<T> {
    /// Per-joint limits (angle, pressures; the load cell is unused).
    pub joint: MeasurementLimits<T>,
    /// Largest |force| (N) or |moment| (N m) of a force/torque sensor.
    pub wrench: T,
}

impl<T: Real> ReadingLimits for ArmLimits<T> {
    fn validated(self) -> Result<Self, Error> {
        positive("wrench_limit", self.wrench)?;
        Ok(Self {
            joint: self.joint.validated()?,
            wrench: self.wrench,
        })
    }
}

impl<T: Real, const N: usize> Readings<T> for ArmMeasurements<T, N> {
    type Limits = ArmLimits<T>;
    type Report = ArmReport<T, N>;
    /// The seed 000 limits per joint, 1e5 per wrench component.
    fn plausible_limits() -> ArmLimits<T> {
        ArmLimits {
            joint: MeasurementLimits::plausible(),
            wrench: T::lit(1.0e5),
        }
    }
    fn joints(&self) -> &[Measurements<T>] {
        &self.joints
    }
    fn joint_limits(limits: &ArmLimits<T>) -> &MeasurementLimits<T> {
        &limits.joint
    }
    fn within(&self, limits: &ArmLimits<T>) -> bool {
        self.joints.iter().all(|m| limits.joint.contain(m))
            && self
                .wrenches
                .iter()
                .all(|w| w.iter().all(|x| x.abs() <= limits.wrench))
    }
    type Watch = [JointWatch<T>; N];
    fn unwatched() -> Self::Watch {
        [JointWatch::unwatched(); N]
    }
    fn no_report() -> ArmReport<T, N> {
        let nan = T::lit(f64::NAN);
        ArmReport {
            feedforward_torque: SVector::from_element(nan),
            disturbance_torque: SVector::from_element(nan),
            tool_force: Vector3::from_element(nan),
        }
    }
}

/// What an arm's loop knows beyond its command.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ArmReport<T, const N: usize> {
    /// The model-based feed-forward torque per joint (N m); NaN without.
    pub feedforward_torque: SVector<T, N>,
    /// The disturbance observer's estimate per joint (N m); NaN without.
    pub disturbance_torque: SVector<T, N>,
    /// The sensorless force estimate at the tool point (N, base frame);
    /// NaN without observer or tool point.
    pub tool_force: Vector3<T>,
}

impl<T: Real, const N: usize> Recorded<T> for ArmReport<T, N> {
    const SIGNALS: &'static [Signal] = &[
        Signal::per_joint("feedforward_torque", N),
        Signal::per_joint("disturbance_torque", N),
        Signal::vector("tool_force_estimate", 3),
    ];
    fn record(&self, row: &mut Row<'_, T>) {
        row.extend(self.feedforward_torque.iter().copied());
        row.extend(self.disturbance_torque.iter().copied());
        row.extend(self.tool_force.iter().copied());
    }
}

/// What an arm's loop commands in one tick: per joint a seed 000
/// [`Actuation`] (valve voltages and pressure references; a motor joint's
/// valves sit at their null and its references at zero), and the motor
/// joints' torque commands (N m; zero on a muscle joint).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ArmCommand<T, const N: usize> {
    /// Per-joint valve commands and pressure references.
    pub joints: [Actuation<T>; N],
    /// Torque commands of the motor joints (N m).
    pub motor_torque: SVector<T, N>,
}

impl<T: Real, const N: usize> ArmCommand<T, N> {
    /// Every valve at `valve` (V), every reference and motor torque at zero.
    pub fn uniform(valve: T) -> Self {
        Self {
            joints: [Actuation {
                valve: MusclePair::both(valve),
                pressure_ref: MusclePair::both(T::zero()),
            }; N],
            motor_torque: SVector::zeros(),
        }
    }
}

impl<T: Real, const N: usize> Finite for ArmCommand<T, N> {
    fn all_finite(&self) -> bool {
        self.joints.iter().all(Finite::all_finite) && self.motor_torque.all_finite()
    }
}

impl<T: Real, const N: usize> Recorded<T> for ArmCommand<T, N> {
    const SIGNALS: &'static [Signal] = &[
        Signal::per_joint("valve_up", N),
        Signal::per_joint("valve_down", N),
        Signal::per_joint("pressure_ref_up", N),
        Signal::per_joint("pressure_ref_down", N),
        Signal::per_joint("motor_torque_command", N),
    ];
    fn record(&self, row: &mut Row<'_, T>) {
        row.extend(self.joints.iter().map(|a| a.valve.up));
        row.extend(self.joints.iter().map(|a| a.valve.down));
        row.extend(self.joints.iter().map(|a| a.pressure_ref.up));
        row.extend(self.joints.iter().map(|a| a.pressure_ref.down));
        row.extend(self.motor_torque.iter().copied());
    }
}

/// A muscle joint is railed when a valve is at 0 or 10 V. Motor and
/// passive joints hold their valves at 0 V with no pressure reference,
/// so a joint without one is not muscle-driven and never railed (a motor
/// at its torque limit is not seen: docs/safety.md).
impl<T: Real, const N: usize> Saturation for ArmCommand<T, N> {
    fn railed(&self, joint: usize) -> bool {
        self.joints.get(joint).is_some_and(|a| {
            let driven = a.pressure_ref.up != T::zero() || a.pressure_ref.down != T::zero();
            driven && a.at_rail()
        })
    }
}

/// An arm is driven by the whole command (the plant ignores the references).
impl<T: Copy, const N: usize> Drives<ArmCommand<T, N>> for ArmCommand<T, N> {
    #[inline]
    fn plant_input(&self) -> ArmCommand<T, N> {
        *self
    }
}

/// What a loop on readings `M` reports.
pub type ReportOf<T, M> = <M as Readings<T>>::Report;

/// A complete control loop, as the simulator and the firmware drive it.
pub trait Loop<T: Real> {
    /// What the loop tracks (rad for the seed 000 loops; per-joint targets
    /// for an arm).
    type Setpoint: Copy;
    /// What the loop reads each tick.
    type Measurements: Readings<T>;
    /// What the loop commands each tick.
    type Command: Copy;
    /// Sample time (s).
    fn sample_time(&self) -> T;
    /// One tick: set-point and readings in, actuator commands out.
    fn tick(&mut self, setpoint: Self::Setpoint, meas: &Self::Measurements) -> Self::Command;
    /// Clears all state and any latched fault.
    fn reset(&mut self);
    /// The latched fault, if the loop is holding its safe command.
    fn fault(&self) -> Option<Fault>;
    /// Estimates and mode after the last tick.
    fn report(&self) -> ReportOf<T, Self::Measurements> {
        Self::Measurements::no_report()
    }
}

/// A chain of stages from set-point to command, behind a safety gate.
///
/// A non-finite set-point or reading, a reading outside its limits
/// ([`Readings::within`]), an angle jump, a frozen angle under a railed
/// command, or a non-finite computed command, latches a [`Fault`]: from
/// then on the loop holds its [`SafeState`] until [`Loop::reset`]: the
/// stages' hold ([`Stage::hold`]) while this tick's pressures are valid,
/// else its fixed safe command (for the seed 000 loops both valves at their
/// null, or at 0 V to vent; for an arm every joint's). NaN never reaches an
/// actuator, and a bad reading of any joint holds them all
/// (docs/safety.md).
#[derive(Copy, Clone, Debug)]
pub struct ControlLoop<T: Real, S: Stage<T, M>, M: Readings<T> = Measurements<T>> {
    stages: S,
    sample_time: T,
    safe: S::Out,
    limits: M::Limits,
    /// [`MeasurementLimits::frozen_time`] in ticks.
    frozen_ticks: u32,
    /// [`MeasurementLimits::speed`] times the sample time (rad): the
    /// largest change of an angle in one tick.
    max_step: T,
    fault: Option<Fault>,
    /// The rate check's and frozen-sensor watchdog's state, joint by joint
    /// ([`Readings::Watch`]).
    watch: M::Watch,
    /// True once a latched fault holds the fixed safe command for good
    /// (a pressure reading failed, or the stages could not hold).
    fallen_back: bool,
}

impl<T: Real, M: Readings<T>, S: Stage<T, M>> ControlLoop<T, S, M>
where
    S::Out: Finite + Saturation,
{
    /// Wraps `stages`, run every `sample_time` seconds, with `safe` as the
    /// command held on a fault.
    pub fn new(stages: S, sample_time: T, safe: S::Out) -> Result<Self, Error> {
        positive("ts", sample_time)?;
        if !safe.all_finite() {
            return Err(Error::NonFinite("safe_command"));
        }
        Self {
            stages,
            sample_time,
            safe,
            limits: M::plausible_limits(),
            frozen_ticks: 0,
            max_step: T::zero(),
            fault: None,
            watch: M::unwatched(),
            fallen_back: false,
        }
        .with_measurement_limits(M::plausible_limits())
    }

    /// The same loop accepting readings within `limits` (default:
    /// [`Readings::plausible_limits`]).
    pub fn with_measurement_limits(mut self, limits: M::Limits) -> Result<Self, Error> {
        self.limits = limits.validated()?;
        // ceil(frozen_time / Ts), saturating for absurdly long times
        let ticks = M::joint_limits(&self.limits).frozen_time / self.sample_time;
        self.frozen_ticks = ticks.ceil().as_f64() as u32;
        self.max_step = M::joint_limits(&self.limits).speed * self.sample_time;
        Ok(self)
    }

    /// The command while `fault` is latched: the stages' hold while it is
    /// finite and this tick's pressures are finite and inside the limits
    /// (and the fault is not a frozen encoder, whose railed ticks left
    /// references of no use); else, from then on, the fixed safe command.
    fn held(&mut self, fault: Fault, meas: &M) -> S::Out {
        if !self.fallen_back && fault != Fault::FrozenSensor {
            let limits = M::joint_limits(&self.limits);
            let valid =
                |p: T| p.is_finite() && p >= limits.pressure_min && p <= limits.pressure_max;
            let pressures = meas
                .joints()
                .iter()
                .all(|m| valid(m.pressure_up) && valid(m.pressure_down));
            if pressures {
                if let Some(out) = self.stages.hold(meas).filter(Finite::all_finite) {
                    return out;
                }
            }
        }
        self.fallen_back = true;
        self.safe
    }

    /// The readings' fault, if any: non-finite, out of range, an angle
    /// jump since the last tick, or a frozen angle under a railed command.
    #[inline]
    fn check(&mut self, meas: &M) -> Option<Fault> {
        // `within` is false for a non-finite reading: which of the two
        // faults it is needs asking only then.
        if !meas.within(&self.limits) {
            return Some(if meas.all_finite() {
                Fault::MeasurementOutOfRange
            } else {
                Fault::NonFiniteMeasurement
            });
        }
        let mut jumped = false;
        for (watch, now) in self.watch.as_mut().iter_mut().zip(meas.joints()) {
            jumped |= (now.angle - watch.last_angle).abs() > self.max_step;
            watch.last_angle = now.angle;
        }
        if jumped {
            return Some(Fault::AngleJump);
        }
        let quantum = M::joint_limits(&self.limits).quantum;
        for (watch, now) in self.watch.as_mut().iter_mut().zip(meas.joints()) {
            if let Some((anchor, ticks)) = watch.rail.as_mut() {
                if (now.angle - *anchor).abs() <= quantum {
                    *ticks = ticks.saturating_add(1);
                    if *ticks >= self.frozen_ticks {
                        return Some(Fault::FrozenSensor);
                    }
                } else {
                    *anchor = now.angle;
                    *ticks = 0;
                }
            }
        }
        None
    }
    /// The stages.
    pub fn stages(&self) -> &S {
        &self.stages
    }
    /// The stages, mutably.
    pub fn stages_mut(&mut self) -> &mut S {
        &mut self.stages
    }
    /// The command held while a fault is latched.
    pub fn safe_command(&self) -> S::Out {
        self.safe
    }
}

impl<T: Real, M: Readings<T>, S: Stage<T, M>> Loop<T> for ControlLoop<T, S, M>
where
    S::In: Finite,
    S::Out: Finite + Saturation,
{
    type Setpoint = S::In;
    type Measurements = M;
    type Command = S::Out;

    fn sample_time(&self) -> T {
        self.sample_time
    }

    fn tick(&mut self, setpoint: S::In, meas: &M) -> S::Out {
        if let Some(fault) = self.fault {
            return self.held(fault, meas);
        }
        if !setpoint.all_finite() {
            self.fault = Some(Fault::NonFiniteSetpoint);
            return self.held(Fault::NonFiniteSetpoint, meas);
        }
        if let Some(fault) = self.check(meas) {
            self.fault = Some(fault);
            return self.held(fault, meas);
        }
        let out = self.stages.step(setpoint, meas);
        if out.all_finite() {
            for (j, (watch, now)) in self
                .watch
                .as_mut()
                .iter_mut()
                .zip(meas.joints())
                .enumerate()
            {
                if !out.railed(j) {
                    watch.rail = None;
                } else if watch.rail.is_none() {
                    watch.rail = Some((now.angle, 0));
                }
            }
            out
        } else {
            self.fault = Some(Fault::NonFiniteCommand);
            self.held(Fault::NonFiniteCommand, meas)
        }
    }

    fn reset(&mut self) {
        self.stages.reset();
        self.fault = None;
        self.watch = M::unwatched();
        self.fallen_back = false;
    }

    fn fault(&self) -> Option<Fault> {
        self.fault
    }

    /// While a fault is latched the stages' estimates are stale: none.
    fn report(&self) -> M::Report {
        match self.fault {
            Some(_) => M::no_report(),
            None => self.stages.report().unwrap_or_else(M::no_report),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    use crate::real::tests::special;

    proptest! {
        #[test]
        fn finite_all_is_every_is_finite(xs in proptest::array::uniform4(special())) {
            prop_assert_eq!(finite_all(xs), xs.iter().all(|x| x.is_finite()));
            let narrow = xs.map(|x| x as f32);
            prop_assert_eq!(finite_all(narrow), narrow.iter().all(|x| x.is_finite()));
        }
    }
}
