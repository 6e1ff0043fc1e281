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


# ---------------------------------------------------------------------------
# 3. bad integers and fixed-length tuples are PamErrors naming the keyword,
#    with the value and the allowed range (they escaped as OverflowError or a
#    plain ValueError)

A, B, T = [1, -2.4463, 2.0028, -0.5529], [0, 0, 0, 0.0078, 0.0529, -0.0212], [1, -2.64, 2.3228, -0.68112]


@pytest.mark.parametrize(
    "fn, parameter, value, allowed",
    [
        (lambda v: pam.Rls(na=3, nb=3, delay=v), "delay", -1, "from 0 to 65536"),
        (lambda v: pam.Rls(na=v, nb=3, delay=3), "na", -1, "from 0 to 11"),
        (lambda v: pam.Rls(na=3, nb=v, delay=3), "nb", 0, "from 1 to 12"),
        (lambda v: pam.identify_arx([0.0] * 9, [0.0] * 9, na=2, nb=1, delay=v), "delay", 2**70, "from 0 to 65536"),
        (lambda v: pam.solve_diophantine(A, B, T, order="high", np=v), "np", -1, "from 0 to"),
        (lambda v: pam.RstController(A, B, T, ts=0.025, order="high", np=v), "np", -1, "from 0 to"),
        (lambda v: pam.AdaptiveController(np=v), "np", -1, "from 0 to 11"),
        (lambda v: pam.HybridEstimator(enter_samples=v), "enter_samples", 0, "from 1 to 4294967295"),
        (lambda v: pam.CalibrationLoop(min_samples=v), "min_samples", -1, "from 0 to 4294967295"),
        (lambda v: pam.ArxPlant("seed001", seed=v), "seed", -1, "from 0 to 18446744073709551615"),
        (lambda v: pam.Arm.seed003().set_external_wrench(v, [0.0] * 6), "site", -1, "from 0 to"),
    ],
)
def test_bad_integers_name_the_keyword_the_value_and_the_range(fn, parameter, value, allowed):
    err = raises_named(parameter, fn, value)
    assert allowed in str(err) and f"got {value}" in str(err)


def test_rls_delay_beyond_the_history_gives_the_history_it_needs():
    err = raises_named("delay", pam.Rls, na=3, nb=3, delay=20)
    assert "22 samples, at most 16" in str(err)


def test_rls_orders_beyond_the_parameter_capacity_give_the_count():
    err = raises_named("na", pam.Rls, na=8, nb=8, delay=1)
    assert "= 16 parameters, at most 12" in str(err)


@pytest.mark.parametrize(
    "fn, parameter, length",
    [
        (lambda g: pam.CascadeLoop(position_gains=g), "position_gains", 3),
        (lambda g: pam.CascadeLoop(pressure_gains=g), "pressure_gains", 2),
        (lambda g: pam.ImpedanceLoop(torque_gains=g), "torque_gains", 3),
    ],
)
def test_a_gains_tuple_of_the_wrong_length_is_named(fn, parameter, length):
    err = raises_named(parameter, fn, (1.0,) * (length + 1))
    assert f"must hold {length} numbers (got {length + 1})" in str(err)
    fn((0.1,) * length)


def test_plant_dt_that_does_not_divide_the_sample_time_gives_both():
    err = raises_named(
        "plant_dt", pam.simulate, pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0), duration=0.1, plant_dt=3e-4
    )
    assert "sample time 0.002 s" in str(err) and "got 0.0003 s" in str(err) and "1 to 10000" in str(err)


# ---------------------------------------------------------------------------
# 4. plotting leaves the user's matplotlib backend alone and returns a Figure


def _every_plot():
    """A result of each plotting path that used pyplot (the run, seed 000's
    shared axes, seeds 001 and 002) and the arm run, kept short."""
    from pam import seed000, seed001, seed002

    rig_run = pam.simulate(pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0, steps=[(0.02, 31.0)]), duration=0.05)
    yield "Run", rig_run
    yield "StepComparison", seed000.StepComparison(hybrid=rig_run, impedance=rig_run)
    yield "Design", seed002.design()
    yield "Frequency", seed002.frequency(n=20)
    yield "RstStudy", seed001.rst_study(samples=300)
    arm = pam.Arm.seed003()
    pose = [0, 30, 0, 45, 0, 20, 0]
    yield "arm Run", pam.simulate(arm, pam.JointLoop(arm, pose_deg=pose), pam.JointTrajectory(pose), duration=0.01)


