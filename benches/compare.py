"""Side-by-side speed comparison, in one run: the seed 000 Fig. 8 flagship
scenario through ``pam.simulate``, through the numpy reference step loop
(``tests/reference.py``) and through python-control (the same numpy rig
and cascade wrapped as one discrete ``control.nlsys`` whose update is one
control tick, plant sub-steps included, run by
``control.input_output_response``), plus the cost of one
``CascadeLoop.step()`` (and of ``HybridLoop.step()`` and
``ImpedanceLoop.step()``) called from Python.

Scenario: 3 kg tip, rest at 30 deg, a 10 deg set-point step at t = 0.5 s
followed at 20 deg/s, cascade position control (seed 000 Fig. 7 gains),
Ts = 2 ms, no pressure noise (so all runs see the same sensor values).
The references integrate by RK4 at 0.1 ms, and so does pam's first run
(``plant_dt=1e-4``); pam is also timed at its default, error-controlled
Dormand-Prince 5(4) at ``tolerance=1e-10``. Each must agree with pam's
RK4 run (final angle within 1e-3 deg) before any time is reported.

    python benches/compare.py [--duration 4] [--step-calls 20000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys
import time
import timeit

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
try:
    import pam
except ImportError:  # a checkout with the extension built in place
    sys.path.insert(0, str(ROOT / "python"))
    import pam

import numpy as np

import reference as ref

START_DEG = 30.0
STEP_DEG = 10.0
SLOPE_DEG_S = 20.0
STEP_TIME = 0.5
TIP_MASS = 3.0
AGREE_DEG = 1e-3


def fmt_time(seconds: float) -> str:
    if seconds >= 1.0:
        return f"{seconds:.2f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.2f} ms"
    if seconds >= 1e-6:
        return f"{seconds * 1e6:.2f} us"
    return f"{seconds * 1e9:.0f} ns"


def run_pam(duration: float, **options):
    rig = pam.Rig(tip_mass=TIP_MASS)
    loop = pam.CascadeLoop()
    sp = pam.Setpoint(START_DEG, ts=loop.ts, slope_deg_s=SLOPE_DEG_S, steps=[(STEP_TIME, START_DEG + STEP_DEG)])
    return pam.simulate(rig, loop, sp, duration=duration, pressure_noise_bar=0.0, **options)


def reference_setup(duration: float):
    """The numpy reference rig and cascade, the set-point (rad per tick)
    and the rest state at the start."""
    rig = pam.Rig(tip_mass=TIP_MASS)
    p = rig.parameters()
    derived = ("inertia", "linearise_above_ratio", "braid_angle", "hysteresis_band")
    params = {k: float(v) for k, v in p.items() if k not in derived and not k.startswith("hysteresis_")}
    params["hysteresis"] = bool(p["hysteresis"])
    for name in ("stiffness", "break_away"):
        params[f"hysteresis_{name}"] = tuple(float(p[f"hysteresis_{name}_{i}"]) for i in range(1, 5))
    params["vertical"] = True
    params["braid_angle_deg"] = math.degrees(p["braid_angle"])
    rr = ref.RigRef(ref.default_rig_params(**params), pam.DMSP20_FORCE_D, pam.DMSP20_FORCE_PHI)
    cascade = ref.CascadeRef()
    n = max(1, round(duration / cascade.ts))
    sp = ref.setpoint_sequence(
        n,
        math.radians(START_DEG),
        cascade.ts,
        math.radians(SLOPE_DEG_S),
        [(STEP_TIME, math.radians(START_DEG + STEP_DEG))],
    )
    x0, dp = rr.equilibrium(math.radians(START_DEG), cascade.mean_pressure_bar * 1e5)
    cascade.preset_pressure_difference(dp / 1e5)
    return rr, cascade, sp, x0


def run_reference(duration: float):
    return ref.simulate(*reference_setup(duration))


def run_control(duration: float, plant_dt: float = 1e-4, pulses: int = 180_000):
    """The reference loop as python-control runs it: one discrete
    ``nlsys`` (sample time Ts, state the rig's six, input the set-point in
    rad, outputs angle and gauge pressures) whose update reads the sensors
    as ``reference.simulate`` does, ticks the cascade and holds its valve
    voltages over the RK4 sub-steps. Returns the outputs by name."""
    import control as ct

    rr, cascade, sp, x0 = reference_setup(duration)
    atm = rr.p["atmosphere"]
    sub = round(cascade.ts / plant_dt)
    rr.relax_hysteresis(x0)

    def update(t, x, u, params):
        theta = ref.quantise(float(x[0]), pulses)
        vu, vd, _, _ = cascade.step(
            math.degrees(float(u[0])), math.degrees(theta), (x[2] - atm) / 1e5, (x[3] - atm) / 1e5
        )
        for _ in range(sub):
            x = rr.rk4_step(x, vu, vd, plant_dt)
            rr.advance_hysteresis(x)
        return x

    def output(t, x, u, params):
        return np.array([x[0], x[2] - atm, x[3] - atm])

    sys_ = ct.nlsys(update, output, states=6, inputs=1, outputs=3, dt=cascade.ts, name="rig_cascade")
    t = np.arange(len(sp)) * cascade.ts
    resp = ct.input_output_response(sys_, t, np.asarray(sp), x0)
    y = resp.outputs
    return {"angle": y[0], "pressure_up": y[1], "pressure_down": y[2]}


def agreement(name: str, run, out) -> bool:
    """Prints how close ``out`` (a reference run) is to pam's ``run``;
    True when their final angles agree within ``AGREE_DEG``."""
    a_pam = np.degrees(run["angle"])
    a_ref = np.degrees(out["angle"])
    final_diff = abs(a_pam[-1] - a_ref[-1])
    max_diff = float(np.max(np.abs(a_pam - a_ref)))
    dp_max = max(float(np.max(np.abs(run[k] - out[k]))) for k in ("pressure_up", "pressure_down"))
    agree = final_diff <= AGREE_DEG
    print(f"final angle: pam {a_pam[-1]:.6f} deg, {name} {a_ref[-1]:.6f} deg "
          f"(|diff| {final_diff:.2e} deg; max over the run {max_diff:.2e} deg, pressures {dp_max:.2e} Pa)"
          f" -> {'agree' if agree else 'DISAGREE'}")
    return agree


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=4.0, help="simulated seconds (default 4)")
    ap.add_argument("--step-calls", type=int, default=20000, help="CascadeLoop.step() calls to time (default 20000)")
    ap.add_argument("--repeat", type=int, default=5, help="pam.simulate repetitions, best taken (default 5)")
    args = ap.parse_args(argv)
    if not (args.duration > 0 and math.isfinite(args.duration)):
        ap.error("--duration must be a positive number of seconds")

    ticks = max(1, round(args.duration / 0.002))
    print(f"seed 000 Fig. 8: {TIP_MASS:g} kg tip, {START_DEG:g} -> {START_DEG + STEP_DEG:g} deg at "
          f"{SLOPE_DEG_S:g} deg/s from t = {STEP_TIME:g} s, {args.duration:g} s simulated "
          f"({ticks} ticks of 2 ms; references: RK4 at 0.1 ms)")

    # pam: best of a few (it is milliseconds)
    pam_times = []
    for _ in range(max(1, args.repeat)):
        t0 = time.perf_counter()
        run = run_pam(args.duration, plant_dt=1e-4)
        pam_times.append(time.perf_counter() - t0)
    t_pam = min(pam_times)
    dp_times = []
    for _ in range(max(1, args.repeat)):
        t0 = time.perf_counter()
        run_dp = run_pam(args.duration)
        dp_times.append(time.perf_counter() - t0)
    t_dp = min(dp_times)

    # numpy reference: once (it is seconds)
    t0 = time.perf_counter()
    out = run_reference(args.duration)
    t_ref = time.perf_counter() - t0

    # python-control on the same model: once
    t0 = time.perf_counter()
    out_ct = run_control(args.duration)
    t_ct = time.perf_counter() - t0

    agree = agreement("numpy reference", run, out)
    agree = agreement("python-control", run, out_ct) and agree
    agree = agreement("pam's default (DP5 at 1e-10)", run, run_dp) and agree
    print(f"pam, RK4 at 0.1 ms {fmt_time(t_pam)}, numpy reference {fmt_time(t_ref)} (ratio {t_ref / t_pam:.0f}x), "
          f"python-control {fmt_time(t_ct)} (ratio {t_ct / t_pam:.0f}x)")
    print(f"pam's default (DP5 at 1e-10) {fmt_time(t_dp)}: numpy reference ratio {t_ref / t_dp:.0f}x, "
          f"python-control ratio {t_ct / t_dp:.0f}x")
    print(f"  per tick: pam {fmt_time(t_pam / ticks)}, numpy reference {fmt_time(t_ref / ticks)}, "
          f"python-control {fmt_time(t_ct / ticks)}")

    # one CascadeLoop.step() from Python, cycling through the run's own readings
    loop = pam.CascadeLoop()
    _, dp_bar = pam.Rig(tip_mass=TIP_MASS).equilibrium(START_DEG)
    loop.preset_pressure_difference(dp_bar)
    sp_deg = np.degrees(run["setpoint"]).tolist()
    ang_deg = np.degrees(run["measured_angle"]).tolist()
    pu_bar = (run["pressure_up"] / 1e5).tolist()
    pd_bar = (run["pressure_down"] / 1e5).tolist()
    inputs = list(zip(sp_deg, ang_deg, pu_bar, pd_bar))
    m = len(inputs)
    calls = max(1, args.step_calls)
    feed = [inputs[i % m] for i in range(calls)]
    step = loop.step

    def pam_steps():
        for a in feed:
            step(*a)

    cref = ref.CascadeRef()
    cref.preset_pressure_difference(dp_bar)
    rstep = cref.step

    def ref_steps():
        for a in feed:
            rstep(*a)

    def empty():
        for a in feed:
            pass

    t_loop = min(timeit.repeat(empty, number=1, repeat=5))
    t_gross = min(timeit.repeat(pam_steps, number=1, repeat=5))
    t_rstep = min(timeit.repeat(ref_steps, number=1, repeat=5)) - t_loop
    print(f"CascadeLoop.step() from Python: {fmt_time((t_gross - t_loop) / calls)} per call "
          f"({fmt_time(t_gross / calls)} with the Python for-loop around it; timeit, {calls} calls). "
          f"The reference's CascadeRef.step: {fmt_time(t_rstep / calls)}")

    # the interaction loops' step() on the same readings (free motion)
    for name, make in (("HybridLoop", pam.HybridLoop), ("ImpedanceLoop", pam.ImpedanceLoop)):
        other = make()
        other.preset_pressure_difference(dp_bar)
        other_step = other.step

        def other_steps():
            for a in feed:
                other_step(*a)

        t_other = min(timeit.repeat(other_steps, number=1, repeat=5)) - t_loop
        print(f"{name}.step() from Python: {fmt_time(t_other / calls)} per call "
              f"({(t_other / (t_gross - t_loop)):.2f}x CascadeLoop.step())")
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())
