"""Scheduled sensor faults on an arm (docs/safety.md, "Fault injection"):
seed 003's 7-axis arm under its joint-space loop, PI pressure loops and
seed 003's flatness + observer loop, against every sensor fault kind on a
muscle joint, a motor joint and a muscle's pressure gauge, and a stuck
valve. Each run:
finite plant signals, valve commands in 0..10 V, detection on the tick
for what the gate can see, the safe state's commands while the fault is
latched, and tracking again after ``reset_at``."""

from __future__ import annotations

import numpy as np
import pytest

import pam
from pam import seed003

POSE = [0.0, 30.0, 0.0, 45.0, 0.0, 20.0, 0.0]
MOVED = [0.0, 35.0, 0.0, 45.0, 0.0, 20.0, 0.0]
AT, UNTIL, RESET, DURATION = 0.6, 0.9, 1.0, 2.0
#: Plant step (s): the default 0.1 ms resolves every joint's lag; 0.25 ms
#: keeps this matrix quick and is well inside RK4's bound (max_plant_dt).
PLANT_DT = 2.5e-4
MUSCLE, MOTOR = 1, 2  # joint 2 (shoulder pitch) is muscle-driven, joint 3 a motor
SEEN_AT_ONCE = {
    "muscle angle nan": pam.Fault("angle", "nan", at=AT, until=UNTIL, joint=MUSCLE),
    "motor angle nan": pam.Fault("angle", "nan", at=AT, until=UNTIL, joint=MOTOR),
    "muscle angle jump 5 deg": pam.Fault("angle", "jump", at=AT, until=UNTIL, value=5.0, joint=MUSCLE),
    "motor angle jump 5 deg": pam.Fault("angle", "jump", at=AT, until=UNTIL, value=5.0, joint=MOTOR),
    "p_up nan": pam.Fault("pressure_up", "nan", at=AT, until=UNTIL, joint=MUSCLE),
    "p_down jump -5 bar": pam.Fault("pressure_down", "jump", at=AT, until=UNTIL, value=-5.0, joint=MUSCLE),
}
#: Plausible readings no check can see (docs/safety.md); the arm holds a
#: pose while they last, so a stale or stuck angle shows no jump when it
#: returns. The bound is the largest joint error they may cause (deg).
#: A stale or stuck angle: the loop acts on a frozen reading; if the joint
#: moved more than ``speed * Ts`` meanwhile, the rate check sees the jump on
#: the tick the reading comes back, else nothing sees it.
STALE = {
    "muscle angle stuck": pam.Fault("angle", "stuck", at=AT, until=UNTIL, joint=MUSCLE),
    "muscle angle dropout": pam.Fault("angle", "dropout", at=AT, until=UNTIL, joint=MUSCLE),
}
UNSEEN_DEPARTURE_DEG = {
    "muscle angle bias 0.5 deg": (pam.Fault("angle", "bias", at=AT, until=UNTIL, value=0.5, joint=MUSCLE), 2.0),
    "p_up bias 0.3 bar": (pam.Fault("pressure_up", "bias", at=AT, until=UNTIL, value=0.3, joint=MUSCLE), 2.0),
    "p_down dropout": (pam.Fault("pressure_down", "dropout", at=AT, until=UNTIL, joint=MUSCLE), 2.0),
}
LOOPS = {
    "pi": dict(feedforward="gravity"),
    "seed003": seed003.arm_controller("c-flatness"),
}


@pytest.fixture(scope="module")
def arm() -> pam.Arm:
    return pam.Arm.seed003()


def run(
    arm: pam.Arm, loop: str, faults: list[pam.Fault], safe_state: str | None = None, duration: float = DURATION
) -> pam.Run:
    options = dict(LOOPS[loop])
    if safe_state is not None:
        options["safe_state"] = safe_state
    trajectory = pam.JointTrajectory(POSE, ts=0.0005, moves=[(0.1, 0.4, MOVED)])
    return pam.simulate(
        arm, pam.JointLoop(arm, pose_deg=POSE, **options), trajectory, duration=duration,
        faults=faults, reset_at=[RESET], plant_dt=PLANT_DT,
    )


@pytest.fixture(scope="module")
def clean(arm: pam.Arm) -> dict[str, pam.Run]:
    return {loop: run(arm, loop, []) for loop in LOOPS}


def muscles(arm: pam.Arm) -> list[int]:
    return [k for k, kind in enumerate(arm.joint_kinds) if kind == "muscle"]


def common_checks(r: pam.Run, arm: pam.Arm) -> None:
    """The plant's signals finite throughout (a motor joint has no
    pressures: NaN by design), every command finite and in range."""
    for name in ("angle", "velocity"):
        assert np.isfinite(r[name]).all(), name
    for name in ("pressure_up", "pressure_down"):
        assert np.isfinite(r[name][:, muscles(arm)]).all(), name
    first = int(np.searchsorted(r.time, AT - 1e-9))
    assert np.isfinite(r["measured_angle"][:first]).all()
    assert (r["fault_code"][:first] == 0).all()
    for v in (r["valve_up"], r["valve_down"]):
        assert np.isfinite(v).all() and (v >= 0.0).all() and (v <= 10.0).all()


def recovered(r: pam.Run, clean: pam.Run) -> None:
    """After the reset no fault is latched and every joint is back within
    1 deg of its set-point over the last 0.2 s (as on the rig), where the
    fault-free run is within 0.5 deg."""
    after = r.time > RESET
    assert (r["fault_code"][after] == 0).all()
    end = r.time > DURATION - 0.2
    assert np.abs(clean.angle_deg[end] - clean.setpoint_deg[end]).max() < 0.5
    error = np.abs(r.angle_deg[end] - r.setpoint_deg[end]).max()
    assert error < 1.0, error


