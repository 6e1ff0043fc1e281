//! Bindings of the simulator: set-point sequences and `simulate`.

use crate::control::cascade::PyCascadeLoop;
use crate::control::hybrid_task::{AnyHybridTask, HybridTaskLoop, PyHybridTaskLoop, PyTaskPath};
use crate::control::interaction;
use crate::control::joint::{AnyJointConfig, PyAdmittanceLoop, PyJointLoop};
use crate::convert::{entries_at, number, numbers_at, required, vector3, whole, MAX_TICKS};
use crate::faults::{Event, FaultyArm, FaultyRig, FaultySensors, PyFault, Schedule};
use crate::objects::{kwargs, object_pymethods, Built};
use crate::plant::arm::{AnyArm, PyArm};
use crate::plant::PyRig;
use crate::task::PyPidAdmittanceLoop;
use crate::{bad, fault_name, KernelError, PA_PER_BAR};
use nalgebra::SVector;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLikeDyn};
use pam_core::control::cascade::CascadePositionLoop;
use pam_core::control::joint::{AdmittanceLoop, JointSpaceLoop};
use pam_core::dynamics::MAX_JOINTS;
use pam_core::pipeline::Loop;
use pam_core::pipeline::MAX_FORCE_SENSORS;
use pam_core::pipeline::{
    Actuation, ArmCommand, ArmMeasurements, Drives, Measurements, MusclePair, Wrench,
};
use pam_core::plant::arm::{Arm, JointActuator};
use pam_core::plant::environment::{Environment, Human, Wall};
use pam_core::plant::rig::RigState;
use pam_core::real::Finite;
use pam_core::sim::integrate::{ErrorNorm, Plant};
use pam_core::sim::sensors::SensorModel;
use pam_core::sim::sensors::{ArmSensorConfig, ArmSensors};
use pam_core::sim::sensors::{SensorConfig, Sensors};
use pam_core::sim::setpoint::Reference;
use pam_core::sim::setpoint::Setpoint;
use pam_core::sim::setpoint::{JointTarget, JointTrajectory, Sampled, SampledTrajectory};
use pam_core::sim::simulator::{max_plant_dt, DEFAULT_TOLERANCE};
use pam_core::sim::{Recorded, Signal, Simulated, Simulator, Trace, MAX_SUBSTEPS};
use pam_core::task::hybrid_stage::HybridPath;
use pam_core::task::pid_admittance::HumanArm;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Fixed capacity of a Python-built set-point sequence.
const SETPOINT_CAPACITY: usize = 32;

/// A slope-limited sequence of angle targets (degrees).
#[pyclass(name = "Setpoint", module = "pam._pam")]
struct PySetpoint {
    inner: Setpoint<f64, SETPOINT_CAPACITY>,
    built: Built,
}

object_pymethods!(PySetpoint {
    #[new]
    #[pyo3(signature = (initial_deg, *, ts = 0.002, slope_deg_s = f64::INFINITY, steps = Vec::new()),
        text_signature = "(initial_deg, *, ts=0.002, slope_deg_s=math.inf, steps=())")]
    fn new(
        py: Python<'_>,
        initial_deg: f64,
        ts: f64,
        slope_deg_s: f64,
        steps: Vec<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let steps = steps
            .iter()
            .enumerate()
            .map(|(i, item)| {
                let [time, target] = numbers_at("steps", i, item, "(time, target_deg)")?;
                Ok((time, target))
            })
            .collect::<PyResult<Vec<(f64, f64)>>>()?;
        let rename = |e: pam_core::Error| {
            KernelError(e.renamed(match e.parameter() {
                "initial" => "initial_deg",
                "slope" => "slope_deg_s",
                "time" | "target" | "targets" => "steps",
                other => other,
            }))
        };
        let mut s = Setpoint::new(initial_deg.to_radians(), ts)
            .and_then(|s| s.with_slope(slope_deg_s.to_radians()))
            .map_err(rename)?;
        for &(time, target_deg) in &steps {
            s = s.then_at(time, target_deg.to_radians()).map_err(rename)?;
        }
        Ok(Self {
            inner: s,
            built: Built::new(kwargs!(py, initial_deg, ts, slope_deg_s, steps))?,
        })
    }

    /// The first `n` samples from time zero (degrees).
    fn values<'py>(&self, py: Python<'py>, n: i128) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = whole("n", n, 0, MAX_TICKS)?;
        let mut s = self.inner;
        s.reset();
        Ok((0..n)
            .map(|_| s.next_value().to_degrees())
            .collect::<Vec<_>>()
            .into_pyarray(py))
    }
});

/// A loop `simulate` can run on the rig: it starts bumplessly from a
/// preset `dP`.
pub(crate) trait Startable:
    Loop<f64, Setpoint = f64, Measurements = Measurements<f64>, Command = Actuation<f64>> + Send
{
    fn preset(&mut self, dp: f64) -> Result<(), pam_core::Error>;
}

macro_rules! startable {
    ($($t:ty),*) => {$(
        impl Startable for $t {
            fn preset(&mut self, dp: f64) -> Result<(), pam_core::Error> {
                self.preset_pressure_difference(dp)
            }
        }
    )*};
}

startable!(
    CascadePositionLoop<f64>,
    interaction::HybridLoopF64,
    interaction::ImpedanceLoopF64,
    interaction::CalibrationLoopF64
);

/// Something that happens between two ticks of a run, the plant in
/// `state`: a load that steps, a fault that starts or ends, the loop reset.
pub(crate) trait RunEvent<P: Simulated<f64>, S: SensorModel<P::Readings>, L> {
    fn apply(
        &self,
        sim: &mut Simulator<f64, P, S>,
        control: &mut L,
        state: &P::State,
    ) -> Result<(), pam_core::Error>;
}

/// A pause in an arm's run: the wrench (force N, moment N m, base frame)
/// at a force site changes from then on, or a fault starts or ends, or the
/// loop is reset.
#[derive(Copy, Clone, Debug)]
enum ArmEvent {
    Wrench(usize, Wrench<f64>),
    Fault(Event),
}

/// The rows of an `(n, dof)` array, flat and row-major, all finite.
pub(crate) fn sample_rows(
    name: &'static str,
    a: &PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    n: usize,
    dof: usize,
) -> PyResult<Vec<f64>> {
    let view = a.as_array();
    if view.shape() != [n, dof] {
        return Err(bad(
            name,
            &format!("must have shape ({n}, {dof}) (got {:?})", view.shape()),
        ));
    }
    let flat: Vec<f64> = view.iter().copied().collect();
    if flat.iter().all(|x| x.is_finite()) {
        Ok(flat)
    } else {
        Err(bad(name, "must be finite (got NaN or infinity)"))
    }
}

/// The rate of `n` flat rows of `dof` samples `ts` apart: central
/// differences inside, one-sided at the ends (zero for one row).
pub(crate) fn central_differences(x: &[f64], n: usize, dof: usize, ts: f64) -> Vec<f64> {
    let at = |k: usize, j: usize| x.get(k * dof + j).copied().unwrap_or(0.0);
    let mut d = vec![0.0; n * dof];
    for k in 0..n {
        let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let span = (b - a) as f64 * ts;
        for j in 0..dof {
            if let Some(out) = d.get_mut(k * dof + j) {
                *out = if span > 0.0 {
                    (at(b, j) - at(a, j)) / span
                } else {
                    0.0
                };
            }
        }
    }
    d
}

