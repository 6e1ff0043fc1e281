//! Calls of the seed 000 and seed 002 control ticks, and of their floor
//! programs (`floors/`), for instruction counting (`benches/instructions.py`,
//! `make instructions`): `tick_calls ROW N` runs `N` ticks (samples,
//! seconds) of one row; the script counts `N` and `2 N` under callgrind and
//! takes the difference, so start-up, recording and warm-up cancel.
//!
//! Rows (each `_f64` and `_f32`): `cascade` (seed 000 cascade replaying
//! 400 ticks of the flagship), `hybrid_free` and `hybrid_contact` (the
//! hybrid loop in free motion, and pushing on the lower stop after the
//! impact), `impedance` (ramping into the stop: approach, impact,
//! contact), the same with `floor_` in front for the floor programs
//! and with `gate_` in front for the safety gate alone (a `ControlLoop`
//! whose one stage gives back the commands the loop gave on the same
//! replay, so that the gate sees the loop's own readings and commands);
//! `adaptive_high` and `adaptive_min` (one sample of seed 002's adaptive
//! loop, high- and minimum-order design, every sample redesigning),
//! `redesign` (one high-order `RstLaw::from_design` alone, from the models
//! the recorded run estimated) and `flagship_second` (one simulated
//! second of seed 000 Fig. 8 with the cascade, RK4 at 0.1 ms; `_hysteresis`
//! with the muscles' hysteresis, `_dp5` by Dormand-Prince 5(4) at the
//! default tolerance, `_dp5_rk4_accuracy` at the loosest tolerance whose
//! errors all beat RK4's); on seed 004's EXO-UL7, `task_pid7` (one tick
//! of the task-space PID loop), `admittance7` (one tick of seed 004's front
//! end, `PidAdmittanceStage`: three sensors fused, six PID admittance rows,
//! the reference) and `admittance_loop7` (one tick of the whole
//! `PidAdmittanceLoop`: the front end and the task PID behind the gate),
//! each replaying 1 s of its recording (`benches/task7.rs`). The replays are the criterion benches' own
//! (`benches/seed000_runs.rs`, `benches/seed002_runs.rs`); each checks the
//! loop's mode on a copy before counting and its fault status after.
//!
//! `tick_calls check` runs each floor beside its kernel loop on the same
//! inputs (from fresh, through three replays) and prints the largest
//! difference of their valve commands (V) per row as JSON.

// Host-side measurement program: a bad argument or set-up is a bug here.
#![allow(clippy::expect_used)]

mod floors;

use std::hint::black_box;
use std::process::ExitCode;

use floors::{CascadeFloor, HybridFloor, ImpedanceFloor};
use pam_core::control::cascade::CascadeConfig;
use pam_core::control::hybrid::Mode;
use pam_core::control::rst::{DesignOrder, RstLaw};
use pam_core::linear::poly::Poly;
use pam_core::pipeline::{Actuation, ControlLoop, Fault, Loop, Measurements, Readings, Stage};
use pam_core::presets::seed002::SEED002_TD;
use pam_core::sim::DEFAULT_TOLERANCE;
use pam_core::Real;

include!("../../../benches/logging.rs");
include!("../../../benches/seed000_runs.rs");
include!("../../../benches/seed002_runs.rs");
include!("../../../benches/task7.rs");

/// The loosest Dormand-Prince tolerance measured at which the flagship's
/// and the collision's errors against a 1 us reference are all below RK4's
/// at 0.1 ms (`docs/performance-sim.md`): the "same accuracy".
const RK4_ACCURACY_TOLERANCE: f64 = 1e-9;

/// A floor program: one tick, the valve commands (V).
trait Floor<T>: Copy {
    fn tick(&mut self, setpoint: T, meas: &Measurements<T>) -> [T; 2];
}

impl<T: Real> Floor<T> for CascadeFloor<T> {
    fn tick(&mut self, setpoint: T, meas: &Measurements<T>) -> [T; 2] {
        CascadeFloor::tick(self, setpoint, meas)
    }
}
impl<T: Real> Floor<T> for HybridFloor<T> {
    fn tick(&mut self, setpoint: T, meas: &Measurements<T>) -> [T; 2] {
        HybridFloor::tick(self, setpoint, meas)
    }
}
impl<T: Real> Floor<T> for ImpedanceFloor<T> {
    fn tick(&mut self, setpoint: T, meas: &Measurements<T>) -> [T; 2] {
        ImpedanceFloor::tick(self, setpoint, meas)
    }
}

/// A stage giving back, tick by tick, the commands a loop gave on a
/// replay: a gate around it does the checks of that loop's ticks (its
/// own cost, a copy and a counter, is about 10 instructions).
#[derive(Copy, Clone, Debug)]
struct Replayed<T: 'static> {
    commands: &'static [Actuation<T>],
    next: usize,
}