@pytest.mark.parametrize("loop", list(LOOPS))
@pytest.mark.parametrize("label", list(SEEN_AT_ONCE))
def test_what_the_gate_sees_is_caught_on_the_tick(arm, clean, loop, label):
    r = run(arm, loop, [SEEN_AT_ONCE[label]])
    common_checks(r, arm)
    (event,) = r.fault_events()
    assert event.latency_ticks == 0, event
    # while latched (hold pressure, the default): motors at zero torque,
    # the muscle joints' references frozen at the last good tick's
    held = (r.time > AT + 0.01) & (r.time < RESET)
    assert (r["motor_torque_command"][held] == 0.0).all()
    refs = r["pressure_ref_up"][held]
    assert np.ptp(refs, axis=0).max() == 0.0
    recovered(r, clean[loop])


@pytest.mark.parametrize("loop", list(LOOPS))
@pytest.mark.parametrize("label", list(UNSEEN_DEPARTURE_DEG))
def test_plausible_readings_are_not_reported_and_stay_bounded(arm, clean, loop, label):
    fault, bound = UNSEEN_DEPARTURE_DEG[label]
    r = run(arm, loop, [fault])
    common_checks(r, arm)
    (event,) = r.fault_events()
    assert event.detected is None, event
    window = (r.time >= AT) & (r.time < RESET)
    departure = np.abs(r.angle_deg[window] - r.setpoint_deg[window]).max()
    assert departure < bound, departure
    recovered(r, clean[loop])


@pytest.mark.parametrize("loop", list(LOOPS))
@pytest.mark.parametrize("label", list(STALE))
def test_a_stale_angle_is_seen_when_it_comes_back_or_not_at_all(arm, clean, loop, label):
    r = run(arm, loop, [STALE[label]])
    common_checks(r, arm)
    (event,) = r.fault_events()
    if event.detected is not None:
        assert event.code == "angle_jump" and event.detected == pytest.approx(UNTIL), event
    window = (r.time >= AT) & (r.time < RESET)
    assert np.abs(r.angle_deg[window] - r.setpoint_deg[window]).max() < 3.0
    recovered(r, clean[loop])


@pytest.mark.parametrize("loop", list(LOOPS))
def test_a_stuck_valve_is_not_seen_and_throws_the_joint(arm, loop):
    """A shoulder valve stuck at 8 V for 0.3 s: no check sees it (the
    readings stay plausible), the commands stay in range, the shoulder is
    thrown 30-45 deg (docs/safety.md), and after the reset the loop brings
    every joint back within 2 deg by the end of a 3 s run (the elbow,
    thrown too, is the slowest)."""
    fault = pam.Fault("valve_up", "stuck", at=AT, until=UNTIL, value=8.0, joint=MUSCLE)
    r = run(arm, loop, [fault], duration=3.0)
    common_checks(r, arm)
    (event,) = r.fault_events()
    assert event.detected is None, event
    window = (r.time >= AT) & (r.time < RESET)
    assert 30.0 < np.abs(r.angle_deg[window] - r.setpoint_deg[window]).max() < 45.0
    assert (r["fault_code"] == 0).all()
    end = r.time > 2.8
    assert np.abs(r.angle_deg[end] - r.setpoint_deg[end]).max() < 2.0


@pytest.mark.parametrize("safe_state", ["hold_closed", "vent"])
def test_a_latched_arm_commands_the_chosen_safe_state(arm, safe_state):
    r = run(arm, "pi", [SEEN_AT_ONCE["muscle angle nan"]], safe_state=safe_state)
    held = (r.time > AT + 0.01) & (r.time < RESET)
    volts = 0.0 if safe_state == "vent" else 5.0
    for name in ("valve_up", "valve_down"):
        assert (r[name][held][:, muscles(arm)] == volts).all(), name
    assert (r["motor_torque_command"][held] == 0.0).all()


def test_the_hold_pressure_keeps_the_arm_up_where_closed_lets_it_sag(arm):
    """A dead shoulder encoder latches the fault; over the 0.4 s until the
    reset, holding the last pressures keeps the muscle joints nearer their
    pose than the closed hold (the valves leak)."""
    fault = pam.Fault("angle", "nan", at=AT, joint=MUSCLE)
    drift = {}
    for state in ("hold_pressure", "hold_closed"):
        r = run(arm, "pi", [fault], safe_state=state)
        held = r.time > AT
        m = muscles(arm)
        drift[state] = np.abs(r.angle_deg[held][:, m] - r.angle_deg[held][0, m]).max()
    assert drift["hold_pressure"] < drift["hold_closed"], drift


@pytest.mark.parametrize(
    "fault, names",
    [
        (pam.Fault("angle", "nan", at=AT), "must name its `joint`"),
        (pam.Fault("angle", "nan", at=AT, joint=7), "joints 0 to 6"),
        (pam.Fault("pressure_up", "nan", at=AT, joint=MOTOR), "has no muscles"),
        (pam.Fault("valve_up", "stuck", at=AT, value=8.0, joint=MOTOR), "has no muscles"),
        (pam.Fault("supply", "drop", at=AT, value=1.0, joint=MUSCLE), "an arm takes 'angle' faults"),
        (pam.Fault("load_cell", "nan", at=AT, joint=MUSCLE), "an arm takes 'angle' faults"),
    ],
)
def test_faults_an_arm_cannot_take_are_named(arm, fault, names):
    with pytest.raises(pam.PamError, match="faults") as info:
        run(arm, "pi", [fault])
    assert names in str(info.value)


def test_a_joint_on_the_rig_is_refused():
    with pytest.raises(pam.PamError, match="`joint` is for an arm"):
        pam.simulate(pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0), duration=0.5,
                     faults=[pam.Fault("angle", "nan", at=0.1, joint=0)])