/// A loop `simulate_arm` can run on an `N`-joint arm. Besides ticking, it
/// starts bumplessly: [`ArmLoop::preset_at`] makes its first command hold
/// `hold` (per joint: a muscle pair's pressure difference, Pa; a motor's
/// torque, N m) at the readings `meas`, tracking `setpoint`.
pub(crate) trait ArmLoop<const N: usize>:
    Loop<f64, Measurements = ArmMeasurements<f64, N>, Command = ArmCommand<f64, N>> + Send
{
    fn preset_at(
        &mut self,
        setpoint: &Self::Setpoint,
        meas: &ArmMeasurements<f64, N>,
        hold: &SVector<f64, N>,
    ) -> Result<(), pam_core::Error>;
    /// The set-point that holds the arm still where `meas` says it is.
    fn still(&self, meas: &ArmMeasurements<f64, N>) -> Self::Setpoint;
}

impl<const N: usize> ArmLoop<N> for JointSpaceLoop<f64, N> {
    fn preset_at(
        &mut self,
        setpoint: &JointTarget<f64, N>,
        meas: &ArmMeasurements<f64, N>,
        hold: &SVector<f64, N>,
    ) -> Result<(), pam_core::Error> {
        self.preset(setpoint, meas, hold)
    }
    fn still(&self, meas: &ArmMeasurements<f64, N>) -> JointTarget<f64, N> {
        JointTarget {
            position: meas.angles(),
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        }
    }
}

/// Seed 001 Fig. 10's loop tracks the planned hand position.
impl ArmLoop<2> for AdmittanceLoop<f64> {
    fn preset_at(
        &mut self,
        setpoint: &nalgebra::Vector3<f64>,
        meas: &ArmMeasurements<f64, 2>,
        hold: &SVector<f64, 2>,
    ) -> Result<(), pam_core::Error> {
        self.preset(setpoint, meas, hold)
    }
    fn still(&self, meas: &ArmMeasurements<f64, 2>) -> nalgebra::Vector3<f64> {
        self.stages().first().kinematics().forward(&meas.angles())
    }
}

/// Runs an `AdmittanceLoop` on a two-joint arm along the planned hand path
/// `trajectory` (`(ticks, 3)`, m), from rest at its first point's inverse
/// kinematics inside the joints' travel.
fn run_admittance<'py>(
    py: Python<'py>,
    arm: &Arm<f64, 2>,
    control: &PyAdmittanceLoop,
    trajectory: &Bound<'py, PyAny>,
    run: &ArmRun<'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let shape = || {
        bad(
            "trajectory",
            "must be a (ticks, 3) array of planned hand positions (m) under an AdmittanceLoop",
        )
    };
    let array = trajectory
        .extract::<PyArrayLikeDyn<'_, f64, AllowTypeChange>>()
        .map_err(|_| shape())?;
    let view = array.as_array();
    if view.ndim() != 2 || view.shape().get(1) != Some(&3) {
        return Err(shape());
    }
    let flat: Vec<f64> = view.iter().copied().collect();
    if !flat.iter().all(|x| x.is_finite()) {
        return Err(bad("trajectory", "must be finite (got NaN or infinity)"));
    }
    let points: Vec<nalgebra::Vector3<f64>> = flat
        .chunks_exact(3)
        .map(nalgebra::Vector3::from_row_slice)
        .collect();
    let Some(&first) = points.first() else {
        return Err(bad("trajectory", "must hold at least one point"));
    };
    let loop_ = control.build()?;
    let kinematics = *loop_.stages().first().kinematics();
    let inside = |q: &SVector<f64, 2>| {
        q.iter()
            .zip(arm.joints())
            .all(|(&x, j)| x >= j.limits.min && x <= j.limits.max)
    };
    let start = [
        pam_core::task::kinematics::Elbow::Positive,
        pam_core::task::kinematics::Elbow::Negative,
    ]
    .into_iter()
    .filter_map(|e| kinematics.inverse(&first, e).ok())
    .find(inside)
    .ok_or_else(|| {
        bad(
            "trajectory",
            "starts where no elbow branch lies inside the joints' travel",
        )
    })?;
    let mut reference = Sampled::new(&points, control.ts()).map_err(KernelError)?;
    run_arm_loop(py, arm, loop_, &mut reference, first, start, run)
}

/// What each joint of `arm` holds in `state` (see [`ArmLoop::preset_at`]):
/// a muscle pair's pressure difference (Pa) from `truth`, a motor's torque,
/// a cylinder's control voltage (V).
fn holding<const N: usize>(
    arm: &Arm<f64, N>,
    state: &<Arm<f64, N> as Plant<f64>>::State,
    truth: &ArmMeasurements<f64, N>,
) -> SVector<f64, N> {
    let mut hold = SVector::<f64, N>::zeros();
    for (((h, j), m), &torque) in hold
        .iter_mut()
        .zip(arm.joints())
        .zip(&truth.joints)
        .zip(state.row(2).iter())
    {
        *h = match j.actuator {
            JointActuator::Motor(_) => torque,
            JointActuator::Cylinder(c) => c.voltage_held(MusclePair {
                up: m.pressure_up,
                down: m.pressure_down,
            }),
            _ => 0.5 * (m.pressure_down - m.pressure_up),
        };
    }
    hold
}

/// A reset restarts the loop as `simulate_arm` starts it: `reset()`, then
/// a bumpless preset holding what the joints hold now (each muscle pair's
/// true pressure difference, each motor's torque) at the angles they are
/// at, standing still.
impl<const N: usize, S, L> RunEvent<FaultyArm<N>, FaultySensors<S, ArmMeasurements<f64, N>>, L>
    for ArmEvent
where
    S: SensorModel<ArmMeasurements<f64, N>>,
    L: ArmLoop<N>,
{
    fn apply(
        &self,
        sim: &mut Simulator<f64, FaultyArm<N>, FaultySensors<S, ArmMeasurements<f64, N>>>,
        control: &mut L,
        state: &<Arm<f64, N> as Plant<f64>>::State,
    ) -> Result<(), pam_core::Error> {
        match *self {
            ArmEvent::Wrench(site, wrench) => {
                sim.plant_mut().arm_mut().set_external_wrench(site, wrench)
            }
            ArmEvent::Fault(Event::On(i) | Event::Off(i)) => {
                let on = matches!(self, ArmEvent::Fault(Event::On(_)));
                sim.plant_mut().switch(i, on);
                sim.sensors_mut().switch(i, on);
                Ok(())
            }
            ArmEvent::Fault(Event::Reset) => {
                control.reset();
                let truth = sim.plant().true_readings(state);
                let hold = holding(sim.plant().arm(), state, &truth);
                let still = control.still(&truth);
                control.preset_at(&still, &truth, &hold)
            }
        }
    }
}

/// Adds a run's fault schedule to its trace dict: `fault_windows` (each
/// fault's start and end, s; None: to the end) and `reset_times` (s), on
/// the ticks they took effect.
fn record_schedule(out: &Bound<'_, PyDict>, schedule: &Schedule, ts: f64) -> PyResult<()> {
    let time = |tick: usize| tick as f64 * ts;
    let windows: Vec<(f64, Option<f64>)> = schedule
        .windows
        .iter()
        .map(|&(on, off)| (time(on), off.map(time)))
        .collect();
    let resets: Vec<f64> = schedule.resets.iter().map(|&k| time(k)).collect();
    out.set_item("fault_windows", windows)?;
    out.set_item("reset_times", resets)
}

/// Most ticks run with the GIL released at a time: between two chunks the
/// run checks for Ctrl-C and reports its progress (10 000 ticks: 20 s of
/// the rig, 5 s of an arm; well under a second of wall time each).
pub(crate) const CHUNK_TICKS: usize = 10_000;

