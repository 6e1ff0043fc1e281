"""Regression tests of the reliability issue: each reproduced defect, the
input that showed it, and what the API does instead."""

from __future__ import annotations

import pytest

import pam

MAX_TICKS = 2_000_000


def raises_named(parameter, fn, *args, **kwargs):
    with pytest.raises(pam.PamError) as info:
        fn(*args, **kwargs)
    err = info.value
    assert err.parameter == parameter, (err.parameter, str(err))
    assert f"`{parameter}`" in str(err)
    return err


# ---------------------------------------------------------------------------
# 1. sizes a user passes are bounded (10**12 samples aborted the interpreter)


@pytest.mark.parametrize("n", [10**12, MAX_TICKS + 1, -1, 2**70])
def test_setpoint_values_refuses_sizes_beyond_the_tick_limit(n):
    err = raises_named("n", pam.Setpoint(30.0).values, n)
    assert f"from 0 to {MAX_TICKS}" in str(err) and f"got {n}" in str(err)


def test_setpoint_values_at_the_limit_edges():
    assert pam.Setpoint(30.0).values(0).shape == (0,)
    assert pam.Setpoint(30.0).values(3).tolist() == pytest.approx([30.0] * 3)


@pytest.mark.parametrize("n", [10**12, -1])
def test_joint_trajectory_values_refuses_sizes_beyond_the_tick_limit(n):
    raises_named("n", pam.JointTrajectory([0.0, 0.0]).values, n)


@pytest.mark.parametrize("periods", [10**12, -1])
def test_pwm_elbow_settle_refuses_period_counts_beyond_the_tick_limit(periods):
    elbow = pam.PwmElbow()
    raises_named("settle_periods", elbow.settle, 0.5, settle_periods=periods)
    raises_named("average_periods", elbow.settle, 0.5, settle_periods=0, average_periods=periods)


@pytest.mark.parametrize("every", [0, -1, 10**12])
def test_simulate_arm_every_is_bounded(every):
    arm = pam.Arm.seed003()
    pose = [0, 30, 0, 45, 0, 20, 0]
    loop = pam.JointLoop(arm, pose_deg=pose)
    err = raises_named(
        "every", pam.simulate, arm, loop, pam.JointTrajectory(pose), duration=0.01, every=every
    )
    assert f"from 1 to {MAX_TICKS}" in str(err)


# ---------------------------------------------------------------------------
# 2. a load the muscles cannot hold is blamed on the load, not on an
#    initial_angle_deg the user never passed


def test_unholdable_tip_mass_is_named_with_the_set_point_start():
    err = raises_named(
        "tip_mass", pam.simulate, pam.Rig(tip_mass=10.0), pam.CascadeLoop(), pam.Setpoint(30.0), duration=1.0
    )
    message = str(err)
    assert "cannot hold a 10 kg tip at 30 deg (the start of the set-point)" in message
    assert "lower tip_mass" in message and "mean_pressure_bar" in message
    assert "initial_angle_deg" not in message


def test_unholdable_tip_mass_names_initial_angle_deg_when_given():
    err = raises_named(
        "tip_mass",
        pam.simulate,
        pam.Rig(tip_mass=10.0),
        pam.CascadeLoop(),
        pam.Setpoint(20.0),
        duration=1.0,
        initial_angle_deg=30.0,
    )
    assert "at 30 deg (initial_angle_deg)" in str(err)


def test_a_start_beyond_the_stops_names_what_set_it():
    err = raises_named("setpoint", pam.simulate, pam.Rig(), pam.CascadeLoop(), pam.Setpoint(80.0), duration=0.1)
    assert "80 deg (the start of the set-point), outside the stops (5 to 65 deg)" in str(err)
    err = raises_named(
        "initial_angle_deg", pam.simulate, pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0),
        duration=0.1, initial_angle_deg=80.0,
    )
    assert "outside the stops" in str(err)
