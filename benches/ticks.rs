//! Criterion benchmarks of the kernel's hot paths:
//!
//! * `pid_tick/{f64,f32}`: one `Pid::update` with the seed 000 position gains;
//! * `cascade_tick/{f64,f32}`: one tick of the seed 000 cascade position loop;
//! * `flagship_1s/{f64,f32}`: one simulated second (500 ticks of 2 ms, RK4 at
//!   0.1 ms) of the seed 000 rig with a 3 kg tip ramping 30 -> 40 deg;
//! * `hybrid_tick/{free,contact}/{f64,f32}`: one tick of the seed 000 hybrid
//!   position/force loop (section 5) with its hybrid estimator: in free
//!   motion (position cascade in charge) and pressing on the lower stop
//!   (scheduled force PID in charge);
//! * `impedance_tick/{f64,f32}`: one tick of the seed 000 impedance loop
//!   (section 6, eq. 14) with its hybrid estimator.
//!
//! The per-tick benchmarks feed a closed-loop recording (set-point and
//! sensor readings, cycled) through `black_box`, so the optimiser can
//! neither fold the inputs nor the gains. Their figures include fetching one
//! recorded input per tick. The cascade and PID replay 400 ticks of the
//! flagship scenario; the interaction loops replay their own runs on a
//! 3 kg rig: the hybrid loop 40 -> 50 -> 40 deg at 10 deg/s in free motion
//! (3 s), and 0.8 s of pushing on a lower stop at 61.5 deg after ramping
//! into it from 55 deg at 20 deg/s; the impedance loop its first 0.8 s of
//! that ramp into the stop (approach, impact, contact). Before each interaction bench the loop replays its
//! recording once, and a copy replays it twice more to check that the loop
//! is in the intended mode at every tick.
//!
//! * `arm7_tick/{f64,f32}`: one tick of the seed 003 7-joint decentralised
//!   cascade with gravity feed-forward (`benches/arm7.rs`), replaying its
//!   own closed-loop run;
//! * `arm7_seed003_tick/{f64,f32}`: the same for seed 003's full loop: the
//!   full feed-forward, flatness-based pressure control, the disturbance
//!   observer and the sensorless tool force;
//! * `arm7_1s/{f64,f32}`: one simulated second of the seed 003 arm (2000
//!   ticks of 0.5 ms, RK4 at 0.1 ms).
//!
//! Run: `cargo bench -p pam-core --bench ticks`.

// Host-side bench setup: a configuration the kernel rejects is a bug in
// this file, and failing loudly at start-up is the right response.
#![allow(clippy::expect_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{criterion_main, BatchSize, BenchmarkGroup, Criterion, Throughput};
use pam_core::control::cascade::{CascadeConfig, CascadePositionLoop};
use pam_core::control::hybrid::{HybridConfig, HybridLoop, Mode};
use pam_core::control::impedance::{ImpedanceConfig, ImpedanceLoop};
use pam_core::control::pid::{AntiWindup, DerivativeOn, Pid, PidConfig};
use pam_core::estimate::estimator::{HybridEstimatorConfig, RigModel};
use pam_core::pipeline::{
    Actuation, ControlLoop, Fault, Loop, Measurements, Readings, Saturation, Stage,
};
use pam_core::plant::muscle::Dmsp20;
use pam_core::plant::rig::{PulleyGeometry, RigConfig, RigState};
use pam_core::presets::seed000::Seed000Rig;
use pam_core::real::Finite;
use pam_core::real::DEG_PER_RAD;
use pam_core::sim::sensors::{SensorConfig, Sensors};
use pam_core::sim::setpoint::Reference;
use pam_core::sim::setpoint::Setpoint;
use pam_core::sim::{Layout, Simulator, Trace, DEFAULT_PLANT_DT};
use pam_core::Real;

type Group<'a> = BenchmarkGroup<'a, WallTime>;