/// A run's kernel error, a diverging plant named as such.
fn run_error(e: KernelError) -> PyErr {
    match e.0 {
        pam_core::Error::NonFinite("plant_state") => bad(
            "plant_dt",
            "is too coarse for this plant: its state diverged to NaN/infinity during the run \
             (RK4 does not resolve its fastest dynamics, e.g. very stiff stops); lower plant_dt",
        ),
        pam_core::Error::OutOfRange("tolerance") => bad(
            "tolerance",
            &format!(
                "is too tight for this plant: a control tick needed more than {MAX_SUBSTEPS} \
                 error-controlled steps; raise tolerance (e.g. to {DEFAULT_TOLERANCE:e})"
            ),
        ),
        _ => e.into(),
    }
}

/// Runs `control` on `sim` from `state` for `ticks` ticks with the GIL
/// released, keeping every `every`-th tick and of it the signals named in
/// `columns` (all if None; the time always); returns the trace as a dict of
/// SI arrays by signal name: shape `(rows,)` for a scalar signal, `(rows,
/// width)` for a per-joint one.
/// `events` are `(tick, event)` pairs in tick order: before tick `tick` the
/// run pauses and applies `event`. The run goes in chunks of at most
/// [`CHUNK_TICKS`] (the same bits as one run: the simulator continues
/// where it stopped) through one chunk-sized trace window, the kept
/// columns copied out after each, so a long run holds only what it keeps;
/// between two chunks it checks for signals (Ctrl-C raises
/// `KeyboardInterrupt`) and calls `progress(done, ticks)` if given.
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_traced<'py, P, S, L, R, E>(
    py: Python<'py>,
    sim: &mut Simulator<f64, P, S>,
    control: &mut L,
    reference: &mut R,
    state: &mut P::State,
    ticks: usize,
    every: usize,
    columns: Option<&[String]>,
    events: &[(usize, E)],
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>>
where
    P: Simulated<f64> + Send,
    P::State: Finite + ErrorNorm<f64> + Send,
    S: SensorModel<P::Readings> + Send,
    L: Loop<f64, Measurements = P::Readings, Setpoint = R::Value> + Send,
    L::Command: Drives<P::Input> + Recorded<f64>,
    R: Reference<f64> + Send,
    E: RunEvent<P, S, L>,
{
    let layout = sim.layout(control, reference);
    if let Some(unknown) = columns
        .unwrap_or_default()
        .iter()
        .find(|name| layout.find(name).is_none())
    {
        let valid: Vec<&str> = layout.signals().map(|s| s.name).collect();
        return Err(bad(
            "columns",
            &format!(
                "names {unknown:?}, which this run does not record; valid: {}",
                valid.join(", ")
            ),
        ));
    }
    let width = layout.width();
    let rows = Trace::<f64>::rows_for(ticks, every);
    // (signal, its offset in a row, its values so far)
    let mut kept: Vec<(Signal, usize, Vec<f64>)> = Vec::new();
    let mut offset = 0;
    for signal in layout.signals() {
        let wanted = match columns {
            None => true,
            Some(c) => signal.name == "time" || c.iter().any(|n| n == signal.name),
        };
        if wanted {
            kept.push((signal, offset, Vec::with_capacity(rows * signal.width)));
        }
        offset += signal.width;
    }
    let mut window =
        vec![0.0; Trace::<f64>::rows_for(CHUNK_TICKS, every).saturating_add(1) * width];
    let mut pending = events.iter().peekable();
    let mut done = 0;
    while done < ticks {
        while let Some((_, event)) = pending.next_if(|(at, _)| *at <= done) {
            event.apply(sim, control, state).map_err(KernelError)?;
        }
        let next = pending.peek().map_or(ticks, |(at, _)| (*at).min(ticks));
        let end = next.min(done + CHUNK_TICKS);
        let first_row = Trace::<f64>::rows_for(done, every);
        let chunk_rows = Trace::<f64>::rows_for(end, every) - first_row;
        let data = window
            .get_mut(..chunk_rows * width)
            .ok_or_else(|| bad("trace", "chunk beyond its window"))?;
        let mut trace = Trace::window(data, layout, every, first_row).map_err(KernelError)?;
        py.detach(|| sim.run_from(control, reference, state, &mut trace, done, end - done))
            .map_err(|e| run_error(KernelError(e)))?;
        for row in data.chunks_exact(width) {
            for (signal, at, values) in &mut kept {
                values.extend(row.iter().skip(*at).take(signal.width));
            }
        }
        done = end;
        py.check_signals()?;
        if let Some(report) = progress {
            report.call1((done, ticks))?;
        }
    }
    let out = PyDict::new(py);
    for (signal, _, values) in kept {
        if signal.vector {
            let array = numpy::ndarray::Array2::from_shape_vec((rows, signal.width), values)
                .map_err(|e| bad("trace", &e.to_string()))?;
            out.set_item(signal.name, array.into_pyarray(py))?;
        } else {
            out.set_item(signal.name, values.into_pyarray(py))?;
        }
    }
    Ok(out)
}

/// A simulator of `plant` stepping every `plant_dt`, checked now (the
/// kernel checks at construction and at the run) with the numbers in the
/// message: against the plant's fastest lag, which RK4 must resolve, and
/// against the loop's sample time `ts`, which it must divide.
fn simulator<P, S>(plant: P, sensors: S, plant_dt: f64, ts: f64) -> PyResult<Simulator<f64, P, S>>
where
    P: Simulated<f64>,
    S: SensorModel<P::Readings>,
{
    let max = max_plant_dt(&plant);
    let sim = Simulator::new(plant, sensors, plant_dt).map_err(|e| match (e, max) {
        (pam_core::Error::OutOfRange("plant_dt"), Some(max)) if plant_dt > max => bad(
            "plant_dt",
            &format!(
                "is {plant_dt:.3e} s, above {max:.3e} s: RK4 is unstable beyond {} times the \
                 plant's fastest time constant ({:.3e} s, a valve spool's or a motor's lag)",
                pam_core::sim::integrate::RK4_STABLE_STEP,
                max / pam_core::sim::integrate::RK4_STABLE_STEP
            ),
        ),
        (e, _) => KernelError(e).into(),
    })?;
    sim.substeps(ts).map_err(|_| {
        bad(
            "plant_dt",
            &format!(
                "must divide the loop's sample time {ts} s into 1 to {MAX_SUBSTEPS} whole steps \
                 (got {plant_dt} s: {} steps)",
                ts / plant_dt
            ),
        )
    })?;
    Ok(sim)
}

/// The rig's simulator: error-controlled Dormand-Prince 5(4) at
/// `tolerance` (default [`DEFAULT_TOLERANCE`]) with steps of at most
/// `plant_dt` (default: one tick); `plant_dt` without a `tolerance` is RK4
/// at that step, checked as [`simulator`] does.
fn rig_simulator<P, S>(
    plant: P,
    sensors: S,
    plant_dt: Option<f64>,
    tolerance: Option<f64>,
    ts: f64,
) -> PyResult<Simulator<f64, P, S>>
where
    P: Simulated<f64>,
    S: SensorModel<P::Readings>,
{
    let tolerance = match (tolerance, plant_dt) {
        (Some(tolerance), _) => tolerance,
        (None, Some(plant_dt)) => return simulator(plant, sensors, plant_dt, ts),
        (None, None) => DEFAULT_TOLERANCE,
    };
    let max_step = plant_dt.unwrap_or(f64::INFINITY);
    Simulator::error_controlled(plant, sensors, tolerance, max_step).map_err(|e| match e {
        pam_core::Error::OutOfRange("tolerance") | pam_core::Error::NonFinite("tolerance") => bad(
            "tolerance",
            &format!(
                "is {tolerance}, outside [{:e}, 0.01] (the local error bound of one \
                 error-controlled step)",
                100.0 * f64::EPSILON
            ),
        ),
        _ => bad(
            "plant_dt",
            &format!(
                "is {max_step}: with a tolerance it is the longest error-controlled step and must \
                 be > 0 s"
            ),
        ),
    })
}

