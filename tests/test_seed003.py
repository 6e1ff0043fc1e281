"""The seed 003 reproductions (python/pam/seed003.py): their numbers, their
plots, and the bad input of the options they brought."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import pam
from pam import _pam, seed003

POSE = list(seed003.ISO_POSE_DEG)


@pytest.fixture(scope="module")
def rig() -> seed003.RigStudy:
    return seed003.seed003_rig()


@pytest.fixture(scope="module")
def iso() -> seed003.IsoPathStudy:
    return seed003.seed003_iso_path()


@pytest.fixture(scope="module")
def force() -> seed003.ForceStudy:
    return seed003.seed003_force()


@pytest.fixture(scope="module")
def fig2() -> seed003.Fig2Study:
    return seed003.seed003_fig2()


def test_rig_feed_forward_and_observer_each_cut_the_error(rig):
    """Seed 003 section 2: feed-forward and observer 'clearly improved' the
    rig; here each at least halves the RMS error, and flatness-based
    pressure control lowers it further."""
    t = rig.table()
    assert all(r.fault is None for r in rig.runs.values())
    a, b, c, flat = (t[k][0] for k in ("a", "b", "c", "c-flatness"))
    assert b < 0.5 * a and c < 0.5 * b and flat < 0.9 * c
    assert t["c"][1] < 0.5 * t["a"][1]
    # the measured figures (docs/seed003.md), within 10 %
    for key, rms in {"a": 4.74, "b": 1.73, "c": 0.645, "c-flatness": 0.50}.items():
        assert t[key][0] == pytest.approx(rms, rel=0.1), key


def test_rig_error_is_angle_minus_reference(rig):
    run = rig.runs["a"]
    e = rig.errors()["a"]
    np.testing.assert_allclose(e, np.degrees(run["angle"][:, 0] - run["setpoint"][:, 0]))
    rms, peak = seed003.rms_and_max(e[:, None])
    assert rig.table()["a"] == pytest.approx((np.sqrt(np.mean(e**2)), np.max(np.abs(e))))
    assert rms[0] <= peak[0]


def test_the_iso_path_is_planar_at_peak_speed_and_the_references_reach_it(iso):
    """The path: in its plane through the tool at the pose, the peak speed
    seed 003's 0.5 m/s, and the inverse kinematics' joint references put
    the tool on it."""
    u, v = seed003.ISO_PLANE
    normal = np.cross(u, v)
    offsets = (iso.path - iso.path[0]) @ normal
    assert np.max(np.abs(offsets)) < 1e-12
    speed = np.linalg.norm(np.diff(iso.path, axis=0), axis=1) / seed003.TS
    assert speed.max() == pytest.approx(seed003.ISO_SPEED, rel=0.02)
    extent = (iso.path - iso.path[0]) @ u
    assert extent.max() == pytest.approx(seed003.ISO_HALF_SIDE, rel=1e-6)
    arm = _pam.Arm.seed003()
    link, point = arm.sites[0]
    run = iso.runs["a"]
    reached = arm.chain.point_position(run["setpoint"], link, point)
    np.testing.assert_allclose(reached, iso.path, atol=1e-7)
    # only joints 1, 2 and 4 move
    still = ~np.asarray(seed003.ISO_ACTIVE)
    np.testing.assert_allclose(np.degrees(run["setpoint"][:, still]), np.tile(np.asarray(POSE)[still], (len(run.time), 1)), atol=1e-9)


def test_iso_path_errors_fall_with_feed_forward_and_observer(iso):
    t = iso.table()
    assert all(r.fault is None for r in iso.runs.values())
    norm = {k: float(np.linalg.norm(rms)) for k, (rms, _) in t.items()}
    assert norm["b"] < 0.85 * norm["a"] and norm["c"] < 0.65 * norm["b"]
    assert norm["a"] == pytest.approx(24.3, rel=0.1) and norm["c"] == pytest.approx(9.8, rel=0.1)
    # the observer lowers the peak error on every axis
    assert np.all(t["c"][1] < t["a"][1])


def test_the_sensorless_force_follows_the_push_without_hysteresis(force):
    """Without the muscles' hysteresis the estimate is within 0.2 N of each
    push after it has settled and reaches 63 % of it within 0.1 s (K_O =
    20/s and the encoder filters); with hysteresis the first push is off by
    more than 1 N: the hysteresis torque the nominal model lacks."""
    smooth = force.push_metrics(force.runs["no hysteresis"])
    for error, lag in smooth:
        assert error < 0.2 and 0.04 < lag < 0.1
    rough = force.push_metrics(force.runs["hysteresis"])
    assert rough[0][0] > 1.0
    assert all(r.fault is None for r in force.runs.values())
    applied = force.applied(force.runs["hysteresis"])
    assert applied[0].tolist() == [0.0, 0.0, 0.0]
    during = force.runs["hysteresis"].time.searchsorted(2.0)
    assert applied[during].tolist() == list(seed003.FORCE_PUSHES[0][2])


def test_fig2_calibration_takes_out_the_model_errors_not_the_loop(fig2):
    """Seed 003 Fig. 2: calibrated on the joint, the model is much closer
    to the true torque than the nominal one; the hysteresis loop stays in
    both models, and (the departure the study prints) not in the true
    torque."""
    e, h = fig2.model_errors(), fig2.loop_heights()
    assert all(r.fault is None for r in fig2.runs.values())
    assert e["calibrated"] < 0.5 * e["nominal"]
    assert h["nominal"] > 2.0 and h["calibrated"] > 1.0
    assert abs(h["true"]) < 0.3
    assert np.sqrt(np.mean(fig2.true_torque**2)) < 0.2
    # the validation sweep covers the amplitude both ways
    assert fig2.angle_deg.max() == pytest.approx(seed003.FIG2_AMPLITUDE_DEG, abs=1.0)
    assert fig2.angle_deg.min() == pytest.approx(-seed003.FIG2_AMPLITUDE_DEG, abs=1.0)
    assert "DEPARTS" in fig2.summary()


def test_fig2_nominal_curve_is_the_affine_model_on_the_measured_pressures(fig2):
    """The nominal curve recomputed from the validation run's readings by
    the controller's coefficients."""
    run = fig2.runs["validation"]
    arm = _pam.Arm.seed003()
    k = len(run.time) // 3
    q = np.degrees(run["measured_angle"][k, 0])
    a, b, c = pam.muscle_torque_coefficients(arm, 0, q)
    expected = a * run["pressure_down"][k, 0] / 1e5 - b * run["pressure_up"][k, 0] / 1e5 + c
    assert fig2.nominal[k] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("name", ["rig", "iso", "force", "fig2"])
