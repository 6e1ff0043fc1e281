//! Calls of the seed 003 arm's closed loop for instruction counting
//! (`benches/callgrind_dynamics.py`, `make bench-dynamics`): `arm7_tick N`
//! runs `N` ticks of the 7-joint decentralised cascade with gravity
//! feed-forward, replaying 0.5 s of its own closed-loop run;
//! `arm7_tick_seed003 N` the same for seed 003's full loop (the full
//! feed-forward, flatness-based pressure control, the disturbance observer
//! and the sensorless tool force); both at f64, and at f32 with the suffix
//! `_f32`; `arm7_second N` simulates `N` seconds of the arm (2000 ticks of
//! 0.5 ms, RK4 at 0.1 ms), each from the same start (`benches/arm7.rs`). A
//! program of its own, apart from `dynamics_calls`, so that neither changes
//! how the other's code is optimised.

// Host-side measurement program: a bad argument or set-up is a bug here.
#![allow(clippy::expect_used)]

use std::hint::black_box;
use std::process::ExitCode;

use pam_core::pipeline::{Fault, Loop, Readings};
use pam_core::Real;

include!("../../../benches/logging.rs");
include!("../../../benches/arm7.rs");

/// `n` ticks of `start`'s loop (`arm7()` or `arm7_seed003()`), replaying
/// 0.5 s of its own closed-loop run; a checksum of the commands.
fn arm7_ticks<T: Real>(start: Arm7<T>, n: usize) -> Option<f64> {
    let inputs = arm7_inputs(&start, 1000);
    let mut control = black_box(arm7_replayable(&start));
    let mut sum = 0.0;
    for (r, m) in inputs.iter().cycle().take(n) {
        let out = control.tick(black_box(*r), black_box(m));
        sum += (out.motor_torque.sum() + out.joints.iter().fold(T::zero(), |s, a| s + a.valve.up))
            .as_f64();
    }
    assert!(control.fault().is_none(), "the replayed loop faulted");
    Some(black_box(sum))
}

/// `n` simulated seconds of the seed 003 arm, each from the same start.
fn arm7_seconds(n: usize) -> Option<f64> {
    let start = arm7::<f64>();
    let mut buffer = arm7_buffer(&start);
    let mut sum = 0.0;
    for _ in 0..n {
        sum += arm7_second(black_box(start), &mut buffer);
    }
    Some(black_box(sum))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let n = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let sum = match args.get(1).map(String::as_str) {
        Some("arm7_tick") => arm7_ticks(arm7::<f64>(), n),
        Some("arm7_tick_f32") => arm7_ticks(arm7::<f32>(), n),
        Some("arm7_tick_seed003") => arm7_ticks(arm7_seed003::<f64>(), n),
        Some("arm7_tick_seed003_f32") => arm7_ticks(arm7_seed003::<f32>(), n),
        Some("arm7_second") => arm7_seconds(n),
        _ => None,
    };
    match sum {
        Some(s) => {
            println!("checksum {s:.6e}");
            ExitCode::SUCCESS
        }
        None => {
            eprintln!(
                "usage: arm_calls arm7_tick|arm7_tick_f32|arm7_tick_seed003|arm7_tick_seed003_f32|arm7_second N"
            );
            ExitCode::FAILURE
        }
    }
}