/// Everything `simulate` needs besides the loop.
struct Scenario<'py> {
    sim: Simulator<f64, FaultyRig, FaultySensors<Sensors<f64>, Measurements<f64>>>,
    setpoint: Setpoint<f64, SETPOINT_CAPACITY>,
    start: f64,
    /// What set `start`: "initial_angle_deg", or "setpoint" (its first value).
    start_from: &'static str,
    ticks: usize,
    every: usize,
    columns: Option<Vec<String>>,
    schedule: Schedule,
    progress: Option<Bound<'py, PyAny>>,
}

impl<'py> Scenario<'py> {
    /// Runs `control` from rest at equilibrium (GIL released); the SI
    /// signals by name, plus `fault`, and when faults or resets were
    /// scheduled `fault_windows` (each fault's start and end, s; None: to
    /// the end) and `reset_times` (s), on the ticks they took effect.
    fn run<L: Startable>(
        mut self,
        py: Python<'py>,
        control: &mut L,
        mean_pressure_bar: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (mut state, dp) = self.equilibrium(mean_pressure_bar)?;
        control.preset(dp).map_err(KernelError)?;
        let out = run_traced(
            py,
            &mut self.sim,
            control,
            &mut self.setpoint,
            &mut state,
            self.ticks,
            self.every,
            self.columns.as_deref(),
            &self.schedule.events,
            self.progress.as_ref(),
        )?;
        out.set_item("fault", control.fault().map(fault_name))?;
        record_schedule(&out, &self.schedule, control.sample_time())?;
        Ok(out)
    }

    /// The rest state at the start and its pressure difference, or why
    /// there is none: a start beyond the stops, or a load the muscles
    /// cannot hold there at the loop's mean pressure.
    fn equilibrium(&self, mean_pressure_bar: f64) -> PyResult<(RigState<f64>, f64)> {
        let config = self.sim.plant().rig().config();
        let (upper, lower) = (config.stops.upper, config.stops.lower);
        // degrees to a micro-degree, so 30 deg reads "30"
        let deg = |rad: f64| (rad.to_degrees() * 1e6).round() / 1e6;
        let start_deg = deg(self.start);
        let origin = match self.start_from {
            "setpoint" => "the start of the set-point",
            _ => "initial_angle_deg",
        };
        pam_core::error::finite(self.start_from, self.start).map_err(KernelError)?;
        if !(upper..=lower).contains(&self.start) {
            return Err(bad(
                self.start_from,
                &format!(
                    "starts at {start_deg} deg ({origin}), outside the stops ({} to {} deg)",
                    deg(upper),
                    deg(lower)
                ),
            ));
        }
        self.sim
            .plant()
            .rig()
            .equilibrium(self.start, mean_pressure_bar * PA_PER_BAR)
            .map_err(|e| match e {
                pam_core::Error::OutOfRange(_) => bad(
                    "tip_mass",
                    &format!(
                        "is too heavy: the muscles cannot hold a {} kg tip at {start_deg} deg ({origin}) \
                         around the loop's mean pressure of {mean_pressure_bar} bar: lower tip_mass, \
                         start elsewhere or raise the loop's mean_pressure_bar",
                        config.arm.tip_mass
                    ),
                ),
                other => KernelError(other).into(),
            })
    }
}

/// `progress` if it is None or callable, else a `PamError`.
fn callable(progress: Option<Bound<'_, PyAny>>) -> PyResult<Option<Bound<'_, PyAny>>> {
    match progress {
        Some(p) if !p.is_callable() => Err(bad(
            "progress",
            &format!(
                "must be None or a callable progress(done, ticks) (got {})",
                p.repr()?
            ),
        )),
        p => Ok(p),
    }
}

/// Closed-loop simulation from rest at equilibrium. Returns SI arrays.
/// `loop` is a CascadeLoop, HybridLoop, ImpedanceLoop or CalibrationLoop;
/// a CalibrationLoop also returns `tip_mass_estimate` (kg, or None when
/// it saw too few rest samples) and `calibration_samples`. `faults`
/// (`pam.Fault`) are injected on schedule, and the loop's `reset()` is
/// called at each time of `reset_at` (s); `progress(done, ticks)` is
/// called every few thousand ticks.
#[pyfunction]
#[pyo3(signature = (rig, r#loop, setpoint, *, duration, plant_dt = None, tolerance = None, every = 1,
    columns = None, initial_angle_deg = None, encoder_pulses_per_turn = 180_000,
    pressure_noise_bar = 0.002, seed = 1, faults = Vec::new(), reset_at = Vec::new(), progress = None))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    rig: PyRef<'py, PyRig>,
    r#loop: Bound<'py, PyAny>,
    setpoint: PyRef<'py, PySetpoint>,
    duration: f64,
    plant_dt: Option<f64>,
    tolerance: Option<f64>,
    every: i128,
    columns: Option<Vec<String>>,
    initial_angle_deg: Option<f64>,
    encoder_pulses_per_turn: i128,
    pressure_noise_bar: f64,
    seed: i128,
    faults: Vec<PyFault>,
    reset_at: Vec<f64>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let progress = callable(progress)?;
    let every = whole("every", every, 1, MAX_TICKS)?;
    let encoder_pulses_per_turn = whole(
        "encoder_pulses_per_turn",
        encoder_pulses_per_turn,
        1,
        u32::MAX,
    )?;
    let seed = whole("seed", seed, 0, u64::MAX)?;
    let cascade = if let Ok(l) = r#loop.cast::<PyCascadeLoop>() {
        l.borrow().config
    } else if let Ok(l) = r#loop.cast::<interaction::PyHybridLoop>() {
        l.borrow().config.cascade
    } else if let Ok(l) = r#loop.cast::<interaction::PyImpedanceLoop>() {
        l.borrow().config.cascade
    } else if let Ok(l) = r#loop.cast::<interaction::PyCalibrationLoop>() {
        l.borrow().config.cascade
    } else {
        return Err(bad(
            "loop",
            "must be a CascadeLoop, HybridLoop, ImpedanceLoop or CalibrationLoop",
        ));
    };
    cascade
        .check_valve(&rig.inner.config().valve)
        .map_err(KernelError)?;
    let ts = cascade.ts;
    let ticks = pam_core::error::positive("duration", duration).map_err(KernelError)? / ts;
    if ticks > MAX_TICKS as f64 {
        return Err(bad(
            "duration",
            &format!(
                "is too long for one run ({duration} s is more than {MAX_TICKS} ticks of {ts} s); split it"
            ),
        ));
    }
    let sensors = Sensors::new(SensorConfig {
        encoder_pulses_per_turn,
        pressure_noise: pressure_noise_bar * PA_PER_BAR,
        seed,
    })
    .map_err(|e| {
        KernelError(e.renamed(match e.parameter() {
            "pressure_noise" => "pressure_noise_bar",
            other => other,
        }))
    })?;
    let mut sp = setpoint.inner;
    sp.reset();
    let (start, start_from) = match initial_angle_deg {
        Some(deg) => (deg.to_radians(), "initial_angle_deg"),
        None => {
            let mut probe = sp;
            (probe.next_value(), "setpoint")
        }
    };
    let ticks = ticks.round().max(1.0) as usize;
    crate::faults::check_for_rig(&faults)?;
    let scenario = Scenario {
        sim: rig_simulator(
            FaultyRig::new(rig.inner, &faults)?,
            FaultySensors::new(sensors, &faults),
            plant_dt,
            tolerance,
            ts,
        )?,
        setpoint: sp,
        start,
        start_from,
        ticks,
        every,
        columns,
        schedule: Schedule::new(&faults, &reset_at, ts, ticks)?,
        progress,
    };
    let p0 = cascade.mean_pressure_bar;
    if r#loop.is_instance_of::<PyCascadeLoop>() {
        let mut control = cascade.build().map_err(KernelError)?;
        scenario.run(py, &mut control, p0)
    } else if let Ok(l) = r#loop.cast::<interaction::PyHybridLoop>() {
        let mut control = l.borrow().build().map_err(KernelError)?;
        scenario.run(py, &mut control, p0)
    } else if let Ok(l) = r#loop.cast::<interaction::PyImpedanceLoop>() {
        let mut control = l.borrow().build().map_err(KernelError)?;
        scenario.run(py, &mut control, p0)
    } else {
        let l = r#loop
            .cast::<interaction::PyCalibrationLoop>()
            .map_err(|_| bad("loop", "is of an unknown kind"))?;
        let mut control = l.borrow().build().map_err(KernelError)?;
        let out = scenario.run(py, &mut control, p0)?;
        out.set_item("tip_mass_estimate", control.tip_mass_estimate().ok())?;
        out.set_item("calibration_samples", control.samples())?;
        Ok(out)
    }
}

