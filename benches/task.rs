//! Criterion benchmarks of seed 004's task-space ticks on its EXO-UL7
//! (`benches/task7.rs`), each replaying 1 s of its recording:
//!
//! * `task_pid7_tick/{f64,f32}`: one tick of the task-space PID loop
//!   (`TaskPidStage<T, 7>` behind the gate: forward kinematics, the task
//!   Jacobian and its augmented row, seven PIDs, `J^T u_x`, the RNEA's
//!   gravity torques);
//! * `admittance7_tick/{f64,f32}`: one tick of seed 004's front end
//!   (`PidAdmittanceStage<T, 7>`: three sensors turned into their frames
//!   and fused at the measured angles, six PID admittance rows, the
//!   planned pose moved by the offsets);
//! * `admittance_loop7_tick/{f64,f32}`: one tick of the whole
//!   `PidAdmittanceLoop<T, 7>` (the front end, then the task-space PID,
//!   behind the gate).
//!
//! Run: `cargo bench -p pam-core --bench task`. Instruction counts: `make
//! instructions` (rows `task_pid7_*`, `admittance7_*`, `admittance_loop7_*`).

// Host-side bench setup: a configuration the kernel rejects is a bug in
// this file, and failing loudly at start-up is the right response.
#![allow(clippy::expect_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{criterion_main, BenchmarkGroup, Criterion};
use pam_core::pipeline::{Fault, Loop, Readings, Stage};
use pam_core::Real;

include!("logging.rs");
include!("task7.rs");

type Group<'a> = BenchmarkGroup<'a, WallTime>;

/// The recording's length: 1 s at 1 ms.
const TICKS: usize = 1000;

/// One group at f64 and f32: 1 s warm-up, 3 s measurement.
fn group(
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

fn task_pid7_tick(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str) {
        let inputs = task7_inputs::<T>(TICKS);
        let mut control = black_box(task7_loop::<T>());
        let mut next = inputs.iter().copied().cycle();
        group.bench_function(name, |b| {
            b.iter(|| {
                next.next()
                    .map(|(r, m)| control.tick(black_box(r), black_box(&m)))
            })
        });
        assert!(control.fault().is_none(), "task_pid7/{name} faulted");
    }
    group(c, "task_pid7_tick", bench::<f64>, bench::<f32>);
}

fn admittance7_tick(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str) {
        let inputs = admittance7_inputs::<T>(TICKS);
        let mut front = black_box(admittance7_stage::<T>());
        let mut next = inputs.iter().copied().cycle();
        group.bench_function(name, |b| {
            b.iter(|| {
                next.next()
                    .map(|(p, m)| front.step(black_box(p), black_box(&m)))
            })
        });
    }
    group(c, "admittance7_tick", bench::<f64>, bench::<f32>);
}

fn admittance_loop7_tick(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str) {
        let inputs = admittance7_inputs::<T>(TICKS);
        let mut control = black_box(admittance7_loop::<T>());
        let mut next = inputs.iter().copied().cycle();
        group.bench_function(name, |b| {
            b.iter(|| {
                next.next()
                    .map(|(p, m)| control.tick(black_box(p), black_box(&m)))
            })
        });
        assert!(control.fault().is_none(), "admittance_loop7/{name} faulted");
    }
    group(c, "admittance_loop7_tick", bench::<f64>, bench::<f32>);
}

/// The benchmark groups; in a private module, so criterion's generated
/// `pub fn` needs no doc comment.
mod suite {
    use super::{admittance7_tick, admittance_loop7_tick, task_pid7_tick};
    criterion::criterion_group!(
        benches,
        task_pid7_tick,
        admittance7_tick,
        admittance_loop7_tick
    );
}
criterion_main!(suite::benches);
