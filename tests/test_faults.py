"""Scheduled faults (docs/safety.md, "Fault injection"): every loop kind
``pam.simulate`` runs on the rig against every fault kind; the detection
bounds of docs/safety.md; the ``faults`` scenario's table; progress on long
runs."""

from __future__ import annotations

import numpy as np
import pytest

import pam
from pam import _pam
from pam import faults as pf

TS = 0.002
#: The gate's bounds (docs/safety.md): a NaN or an out-of-range reading on
#: the tick it arrives; an angle jump beyond speed * Ts on its tick; a stale
#: or stuck angle at the latest on the tick it comes back (the jump) when
#: the arm moved more than speed * Ts meanwhile.
SEEN_AT_ONCE = {"angle nan", "angle jump 5 deg", "p_up nan", "p_up jump -5 bar", "load cell nan"}
SEEN_WHEN_BACK = {"angle dropout", "angle stuck 41 deg"}
#: Faults no check can see (docs/safety.md): the largest departure from
#: the set-point each may cause under any of the four loops in the study's
#: 0.3 s window (deg; a stuck pressure gauge throws the hybrid loop's arm
#: most of its travel).
UNSEEN_DEPARTURE_DEG = {
    "angle bias 0.5 deg": 5.0,
    "p_up dropout": 7.0,
    "p_up stuck 2 bar": 45.0,
    "p_up bias 0.3 bar": 2.0,
    "valve_up stuck 8 V": 10.0,
    "supply drop 3 bar": 3.0,
}
JUMP_BOUND_DEG = np.degrees(20.0 * TS)  # the gate's default speed (20 rad/s) * Ts


def loops(safe_state: str) -> dict[str, object]:
    cascade = lambda: _pam.CascadeLoop(safe_state=safe_state)  # noqa: E731
    return {
        "cascade": cascade(),
        "hybrid": _pam.HybridLoop(cascade=cascade()),
        "impedance": _pam.ImpedanceLoop(cascade=cascade()),
        "calibration": _pam.CalibrationLoop(cascade=cascade()),
    }


def test_the_matrix_covers_every_fault_kind_and_loop_kind():
    kinds = {(f.target, f.kind) for f in pf.fault_kinds().values()}
    sensors = {"angle", "pressure_up", "load_cell"}
    assert {(s, k) for s in ("angle", "pressure_up") for k in ("nan", "dropout", "stuck", "bias", "jump")} <= kinds
    assert {("load_cell", "nan"), ("valve_up", "stuck"), ("supply", "drop")} <= kinds
    assert {t for t, _ in kinds} >= sensors
    assert set(pf.fault_kinds()) == SEEN_AT_ONCE | SEEN_WHEN_BACK | set(UNSEEN_DEPARTURE_DEG)


@pytest.mark.parametrize("loop_name", ["cascade", "hybrid", "impedance", "calibration"])
@pytest.mark.parametrize("label", list(pf.fault_kinds()))
def test_fault_matrix(loop_name, label):
    fault = pf.fault_kinds()[label]
    loop = loops("hold_closed")[loop_name]
    run = pf.run_fault(fault, loop)
    t, code = run.time, run["fault_code"]
    first = int(round(pf.AT / TS))
    end = int(round(pf.UNTIL / TS))
    reset = int(round(pf.RESET / TS))
    # the plant's signals finite throughout, every signal finite up to the fault
    for name in ("angle", "velocity", "pressure_up", "pressure_down", "muscle_torque"):
        assert np.isfinite(run[name]).all(), name
    for name in ("measured_angle", "valve_up", "valve_down", "pressure_ref_up", "pressure_ref_down"):
        assert np.isfinite(run[name][:first]).all(), name
    assert (code[:first] == 0).all()
    # the valve commands in 0..10 V and never NaN, always
    for v in (run["valve_up"], run["valve_down"]):
        assert np.isfinite(v).all() and (v >= 0.0).all() and (v <= 10.0).all()
    (event,) = run.fault_events()
    assert event.injection.start == pytest.approx(t[first]) and event.injection.end == pytest.approx(t[end])
    if label in SEEN_AT_ONCE:
        assert event.latency_ticks == 0, event
    elif label in SEEN_WHEN_BACK:
        # the stale reading hides the arm's departure until it comes back
        assert event.latency_ticks is not None and event.latency_ticks <= end - first, event
        m = np.degrees(run["measured_angle"])
        assert abs(m[end] - m[end - 1]) > JUMP_BOUND_DEG and event.code == "angle_jump"
    else:
        # not detected, and honest about it: how far the arm goes
        assert event.detected is None and (code == 0).all(), event
        departure = np.abs(run.angle_deg - run.setpoint_deg)[first:reset].max()
        assert departure < UNSEEN_DEPARTURE_DEG[label], departure
    if event.detected is not None:
        # from the detection to the reset: the safe state's commands (closed: both at the 5 V null)
        k = first + event.latency_ticks
        assert (code[k:reset] != 0).all()
        assert (run["valve_up"][k:reset] == 5.0).all() and (run["valve_down"][k:reset] == 5.0).all()
    # the reset clears the fault, and the loop tracks again
    assert (code[reset:] == 0).all()
    tail = t >= t[-1] - 0.2
    assert np.abs(run.angle_deg - run.setpoint_deg)[tail].max() < pf.RECOVERED_DEG