/// One tick bench group: 1 s warm-up, 3 s measurement, at f64 and f32.
fn tick_group(
    c: &mut Criterion,
    name: &str,
    f64: fn(&mut Group<'_>, &str),
    f32: fn(&mut Group<'_>, &str),
) {
    let mut group = c.benchmark_group(name);
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    f64(&mut group, "f64");
    f32(&mut group, "f32");
    group.finish();
}

/// Control ticks in one simulated second at Ts = 2 ms.
const TICKS_PER_SECOND: usize = 500;
/// Length of the recorded input sequence the per-tick benchmarks cycle through.
const RECORDED_TICKS: usize = 400;

/// The seed 000 position PID: kp 0.21, ki 1.2, kd 0.04 (deg in, bar out),
/// Ts 2 ms, 10 ms derivative filter on the error, limits +/- 3 bar.
fn seed000_position_pid<T: Real>() -> Pid<T> {
    let config = PidConfig::builder(T::lit(0.002))
        .gains(T::lit(0.21), T::lit(1.2), T::lit(0.04))
        .derivative_filter(T::lit(0.01))
        .derivative_on(DerivativeOn::Error)
        .limits(T::lit(-3.0), T::lit(3.0))
        .anti_windup(AntiWindup::Clamping)
        .build()
        .expect("seed 000 position PID gains are valid");
    Pid::new(config)
}

/// Everything one run of the flagship scenario starts from; all `Copy`, so
/// each benchmark iteration starts from a fresh copy.
#[derive(Copy, Clone)]
struct Flagship<T: Real> {
    sim: Simulator<T, Seed000Rig<T>, Sensors<T>>,
    control: CascadePositionLoop<T>,
    setpoint: Setpoint<T, 1>,
    state: RigState<T>,
}

/// Seed 000 rig with a 3 kg tip at rest at 30 deg (P0 = 3 bar, bumpless
/// preset), set-point ramping to 40 deg at 20 deg/s from t = 0.1 s.
fn flagship<T: Real>() -> Flagship<T> {
    let rig = Seed000Rig::new(RigConfig::seed000(T::lit(3.0)).expect("seed 000 rig config"))
        .expect("seed 000 rig is valid");
    let sensors = Sensors::new(SensorConfig::seed000()).expect("seed 000 sensors are valid");
    let sim = Simulator::new(rig, sensors, T::lit(DEFAULT_PLANT_DT)).expect("plant_dt is valid");
    let cfg = CascadeConfig::<T>::seed000();
    let mut control = cfg.build().expect("seed 000 cascade is valid");
    let start = T::lit(30f64.to_radians());
    let (state, dp) = sim
        .plant()
        .equilibrium(start, T::lit(3e5))
        .expect("30 deg is reachable with a 3 kg tip");
    control
        .preset_pressure_difference(dp)
        .expect("equilibrium dP is finite");
    let setpoint = Setpoint::new(start, cfg.ts)
        .and_then(|s| s.with_slope(T::lit(20f64.to_radians())))
        .and_then(|s| s.then_at(T::lit(0.1), T::lit(40f64.to_radians())))
        .expect("ramp set-point is valid");
    Flagship {
        sim,
        control,
        setpoint,
        state,
    }
}

/// One tick's inputs as the controller saw them in a closed-loop run.
type TickInputs<T> = (T, Measurements<T>);

include!("logging.rs");

/// Runs the flagship scenario for `RECORDED_TICKS` ticks, recording what
/// the controller read (set-point, quantised angle, noisy pressures).
fn record_inputs<T: Real>() -> Vec<TickInputs<T>> {
    let Flagship {
        sim,
        mut control,
        setpoint,
        state,
    } = flagship::<T>();
    record_run(sim.plant(), &mut control, setpoint, state, RECORDED_TICKS)
}

/// Runs `control` in the simulator against `rig` from `state` for `ticks`
/// ticks, recording what the controller read.
fn record_run<T: Real, L, const N: usize>(
    rig: &Seed000Rig<T>,
    control: &mut L,
    mut setpoint: Setpoint<T, N>,
    mut state: RigState<T>,
    ticks: usize,
) -> Vec<TickInputs<T>>
where
    L: Loop<T, Setpoint = T, Measurements = Measurements<T>, Command = Actuation<T>>,
{
    let sensors = Sensors::new(SensorConfig::seed000()).expect("seed 000 sensors are valid");
    let mut sim =
        Simulator::new(*rig, sensors, T::lit(DEFAULT_PLANT_DT)).expect("plant_dt is valid");
    let mut logging = Logging::new(control, ticks);
    let mut buffers = TraceBuffer::new(&sim, &logging, &setpoint, ticks);
    sim.run(
        &mut logging,
        &mut setpoint,
        &mut state,
        &mut buffers.trace(),
        ticks,
    )
    .expect("recording run is consistent");
    assert!(logging.fault().is_none(), "recording run faulted");
    logging.log
}

/// A caller-owned trace buffer, allocated once.
struct TraceBuffer<T> {
    data: Vec<T>,
    layout: Layout,
}

impl<T: Real> TraceBuffer<T> {
    fn new<L, R>(
        sim: &Simulator<T, Seed000Rig<T>, Sensors<T>>,
        control: &L,
        setpoint: &R,
        ticks: usize,
    ) -> Self
    where
        L: Loop<T, Measurements = Measurements<T>, Command = Actuation<T>>,
        R: Reference<T>,
    {
        let layout = sim.layout(control, setpoint);
        Self {
            data: vec![T::zero(); layout.width() * ticks],
            layout,
        }
    }

    fn trace(&mut self) -> Trace<'_, T> {
        Trace::new(&mut self.data, self.layout, 1).expect("the buffer fits the layout")
    }
}

/// Simulates one second from a fresh copy of `start`; returns the final
/// true angle (rad).
fn simulate_one_second<T: Real>(mut run: Flagship<T>, buffer: &mut TraceBuffer<T>) -> T {
    run.sim
        .run(
            &mut run.control,
            &mut run.setpoint,
            &mut run.state,
            &mut buffer.trace(),
            TICKS_PER_SECOND,
        )
        .expect("flagship run is consistent");
    run.state.x // the angle
}

fn pid_tick(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str) {
        let deg = T::lit(DEG_PER_RAD);
        let inputs: Vec<(T, T)> = record_inputs::<T>()
            .iter()
            .map(|(r, m)| (*r * deg, m.angle * deg))
            .collect();
        let mut pid = black_box(seed000_position_pid::<T>());
        let mut next = inputs.iter().copied().cycle();
        group.bench_function(name, |b| {
            b.iter(|| match next.next() {
                Some((r, y)) => pid.update(black_box(r), black_box(y)),
                None => T::zero(),
            })
        });
    }
    tick_group(c, "pid_tick", bench::<f64>, bench::<f32>);
}

