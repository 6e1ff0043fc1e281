//! Scheduled fault injection for `simulate` (docs/safety.md, "Fault
//! injection"): a `pam.Fault` names what fails, how, and when; the run
//! pauses at the ticks where a fault starts or ends (and where the loop is
//! reset) and switches the sensor model and the plant wrapped here.
//!
//! Sensor faults change what the loop reads ([`FaultySensors`]); actuator
//! faults change what drives the plant ([`FaultyRig`]): a valve stuck at a
//! voltage whatever the loop commands, a supply pressure that drops. The
//! trace still records the loop's commands and the plant's true signals.

use crate::objects::kwargs;
use crate::sim::{RunEvent, Startable};
use crate::{bad, PA_PER_BAR};
use pam_core::pipeline::{ArmCommand, ArmMeasurements, Measurements, MusclePair};
use pam_core::plant::arm::{Arm, ArmState};
use pam_core::presets::seed000::Seed000Rig;
use pam_core::sim::integrate::Plant;
use pam_core::sim::sensors::SensorModel;
use pam_core::sim::{Row, Signal, Simulated, Simulator};
use pyo3::prelude::*;

/// What fails.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum Target {
    Angle,
    PressureUp,
    PressureDown,
    LoadCell,
    ValveUp,
    ValveDown,
    Supply,
}

/// How it fails.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Kind {
    /// The reading is NaN.
    Nan,
    /// The reading stops arriving; the driver repeats the last one.
    Dropout,
    /// The reading (or a valve) holds one value.
    Stuck,
    /// An offset on the reading.
    Bias,
    /// A step of the reading that stays.
    Jump,
    /// The supply pressure falls.
    Drop,
}

const TARGETS: [(&str, Target); 7] = [
    ("angle", Target::Angle),
    ("pressure_up", Target::PressureUp),
    ("pressure_down", Target::PressureDown),
    ("load_cell", Target::LoadCell),
    ("valve_up", Target::ValveUp),
    ("valve_down", Target::ValveDown),
    ("supply", Target::Supply),
];

const KINDS: [(&str, Kind); 6] = [
    ("nan", Kind::Nan),
    ("dropout", Kind::Dropout),
    ("stuck", Kind::Stuck),
    ("bias", Kind::Bias),
    ("jump", Kind::Jump),
    ("drop", Kind::Drop),
];