/// Most moves a `JointTrajectory` holds.
const TRAJECTORY_CAPACITY: usize = 32;

/// Most numbers one arm run records (8e7 floats, 640 MB): a bound on
/// `duration / (ts every) * width`.
const MAX_TRACE_VALUES: f64 = 8.0e7;

/// Runs `$body` with the const `$n` set to `$count` (1 to 8 joints), or
/// refuses the count naming `$name`.
macro_rules! by_joint_count {
    ($count:expr, $name:expr, $n:ident => $body:expr) => {
        match $count {
            1 => {
                const $n: usize = 1;
                $body
            }
            2 => {
                const $n: usize = 2;
                $body
            }
            3 => {
                const $n: usize = 3;
                $body
            }
            4 => {
                const $n: usize = 4;
                $body
            }
            5 => {
                const $n: usize = 5;
                $body
            }
            6 => {
                const $n: usize = 6;
                $body
            }
            7 => {
                const $n: usize = 7;
                $body
            }
            8 => {
                const $n: usize = 8;
                $body
            }
            _ => Err(bad($name, &format!("must hold 1 to {MAX_JOINTS} joints"))),
        }
    };
}

/// A joint-space trajectory for an arm: from `start_deg` (one angle per
/// joint), moves `(time s, duration s, target_deg)` along minimum-jerk
/// profiles (a zero duration is a step), holding between and after them
/// (`pam_core::sim::setpoint::JointTrajectory`).
///
/// `JointTrajectory.sampled` gives one sampled beforehand instead (e.g.
/// from inverse kinematics of a task-space path), holding its last sample.
#[pyclass(name = "JointTrajectory", module = "pam._pam")]
pub(crate) struct PyJointTrajectory {
    start: Vec<f64>,
    ts: f64,
    moves: Vec<(f64, f64, Vec<f64>)>,
    /// A sampled trajectory's rows, `3 N` numbers each: positions (rad),
    /// velocities (rad/s), accelerations (rad/s^2); empty for moves.
    samples: Vec<f64>,
    built: Built,
}

impl PyJointTrajectory {
    /// The kernel trajectory for `N` joints.
    fn build<const N: usize>(&self) -> PyResult<JointTrajectory<f64, N, TRAJECTORY_CAPACITY>> {
        let vector = |name: &'static str, v: &[f64]| -> PyResult<SVector<f64, N>> {
            if v.len() != N {
                return Err(bad(
                    name,
                    &format!("must have one angle per joint ({N}, got {})", v.len()),
                ));
            }
            Ok(SVector::from_iterator(v.iter().map(|d| d.to_radians())))
        };
        let rename = |e: pam_core::Error| {
            KernelError(e.renamed(match e.parameter() {
                "start" => "start_deg",
                "time" | "duration" | "target" | "moves" => "moves",
                other => other,
            }))
        };
        let mut t =
            JointTrajectory::new(vector("start_deg", &self.start)?, self.ts).map_err(rename)?;
        for (time, duration, target) in &self.moves {
            t = t
                .then_move(*time, *duration, vector("moves", target)?)
                .map_err(rename)?;
        }
        Ok(t)
    }

    /// A sampled trajectory's targets.
    fn targets<const N: usize>(&self) -> Vec<JointTarget<f64, N>> {
        self.samples
            .chunks_exact(3 * N)
            .map(|row| {
                let part =
                    |k: usize| SVector::from_iterator(row.iter().skip(k * N).take(N).copied());
                JointTarget {
                    position: part(0),
                    velocity: part(1),
                    acceleration: part(2),
                }
            })
            .collect()
    }

    /// The positions (deg) of the first `n` ticks, row by row.
    fn positions<const N: usize>(&self, n: usize) -> PyResult<Vec<Vec<f64>>> {
        let degrees = |t: JointTarget<f64, N>| t.position.iter().map(|a| a.to_degrees()).collect();
        if self.samples.is_empty() {
            let t = self.build::<N>()?;
            Ok((0..n).map(|k| degrees(t.at(k as f64 * self.ts))).collect())
        } else {
            let targets = self.targets::<N>();
            let t = SampledTrajectory::new(&targets, self.ts).map_err(KernelError)?;
            Ok((0..n).map(|k| degrees(t.at_tick(k))).collect())
        }
    }
}