fn cascade_tick(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str) {
        let inputs = record_inputs::<T>();
        let mut control = black_box(replayable(
            CascadeConfig::<T>::seed000()
                .build()
                .expect("seed 000 cascade is valid"),
        ));
        let mut next = inputs.iter().copied().cycle();
        group.bench_function(name, |b| {
            b.iter(|| {
                next.next()
                    .map(|(r, m)| control.tick(black_box(r), black_box(&m)))
            })
        });
        assert!(control.fault().is_none(), "cascade_tick/{name} faulted");
    }
    tick_group(c, "cascade_tick", bench::<f64>, bench::<f32>);
}

fn flagship_1s(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str) {
        let start = flagship::<T>();
        let mut buffers = TraceBuffer::new(
            &start.sim,
            &start.control,
            &start.setpoint,
            TICKS_PER_SECOND,
        );
        // Sanity check outside the measurement: the ramp ends at 0.6 s, so
        // after 1 s the arm is close to 40 deg.
        let end_deg = simulate_one_second(start, &mut buffers)
            .as_f64()
            .to_degrees();
        assert!(
            (end_deg - 40.0).abs() < 1.0,
            "flagship_1s/{name}: angle {end_deg} deg at 1 s"
        );
        group.bench_function(name, |b| {
            b.iter_batched(
                || black_box(start),
                |run| simulate_one_second(run, &mut buffers),
                BatchSize::SmallInput,
            )
        });
    }
    let mut group = c.benchmark_group("flagship_1s");
    group
        .sample_size(30)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .throughput(Throughput::Elements(TICKS_PER_SECOND as u64));
    bench::<f64>(&mut group, "f64");
    bench::<f32>(&mut group, "f32");
    group.finish();
}

/// The estimator's model of the seed 000 rig with the 3 kg tip it carries.
type Model<T> = RigModel<T, Dmsp20<T>, PulleyGeometry<T>>;
type Hybrid<T> = HybridLoop<T, Dmsp20<T>, PulleyGeometry<T>>;
type Impedance<T> = ImpedanceLoop<T, Dmsp20<T>, PulleyGeometry<T>>;

/// Tip mass of the interaction benches (kg), known to the estimator.
const INTERACTION_TIP_MASS: f64 = 3.0;
/// Lower stop of the contact scenarios (deg): seed 000 Fig. 9's obstacle.
const BLOCKED_STOP_DEG: f64 = 61.5;

fn estimator_model<T: Real>() -> Model<T> {
    RigModel::seed000(T::lit(INTERACTION_TIP_MASS)).expect("seed 000 estimator model is valid")
}

/// A one-joint loop with [`replay_limits`] (`benches/arm7.rs`).
fn replayable<T: Real, S: Stage<T>>(control: ControlLoop<T, S>) -> ControlLoop<T, S>
where
    S::Out: Finite + Saturation,
{
    control
        .with_measurement_limits(replay_limits())
        .expect("the replay limits are valid")
}