fn name_of<V: PartialEq + Copy>(table: &[(&'static str, V)], v: V) -> &'static str {
    table
        .iter()
        .find(|(_, x)| *x == v)
        .map_or("?", |(name, _)| name)
}

impl Target {
    fn is_sensor(self) -> bool {
        matches!(
            self,
            Target::Angle | Target::PressureUp | Target::PressureDown | Target::LoadCell
        )
    }
    /// The unit `value` is given in, and its factor to SI.
    fn unit(self) -> (&'static str, f64) {
        match self {
            Target::Angle => ("deg", 1f64.to_radians()),
            Target::PressureUp | Target::PressureDown | Target::Supply => ("bar", PA_PER_BAR),
            Target::LoadCell => ("N", 1.0),
            Target::ValveUp | Target::ValveDown => ("V", 1.0),
        }
    }
}

/// A scheduled fault: `target` fails as `kind` from time `at` (s) until
/// `until` (s; None: to the end of the run).
///
/// Sensors (`"angle"`, `"pressure_up"`, `"pressure_down"`, `"load_cell"`):
/// `"nan"` (reads NaN), `"dropout"` (the samples stop arriving and the
/// driver repeats the last one it got: a stale reading), `"stuck"` (reads
/// `value`, or without one the last reading before `at`), `"bias"` and
/// `"jump"` (`value` added to the reading: a bias is meant as small, a
/// jump as large; the injection is the same offset). Valves (`"valve_up"`,
/// `"valve_down"`): `"stuck"` at `value` volts whatever the loop commands.
/// `"supply"`: `"drop"` by `value` bar. Units of `value`: deg for the
/// angle, bar for pressures and the supply, N for the load cell, V for a
/// valve. On an arm a fault names its `joint` (0-based): `"angle"` on any
/// joint, the pressures and valves on a muscle joint (no supply drop).
#[pyclass(name = "Fault", module = "pam._pam")]
#[derive(Copy, Clone, Debug)]
pub(crate) struct PyFault {
    target: Target,
    kind: Kind,
    at: f64,
    until: Option<f64>,
    value: Option<f64>,
    joint: Option<usize>,
}

#[pymethods]
impl PyFault {
    #[new]
    #[pyo3(signature = (target, kind, *, at, until = None, value = None, joint = None))]
    fn new(
        target: &str,
        kind: &str,
        at: f64,
        until: Option<f64>,
        value: Option<f64>,
        joint: Option<i128>,
    ) -> PyResult<Self> {
        let joint = joint
            .map(|j| crate::convert::whole("joint", j, 0, MAX_FAULT_JOINT))
            .transpose()?;
        let names = |table: &[(&str, _)]| {
            table
                .iter()
                .map(|(n, _)| format!("'{n}'"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let target = TARGETS
            .iter()
            .find(|(n, _)| *n == target)
            .map(|(_, t)| *t)
            .ok_or_else(|| {
                bad(
                    "target",
                    &format!("must be one of {} (got '{target}')", names(&TARGETS)),
                )
            })?;
        let allowed: &[Kind] = match target {
            Target::ValveUp | Target::ValveDown => &[Kind::Stuck],
            Target::Supply => &[Kind::Drop],
            _ => &[
                Kind::Nan,
                Kind::Dropout,
                Kind::Stuck,
                Kind::Bias,
                Kind::Jump,
            ],
        };
        let kind = KINDS
            .iter()
            .find(|(n, k)| *n == kind && allowed.contains(k))
            .map(|(_, k)| *k)
            .ok_or_else(|| {
                let list: Vec<String> = allowed
                    .iter()
                    .map(|k| format!("'{}'", name_of(&KINDS, *k)))
                    .collect();
                bad(
                    "kind",
                    &format!(
                        "of a '{}' fault must be one of {} (got '{kind}')",
                        name_of(&TARGETS, target),
                        list.join(", ")
                    ),
                )
            })?;
        if !(at.is_finite() && at >= 0.0) {
            return Err(bad(
                "at",
                &format!("must be a finite time of 0 s or more (got {at})"),
            ));
        }
        if let Some(u) = until {
            if !(u.is_finite() && u > at) {
                return Err(bad(
                    "until",
                    &format!("must be None or a finite time after at = {at} s (got {u})"),
                ));
            }
        }
        let (unit, _) = target.unit();
        let needs = match kind {
            Kind::Nan | Kind::Dropout => Some(false),
            Kind::Stuck if target.is_sensor() => None,
            _ => Some(true),
        };
        match (needs, value) {
            (Some(false), Some(v)) => {
                return Err(bad(
                    "value",
                    &format!(
                        "must be None for a '{}' fault (got {v})",
                        name_of(&KINDS, kind)
                    ),
                ))
            }
            (Some(true), None) => {
                return Err(bad(
                    "value",
                    &format!("is needed for a '{}' fault ({unit})", name_of(&KINDS, kind)),
                ))
            }
            _ => {}
        }
        if let Some(v) = value {
            let ok = match (target, kind) {
                (Target::ValveUp | Target::ValveDown, _) => (0.0..=10.0).contains(&v),
                (_, Kind::Drop) => v.is_finite() && v > 0.0,
                _ => v.is_finite(),
            };
            if !ok {
                let range = match (target, kind) {
                    (Target::ValveUp | Target::ValveDown, _) => "from 0 to 10 V",
                    (_, Kind::Drop) => "a finite drop above 0 bar",
                    _ => "finite",
                };
                return Err(bad("value", &format!("must be {range} (got {v} {unit})")));
            }
        }
        Ok(Self {
            target,
            kind,
            at,
            until,
            value,
            joint,
        })
    }

    /// What fails: a sensor, a valve or the supply.
    #[getter]
    fn target(&self) -> &'static str {
        name_of(&TARGETS, self.target)
    }

    /// How it fails.
    #[getter]
    fn kind(&self) -> &'static str {
        name_of(&KINDS, self.kind)
    }

    /// When it starts (s).
    #[getter]
    fn at(&self) -> f64 {
        self.at
    }

    /// When it ends (s); None: at the end of the run.
    #[getter]
    fn until(&self) -> Option<f64> {
        self.until
    }

    /// Its size in the target's unit (deg, bar, N, V), or None.
    #[getter]
    fn value(&self) -> Option<f64> {
        self.value
    }

    /// The arm joint whose sensor fails (0-based); None on the rig.
    #[getter]
    fn joint(&self) -> Option<usize> {
        self.joint
    }

    /// The keyword arguments that rebuild this fault (docs/architecture.md).
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let (target, kind) = (self.target(), self.kind());
        let (at, until, value, joint) = (self.at, self.until, self.value, self.joint);
        Ok(kwargs!(py, target, kind, at, until, value, joint))
    }

    /// Pickling and `copy.deepcopy`: the same fault from `config()`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let config = slf.borrow().config(slf.py())?;
        crate::objects::Built::new(config)?.reduce(slf.as_any(), None)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::objects::repr(slf.as_any())
    }
}

/// One fault as the wrappers apply it: `value` in SI.
#[derive(Copy, Clone, Debug)]
struct Injected {
    target: Target,
    /// The joint whose reading fails (0 on the rig).
    joint: usize,
    kind: Kind,
    value: Option<f64>,
    on: bool,
    /// A stale or stuck reading's value, once known.
    held: Option<f64>,
}

/// A pause in a run: fault `i` starts or ends, or the loop is reset.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Event {
    /// Fault `i` ends (before anything else at its tick).
    Off(usize),
    /// Fault `i` starts.
    On(usize),
    /// The loop's `reset()`.
    Reset,
}

/// The first tick at or after `time` (to a millionth of a tick, so that
/// 0.5 s at 2 ms is tick 250, whatever the rounding of 0.5 / 0.002).
pub(crate) fn tick_at(time: f64, ts: f64) -> usize {
    let ticks = time / ts;
    let near = ticks.round();
    (if (ticks - near).abs() < 1e-6 {
        near
    } else {
        ticks.ceil()
    })
    .max(0.0) as usize
}

/// A run's fault schedule.
pub(crate) struct Schedule {
    /// The pauses, in tick order.
    pub(crate) events: Vec<(usize, Event)>,
    /// Each fault's first and (if it ends) first clean tick.
    pub(crate) windows: Vec<(usize, Option<usize>)>,
    /// The ticks at which the loop is reset.
    pub(crate) resets: Vec<usize>,
}

impl Schedule {
    /// The schedule of `faults` and `reset_at` (s) in a run of `ticks`
    /// ticks of `ts`; every time must lie inside the run.
    pub(crate) fn new(
        faults: &[PyFault],
        reset_at: &[f64],
        ts: f64,
        ticks: usize,
    ) -> PyResult<Self> {
        let end = ticks as f64 * ts;
        let mut events = Vec::new();
        let mut windows = Vec::new();
        for (i, f) in faults.iter().enumerate() {
            if f.at >= end {
                return Err(bad(
                    "faults",
                    &format!("[{i}].at = {} s is not inside the run (0 to {end} s)", f.at),
                ));
            }
            if let Some(u) = f.until.filter(|u| *u > end) {
                return Err(bad(
                    "faults",
                    &format!("[{i}].until = {u} s is after the run's end ({end} s); None runs to the end"),
                ));
            }
            let on = tick_at(f.at, ts);
            let off = f.until.map(|u| tick_at(u, ts)).filter(|off| *off < ticks);
            events.push((on, Event::On(i)));
            if let Some(off) = off {
                events.push((off, Event::Off(i)));
            }
            windows.push((on, off));
        }
        let mut resets = Vec::new();
        for &t in reset_at {
            if !(t.is_finite() && (0.0..end).contains(&t)) {
                return Err(bad(
                    "reset_at",
                    &format!("times must lie inside the run, 0 to {end} s (got {t})"),
                ));
            }
            resets.push(tick_at(t, ts));
            events.push((tick_at(t, ts), Event::Reset));
        }
        events.sort();
        resets.sort_unstable();
        Ok(Self {
            events,
            windows,
            resets,
        })
    }
}

fn injected(faults: &[PyFault]) -> Vec<Injected> {
    faults
        .iter()
        .map(|f| Injected {
            target: f.target,
            joint: f.joint.unwrap_or(0),
            kind: f.kind,
            value: f.value.map(|v| v * f.target.unit().1),
            on: false,
            held: None,
        })
        .collect()
}

/// The largest joint index a fault may name (arms have at most eight).
const MAX_FAULT_JOINT: usize = 7;

/// Refuses the faults the rig cannot take: one that names a joint.
pub(crate) fn check_for_rig(faults: &[PyFault]) -> PyResult<()> {
    match faults.iter().position(|f| f.joint.is_some()) {
        Some(i) => Err(bad(
            "faults",
            &format!("[{i}] names a joint: `joint` is for an arm's sensors; the rig has one joint"),
        )),
        None => Ok(()),
    }
}

/// Refuses the faults an arm cannot take: each must name one of its
/// joints (`muscles[j]` says whether joint `j` has muscles) and what fails
/// there: its angle, or a muscle joint's pressure sensor or valve. A
/// supply drop is injected on the rig only.
pub(crate) fn check_for_arm(faults: &[PyFault], muscles: &[bool]) -> PyResult<()> {
    for (i, f) in faults.iter().enumerate() {
        let Some(j) = f.joint else {
            return Err(bad(
                "faults",
                &format!(
                    "[{i}] must name its `joint` on an arm (0 to {})",
                    muscles.len() - 1
                ),
            ));
        };
        let muscle = muscles.get(j).copied().ok_or_else(|| {
            bad(
                "faults",
                &format!(
                    "[{i}].joint = {j}: the arm has joints 0 to {}",
                    muscles.len() - 1
                ),
            )
        })?;
        let fits = match f.target {
            Target::Angle => true,
            Target::PressureUp | Target::PressureDown | Target::ValveUp | Target::ValveDown => {
                muscle
            }
            Target::LoadCell | Target::Supply => false,
        };
        if !fits {
            return Err(bad(
                "faults",
                &format!(
                    "[{i}]: an arm takes 'angle' faults, and 'pressure_up'/'pressure_down'/'valve_up'/\
                     'valve_down' on a muscle joint (got '{}' on joint {j}{})",
                    name_of(&TARGETS, f.target),
                    if muscle { "" } else { ", which has no muscles" }
                ),
            ));
        }
    }
    Ok(())
}

fn field(m: &mut Measurements<f64>, target: Target) -> Option<&mut f64> {
    match target {
        Target::Angle => Some(&mut m.angle),
        Target::PressureUp => Some(&mut m.pressure_up),
        Target::PressureDown => Some(&mut m.pressure_down),
        Target::LoadCell => Some(&mut m.contact_force),
        _ => None,
    }
}

/// Readings a sensor fault can corrupt: reading `target` of joint `joint`.
pub(crate) trait FaultReadings: Copy {
    fn reading(&mut self, target: Target, joint: usize) -> Option<&mut f64>;
}

impl FaultReadings for Measurements<f64> {
    fn reading(&mut self, target: Target, joint: usize) -> Option<&mut f64> {
        (joint == 0).then(|| field(self, target)).flatten()
    }
}

impl<const N: usize> FaultReadings for ArmMeasurements<f64, N> {
    fn reading(&mut self, target: Target, joint: usize) -> Option<&mut f64> {
        self.joints.get_mut(joint).and_then(|m| field(m, target))
    }
}

/// A sensor model `S` (the rig's or an arm's) with scheduled faults on its
/// readings `M`. The sensors read every tick as without faults (so the
/// noise sequence and a fault-free run stay bit for bit what they were).
#[derive(Clone, Debug)]
pub(crate) struct FaultySensors<S, M> {
    sensors: S,
    faults: Vec<Injected>,
    /// The reading delivered last tick, for a stale or stuck reading.
    last: Option<M>,
}

impl<S, M: FaultReadings> FaultySensors<S, M> {
    pub(crate) fn new(sensors: S, faults: &[PyFault]) -> Self {
        Self {
            sensors,
            faults: injected(faults),
            last: None,
        }
    }

    pub(crate) fn switch(&mut self, i: usize, on: bool) {
        let last = self.last;
        if let Some(f) = self.faults.get_mut(i) {
            f.on = on;
            f.held = match (on, f.kind, f.value, last) {
                (false, ..) => None,
                (true, Kind::Stuck, Some(v), _) => Some(v),
                (true, _, _, Some(mut m)) => m.reading(f.target, f.joint).map(|x| *x),
                _ => None,
            };
        }
    }
}

impl<M: FaultReadings, S: SensorModel<M>> SensorModel<M> for FaultySensors<S, M> {
    fn read(&mut self, truth: &M) -> M {
        let mut m = self.sensors.read(truth);
        let clean = m;
        for f in self.faults.iter_mut().filter(|f| f.on) {
            let mut reference = clean;
            let now = reference.reading(f.target, f.joint).map(|x| *x);
            if let (Some(x), Some(now)) = (m.reading(f.target, f.joint), now) {
                *x = match f.kind {
                    Kind::Nan => f64::NAN,
                    Kind::Dropout | Kind::Stuck => *f.held.get_or_insert(now),
                    Kind::Bias | Kind::Jump => *x + f.value.unwrap_or(0.0),
                    Kind::Drop => *x,
                };
            }
        }
        self.last = Some(m);
        m
    }
}

/// The seed 000 rig with scheduled actuator faults: a valve stuck at a
/// voltage, a supply pressure that drops (the same rig with the lower
/// supply, its hysteresis committed along with the rig's, so the two stay
/// the same but for the supply).
#[derive(Clone, Debug)]
pub(crate) struct FaultyRig {
    rig: Seed000Rig<f64>,
    faults: Vec<Injected>,
    /// Per fault, the rig with its supply drop (None for other faults).
    dropped: Vec<Option<Seed000Rig<f64>>>,
}

impl FaultyRig {
    pub(crate) fn new(rig: Seed000Rig<f64>, faults: &[PyFault]) -> PyResult<Self> {
        let injected = injected(faults);
        let mut dropped = Vec::with_capacity(injected.len());
        for (i, f) in injected.iter().enumerate() {
            dropped.push(match (f.kind, f.value) {
                (Kind::Drop, Some(drop)) => {
                    let mut config = *rig.config();
                    let supply = config.pneumatics.supply;
                    config.pneumatics.supply -= drop;
                    Some(Seed000Rig::new(config).map_err(|_| {
                        bad(
                            "faults",
                            &format!(
                                "[{i}]: a supply drop of {} bar leaves the {} bar (absolute) supply at or \
                                 below the atmosphere ({} bar)",
                                drop / PA_PER_BAR,
                                supply / PA_PER_BAR,
                                config.pneumatics.atmosphere / PA_PER_BAR
                            ),
                        )
                    })?)
                }
                _ => None,
            });
        }
        Ok(Self {
            rig,
            faults: injected,
            dropped,
        })
    }

    /// The rig without faults.
    pub(crate) fn rig(&self) -> &Seed000Rig<f64> {
        &self.rig
    }

    fn switch(&mut self, i: usize, on: bool) {
        if let Some(f) = self.faults.get_mut(i) {
            f.on = on;
        }
    }

    /// The rig as it is now: the last started supply drop's, else the rig.
    fn active(&self) -> &Seed000Rig<f64> {
        self.faults
            .iter()
            .zip(&self.dropped)
            .rev()
            .find_map(|(f, d)| d.as_ref().filter(|_| f.on))
            .unwrap_or(&self.rig)
    }

    fn each_rig(&mut self, mut apply: impl FnMut(&mut Seed000Rig<f64>)) {
        apply(&mut self.rig);
        self.dropped.iter_mut().flatten().for_each(apply);
    }

    /// The voltages the valves see: a stuck valve's in place of the command.
    fn valve_volts(&self, volts: &MusclePair<f64>) -> MusclePair<f64> {
        let mut volts = *volts;
        for f in self.faults.iter().filter(|f| f.on) {
            match (f.target, f.value) {
                (Target::ValveUp, Some(v)) => volts.up = v,
                (Target::ValveDown, Some(v)) => volts.down = v,
                _ => {}
            }
        }
        volts
    }
}

impl Plant<f64> for FaultyRig {
    type State = <Seed000Rig<f64> as Plant<f64>>::State;
    type Input = MusclePair<f64>;
    /// The rig's derivatives with a stuck valve's voltage in place of the
    /// command.
    fn derivatives(&self, state: &Self::State, volts: &MusclePair<f64>) -> Self::State {
        self.active().derivatives(state, &self.valve_volts(volts))
    }
    /// The rig's spools on the same voltages.
    fn closed_form(
        &self,
        from: &Self::State,
        volts: &MusclePair<f64>,
        t: f64,
        state: &mut Self::State,
    ) -> bool {
        self.active()
            .closed_form(from, &self.valve_volts(volts), t, state)
    }
}

impl Simulated<f64> for FaultyRig {
    type Readings = Measurements<f64>;
    const SIGNALS: &'static [Signal] = <Seed000Rig<f64> as Simulated<f64>>::SIGNALS;
    fn true_readings(&self, state: &Self::State) -> Measurements<f64> {
        self.active().true_readings(state)
    }
    fn record(&self, state: &Self::State, truth: &Measurements<f64>, row: &mut Row<'_, f64>) {
        self.active().record(state, truth, row);
    }
    fn start(&mut self, state: &Self::State) {
        self.each_rig(|r| r.start(state));
    }
    fn after_step(&mut self, state: &Self::State) {
        self.each_rig(|r| r.after_step(state));
    }
    fn event_within(
        &self,
        from: &Self::State,
        from_rate: &Self::State,
        to: &Self::State,
        to_rate: &Self::State,
        dt: f64,
    ) -> Option<f64> {
        self.active().event_within(from, from_rate, to, to_rate, dt)
    }
    fn fastest_time_constant(&self) -> Option<f64> {
        self.rig.fastest_time_constant()
    }
}

/// A reset restarts the loop as `simulate` starts it: `reset()`, then a
/// bumpless preset of the pressure difference the muscles hold now (the
/// true one: a rig would read it, once its pressure sensors are sound).
impl<S, L> RunEvent<FaultyRig, FaultySensors<S, Measurements<f64>>, L> for Event
where
    S: SensorModel<Measurements<f64>>,
    L: Startable,
{
    fn apply(
        &self,
        sim: &mut Simulator<f64, FaultyRig, FaultySensors<S, Measurements<f64>>>,
        control: &mut L,
        state: &<FaultyRig as Plant<f64>>::State,
    ) -> Result<(), pam_core::Error> {
        match *self {
            Event::On(i) | Event::Off(i) => {
                let on = matches!(self, Event::On(_));
                sim.plant_mut().switch(i, on);
                sim.sensors_mut().switch(i, on);
                Ok(())
            }
            Event::Reset => {
                control.reset();
                let held = sim.plant().true_readings(state);
                control.preset(0.5 * (held.pressure_down - held.pressure_up))
            }
        }
    }
}

/// An arm with scheduled valve faults: a muscle joint's valve stuck at a
/// voltage whatever the loop commands.
#[derive(Clone, Debug)]
pub(crate) struct FaultyArm<const N: usize> {
    arm: Arm<f64, N>,
    faults: Vec<Injected>,
}

impl<const N: usize> FaultyArm<N> {
    pub(crate) fn new(arm: Arm<f64, N>, faults: &[PyFault]) -> Self {
        Self {
            arm,
            faults: injected(faults),
        }
    }

    pub(crate) fn arm(&self) -> &Arm<f64, N> {
        &self.arm
    }

    pub(crate) fn arm_mut(&mut self) -> &mut Arm<f64, N> {
        &mut self.arm
    }

    pub(crate) fn switch(&mut self, i: usize, on: bool) {
        if let Some(f) = self.faults.get_mut(i) {
            f.on = on;
        }
    }
}

impl<const N: usize> Plant<f64> for FaultyArm<N> {
    type State = ArmState<f64, N>;
    type Input = ArmCommand<f64, N>;
    /// The arm's derivatives with a stuck valve's voltage in place of the
    /// command to it.
    fn derivatives(&self, state: &Self::State, command: &ArmCommand<f64, N>) -> Self::State {
        let mut command = *command;
        for f in self.faults.iter().filter(|f| f.on) {
            if let (Some(joint), Some(v)) = (command.joints.get_mut(f.joint), f.value) {
                match f.target {
                    Target::ValveUp => joint.valve.up = v,
                    Target::ValveDown => joint.valve.down = v,
                    _ => {}
                }
            }
        }
        self.arm.derivatives(state, &command)
    }
}

impl<const N: usize> Simulated<f64> for FaultyArm<N> {
    type Readings = ArmMeasurements<f64, N>;
    const SIGNALS: &'static [Signal] = <Arm<f64, N> as Simulated<f64>>::SIGNALS;
    fn true_readings(&self, state: &Self::State) -> ArmMeasurements<f64, N> {
        self.arm.true_readings(state)
    }
    fn record(&self, state: &Self::State, truth: &ArmMeasurements<f64, N>, row: &mut Row<'_, f64>) {
        Simulated::record(&self.arm, state, truth, row);
    }
    fn start(&mut self, state: &Self::State) {
        Simulated::start(&mut self.arm, state);
    }
    fn after_step(&mut self, state: &Self::State) {
        self.arm.after_step(state);
    }
    fn event_within(
        &self,
        from: &Self::State,
        from_rate: &Self::State,
        to: &Self::State,
        to_rate: &Self::State,
        dt: f64,
    ) -> Option<f64> {
        self.arm.event_within(from, from_rate, to, to_rate, dt)
    }
    fn fastest_time_constant(&self) -> Option<f64> {
        self.arm.fastest_time_constant()
    }
}