object_pymethods!(PyJointTrajectory {
    #[new]
    #[pyo3(signature = (start_deg, *, ts = 0.0005, moves = Vec::new()),
        text_signature = "(start_deg, *, ts=0.0005, moves=())")]
    fn new(
        py: Python<'_>,
        start_deg: Vec<f64>,
        ts: f64,
        moves: Vec<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let shape = "(time, duration, target_deg)";
        let moves = moves
            .iter()
            .enumerate()
            .map(|(i, item)| {
                let [time, duration, target] = entries_at("moves", i, item, shape)?;
                let number = |v: Bound<'_, PyAny>| {
                    v.extract::<f64>()
                        .map_err(|_| bad("moves", &format!("item {i} must be {shape} of numbers")))
                };
                let target = target.extract::<Vec<f64>>().map_err(|_| {
                    bad("moves", &format!("item {i} must be {shape}, target_deg numbers"))
                })?;
                Ok((number(time)?, number(duration)?, target))
            })
            .collect::<PyResult<Vec<(f64, f64, Vec<f64>)>>>()?;
        if moves.len() > TRAJECTORY_CAPACITY {
            return Err(bad(
                "moves",
                &format!("holds at most {TRAJECTORY_CAPACITY} moves"),
            ));
        }
        let built = Built::new(kwargs!(py, start_deg, ts, moves))?;
        let t = Self {
            start: start_deg,
            ts,
            moves,
            samples: Vec::new(),
            built,
        };
        // refuse a bad move where it was written, not at the simulation
        by_joint_count!(t.start.len(), "start_deg", N => t.build::<N>().map(|_| ()))?;
        Ok(t)
    }

    /// A trajectory sampled beforehand, one row per tick: `position_deg`
    /// of shape `(n, N)`, and `velocity_deg_s` and `acceleration_deg_s2` of
    /// the same shape (by central differences of the positions when
    /// absent; only the full feed-forward reads them). After the last row
    /// the last position holds at rest.
    #[staticmethod]
    #[pyo3(signature = (position_deg, *, ts = 0.0005, velocity_deg_s = None, acceleration_deg_s2 = None))]
    fn sampled(
        py: Python<'_>,
        position_deg: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        ts: f64,
        velocity_deg_s: Option<PyArrayLikeDyn<'_, f64, AllowTypeChange>>,
        acceleration_deg_s2: Option<PyArrayLikeDyn<'_, f64, AllowTypeChange>>,
    ) -> PyResult<Self> {
        pam_core::error::positive("ts", ts).map_err(KernelError)?;
        let (n, dof) = match position_deg.as_array().shape() {
            [n, dof] if *n >= 1 && (1..=MAX_JOINTS).contains(dof) => (*n, *dof),
            s => {
                return Err(bad(
                    "position_deg",
                    &format!("must have shape (n, N), n >= 1, 1 <= N <= {MAX_JOINTS} (got {s:?})"),
                ))
            }
        };
        if n > MAX_TICKS {
            return Err(bad(
                "position_deg",
                &format!("is too long ({n} samples, at most {MAX_TICKS})"),
            ));
        }
        let rows = |name: &'static str, a: &PyArrayLikeDyn<'_, f64, AllowTypeChange>| {
            sample_rows(name, a, n, dof)
        };
        let position = rows("position_deg", &position_deg)?;
        let derivative = |x: &[f64]| central_differences(x, n, dof, ts);
        let velocity = match &velocity_deg_s {
            Some(v) => rows("velocity_deg_s", v)?,
            None => derivative(&position),
        };
        let acceleration = match &acceleration_deg_s2 {
            Some(a) => rows("acceleration_deg_s2", a)?,
            None => derivative(&velocity),
        };
        let mut samples = Vec::with_capacity(3 * n * dof);
        for k in 0..n {
            for part in [&position, &velocity, &acceleration] {
                samples.extend(part.iter().skip(k * dof).take(dof).map(|x| x.to_radians()));
            }
        }
        let built = Built::by(
            Some("sampled"),
            kwargs!(
                py,
                position_deg = position_deg.as_array().to_owned().into_pyarray(py),
                ts,
                velocity_deg_s = velocity_deg_s.map(|v| v.as_array().to_owned().into_pyarray(py)),
                acceleration_deg_s2 =
                    acceleration_deg_s2.map(|a| a.as_array().to_owned().into_pyarray(py)),
            ),
        )?;
        Ok(Self {
            start: position.iter().take(dof).copied().collect(),
            ts,
            moves: Vec::new(),
            samples,
            built,
        })
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.start.len()
    }

    /// Sample time (s).
    #[getter]
    fn ts(&self) -> f64 {
        self.ts
    }

    /// The positions (deg) of the first `n` samples from time zero, shape
    /// `(n, N)`.
    fn values<'py>(&self, py: Python<'py>, n: i128) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = whole("n", n, 0, MAX_TICKS)?;
        let rows = by_joint_count!(self.start.len(), "start_deg", N => self.positions::<N>(n))?;
        if rows.is_empty() {
            return Ok(PyArray2::zeros(py, [0, self.start.len()], false));
        }
        PyArray2::from_vec2(py, &rows).map_err(|e| bad("n", &e.to_string()))
    }
});

/// Options of an arm run (besides the arm, the loop and the trajectory).
pub(crate) struct ArmRun<'py> {
    duration: f64,
    plant_dt: f64,
    every: usize,
    cold_start: bool,
    initial: Option<Vec<f64>>,
    mean_pressure: f64,
    sensors: (u32, f64, f64, u64),
    /// White noise on the angle readings (rad).
    angle_noise: f64,
    /// `(time s, site, wrench)`: the wrench at the site from that time on.
    wrenches: Vec<(f64, usize, Wrench<f64>)>,
    /// Scheduled sensor faults, and the times (s) the loop is reset.
    faults: Vec<PyFault>,
    reset_at: Vec<f64>,
    /// Called as `progress(done, ticks)` between chunks of the run.
    progress: Option<Bound<'py, PyAny>>,
}

/// Runs `control` on `arm` along `trajectory` (moves or samples).
fn run_arm<'py, const N: usize, L>(
    py: Python<'py>,
    arm: &Arm<f64, N>,
    control: L,
    trajectory: &PyJointTrajectory,
    run: &ArmRun<'py>,
) -> PyResult<Bound<'py, PyDict>>
where
    L: ArmLoop<N, Setpoint = JointTarget<f64, N>>,
{
    if trajectory.samples.is_empty() {
        let mut reference = trajectory.build::<N>()?;
        let start = reference.at(0.0);
        run_arm_loop(py, arm, control, &mut reference, start, start.position, run)
    } else {
        if trajectory.dof() != N {
            return Err(bad(
                "trajectory",
                &format!("has {} joints, the arm {N}", trajectory.dof()),
            ));
        }
        let targets = trajectory.targets::<N>();
        let mut reference = SampledTrajectory::new(&targets, trajectory.ts).map_err(KernelError)?;
        let start = reference.at_tick(0);
        run_arm_loop(py, arm, control, &mut reference, start, start.position, run)
    }
}