impl<T: Real> Stage<T> for Replayed<T> {
    type In = T;
    type Out = Actuation<T>;
    fn step(&mut self, _setpoint: T, _meas: &Measurements<T>) -> Actuation<T> {
        let out = self.commands.get(self.next).copied();
        self.next += 1;
        if self.next == self.commands.len() {
            self.next = 0;
        }
        out.expect("a replayed command")
    }
    fn reset(&mut self) {
        self.next = 0;
    }
}

/// One seed 000 scenario: its recording, its loop, the floor of its tick
/// and the mode the loop must be in at every replayed tick.
struct Scenario<T: Real, L, F> {
    inputs: Vec<TickInputs<T>>,
    control: L,
    floor: F,
    in_mode: fn(&L) -> bool,
}

type Cascade<T> = pam_core::control::cascade::CascadePositionLoop<T>;

fn cascade<T: Real>() -> Scenario<T, Cascade<T>, CascadeFloor<T>> {
    Scenario {
        inputs: record_inputs::<T>(),
        control: replayable(
            CascadeConfig::<T>::seed000()
                .build()
                .expect("seed 000 cascade"),
        ),
        floor: CascadeFloor::seed000(),
        in_mode: |_| true,
    }
}

fn hybrid_free<T: Real>() -> Scenario<T, Hybrid<T>, HybridFloor<T>> {
    Scenario {
        inputs: record_hybrid_free::<T>(),
        control: replayable(seed000_hybrid::<T>()),
        floor: HybridFloor::seed000(),
        in_mode: |l| l.supervisor().mode() == Mode::Position,
    }
}

/// 0.8 s of pushing on the stop, from 1 s (the impact is at 0.36 s).
fn hybrid_contact<T: Real>() -> Scenario<T, Hybrid<T>, HybridFloor<T>> {
    let preset = |l: &mut Hybrid<T>, dp| l.preset_pressure_difference(dp).expect("finite dP");
    Scenario {
        inputs: record_blocked(seed000_hybrid::<T>(), preset, 500, RECORDED_TICKS),
        control: replayable(seed000_hybrid::<T>()),
        floor: HybridFloor::seed000(),
        in_mode: |l| l.supervisor().mode() == Mode::Force && l.report().contact,
    }
}

/// The first 0.8 s of the ramp into the stop (approach, impact, contact).
fn impedance<T: Real>() -> Scenario<T, Impedance<T>, ImpedanceFloor<T>> {
    let preset = |l: &mut Impedance<T>, dp| l.preset_pressure_difference(dp).expect("finite dP");
    Scenario {
        inputs: record_blocked(seed000_impedance::<T>(), preset, 0, RECORDED_TICKS),
        control: replayable(seed000_impedance::<T>()),
        floor: ImpedanceFloor::seed000(),
        in_mode: |_| true,
    }
}

impl<T, L, F> Scenario<T, L, F>
where
    T: Real,
    L: Loop<T, Setpoint = T, Measurements = Measurements<T>, Command = Actuation<T>> + Copy,
    F: Floor<T>,
{
    /// The loop after one replay, checked on a copy to stay in its mode
    /// through two more.
    fn warm(&self) -> L {
        let mut control = self.control;
        for (r, m) in &self.inputs {
            control.tick(*r, m);
        }
        let mut probe = control;
        for (k, (r, m)) in self.inputs.iter().chain(&self.inputs).enumerate() {
            probe.tick(*r, m);
            assert!((self.in_mode)(&probe), "wrong mode at replayed tick {k}");
        }
        control
    }

    /// `n` ticks of the loop after the warm-up; a checksum of the commands.
    fn count(&self, n: usize) -> f64 {
        let mut control = black_box(self.warm());
        let mut sum = 0.0;
        for (r, m) in self.inputs.iter().cycle().take(n) {
            let out = control.tick(black_box(*r), black_box(m));
            sum += (out.valve.up + out.valve.down).as_f64();
        }
        assert_eq!(control.fault(), None, "the replayed loop faulted");
        assert!((self.in_mode)(&control), "wrong mode after the count");
        black_box(sum)
    }

    /// `n` ticks of the safety gate alone: a `ControlLoop` around
    /// [`Replayed`] commands of the warmed loop, itself warmed by one
    /// replay (the loop's row minus this one is what its stages cost).
    fn count_gate(&self, n: usize) -> f64 {
        let mut control = self.warm();
        let commands: Vec<Actuation<T>> = self
            .inputs
            .iter()
            .map(|(r, m)| control.tick(*r, m))
            .collect();
        let stage = Replayed {
            commands: commands.leak(),
            next: 0,
        };
        let safe = stage.commands.first().copied().expect("a recording");
        let mut gate = replayable(
            ControlLoop::new(stage, control.sample_time(), safe).expect("a finite safe command"),
        );
        for (r, m) in &self.inputs {
            gate.tick(*r, m);
        }
        let mut gate = black_box(gate);
        let mut sum = 0.0;
        for (r, m) in self.inputs.iter().cycle().take(n) {
            let out = gate.tick(black_box(*r), black_box(m));
            sum += (out.valve.up + out.valve.down).as_f64();
        }
        assert_eq!(
            gate.fault(),
            None,
            "the gate faulted on the loop's own commands"
        );
        black_box(sum)
    }

    /// `n` ticks of the floor after the same warm-up replay.
    fn count_floor(&self, n: usize) -> f64 {
        let mut floor = self.floor;
        for (r, m) in &self.inputs {
            floor.tick(*r, m);
        }
        let mut floor = black_box(floor);
        let mut sum = 0.0;
        for (r, m) in self.inputs.iter().cycle().take(n) {
            let [up, down] = floor.tick(black_box(*r), black_box(m));
            sum += (up + down).as_f64();
        }
        black_box(sum)
    }

    /// The largest difference (V) of the floor's valve commands from the
    /// loop's over three replays from fresh.
    fn floor_error(&self) -> f64 {
        let (mut control, mut floor) = (self.control, self.floor);
        let mut worst: f64 = 0.0;
        for (r, m) in self.inputs.iter().cycle().take(3 * self.inputs.len()) {
            let out = control.tick(*r, m);
            let [up, down] = floor.tick(*r, m);
            worst = worst
                .max((out.valve.up - up).abs().as_f64())
                .max((out.valve.down - down).abs().as_f64());
        }
        assert_eq!(control.fault(), None, "the checked loop faulted");
        worst
    }
}