fn seed000_hybrid<T: Real>() -> Hybrid<T> {
    HybridConfig::seed000(HybridEstimatorConfig::seed000(estimator_model()))
        .and_then(|c| c.build())
        .expect("seed 000 hybrid loop is valid")
}

fn seed000_impedance<T: Real>() -> Impedance<T> {
    ImpedanceConfig::seed000(HybridEstimatorConfig::seed000(estimator_model()))
        .build()
        .expect("seed 000 impedance loop is valid")
}

/// The 3 kg seed 000 rig, optionally with the lower stop at `lower_deg`.
fn interaction_rig<T: Real>(lower_deg: Option<f64>) -> Seed000Rig<T> {
    let mut cfg = RigConfig::seed000(T::lit(INTERACTION_TIP_MASS)).expect("seed 000 rig config");
    if let Some(deg) = lower_deg {
        cfg.stops.lower = T::lit(deg.to_radians());
    }
    Seed000Rig::new(cfg).expect("interaction rig is valid")
}

/// From rest at `start_deg`, slope-limited steps `(time s, target deg)` at
/// `slope_deg_s`; the rest state and its pressure difference (Pa).
fn interaction_scenario<T: Real>(
    rig: &Seed000Rig<T>,
    start_deg: f64,
    slope_deg_s: f64,
    steps: &[(f64, f64)],
) -> (Setpoint<T, 4>, RigState<T>, T) {
    let rad = |d: f64| T::lit(d.to_radians());
    let mut setpoint = Setpoint::new(rad(start_deg), T::lit(0.002))
        .and_then(|s| s.with_slope(rad(slope_deg_s)))
        .expect("interaction set-point is valid");
    for &(time, target) in steps {
        setpoint = setpoint
            .then_at(T::lit(time), rad(target))
            .expect("interaction set-point step is valid");
    }
    let (state, dp) = rig
        .equilibrium(rad(start_deg), T::lit(3e5))
        .expect("start angle is reachable");
    (setpoint, state, dp)
}

/// Free motion: 40 -> 50 deg at 0.2 s, back to 40 deg at 1.6 s, at
/// 10 deg/s; 3 s, so the recording ends at rest where it starts and cycles
/// without a jump. (At 20 deg/s the differentiator's lag alone pushes the
/// contact observer's residual past its 15 N threshold at the start of a
/// ramp, and the loop would run the force PID in free air for 58 ms.)
fn record_hybrid_free<T: Real>() -> Vec<TickInputs<T>> {
    let rig = interaction_rig::<T>(None);
    let (setpoint, state, dp) = interaction_scenario(&rig, 40.0, 10.0, &[(0.2, 50.0), (1.6, 40.0)]);
    let mut control = seed000_hybrid::<T>();
    control
        .preset_pressure_difference(dp)
        .expect("equilibrium dP is finite");
    record_run(&rig, &mut control, setpoint, state, 1500)
}

/// Ramps from 55 deg toward 64 deg into the stop at 61.5 deg; returns
/// `window` ticks of the run from `skip` on.
fn record_blocked<T: Real, L>(
    mut control: L,
    preset: impl Fn(&mut L, T),
    skip: usize,
    window: usize,
) -> Vec<TickInputs<T>>
where
    L: Loop<T, Setpoint = T, Measurements = Measurements<T>, Command = Actuation<T>>,
{
    let rig = interaction_rig::<T>(Some(BLOCKED_STOP_DEG));
    let (setpoint, state, dp) = interaction_scenario(&rig, 55.0, 20.0, &[(0.0, 64.0)]);
    preset(&mut control, dp);
    let mut out = record_run(&rig, &mut control, setpoint, state, skip + window);
    out.drain(..skip);
    out
}

/// Benches one tick of `control` replaying `inputs` cycled, after one
/// replay to warm it up and a check on a copy that `in_mode` holds at every
/// tick of two more.
fn bench_replay<T: Real, L: Loop<T, Setpoint = T, Measurements = Measurements<T>> + Copy>(
    group: &mut Group<'_>,
    name: &str,
    mut control: L,
    inputs: &[TickInputs<T>],
    in_mode: impl Fn(&L) -> bool,
) {
    for x in inputs {
        control.tick(x.0, &x.1);
    }
    let mut probe = control;
    for (k, x) in inputs.iter().chain(inputs).enumerate() {
        probe.tick(x.0, &x.1);
        assert!(in_mode(&probe), "{name}: wrong mode at replayed tick {k}");
    }
    let mut control = black_box(control);
    let mut next = inputs.iter().copied().cycle();
    group.bench_function(name, |b| {
        b.iter(|| {
            next.next()
                .map(|(r, m)| control.tick(black_box(r), black_box(&m)))
        })
    });
    assert!(control.fault().is_none(), "{name} faulted");
    assert!(in_mode(&control), "{name}: wrong mode after the bench");
}

