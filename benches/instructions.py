"""Instructions per control tick of the kernel's loops, against floor
programs that do only the bare arithmetic of the same tick, counted by
valgrind's callgrind (``make instructions``).

    python benches/instructions.py [--ticks 100000] [--only PATTERN]

Method (docs/performance.md): each row's program runs ``n`` and ``2n``
ticks (samples, seconds) under callgrind and the difference of the two
totals over ``n`` is the cost of one, so start-up, the recorded run the
ticks replay and the warm-up cancel (``callgrind_dynamics.per_call``, the
one counting method of the benches). Release profile, x86-64, f64 and f32.

The rows: ``crates/pam-core/examples/tick_calls.rs`` for the seed 000
ticks (cascade; hybrid in free motion and in contact; impedance), their
floors (``crates/pam-core/examples/floors/``), seed 002's adaptive sample
(high and minimum order), one simulated second of the flagship, and on
seed 004's EXO-UL7 the task-space PID tick, the front end's tick
(``PidAdmittanceStage``) and the whole ``PidAdmittanceLoop``'s tick
(``benches/task7.rs``);
``crates/pam-core/examples/arm_calls.rs`` for the seed 003 arm's ticks.
Before counting, ``tick_calls check`` runs each floor beside its loop on
the same readings and the valve commands must agree within
:data:`FLOOR_TOLERANCE` (V), or the floor is not a floor of that tick.
Every counted run checks the loop's mode before and its fault status
after, and fails loudly on either.

Each figure prints as ``cascade_f64: 368 instructions/tick (floor 85,
4.33x; gate alone 116)``, where the gate's row is the loop's safety gate
around a stage that gives back the loop's own commands of the same replay
(the replay loop and the call counted in it as in the floor); rows
without a floor as ``adaptive_high_f64: 98988 instructions/sample``.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import os
import pathlib
import shutil
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from callgrind_dynamics import ARM_EXAMPLE, ROOT, build, per_call  # noqa: E402

TICKS = ROOT / "target" / "release" / "examples" / "tick_calls"

#: Largest difference (V) of a floor's valve commands from its loop's over
#: three replays from fresh: the floors fold constants (reassociating a few
#: products), so they agree to rounding, not bit for bit.
FLOOR_TOLERANCE = {"f64": 1e-9, "f32": 1e-3}

#: The seed 000 ticks, each with a floor, counted over --ticks ticks.
SEED000 = ["cascade", "hybrid_free", "hybrid_contact", "impedance"]
#: Rows without a floor: (row, unit, calls per count, precisions).
OTHERS = [
    ("adaptive_high", "sample", 1000, ("f64", "f32")),
    ("adaptive_min", "sample", 1000, ("f64", "f32")),
    ("redesign", "design", 1000, ("f64", "f32")),
    # the row: RK4 at 0.1 ms, no hysteresis (the Rust rig's default)
    ("flagship_second", "second", 1, ("f64", "f32")),
    # with the seed 000 muscle hysteresis (the Python rig's default), by
    # RK4 at 0.1 ms and by Dormand-Prince 5(4) at the default tolerance
    # (1e-10, below f32's precision: f64 only); and DP5 without hysteresis
    ("flagship_second_hysteresis", "second", 1, ("f64", "f32")),
    ("flagship_second_dp5_hysteresis", "second", 1, ("f64",)),
    ("flagship_second_dp5", "second", 1, ("f64",)),
    # DP5 without hysteresis at 1e-9, the loosest tolerance whose errors all
    # beat RK4 at 0.1 ms: the row at the same accuracy
    ("flagship_second_dp5_rk4_accuracy", "second", 1, ("f64",)),
    ("task_pid7", "tick", 20_000, ("f64", "f32")),
    ("admittance7", "tick", 20_000, ("f64", "f32")),
    ("admittance_loop7", "tick", 20_000, ("f64", "f32")),
]
#: The seed 003 arm's rows (arm_calls function, calls per count).
ARM = [
    ("arm7_cascade_f64", "arm7_tick"),
    ("arm7_cascade_f32", "arm7_tick_f32"),
    ("arm7_seed003_f64", "arm7_tick_seed003"),
    ("arm7_seed003_f32", "arm7_tick_seed003_f32"),
]
ARM_TICKS = 20_000


def check_floors() -> None:
    errors = json.loads(subprocess.run([str(TICKS), "check"], capture_output=True, text=True, check=True).stdout)
    for row, err in errors.items():
        tol = FLOOR_TOLERANCE[row.rsplit("_", 1)[1]]
        if not err <= tol:
            raise SystemExit(f"the floor of {row} is not the same tick: its valve commands differ by {err:.2e} V (> {tol:g})")
    worst = {p: max(e for r, e in errors.items() if r.endswith(p)) for p in FLOOR_TOLERANCE}
    print(
        "floors give the loops' valve commands: within "
        + ", ".join(f"{worst[p]:.1e} V at {p} (tolerance {FLOOR_TOLERANCE[p]:g})" for p in FLOOR_TOLERANCE)
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ticks", type=int, default=100_000, help="n of the n/2n difference for the ticks")
    ap.add_argument("--only", default="*", help="count only the rows matching this glob")
    args = ap.parse_args()
    if shutil.which("valgrind") is None:
        raise SystemExit("valgrind is not installed (apt-get install valgrind)")
    build("tick_calls", "arm_calls")
    check_floors()

    def count(row: str, n: int) -> float:
        return per_call(lambda k: [str(TICKS), row, str(k)], n)

    def want(row: str) -> bool:
        return fnmatch.fnmatch(row, args.only)

    for precision in ("f64", "f32"):
        for name in SEED000:
            row = f"{name}_{precision}"
            if not want(row):
                continue
            ours = count(row, args.ticks)
            floor = count(f"floor_{row}", args.ticks)
            gate = count(f"gate_{row}", args.ticks)
            print(
                f"{row}: {ours:.0f} instructions/tick (floor {floor:.0f}, {ours / floor:.2f}x; gate alone {gate:.0f})",
                flush=True,
            )
    for precision in ("f64", "f32"):
        for name, unit, calls, precisions in OTHERS:
            row = f"{name}_{precision}"
            if precision in precisions and want(row):
                print(f"{row}: {count(row, calls):.0f} instructions/{unit}", flush=True)
    for row, function in ARM:
        if want(row):
            cost = per_call(lambda k, f=function: [str(ARM_EXAMPLE), f, str(k)], ARM_TICKS)
            print(f"{row}: {cost:.0f} instructions/tick", flush=True)
    return 0


if __name__ == "__main__":
    os.environ.setdefault("PYTHONHASHSEED", "0")
    sys.exit(main())