@pytest.mark.parametrize("safe_state", ["vent", "hold_pressure"])
@pytest.mark.parametrize("label", sorted(SEEN_AT_ONCE))
def test_after_detection_the_commands_are_the_safe_states(safe_state, label):
    run = pf.run_fault(pf.fault_kinds()[label], _pam.CascadeLoop(safe_state=safe_state))
    first, reset = int(round(pf.AT / TS)), int(round(pf.RESET / TS))
    up, down = run["valve_up"][first:reset], run["valve_down"][first:reset]
    if safe_state == "vent":
        assert (up == 0.0).all() and (down == 0.0).all()
        return
    refs = np.stack([run["pressure_ref_up"], run["pressure_ref_down"]])
    if label == "p_up nan" or label == "p_up jump -5 bar":
        # a pressure reading is the bad one: held closed instead
        assert (up == 5.0).all() and (down == 5.0).all()
    else:
        # the pressure loops hold the last good references
        assert (refs[:, first:reset] == refs[:, [first - 1]]).all()
        p_true = np.stack([run["pressure_up"], run["pressure_down"]])
        assert np.abs(p_true[:, reset - 1] - refs[:, first - 1]).max() < 0.1e5
        assert pf.safe_state_held(run, first, reset, safe_state)


def test_without_faults_a_run_is_bit_for_bit_the_plain_run():
    """The wrappers read and drive as the plain rig does until a fault starts."""
    f = pf.fault_kinds()["angle nan"]
    plain = pf.run_fault(f, reset=False, duration=0.6)
    late = pam.simulate(
        _pam.Rig(tip_mass=3.0), _pam.CascadeLoop(),
        _pam.Setpoint(pf.START_DEG, slope_deg_s=20.0, steps=[(pf.MOVE_AT, pf.TARGET_DEG)]),
        duration=0.6, plant_dt=pf.PLANT_DT,
    )
    k = int(round(pf.AT / TS))
    for name in late.keys():
        np.testing.assert_array_equal(plain[name][:k], late[name][:k], err_msg=name)


def test_stale_and_stuck_readings_hold_their_value():
    run = pf.run_fault(pf.fault_kinds()["angle dropout"], reset=False)
    first, end = int(round(pf.AT / TS)), int(round(pf.UNTIL / TS))
    m = run["measured_angle"]
    assert (m[first:end] == m[first - 1]).all()
    run = pf.run_fault(pf.fault_kinds()["angle stuck 41 deg"], reset=False)
    np.testing.assert_allclose(np.degrees(run["measured_angle"][first:end]), 41.0, rtol=1e-12)
    bias = pf.run_fault(pf.fault_kinds()["angle bias 0.5 deg"], reset=False)
    truth = bias["angle"][first:end]
    step = 2 * np.pi / 180_000
    np.testing.assert_allclose(np.degrees(bias["measured_angle"][first:end] - np.round(truth / step) * step), 0.5, rtol=1e-9)


@pytest.mark.parametrize(
    "args, kwargs, parameter",
    [
        (("elbow", "nan"), {"at": 0.1}, "target"),
        (("valve_up", "nan"), {"at": 0.1}, "kind"),
        (("angle", "nan"), {"at": -1.0}, "at"),
        (("angle", "nan"), {"at": 0.5, "until": 0.4}, "until"),
        (("angle", "nan"), {"at": 0.1, "value": 1.0}, "value"),
        (("angle", "bias"), {"at": 0.1}, "value"),
        (("valve_up", "stuck"), {"at": 0.1, "value": 11.0}, "value"),
        (("supply", "drop"), {"at": 0.1, "value": float("nan")}, "value"),
    ],
)
def test_a_bad_fault_is_a_named_error(args, kwargs, parameter):
    with pytest.raises(pam.PamError) as err:
        pam.Fault(*args, **kwargs)
    assert err.value.parameter == parameter