def test_plots_keep_the_backend_and_return_a_figure(tmp_path):
    matplotlib = pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    before = matplotlib.get_backend()
    matplotlib.use("template")  # what a user's interactive backend would be
    try:
        for name, result in _every_plot():
            fig = result.plot(tmp_path / f"{name}.png")
            assert isinstance(fig, Figure), name
            assert (tmp_path / f"{name}.png").stat().st_size > 0, name
            assert matplotlib.get_backend() == "template", name
    finally:
        matplotlib.use(before)


def test_no_module_of_pam_selects_a_backend():
    from pathlib import Path

    package = Path(pam.__file__).parent
    for source in package.glob("*.py"):
        text = source.read_text()
        assert "matplotlib.use(" not in text and "import matplotlib.pyplot" not in text, source.name


# ---------------------------------------------------------------------------
# 6. metrics measure each move of a set-point profile; a move unfinished at
#    the end of the run is not measured against where the ramp happened to be


def _step_run(steps, duration):
    setpoint = pam.Setpoint(30.0, slope_deg_s=20.0, steps=steps)
    return pam.simulate(pam.Rig(), pam.CascadeLoop(), setpoint, duration=duration)


def test_summary_of_a_set_point_that_steps_there_and_back_measures_both_moves():
    run = _step_run([(0.5, 40.0), (2.0, 30.0)], duration=3.5)
    assert len(run.steps()) == 2
    summary = run.summary()
    assert "move 1 (30 -> 40 deg)" in summary and "move 2 (40 -> 30 deg)" in summary
    up, down = run.step_metrics(step=0), run.step_metrics(step=1)
    for m in (up, down):
        assert 0.2 < m.rise_time < 0.7 and m.steady_state_error < 0.2 and m.overshoot < 1.0


def test_the_first_move_is_measured_up_to_the_second():
    both = _step_run([(0.5, 40.0), (2.0, 30.0)], duration=3.5).step_metrics(step=0)
    alone = _step_run([(0.5, 40.0)], duration=2.0).step_metrics()
    assert both == alone


def test_a_move_under_way_at_the_end_is_refused_not_measured():
    run = _step_run([(0.5, 40.0)], duration=0.7)
    with pytest.raises(ValueError, match="still moving when the run ends"):
        run.step_metrics()
    assert "still under way at the end of the run" in run.summary()


def test_a_step_the_profile_does_not_have_is_refused():
    with pytest.raises(ValueError, match="makes 1 moves"):
        _step_run([(0.1, 31.0)], duration=0.5).step_metrics(step=1)


# ---------------------------------------------------------------------------
# 7. the CLI refuses options a scenario does not use and bad values, before
#    the run, without a traceback


def _cli(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "pam", *args], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize(
    "args, message",
    [
        (["fig11-masses", "--tip-mass", "nan"], "fig11-masses does not take a tip mass"),
        (["seed002-design", "--tip-mass", "2"], "seed002-design does not take a tip mass"),
        (["fig8", "--tip-mass", "nan"], "must be a finite mass of 0 kg or more (got nan)"),
        (["fig8", "--tip-mass", "-1"], "must be a finite mass of 0 kg or more (got -1.0)"),
        (["fig8", "--tip-mass", "100"], "cannot hold a 100 kg tip"),
    ],
)
def test_cli_refuses_bad_options_without_a_traceback(args, message):
    done = _cli(*args, "--no-plot")
    assert done.returncode != 0
    assert message in done.stderr
    assert "Traceback" not in done.stderr
    if "does not take" in message or "finite mass" in message:
        assert "running" not in done.stdout  # refused before the run


def test_cli_passes_a_valid_tip_mass():
    done = _cli("fig8", "--tip-mass", "2.5", "--no-plot")
    assert done.returncode == 0, done.stderr
    assert "rise time" in done.stdout
