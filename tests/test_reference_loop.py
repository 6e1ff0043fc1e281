"""Closed loop: the numpy reference step loop against ``pam.simulate``, plus
its two discrete parts (set-point generator, cascade tick) on their own.

The rig comparisons run with the muscle hysteresis on (the binding's
default) and off."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pam
import reference as ref
from conftest import ref_rig

finite = dict(allow_nan=False, allow_infinity=False)


def reference_run(rig, loop_kwargs, start_deg, slope_deg_s, steps, duration, plant_dt=1e-4):
    """The reference closed loop from rest at equilibrium at ``start_deg``,
    with the position PID preset to the equilibrium dP (as pam.simulate does)."""
    rr = ref_rig(rig)
    cascade = ref.CascadeRef(**loop_kwargs)
    n = max(1, round(duration / cascade.ts))
    sp = ref.setpoint_sequence(
        n,
        math.radians(start_deg),
        cascade.ts,
        math.radians(slope_deg_s),
        [(t, math.radians(v)) for t, v in steps],
    )
    x0, dp = rr.equilibrium(math.radians(start_deg), cascade.mean_pressure_bar * 1e5)
    cascade.preset_pressure_difference(dp / 1e5)
    return ref.simulate(rr, cascade, sp, x0, plant_dt=plant_dt)


def kernel_run(rig, loop_kwargs, start_deg, slope_deg_s, steps, duration, plant_dt=1e-4):
    loop = pam.CascadeLoop(**loop_kwargs)
    sp = pam.Setpoint(start_deg, ts=loop.ts, slope_deg_s=slope_deg_s, steps=steps)
    return pam.simulate(rig, loop, sp, duration=duration, plant_dt=plant_dt, pressure_noise_bar=0.0)


def max_diffs(run, out):
    keys = ["angle", "measured_angle", "velocity", "pressure_up", "pressure_down",
            "pressure_ref_up", "pressure_ref_down", "valve_up", "valve_down", "contact_force", "setpoint", "time"]
    return {k: float(np.max(np.abs(run[k] - out[k]))) for k in keys}


def assert_trajectories_agree(run, out):
    d = max_diffs(run, out)
    print("max |pam - reference|:", {k: f"{v:.3g}" for k, v in d.items()})
    assert len(run["angle"]) == len(out["angle"])
    assert run.fault is None
    assert d["time"] < 1e-12
    assert d["setpoint"] < 1e-12
    assert d["angle"] < 1e-6  # rad
    assert d["measured_angle"] < 1e-6
    assert d["velocity"] < 1e-4  # rad/s
    assert d["pressure_up"] < 5.0 and d["pressure_down"] < 5.0  # Pa
    assert d["pressure_ref_up"] < 5.0 and d["pressure_ref_down"] < 5.0
    assert d["valve_up"] < 1e-4 and d["valve_down"] < 1e-4  # V
    assert d["contact_force"] < 1e-3  # N


FLAGSHIP = dict(start_deg=30.0, slope_deg_s=20.0, steps=[(0.1, 40.0)], duration=0.4)
HYSTERESIS = [pytest.param(dict(hysteresis=True), id="hysteresis"), pytest.param(dict(hysteresis=False), id="static")]


@pytest.mark.parametrize("hyst", HYSTERESIS)
def test_flagship_closed_loop_matches_reference(hyst):
    """Seed 000 flagship: 3 kg tip, 30 deg start, ramp to 40 deg at 20 deg/s
    from t = 0.1 s, 0.4 s, no pressure noise: same trajectory."""
    rig = pam.Rig(tip_mass=3.0, **hyst)
    run = kernel_run(rig, {}, **FLAGSHIP)
    out = reference_run(rig, {}, **FLAGSHIP)
    assert_trajectories_agree(run, out)
    # the ramp is under way and the arm follows it
    assert math.degrees(run["angle"][-1]) > 33.0


def test_hysteresis_changes_the_closed_loop_and_matches_reference():
    """Through the ramp and the settling (1.5 s), a 30 N band: the kernel
    follows the reference, and the hysteresis visibly changes the run: the
    arm came down, so the lengthened up muscle pulls 30 N more and the
    shortened down muscle 30 N less, and the eq. (7) pressure difference dP
    that holds it at 40 deg is 2 x 30 N x 32 mm / (10.8 N*m/bar) = 0.18 bar
    less negative (10.8 N*m/bar: lifting torque per bar of dP at q = 0.1)."""
    args = dict(FLAGSHIP, duration=1.5)
    rig = pam.Rig(tip_mass=3.0, hysteresis_band_n=30.0)
    run = kernel_run(rig, {}, **args)
    out = reference_run(rig, {}, **args)
    assert_trajectories_agree(run, out)
    static = kernel_run(pam.Rig(tip_mass=3.0, hysteresis=False), {}, **args)
    dp = lambda r: 0.5 * (r["pressure_ref_down"][-1] - r["pressure_ref_up"][-1]) / 1e5  # noqa: E731
    assert dp(run) - dp(static) == pytest.approx(2 * 30.0 * 0.032 / 10.8, rel=0.15)


@pytest.mark.parametrize("hyst", HYSTERESIS)
def test_collision_with_the_lower_stop_matches_reference(hyst):
    """6 kg tip driven from 55 deg past the 65 deg lower stop, derivative on
    the measurement, a stiffer stop: the contact phase (stops, load cell)
    agrees too."""
    rig = pam.Rig(tip_mass=6.0, stop_stiffness=2e4, **hyst)
    loop = dict(position_derivative_on="measurement", position_gains=(0.3, 1.5, 0.02))
    args = dict(start_deg=55.0, slope_deg_s=20.0, steps=[(0.05, 72.0)], duration=1.0)
    run = kernel_run(rig, loop, **args)
    out = reference_run(rig, loop, **args)
    assert run["contact_force"].max() > 1.0  # it did hit the stop
    assert_trajectories_agree(run, out)


@pytest.mark.parametrize("hyst", HYSTERESIS)
def test_horizontal_plane_step_without_slope_limit(hyst):
    rig = pam.Rig(tip_mass=0.0, plane="horizontal", **hyst)
    args = dict(start_deg=20.0, slope_deg_s=math.inf, steps=[(0.02, 30.0)], duration=0.3)
    run = kernel_run(rig, {"mean_pressure_bar": 2.5}, **args)
    out = reference_run(rig, {"mean_pressure_bar": 2.5}, **args)
    assert_trajectories_agree(run, out)


# ---------------------------------------------------------------------------
# the two discrete blocks on their own


@settings(max_examples=100)
@given(
    initial=st.floats(-90.0, 90.0, **finite),
    ts=st.sampled_from([0.001, 0.002, 0.005, 0.01]),
    slope=st.one_of(st.just(math.inf), st.floats(0.1, 500.0, **finite)),
    steps=st.lists(st.tuples(st.floats(0.0, 0.5, **finite), st.floats(-90.0, 90.0, **finite)), max_size=5),
    n=st.integers(1, 300),
)
def test_setpoint_matches_reference(initial, ts, slope, steps, n):
    steps = sorted(steps, key=lambda s: s[0])
    got = pam.Setpoint(initial, ts=ts, slope_deg_s=slope, steps=steps).values(n)
    want = ref.setpoint_sequence(n, initial, ts, slope, steps)
    # the kernel runs in radians; degrees round-trip through the conversion
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-11)


@st.composite
def cascade_configs(draw):
    p0 = draw(st.floats(1.0, 4.0, **finite))
    return dict(
        ts=draw(st.sampled_from([0.001, 0.002, 0.005])),
        position_gains=(
            draw(st.floats(0.0, 1.0, **finite)),
            draw(st.floats(0.0, 5.0, **finite)),
            draw(st.floats(0.0, 0.1, **finite)),
        ),
        position_derivative_filter=draw(st.floats(0.0, 0.05, **finite)),
        position_derivative_on=draw(st.sampled_from(["error", "measurement"])),
        pressure_gains=(draw(st.floats(0.0, 10.0, **finite)), draw(st.floats(0.0, 10.0, **finite))),
        mean_pressure_bar=p0,
        max_pressure_bar=draw(st.floats(p0 + 0.1, 8.0, **finite)),
        null_voltage=draw(st.floats(1.0, 6.0, **finite)),
    )


ticks = st.lists(
    st.tuples(
        st.floats(0.0, 70.0, **finite),  # set-point (deg)
        st.floats(0.0, 70.0, **finite),  # angle (deg)
        st.floats(-0.5, 7.0, **finite),  # p_up (bar gauge)
        st.floats(-0.5, 7.0, **finite),  # p_down
    ),
    min_size=1,
    max_size=80,
)


@settings(max_examples=150)
@given(cascade_configs(), ticks, st.floats(-3.0, 3.0, **finite))
def test_cascade_tick_matches_reference(cfg, seq, preset):
    # arbitrary readings jump and stall: the gate's watchdogs (tests/test_safety.py) off
    k = pam.CascadeLoop(**cfg, max_joint_speed=1e12, frozen_time=1e12)
    m = ref.CascadeRef(**cfg)
    k.preset_pressure_difference(preset)
    m.preset_pressure_difference(preset)
    for r, y, pu, pd in seq:
        a = k.step(r, y, pu, pd)
        want = m.step(r, y, pu, pd)
        got = (a.valve_up, a.valve_down, a.pressure_ref_up_bar, a.pressure_ref_down_bar)
        # angles go deg -> rad (binding) -> deg (kernel): an ulp of 70 deg,
        # amplified by kd / (Tf + Ts) <= 100 and the pressure PI's kp <= 10
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
        assert 0.0 <= a.valve_up <= 2 * cfg["null_voltage"] * (1 + 1e-15)
        # the rating goes bar -> Pa (kernel) -> bar (binding): one ulp
        assert 0.0 <= a.pressure_ref_up_bar <= cfg["max_pressure_bar"] * (1 + 1e-15)
    assert k.fault is None


def test_cascade_first_tick_by_hand():
    """1 deg error from rest: dP = 0.21 bar, valves 5 -/+ 4 * 0.21 V."""
    a = pam.CascadeLoop().step(31.0, 30.0, 3.0, 3.0)
    assert a.pressure_ref_up_bar == pytest.approx(3.0 - 0.21, abs=1e-9)
    assert a.pressure_ref_down_bar == pytest.approx(3.0 + 0.21, abs=1e-9)
    assert a.valve_up == pytest.approx(5.0 - 0.84, abs=1e-9)
    assert a.valve_down == pytest.approx(5.0 + 0.84, abs=1e-9)