/// `n` samples of seed 002's adaptive loop replaying its recorded run,
/// every sample redesigning.
fn adaptive<T: Real>(order: DesignOrder, n: usize) -> f64 {
    let inputs: Vec<(T, T)> = record()
        .iter()
        .map(|s| (T::lit(s.r), T::lit(s.y)))
        .collect();
    let mut control = black_box(seed002_loop::<T>(order));
    control.preset(T::lit(0.7)).expect("finite duty");
    let mut sum = 0.0;
    for (r, y) in inputs.iter().cycle().take(n) {
        sum += control.step(black_box(*r), black_box(*y)).as_f64();
    }
    assert!(sum.is_finite(), "the adaptive loop gave a non-finite duty");
    let c = control.counters();
    assert!(
        c.redesigns as f64 > 0.95 * c.steps as f64,
        "only {} of {} samples redesigned",
        c.redesigns,
        c.steps
    );
    black_box(sum)
}

/// `n` high-order designs from the models the recorded adaptive run
/// estimated, cycled; a checksum of the reference gains.
fn redesigns<T: Real>(n: usize) -> f64 {
    let td = Poly::<T, 12>::from_slice(&SEED002_TD.map(T::lit)).expect("Td");
    let models: Vec<(Poly<T, 12>, Poly<T, 12>)> = record()
        .iter()
        .map(|s| {
            let [a1, a2, a3] = s.a.map(T::lit);
            let [b0, b1, b2] = s.b.map(T::lit);
            let a = Poly::from_slice(&[T::one(), a1, a2, a3]).expect("A");
            let b = Poly::from_slice(&[T::zero(), T::zero(), T::zero(), b0, b1, b2]).expect("B");
            (a, b)
        })
        .collect();
    let order = DesignOrder::High { np: 2 };
    let mut sum = 0.0;
    for (a, b) in models.iter().cycle().take(n) {
        let law =
            RstLaw::from_design(black_box(a), black_box(b), &td, order, true).expect("design");
        sum += law.reference_gain().as_f64();
    }
    black_box(sum)
}

/// `n` simulated seconds of the flagship, each from the same start, with
/// hysteresis or not, by RK4 at the default step or error-controlled at
/// `tolerance`.
fn flagship_seconds<T: Real>(n: usize, hysteresis: bool, tolerance: Option<f64>) -> f64 {
    let start = flagship_with::<T>(hysteresis, tolerance);
    let mut buffer = TraceBuffer::new(
        &start.sim,
        &start.control,
        &start.setpoint,
        TICKS_PER_SECOND,
    );
    let mut sum = 0.0;
    for _ in 0..n {
        sum += simulate_one_second(black_box(start), &mut buffer).as_f64();
    }
    black_box(sum)
}

/// `n` ticks of the task-space PID loop replaying its 1 s recording; a
/// checksum of the torques.
fn task_pid7<T: Real>(n: usize) -> f64 {
    let inputs = task7_inputs::<T>(1000);
    let mut control = black_box(task7_loop::<T>());
    let mut sum = 0.0;
    for (r, m) in inputs.iter().cycle().take(n) {
        sum += control
            .tick(black_box(*r), black_box(m))
            .motor_torque
            .sum()
            .as_f64();
    }
    assert_eq!(control.fault(), None, "the replayed loop faulted");
    assert!(!control.stages().holding(), "the replayed loop held");
    black_box(sum)
}