def test_times_outside_the_run_and_an_impossible_drop_are_named():
    run = lambda **kw: pam.simulate(pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0), duration=0.1, **kw)  # noqa: E731
    for kwargs, parameter in [
        ({"faults": [pam.Fault("angle", "nan", at=0.2)]}, "faults"),
        ({"faults": [pam.Fault("angle", "nan", at=0.05, until=0.2)]}, "faults"),
        ({"faults": [pam.Fault("supply", "drop", at=0.05, value=6.5)]}, "faults"),
        ({"reset_at": [0.1]}, "reset_at"),
        ({"reset_at": [float("nan")]}, "reset_at"),
    ]:
        with pytest.raises(pam.PamError) as err:
            run(**kwargs)
        assert err.value.parameter == parameter
    # on an arm a fault names its joint (tests/test_faults_arm.py)
    with pytest.raises(pam.PamError, match="must name its `joint`"):
        arm = pam.Arm.seed003_rig()
        pam.simulate(arm, pam.JointLoop(arm, pose_deg=[0.0]), pam.JointTrajectory([0.0]), duration=0.01,
                     faults=[pam.Fault("angle", "nan", at=0.0)])


def test_the_faults_scenario_table():
    """The scenario's numbers against the bounds above."""
    result = pam.scenarios.SCENARIOS["faults"]()
    rows = {o.label: o for o in result.outcomes}
    assert set(rows) == set(pf.fault_kinds())
    for label, o in rows.items():
        assert o.recovered, label
        if label in SEEN_AT_ONCE:
            assert o.detected and o.latency_ms == 0.0 and o.safe_state, label
        elif label in SEEN_WHEN_BACK:
            assert o.detected and o.latency_ms <= (pf.UNTIL - pf.AT) * 1e3 + 1e-9 and o.safe_state, label
        else:
            assert not o.detected and o.departure_deg < UNSEEN_DEPARTURE_DEG[label], label
    table = result.summary().splitlines()
    assert len(table) == 1 + len(rows) and all(label in "\n".join(table) for label in rows)


LONG = {"duration": 420.0, "plant_dt": 2e-3}  # 210 000 ticks, one plant step each


def test_a_long_run_shows_progress_and_gives_the_same_bits(capfd):
    args = (pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0, steps=[(1.0, 35.0)]))
    quiet = pam.simulate(*args, progress=False, **LONG)
    assert capfd.readouterr().err == ""
    shown = pam.simulate(*args, **LONG)
    err = capfd.readouterr().err
    assert "210000" in err and "100" in err
    for name in quiet.keys():
        np.testing.assert_array_equal(quiet[name], shown[name], err_msg=name)
    pam.simulate(*args, duration=1.0)
    assert capfd.readouterr().err == ""
    pam.simulate(*args, duration=1.0, progress=True)
    assert "500" in capfd.readouterr().err


def test_the_run_goes_in_chunks_and_stops_when_interrupted():
    calls = []
    _pam.simulate(pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0), duration=50.0, plant_dt=2e-3,
                  progress=lambda done, ticks: calls.append((done, ticks)))
    assert calls == [(10_000, 25_000), (20_000, 25_000), (25_000, 25_000)]

    def interrupt(done, ticks):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _pam.simulate(pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0), duration=50.0, plant_dt=2e-3,
                      progress=interrupt)
    with pytest.raises(pam.PamError) as err:
        _pam.simulate(pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0), duration=0.1, progress=3.0)
    assert err.value.parameter == "progress"


def test_a_run_with_faults_saves_and_loads(tmp_path):
    run = pf.run_fault(pf.fault_kinds()["angle nan"])
    back = pam.load_run(run.save(tmp_path / "r.npz"))
    assert back.resets == run.resets and len(back.injected) == 1
    assert repr(back.injected[0].fault) == repr(run.injected[0].fault)
    same = lambda e: (e.injection.start, e.injection.end, e.detected, e.latency_ticks, e.code)  # noqa: E731
    assert [same(e) for e in back.fault_events()] == [same(e) for e in run.fault_events()]