def test_every_study_prints_and_plots(name, request, tmp_path):
    study = request.getfixturevalue(name)
    text = study.summary()
    assert "FAULT" not in text and "seed 003" in text
    path = tmp_path / f"{name}.png"
    fig = study.plot(path)
    assert path.stat().st_size > 20_000
    for ax in fig.axes:
        assert ax.get_xlabel() or ax.get_ylabel()


def test_the_studies_are_listed():
    out = subprocess.run([sys.executable, "-m", "pam", "list"], capture_output=True, text=True, check=True).stdout
    for name in ("seed003-rig", "seed003-fig2", "seed003-iso-path", "seed003-force"):
        assert name in out
        assert name in pam.scenarios.SCENARIOS


def test_bad_seed003_options_are_named():
    arm = _pam.Arm.seed003()
    cases = [
        (dict(observer_feedback=[True] * 7), "observer_feedback"),
        (dict(tool=(6, (0.0, 0.0, 0.07))), "tool"),
        (dict(observer_gain=20.0, observer_feedback=[True] * 3), "observer_feedback"),
        (dict(observer_gain=[20.0] * 3), "observer_gain"),
        (dict(observer_gain=-1.0), "observer_gain"),
        (dict(pressure="bang-bang"), "pressure"),
        (dict(pressure="flatness", flatness_gain=0.0), "flatness_gain"),
        (dict(co_contraction_bar=9.0), "co_contraction_bar"),
        (dict(observer_gain=20.0, tool=(9, (0.0, 0.0, 0.0))), "tool"),
    ]
    for options, name in cases:
        with pytest.raises(pam.PamError, match=f"`{name}`"):
            _pam.JointLoop(arm, pose_deg=POSE, **options)
    loop = _pam.JointLoop(arm, pose_deg=POSE)
    hold = _pam.JointTrajectory(POSE)
    for wrenches in (
        [(0.0, 5, (0.0,) * 6)],
        [(0.0, 0, (0.0,) * 5)],
        [(float("nan"), 0, (0.0,) * 6)],
        [(1.0, 0, (0.0,) * 6), (0.5, 0, (0.0,) * 6)],
        [(0.0, 0, (np.nan, 0.0, 0.0, 0.0, 0.0, 0.0))],
    ):
        with pytest.raises(pam.PamError, match="`wrenches`"):
            _pam.simulate_arm(arm, loop, hold, duration=0.01, wrenches=wrenches)
    with pytest.raises(pam.PamError, match="`trajectory` has 6 joints"):
        _pam.simulate_arm(arm, loop, _pam.JointTrajectory.sampled(np.zeros((5, 6))), duration=0.01)
    with pytest.raises(pam.PamError, match="`velocity_deg_s`"):
        _pam.JointTrajectory.sampled(np.zeros((5, 7)), velocity_deg_s=np.zeros((4, 7)))
    with pytest.raises(pam.PamError, match="`position_deg`"):
        _pam.JointTrajectory.sampled(np.full((5, 7), np.nan))
    with pytest.raises(pam.PamError, match="`targets`"):
        arm.chain.inverse_kinematics([5.0, 5.0, 5.0], np.zeros(7))
    with pytest.raises(pam.PamError, match="`active`"):
        arm.chain.inverse_kinematics([0.3, 0.0, 0.5], np.zeros(7), active=[True] * 3)


