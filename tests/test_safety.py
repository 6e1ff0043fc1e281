"""Regression tests of the reliability issue's reproductions (docs/safety.md):
valve commands inside the valve's 0..10 V input, the null voltage the
valve's, physically impossible readings latched as faults, and the safe
states a faulted loop holds."""

import math

import pytest

import pam


# -- 1. valve commands and the null voltage ----------------------------------


def test_valve_commands_stay_inside_zero_to_ten_volts():
    # was valve_down = 18.0, no fault
    a = pam.CascadeLoop(null_voltage=9.0).step(60.0, 30.0, 6.0, 0.0)
    assert 0.0 <= a.valve_up <= 10.0
    assert a.valve_down == 10.0


@pytest.mark.parametrize("null", [1e300, 10.0, 0.0, -5.0, math.inf])
def test_nonsense_null_voltage_is_rejected(null):
    with pytest.raises(pam.PamError) as e:
        pam.CascadeLoop(null_voltage=null)
    assert e.value.parameter == "null_voltage"


def test_a_loop_null_must_be_the_rigs_valve_null():
    # the rig's MPYE closes at 5 V: a hold at 4 V would exhaust both muscles
    with pytest.raises(pam.PamError) as e:
        pam.simulate(pam.Rig(), pam.CascadeLoop(null_voltage=4.0), pam.Setpoint(30.0), duration=0.01)
    assert e.value.parameter == "null_voltage"


# -- 2. physically impossible readings ---------------------------------------


def test_a_pressure_below_vacuum_is_a_fault():
    loop = pam.CascadeLoop()
    loop.step(30.0, 30.0, 3.0, -1.0)
    assert loop.fault is None
    a = loop.step(30.0, 30.0, 3.0, -1.4)
    assert loop.fault == "measurement_out_of_range"
    assert (a.valve_up, a.valve_down) == (5.0, 5.0)


def test_a_ninety_degree_encoder_jump_is_a_fault():
    loop = pam.CascadeLoop()
    loop.step(30.0, 30.0, 3.0, 3.0)
    loop.step(30.0, 120.0, 3.0, 3.0)
    assert loop.fault == "angle_jump"
    # the bound is configurable (rad/s)
    loop = pam.CascadeLoop(max_joint_speed=1000.0)
    loop.step(30.0, 30.0, 3.0, 3.0)
    loop.step(30.0, 120.0, 3.0, 3.0)
    assert loop.fault is None


def test_a_frozen_encoder_under_saturated_valves_is_a_fault():
    loop = pam.CascadeLoop()
    ticks = 0
    while loop.fault is None and ticks < 1000:
        a = loop.step(60.0, 30.0, 3.0, 0.0)  # the encoder stuck at 30 deg
        ticks += 1
    assert loop.fault == "frozen_sensor"
    assert ticks == 126  # 0.25 s of rails at 2 ms, then the fault
    assert (a.valve_up, a.valve_down) == (5.0, 5.0)
    loop = pam.CascadeLoop(frozen_time=0.1)
    for _ in range(52):
        loop.step(60.0, 30.0, 3.0, 0.0)
    assert loop.fault == "frozen_sensor"


@pytest.mark.parametrize("bad", [dict(max_joint_speed=0.0), dict(max_joint_speed=math.nan), dict(frozen_time=-1.0)])
def test_bad_watchdog_bounds_are_named(bad):
    with pytest.raises(pam.PamError) as e:
        pam.CascadeLoop(**bad)
    assert e.value.parameter in bad


def test_a_pulling_force_setpoint_is_rejected():
    with pytest.raises(pam.PamError) as e:
        pam.HybridLoop(force_setpoint=[(0.0, -30.0)])
    assert e.value.parameter == "force_setpoint"
    loop = pam.HybridLoop(force_setpoint=[(0.0, 30.0)])
    with pytest.raises(pam.PamError) as e:
        loop.set_force_setpoint([(0.0, 30.0), (5.0, -30.0)])
    assert e.value.parameter == "force_setpoint"


