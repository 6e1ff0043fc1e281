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