/// `n` ticks of seed 004's front end replaying the admittance loop's 1 s
/// recording; a checksum of the references.
fn admittance7<T: Real>(n: usize) -> f64 {
    let inputs = admittance7_inputs::<T>(1000);
    let mut front = black_box(admittance7_stage::<T>());
    let mut sum = 0.0;
    for (p, m) in inputs.iter().cycle().take(n) {
        sum += front.step(black_box(*p), black_box(m)).sum().as_f64();
    }
    assert!(sum.is_finite(), "the front end gave a non-finite reference");
    black_box(sum)
}

/// `n` ticks of the whole admittance loop replaying the same recording; a
/// checksum of the torques.
fn admittance_loop7<T: Real>(n: usize) -> f64 {
    let inputs = admittance7_inputs::<T>(1000);
    let mut control = black_box(admittance7_loop::<T>());
    let mut sum = 0.0;
    for (p, m) in inputs.iter().cycle().take(n) {
        sum += control
            .tick(black_box(*p), black_box(m))
            .motor_torque
            .sum()
            .as_f64();
    }
    assert_eq!(control.fault(), None, "the replayed loop faulted");
    assert!(
        !control.stages().second().holding(),
        "the replayed loop held"
    );
    black_box(sum)
}

/// Row `name` at precision `T`, `n` times.
fn row<T: Real>(name: &str, n: usize) -> Option<f64> {
    Some(match name {
        "cascade" => cascade::<T>().count(n),
        "floor_cascade" => cascade::<T>().count_floor(n),
        "gate_cascade" => cascade::<T>().count_gate(n),
        "hybrid_free" => hybrid_free::<T>().count(n),
        "floor_hybrid_free" => hybrid_free::<T>().count_floor(n),
        "gate_hybrid_free" => hybrid_free::<T>().count_gate(n),
        "hybrid_contact" => hybrid_contact::<T>().count(n),
        "floor_hybrid_contact" => hybrid_contact::<T>().count_floor(n),
        "gate_hybrid_contact" => hybrid_contact::<T>().count_gate(n),
        "impedance" => impedance::<T>().count(n),
        "floor_impedance" => impedance::<T>().count_floor(n),
        "gate_impedance" => impedance::<T>().count_gate(n),
        "adaptive_high" => adaptive::<T>(DesignOrder::High { np: 2 }, n),
        "adaptive_min" => adaptive::<T>(DesignOrder::Minimum, n),
        "redesign" => redesigns::<T>(n),
        "flagship_second" => flagship_seconds::<T>(n, false, None),
        "flagship_second_hysteresis" => flagship_seconds::<T>(n, true, None),
        "flagship_second_dp5" => flagship_seconds::<T>(n, false, Some(DEFAULT_TOLERANCE)),
        "flagship_second_dp5_hysteresis" => flagship_seconds::<T>(n, true, Some(DEFAULT_TOLERANCE)),
        "flagship_second_dp5_rk4_accuracy" => {
            flagship_seconds::<T>(n, false, Some(RK4_ACCURACY_TOLERANCE))
        }
        "task_pid7" => task_pid7::<T>(n),
        "admittance7" => admittance7::<T>(n),
        "admittance_loop7" => admittance_loop7::<T>(n),
        _ => return None,
    })
}

/// Every floor's largest command difference from its loop, at `suffix`'s precision.
fn check<T: Real>(suffix: &str) -> Vec<String> {
    [
        ("cascade", cascade::<T>().floor_error()),
        ("hybrid_free", hybrid_free::<T>().floor_error()),
        ("hybrid_contact", hybrid_contact::<T>().floor_error()),
        ("impedance", impedance::<T>().floor_error()),
    ]
    .iter()
    .map(|(name, err)| format!("\"{name}_{suffix}\": {err:e}"))
    .collect()
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let n = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let arg = args.get(1).map(String::as_str).unwrap_or("");
    if arg == "check" {
        let mut rows = check::<f64>("f64");
        rows.extend(check::<f32>("f32"));
        println!("{{{}}}", rows.join(", "));
        return ExitCode::SUCCESS;
    }
    let sum = if let Some(name) = arg.strip_suffix("_f64") {
        row::<f64>(name, n)
    } else if let Some(name) = arg.strip_suffix("_f32") {
        row::<f32>(name, n)
    } else {
        None
    };
    match sum {
        Some(s) => {
            println!("checksum {s:e}");
            ExitCode::SUCCESS
        }
        None => {
            eprintln!("usage: tick_calls ROW_f64|ROW_f32 N | check (rows: see the module docs)");
            ExitCode::FAILURE
        }
    }
}