# -- 3. the safe states (sag over 10 s in simulation: crates/pam-core sim tests)


def faulted(safe_state=None):
    loop = pam.CascadeLoop() if safe_state is None else pam.CascadeLoop(safe_state=safe_state)
    good = loop.step(34.0, 30.0, 4.0, 2.0)
    return loop, good, loop.step(34.0, math.nan, 4.0, 2.0)  # the encoder dies


def test_hold_closed_puts_both_valves_at_null():
    loop, _, a = faulted("hold_closed")
    assert loop.fault == "non_finite_measurement"
    assert (a.valve_up, a.valve_down) == (5.0, 5.0)


def test_vent_exhausts_both_muscles():
    _, _, a = faulted("vent")
    assert (a.valve_up, a.valve_down) == (0.0, 0.0)
    assert (a.pressure_ref_up_bar, a.pressure_ref_down_bar) == (0.0, 0.0)


def test_hold_pressure_is_the_default_and_tracks_the_last_references():
    loop, good, a = faulted("hold_pressure")
    _, _, default = faulted()
    assert (pam.CascadeLoop().step(34.0, math.nan, 4.0, 2.0).valve_up) == 5.0  # no good tick yet: closed
    assert (default.valve_up, default.valve_down) == (a.valve_up, a.valve_down)
    assert (a.pressure_ref_up_bar, a.pressure_ref_down_bar) == (good.pressure_ref_up_bar, good.pressure_ref_down_bar)
    assert a.valve_up < 5.0 < a.valve_down  # up above its reference, down below
    # a faulty pressure reading falls back to the closed hold, for good
    a = loop.step(34.0, 30.0, 4.0, -3.0)
    assert (a.valve_up, a.valve_down) == (5.0, 5.0)
    a = loop.step(34.0, 30.0, 4.0, 2.0)
    assert (a.valve_up, a.valve_down) == (5.0, 5.0)


def test_a_bad_safe_state_is_named():
    with pytest.raises(pam.PamError) as e:
        pam.CascadeLoop(safe_state="float")
    assert e.value.parameter == "safe_state"


# the interaction loops take the same safe states (their cascade's, unless given)

INTERACTION = [pam.HybridLoop, pam.ImpedanceLoop]


def faulted_loop(loop):
    loop.step(34.0, 30.0, 4.0, 2.0)
    return loop.step(34.0, math.nan, 4.0, 2.0)  # the encoder dies


@pytest.mark.parametrize("make", INTERACTION)
@pytest.mark.parametrize("safe_state, valves", [("hold_closed", (5.0, 5.0)), ("vent", (0.0, 0.0))])
def test_a_faulted_interaction_loop_commands_its_safe_state(make, safe_state, valves):
    loop = make(safe_state=safe_state)
    a = faulted_loop(loop)
    assert loop.fault == "non_finite_measurement"
    assert (a.valve_up, a.valve_down) == valves
    # the cascade's own safe state when none is given; the keyword wins over it
    a = faulted_loop(make(cascade=pam.CascadeLoop(safe_state=safe_state)))
    assert (a.valve_up, a.valve_down) == valves
    a = faulted_loop(make(cascade=pam.CascadeLoop(safe_state="hold_pressure"), safe_state=safe_state))
    assert (a.valve_up, a.valve_down) == valves


@pytest.mark.parametrize("make", INTERACTION)
def test_an_interaction_loop_holds_pressure_by_default(make):
    a, held = faulted_loop(make()), faulted_loop(make(safe_state="hold_pressure"))
    assert a.valve_up < 5.0 < a.valve_down  # tracking the last references, as the cascade's default does
    assert (a.valve_up, a.valve_down) == (held.valve_up, held.valve_down)


@pytest.mark.parametrize("make", INTERACTION)
def test_an_interaction_loops_bad_safe_state_is_named(make):
    with pytest.raises(pam.PamError) as e:
        make(safe_state="float")
    assert e.value.parameter == "safe_state"