/// Runs `control` on `arm` along `reference` from rest at equilibrium (GIL
/// released); the trace by name, plus `fault`. The arm starts at
/// `start_q` (rad) unless `run.initial` says otherwise, and the loop,
/// unless `run.cold_start`, bumplessly at `start_setpoint` holding what
/// the joints hold there.
pub(crate) fn run_arm_loop<'py, const N: usize, L, R>(
    py: Python<'py>,
    arm: &Arm<f64, N>,
    mut control: L,
    reference: &mut R,
    start_setpoint: L::Setpoint,
    start_q: SVector<f64, N>,
    run: &ArmRun<'py>,
) -> PyResult<Bound<'py, PyDict>>
where
    L: ArmLoop<N>,
    R: Reference<f64, Value = L::Setpoint> + Send,
{
    let ts = control.sample_time();
    let ticks = pam_core::error::positive("duration", run.duration).map_err(KernelError)? / ts;
    let width = N as f64 * 16.0;
    if ticks > MAX_TICKS as f64 || ticks * width / run.every as f64 > MAX_TRACE_VALUES {
        return Err(bad(
            "duration",
            &format!(
                "is too long for one run ({} s: more than {MAX_TICKS} ticks or {MAX_TRACE_VALUES:e} recorded numbers); split it or raise `every`",
                run.duration
            ),
        ));
    }
    let start = match &run.initial {
        Some(q) => {
            if q.len() != N {
                return Err(bad(
                    "initial_deg",
                    &format!("must have one angle per joint ({N})"),
                ));
            }
            SVector::from_iterator(q.iter().map(|d| d.to_radians()))
        }
        None => start_q,
    };
    let (mut state, dp) = arm
        .equilibrium(&start, run.mean_pressure * PA_PER_BAR)
        .map_err(|e| {
            let what = match e {
                pam_core::Error::OutOfRange(_) => {
                    "is outside a joint's travel, or a joint cannot hold the arm there"
                }
                _ => "is not a valid start",
            };
            bad(
                if run.initial.is_some() {
                    "initial_deg"
                } else {
                    "start_deg"
                },
                what,
            )
        })?;
    if !run.cold_start {
        // the equilibrium's own dP (bit for bit what it set), each motor's torque
        let mut hold = dp;
        for ((h, j), &torque) in hold.iter_mut().zip(arm.joints()).zip(state.row(2).iter()) {
            if let JointActuator::Motor(_) = j.actuator {
                *h = torque;
            }
        }
        control
            .preset_at(&start_setpoint, &arm.true_readings(&state), &hold)
            .map_err(KernelError)?;
    }
    let (bits, pressure_noise, wrench_noise, seed) = run.sensors;
    let muscles = arm
        .joints()
        .map(|j| matches!(j.actuator, JointActuator::Muscle(_)));
    let sites = arm.sites().map(|s| s.is_some());
    let sensors = ArmSensors::new(
        ArmSensorConfig {
            angle_noise: run.angle_noise,
            ..ArmSensorConfig::encoders(bits, pressure_noise * PA_PER_BAR, wrench_noise, seed)
        },
        muscles,
        sites,
    )
    .map_err(|e| {
        KernelError(e.renamed(match e.parameter() {
            "pressure_noise" => "pressure_noise_bar",
            "angle_noise" => "angle_noise_rad",
            other => other,
        }))
    })?;
    crate::faults::check_for_arm(&run.faults, &muscles)?;
    let ticks = ticks.round().max(1.0) as usize;
    let schedule = Schedule::new(&run.faults, &run.reset_at, ts, ticks)?;
    let mut events = Vec::with_capacity(run.wrenches.len() + schedule.events.len());
    let mut check = *arm;
    for &(time, site, wrench) in &run.wrenches {
        check.set_external_wrench(site, wrench).map_err(|_| {
            bad(
                "wrenches",
                &format!("site {site} is not a force site of the arm"),
            )
        })?;
        events.push(((time / ts).ceil() as usize, ArmEvent::Wrench(site, wrench)));
    }
    events.extend(
        schedule
            .events
            .iter()
            .map(|&(at, e)| (at, ArmEvent::Fault(e))),
    );
    // in tick order; at one tick the wrenches first, then the schedule's
    // order (a fault ends before anything else starts)
    events.sort_by_key(|(at, _)| *at);
    let sensors = FaultySensors::new(sensors, &run.faults);
    let mut sim = simulator(FaultyArm::new(*arm, &run.faults), sensors, run.plant_dt, ts)?;
    let out = run_traced(
        py,
        &mut sim,
        &mut control,
        reference,
        &mut state,
        ticks,
        run.every,
        None,
        &events,
        run.progress.as_ref(),
    )?;
    record_schedule(&out, &schedule, ts)?;
    out.set_item("fault", control.fault().map(fault_name))?;
    Ok(out)
}

/// Closed-loop simulation of an arm (`pam.Arm`) under a `pam.JointLoop`
/// along a `pam.JointTrajectory`, from rest at equilibrium at the
/// trajectory's start (or `initial_deg`); under a `pam.AdmittanceLoop`
/// along a planned hand path (`(ticks, 3)` positions, m, base frame, one
/// per tick, the last held; recorded as `planned_position`); or under a
/// `pam.HybridTaskLoop` along a `pam.TaskPath`, from rest at
/// `initial_deg` (required: a task path gives no joint angles). The loop starts bumplessly
/// (preset to the equilibrium) unless `cold_start`, which starts its
/// integrators at zero as a controller switched on with the arm held by
/// the pressures already in its muscles. Sensors: `encoder_bits`-bit
/// encoders (seed 003: 17), white noise on the angles (`angle_noise_rad`,
/// before the encoder; seed 001's potentiometers: 0.002), pressure and
/// force/torque noise. Keeps every
/// `every`-th tick. `wrenches`: `(time s, site, (fx, fy, fz, mx, my, mz))`
/// events, each applying that wrench (N, N m, base frame; by the
/// environment on the arm) at a force site from the first tick at or after
/// its time on. `progress(done, ticks)` is called every few thousand
/// ticks. Returns SI arrays of shape `(rows, N)` by name (the tool force
/// estimate `(rows, 3)`), plus `time` and `fault_code` `(rows,)` and
/// `fault`.
#[pyfunction]
#[pyo3(signature = (arm, r#loop, trajectory, *, duration, plant_dt = 1e-4, every = 1, cold_start = false,
    initial_deg = None, mean_pressure_bar = 3.0, encoder_bits = 17, angle_noise_rad = 0.0,
    pressure_noise_bar = 0.002, wrench_noise = 0.1, seed = 1, wrenches = Vec::new(), faults = Vec::new(),
    reset_at = Vec::new(), progress = None, environment = Vec::new()))]