fn hybrid_tick(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str) {
        let free = record_hybrid_free::<T>();
        bench_replay(
            group,
            &format!("free/{name}"),
            replayable(seed000_hybrid::<T>()),
            &free,
            |l| l.supervisor().mode() == Mode::Position,
        );
        // 0.8 s of pushing on the stop, from 1 s (the impact is at 0.36 s).
        let blocked = record_blocked(
            seed000_hybrid::<T>(),
            |l, dp| {
                l.preset_pressure_difference(dp)
                    .expect("equilibrium dP is finite")
            },
            500,
            RECORDED_TICKS,
        );
        bench_replay(
            group,
            &format!("contact/{name}"),
            replayable(seed000_hybrid::<T>()),
            &blocked,
            |l| l.supervisor().mode() == Mode::Force && l.report().contact,
        );
    }
    tick_group(c, "hybrid_tick", bench::<f64>, bench::<f32>);
}

fn impedance_tick(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str) {
        let inputs = record_blocked(
            seed000_impedance::<T>(),
            |l, dp| {
                l.preset_pressure_difference(dp)
                    .expect("equilibrium dP is finite")
            },
            0,
            RECORDED_TICKS,
        );
        bench_replay(
            group,
            name,
            replayable(seed000_impedance::<T>()),
            &inputs,
            |_| true,
        );
    }
    tick_group(c, "impedance_tick", bench::<f64>, bench::<f32>);
}

include!("arm7.rs");

/// Benches one tick of `start`'s loop replaying 0.5 s of its own
/// closed-loop run (the move of joint 2 included).
fn bench_arm7<T: Real>(group: &mut Group<'_>, name: &str, start: Arm7<T>) {
    let inputs = arm7_inputs(&start, 1000);
    let mut control = black_box(arm7_replayable(&start));
    let mut next = inputs.iter().copied().cycle();
    group.bench_function(name, |b| {
        b.iter(|| {
            next.next()
                .map(|(r, m)| control.tick(black_box(r), black_box(&m)))
        })
    });
    assert!(control.fault().is_none(), "{name} faulted");
}

/// One tick of the seed 003 7-joint decentralised cascade with gravity
/// feed-forward, replaying 0.5 s of its own closed-loop run (the move of
/// joint 2 included), f64 and f32.
fn arm7_tick(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str) {
        bench_arm7(group, name, arm7::<T>());
    }
    tick_group(c, "arm7_tick", bench::<f64>, bench::<f32>);
}

/// One tick of seed 003's full loop (the full feed-forward, flatness-based
/// pressure control, the disturbance observer and the sensorless tool
/// force), replaying 0.5 s of its own closed-loop run, f64 and f32.
fn arm7_seed003_tick(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str) {
        bench_arm7(group, name, arm7_seed003::<T>());
    }
    tick_group(c, "arm7_seed003_tick", bench::<f64>, bench::<f32>);
}

/// One simulated second of the seed 003 arm: 2000 ticks of 0.5 ms, five RK4
/// steps of 0.1 ms each, a trace of every 20th tick.
fn arm7_1s(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str) {
        let start = arm7::<T>();
        let mut buffer = arm7_buffer(&start);
        let moved = arm7_second(start, &mut buffer).as_f64().to_degrees();
        assert!(
            (moved - 40.0).abs() < 0.5,
            "arm7_1s/{name}: joint 2 at {moved} deg after 1 s"
        );
        group.bench_function(name, |b| {
            b.iter_batched(
                || black_box(start),
                |run| arm7_second(run, &mut buffer),
                BatchSize::SmallInput,
            )
        });
    }
    let mut group = c.benchmark_group("arm7_1s");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        .throughput(Throughput::Elements(ARM7_TICKS_PER_SECOND as u64));
    bench::<f64>(&mut group, "f64");
    bench::<f32>(&mut group, "f32");
    group.finish();
}

/// The benchmark groups in run order; in a private module, so criterion's
/// generated `pub fn` needs no doc comment.
mod suite {
    use super::{
        arm7_1s, arm7_seed003_tick, arm7_tick, cascade_tick, flagship_1s, hybrid_tick,
        impedance_tick, pid_tick,
    };
    criterion::criterion_group!(
        benches,
        pid_tick,
        cascade_tick,
        flagship_1s,
        hybrid_tick,
        impedance_tick,
        arm7_tick,
        arm7_seed003_tick,
        arm7_1s
    );
}

criterion_main!(suite::benches);