def test_the_loop_reports_its_options():
    arm = _pam.Arm.seed003()
    loop = _pam.JointLoop(arm, pose_deg=POSE, **seed003.arm_controller("c"))
    assert loop.pressure == "pi" and loop.feedforward == "full"
    assert loop.observer_gain == [seed003.OBSERVER_GAIN] * 7
    assert loop.observer_feedback == list(pam.SEED003_OBSERVER_FEEDBACK)
    # the tool defaults to the arm's first force site
    link, point = arm.sites[0]
    assert loop.tool == (link, tuple(point))
    plain = _pam.JointLoop(arm, pose_deg=POSE, pressure="flatness")
    assert plain.pressure == "flatness" and plain.observer_gain is None and plain.tool is None


def test_arm_parameters_round_trip():
    arm = _pam.Arm.seed003()
    again = _pam.Arm(arm.chain, arm.parameters(), sites=arm.sites)
    assert again.parameters() == arm.parameters()
    assert again.sites == arm.sites
    rig = _pam.Arm.seed003_rig()
    assert rig.dof == 1 and rig.joint_kinds == ["muscle"] and len(rig.sites) == 1


def test_sampled_trajectory_differentiates_by_central_differences():
    """A quadratic's central differences are exact inside: the velocity the
    loop reads is 2 a t and the acceleration 2 a."""
    ts, a = seed003.TS, 40.0
    t = np.arange(200) * ts
    q = np.tile(np.asarray(POSE), (len(t), 1))
    q[:, 0] += a * t**2
    arm = _pam.Arm.seed003()
    loop = _pam.JointLoop(arm, pose_deg=POSE, feedforward="full")
    run = seed003.simulate(arm, loop, _pam.JointTrajectory.sampled(q, ts=ts), duration=len(t) * ts)
    np.testing.assert_allclose(np.degrees(run["setpoint"][:, 0]), q[:, 0], atol=1e-9)
    inside = slice(1, len(t) - 1)
    np.testing.assert_allclose(np.degrees(run["setpoint_velocity"][inside, 0]), 2 * a * t[inside], rtol=1e-9, atol=1e-9)