#[allow(clippy::too_many_arguments)]
fn simulate_arm<'py>(
    py: Python<'py>,
    arm: PyRef<'py, PyArm>,
    r#loop: &Bound<'py, PyAny>,
    trajectory: &Bound<'py, PyAny>,
    duration: f64,
    plant_dt: f64,
    every: i128,
    cold_start: bool,
    initial_deg: Option<Vec<f64>>,
    mean_pressure_bar: f64,
    encoder_bits: i128,
    angle_noise_rad: f64,
    pressure_noise_bar: f64,
    wrench_noise: f64,
    seed: i128,
    wrenches: Vec<(f64, i128, Vec<f64>)>,
    faults: Vec<PyFault>,
    reset_at: Vec<f64>,
    progress: Option<Bound<'py, PyAny>>,
    environment: Vec<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let progress = callable(progress)?;
    let every = whole("every", every, 1, MAX_TICKS)?;
    let environment = environments(&environment, plant_dt)?;
    let encoder_bits = whole("encoder_bits", encoder_bits, 1, 32)?;
    let seed = whole("seed", seed, 0, u64::MAX)?;
    let mut events = Vec::with_capacity(wrenches.len());
    let mut last = 0.0;
    for (time, site, w) in wrenches {
        if !(time.is_finite() && time >= last) {
            return Err(bad("wrenches", "times must be finite, from 0 on, in order"));
        }
        last = time;
        let site = usize::try_from(site).map_err(|_| bad("wrenches", "sites count from 0"))?;
        let w: [f64; 6] = w.try_into().map_err(|_| {
            bad(
                "wrenches",
                "each wrench has six numbers (fx, fy, fz, mx, my, mz)",
            )
        })?;
        if !w.iter().all(|x| x.is_finite()) {
            return Err(bad("wrenches", "must be finite"));
        }
        events.push((time, site, Wrench::from(w)));
    }
    let run = ArmRun {
        duration,
        plant_dt,
        every,
        cold_start,
        initial: initial_deg,
        mean_pressure: mean_pressure_bar,
        sensors: (encoder_bits, pressure_noise_bar, wrench_noise, seed),
        angle_noise: angle_noise_rad,
        wrenches: events,
        faults,
        reset_at,
        progress,
    };
    let mismatch = || bad("loop", "was built for an arm with another number of joints");
    // the joint-space set-point of a JointLoop or a PidAdmittanceLoop
    let joint_trajectory = |loop_ts: f64, what: &str| -> PyResult<PyRef<'py, PyJointTrajectory>> {
        let t = trajectory
            .cast::<PyJointTrajectory>()
            .map_err(|_| {
                bad(
                    "trajectory",
                    &format!("must be a pam.JointTrajectory for a {what}"),
                )
            })?
            .borrow();
        if (t.ts - loop_ts).abs() > 1e-9 * loop_ts {
            return Err(bad("trajectory", "must have the loop's sample time"));
        }
        Ok(t)
    };
    if let Ok(l) = r#loop.cast::<PyAdmittanceLoop>() {
        let AnyArm::A2(a) = &arm.inner else {
            return Err(mismatch());
        };
        return run_admittance(
            py,
            &touched(a, &environment)?,
            &l.borrow(),
            trajectory,
            &run,
        );
    }
    if let Ok(l) = r#loop.cast::<PyPidAdmittanceLoop>() {
        let control = l.borrow().inner;
        let trajectory = joint_trajectory(Loop::sample_time(&control), "pam.PidAdmittanceLoop")?;
        let AnyArm::A7(a) = &arm.inner else {
            return Err(mismatch());
        };
        return run_arm(py, &touched(a, &environment)?, control, &trajectory, &run);
    }
    if let Ok(task_loop) = r#loop.cast::<PyHybridTaskLoop>() {
        let task_loop = task_loop.borrow();
        let path = trajectory.cast::<PyTaskPath>().map_err(|_| {
            bad(
                "trajectory",
                "must be a pam.TaskPath for a pam.HybridTaskLoop",
            )
        })?;
        let path = path.borrow();
        return match (&arm.inner, &task_loop.inner) {
            (AnyArm::A2(a), AnyHybridTask::H2(l)) => {
                run_task_path(py, &touched(a, &environment)?, l, &path, &run)
            }
            (AnyArm::A3(a), AnyHybridTask::H3(l)) => {
                run_task_path(py, &touched(a, &environment)?, l, &path, &run)
            }
            _ => Err(mismatch()),
        };
    }
    let Ok(joint_loop) = r#loop.cast::<PyJointLoop>() else {
        return Err(bad(
            "loop",
            "must be a pam.JointLoop, a pam.AdmittanceLoop, a pam.HybridTaskLoop or a pam.PidAdmittanceLoop",
        ));
    };
    let config = joint_loop.borrow().config;
    let trajectory = joint_trajectory(joint_loop.borrow().ts(), "pam.JointLoop")?;
    macro_rules! joint_run {
        ($a:expr, $c:expr) => {
            run_arm(
                py,
                &touched($a, &environment)?,
                $c.build().map_err(KernelError)?,
                &trajectory,
                &run,
            )
        };
    }
    match (&arm.inner, &config) {
        (AnyArm::A1(a), AnyJointConfig::J1(c)) => joint_run!(a, c),
        (AnyArm::A2(a), AnyJointConfig::J2(c)) => joint_run!(a, c),
        (AnyArm::A3(a), AnyJointConfig::J3(c)) => joint_run!(a, c),
        (AnyArm::A4(a), AnyJointConfig::J4(c)) => joint_run!(a, c),
        (AnyArm::A5(a), AnyJointConfig::J5(c)) => joint_run!(a, c),
        (AnyArm::A6(a), AnyJointConfig::J6(c)) => joint_run!(a, c),
        (AnyArm::A7(a), AnyJointConfig::J7(c)) => joint_run!(a, c),
        (AnyArm::A8(a), AnyJointConfig::J8(c)) => joint_run!(a, c),
        _ => Err(mismatch()),
    }
}

/// Runs the hybrid task loop `control` on `arm` along `path`, from rest
/// at the angles whose tool position is nearest the path's start (the
/// `initial_deg` of the run: a task path has no joint angles of its own).
fn run_task_path<'py, const N: usize>(
    py: Python<'py>,
    arm: &Arm<f64, N>,
    control: &HybridTaskLoop<N>,
    path: &PyTaskPath,
    run: &ArmRun<'py>,
) -> PyResult<Bound<'py, PyDict>> {
    if (path.ts - control.sample_time()).abs() > 1e-9 * control.sample_time() {
        return Err(bad("trajectory", "must have the loop's sample time"));
    }
    if run.initial.is_none() {
        return Err(bad(
            "initial_deg",
            "is required with a pam.TaskPath: the joint angles the run starts from",
        ));
    }
    let samples = path.hybrid_targets::<N>()?;
    let mut reference = HybridPath::new(&samples, path.ts).map_err(KernelError)?;
    let start = reference.at_tick(0);
    run_arm_loop(
        py,
        arm,
        *control,
        &mut reference,
        start,
        SVector::zeros(),
        run,
    )
}

/// `simulate_arm`'s `environment`: per entry a dict with `site` and
/// `kind`, `"human"` (seed 004's simulated human: `path` of `(time s,
/// (x, y, z) m)`, `gain` N/m, `time_constant` s, `damping_ratio`; run at
/// `plant_dt`) or `"wall"` (`point` m, `normal`, `stiffness` N/m,
/// `damping` N s/m).
fn environments(
    items: &[Bound<'_, PyAny>],
    plant_dt: f64,
) -> PyResult<Vec<(usize, Environment<f64>)>> {
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let d = crate::convert::entries(
            "environment",
            item,
            &[
                "site",
                "kind",
                "path",
                "gain",
                "time_constant",
                "damping_ratio",
                "point",
                "normal",
                "stiffness",
                "damping",
            ],
        )?;
        let site: i128 = required(&d, "site", i)?
            .extract()
            .map_err(|_| bad("environment", "site must be an integer"))?;
        let site = whole("site", site, 0usize, MAX_FORCE_SENSORS - 1)?;
        let kind: String = required(&d, "kind", i)?
            .extract()
            .map_err(|_| bad("environment", "kind must be 'human' or 'wall'"))?;
        let num = |key: &'static str| -> PyResult<f64> { number(key, &required(&d, key, i)?) };
        let env = match kind.as_str() {
            "human" => {
                let path: Vec<(f64, Bound<'_, PyAny>)> = required(&d, "path", i)?
                    .extract()
                    .map_err(|_| bad("path", "must be a list of (time s, (x, y, z) m)"))?;
                let path = path
                    .iter()
                    .map(|(t, p)| Ok((*t, vector3("path", p)?)))
                    .collect::<PyResult<Vec<_>>>()?;
                let arm = HumanArm {
                    gain: num("gain")?,
                    time_constant: num("time_constant")?,
                    damping_ratio: num("damping_ratio")?,
                };
                Environment::Human(Human::new(arm, &path, plant_dt).map_err(|e| {
                    KernelError(e.renamed(match e.parameter() {
                        "dt" => "plant_dt",
                        p => p,
                    }))
                })?)
            }
            "wall" => Environment::Wall(
                Wall::new(
                    vector3("point", &required(&d, "point", i)?)?,
                    vector3("normal", &required(&d, "normal", i)?)?,
                    num("stiffness")?,
                    num("damping")?,
                )
                .map_err(KernelError)?,
            ),
            _ => {
                return Err(bad(
                    "environment",
                    &format!("kind must be 'human' or 'wall' (got {kind:?})"),
                ))
            }
        };
        out.push((site, env));
    }
    Ok(out)
}

/// A copy of `arm` with the environments at their sites.
fn touched<const N: usize>(
    arm: &Arm<f64, N>,
    environment: &[(usize, Environment<f64>)],
) -> PyResult<Arm<f64, N>> {
    let mut out = *arm;
    for &(site, env) in environment {
        out.set_environment(site, env).map_err(|_| {
            bad(
                "environment",
                &format!("site {site} is not a force site of the arm"),
            )
        })?;
    }
    Ok(out)
}

/// Registers this module's functions and classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_arm, m)?)?;
    m.add_class::<PyJointTrajectory>()?;
    m.add_class::<PySetpoint>()?;
    m.add_class::<crate::faults::PyFault>()?;
    Ok(())
}
