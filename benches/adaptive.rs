//! Criterion benchmarks of seed 002's adaptive pole-placement loop:
//!
//! * `adaptive_sample/{f64,f32}`: one [`AdaptivePolePlacement::step`] of the
//!   seed 002 configuration (high-order design, `np = 2`): read, RST
//!   command, RLS update (UD, 7 parameters), safeguards, Diophantine
//!   redesign (9-unknown Sylvester LU plus the `np = 2` least squares) and
//!   law swap. Seed 002's 486/50 MHz took about 5 ms for steps 3-4 (model
//!   update and redesign) and 100 us for steps 1-2.
//! * `adaptive_sample_min_order/{f64,f32}`: the same with the minimum-order
//!   design (no least-squares step).
//! * `redesign/{f64,f32}`: `RstLaw::from_design` alone (high-order, `np = 2`)
//!   on a sequence of estimated models.
//! * `rst_step/{f64,f32}`: the RST control law alone (steps 1-2).
//!
//! The inputs are a recorded closed-loop run of the loop on seed 002's
//! Table 3 model (0.1 Hz square wave 0.7 <-> 1.3 V, 0.2 mV equation noise),
//! cycled through `black_box`. The excitation freeze is disabled
//! (`min_excitation = 0`) so that every sample updates the model and
//! redesigns: the figures are the full cost of steps 1-4. The benchmark
//! checks, outside the measurement, that the recorded run tracked and that
//! (nearly) every benchmarked sample redesigned.
//!
//! Run: `cargo bench -p pam-core --bench adaptive`.

// Host-side bench setup: a configuration the kernel rejects is a bug in
// this file, and failing loudly at start-up is the right response.
#![allow(clippy::expect_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{criterion_main, BenchmarkGroup, Criterion};
use pam_core::control::rst::{DesignOrder, RstConfig, RstController, RstLaw};
use pam_core::linear::poly::Poly;
use pam_core::presets::seed002::{SEED002_A, SEED002_B, SEED002_TD};
use pam_core::Real;

type Group<'a> = BenchmarkGroup<'a, WallTime>;

/// Benchmarked samples below which the share of redesigns is not judged.
const MIN_STEPS_TO_JUDGE: u64 = 100;

include!("seed002_runs.rs");

fn adaptive_sample(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str, order: DesignOrder, rec: &[Sample]) {
        let inputs: Vec<(T, T)> = rec.iter().map(|s| (T::lit(s.r), T::lit(s.y))).collect();
        let mut control = black_box(seed002_loop::<T>(order));
        control.preset(T::lit(0.7)).expect("finite duty");
        let mut next = inputs.iter().copied().cycle();
        group.bench_function(name, |b| {
            b.iter(|| match next.next() {
                Some((r, y)) => control.step(black_box(r), black_box(y)),
                None => T::zero(),
            })
        });
        let n = control.counters();
        if n.steps == 0 {
            return; // filtered out on the command line: nothing ran to check
        }
        let share = n.redesigns as f64 / n.steps as f64;
        println!(
            "{name}: {} steps, {:.1} % redesigned, {} refused",
            n.steps,
            100.0 * share,
            n.refused
        );
        // `--test` (and `cargo test --benches`) runs a routine once: the
        // first samples after the preset prime the estimator and do not
        // redesign, so a share is only judged over a real run.
        if n.steps < MIN_STEPS_TO_JUDGE {
            println!("{name}: fewer than {MIN_STEPS_TO_JUDGE} steps, the share is not checked");
            return;
        }
        assert!(
            share > 0.95,
            "{name}: only {share} of the samples redesigned"
        );
    }
    let rec = record();
    let mut group = c.benchmark_group("adaptive_sample");
    group
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(800));
    bench::<f64>(&mut group, "f64", DesignOrder::High { np: 2 }, &rec);
    bench::<f32>(&mut group, "f32", DesignOrder::High { np: 2 }, &rec);
    group.finish();
    let mut group = c.benchmark_group("adaptive_sample_min_order");
    group
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(800));
    bench::<f64>(&mut group, "f64", DesignOrder::Minimum, &rec);
    bench::<f32>(&mut group, "f32", DesignOrder::Minimum, &rec);
    group.finish();
}

fn redesign(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str, rec: &[Sample]) {
        let td = Poly::<T, 12>::from_slice(&SEED002_TD.map(T::lit)).expect("Td");
        let models: Vec<(Poly<T, 12>, Poly<T, 12>)> = rec
            .iter()
            .map(|s| {
                let [a1, a2, a3] = s.a.map(T::lit);
                let [b0, b1, b2] = s.b.map(T::lit);
                (
                    Poly::from_slice(&[T::one(), a1, a2, a3]).expect("A"),
                    Poly::from_slice(&[T::zero(), T::zero(), T::zero(), b0, b1, b2]).expect("B"),
                )
            })
            .collect();
        let mut next = models.iter().cycle();
        let order = DesignOrder::High { np: 2 };
        group.bench_function(name, |b| {
            b.iter(|| {
                next.next().map(|(a, bp)| {
                    RstLaw::from_design(black_box(a), black_box(bp), &td, order, true).is_ok()
                })
            })
        });
    }
    let rec = record();
    let mut group = c.benchmark_group("redesign");
    group
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(800));
    bench::<f64>(&mut group, "f64", &rec);
    bench::<f32>(&mut group, "f32", &rec);
    group.finish();
}

fn rst_step(c: &mut Criterion) {
    fn bench<T: Real>(group: &mut Group<'_>, name: &str, rec: &[Sample]) {
        let a =
            Poly::<T, 12>::from_slice(&[1.0, SEED002_A[0], SEED002_A[1], SEED002_A[2]].map(T::lit))
                .expect("A");
        let b = Poly::from_slice(
            &[0.0, 0.0, 0.0, SEED002_B[0], SEED002_B[1], SEED002_B[2]].map(T::lit),
        )
        .expect("B");
        let td = Poly::from_slice(&SEED002_TD.map(T::lit)).expect("Td");
        let law = RstLaw::from_design(&a, &b, &td, DesignOrder::High { np: 2 }, true).expect("law");
        let cfg = RstConfig::builder(T::lit(0.025), law)
            .limits(T::zero(), T::one())
            .build()
            .expect("rst config");
        let mut control = black_box(RstController::new(cfg));
        control.preset(T::lit(0.7)).expect("finite duty");
        let inputs: Vec<(T, T)> = rec.iter().map(|s| (T::lit(s.r), T::lit(s.y))).collect();
        let mut next = inputs.iter().copied().cycle();
        group.bench_function(name, |bn| {
            bn.iter(|| match next.next() {
                Some((r, y)) => control.step(black_box(r), black_box(y)),
                None => T::zero(),
            })
        });
    }
    let rec = record();
    let mut group = c.benchmark_group("rst_step");
    group
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(800));
    bench::<f64>(&mut group, "f64", &rec);
    bench::<f32>(&mut group, "f32", &rec);
    group.finish();
}

/// The benchmark groups in run order; in a private module, so criterion's
/// generated `pub fn` needs no doc comment.
mod suite {
    use super::{adaptive_sample, redesign, rst_step};
    criterion::criterion_group!(benches, adaptive_sample, redesign, rst_step);
}

criterion_main!(suite::benches);
