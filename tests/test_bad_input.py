"""Bad input on the public API: named ``PamError`` (a ``ValueError``) for
rejected parameters, the safe command for bad readings, and a Hypothesis
fuzz showing that arbitrary floats give a result or a ``ValueError``, never
another exception and never a crash (docs/architecture.md)."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pam

NAN, INF = math.nan, math.inf
X0 = np.array([0.5, 0.0, 3e5, 3e5, 0.0, 0.0])


def raises_named(parameter, fn, *args, **kwargs):
    with pytest.raises(pam.PamError) as info:
        fn(*args, **kwargs)
    err = info.value
    assert isinstance(err, ValueError)
    assert err.parameter == parameter, (err.parameter, str(err))
    assert parameter in str(err)
    return err


def test_pam_error_is_a_value_error():
    assert issubclass(pam.PamError, ValueError)


# ---------------------------------------------------------------------------
# constructors


@pytest.mark.parametrize("value", [NAN, INF, -INF, -1.0, -1e-9])
def test_tip_mass(value):
    raises_named("tip_mass", pam.Rig, tip_mass=value)


@pytest.mark.parametrize(
    "kwargs, parameter",
    [
        (dict(plane="diagonal"), "plane"),
        (dict(plane=""), "plane"),
        (dict(friction=NAN), "friction"),
        (dict(friction=-0.1), "friction"),
        (dict(arm_mass=0.0), "arm_mass"),
        (dict(arm_length=INF), "arm_length"),
        (dict(upper_stop_deg=NAN), "upper_stop_deg"),
        (dict(upper_stop_deg=70.0), "upper_stop_deg"),  # above the lower stop
        (dict(lower_stop_deg=-INF), "lower_stop_deg"),
        (dict(stop_stiffness=0.0), "stop_stiffness"),
        (dict(contact_radius=-1.0), "contact_radius"),
        (dict(supply_bar=0.5), "supply_bar"),  # below the atmosphere
        (dict(supply_bar=NAN), "supply_bar"),
        (dict(polytropic=1.5), "polytropic"),
        (dict(dead_volume_cm3=-1.0), "dead_volume_cm3"),
        (dict(valve_conductance=0.0), "valve_conductance"),
        (dict(valve_critical_ratio=1.0), "valve_critical_ratio"),
        (dict(spool_time_constant=0.0), "spool_time_constant"),
        (dict(valve_dead_band=NAN), "valve_dead_band"),
        (dict(valve_leak_fraction=0.5), "valve_leak_fraction"),
        (dict(hysteresis_band_n=0.0), "hysteresis_band_n"),
        (dict(hysteresis_band_n=-40.0), "hysteresis_band_n"),
        (dict(hysteresis_band_n=NAN), "hysteresis_band_n"),
        (dict(hysteresis_band_n=1e308), "hysteresis_band_n"),  # the stiffnesses overflow
        (dict(hysteresis=False, hysteresis_band_n=INF), "hysteresis_band_n"),  # checked even when off
    ],
)
def test_rig_parameters_are_named(kwargs, parameter):
    raises_named(parameter, pam.Rig, **kwargs)


@pytest.mark.parametrize(
    "kwargs, parameter",
    [
        (dict(ts=0.0), "ts"),
        (dict(ts=-0.002), "ts"),
        (dict(ts=NAN), "ts"),
        (dict(ts=INF), "ts"),
        (dict(kp=NAN), "kp"),
        (dict(kp=-1.0), "kp"),
        (dict(ki=INF), "ki"),
        (dict(kd=-INF), "kd"),
        (dict(derivative_filter=NAN), "derivative_filter"),
        (dict(derivative_filter=-1.0), "derivative_filter"),
        (dict(out_min=NAN), "out_min"),
        (dict(out_max=NAN), "out_max"),
        (dict(out_min=1.0, out_max=-1.0), "out_min"),
        (dict(derivative_on="setpoint"), "derivative_on"),
        (dict(anti_windup="none"), "anti_windup"),
        (dict(anti_windup="back_calculation", tracking_gain=0.0), "tracking_gain"),
        (dict(anti_windup="back_calculation", tracking_gain=NAN), "tracking_gain"),
    ],
)
def test_pid_parameters_are_named(kwargs, parameter):
    base = dict(ts=0.01, kp=1.0)
    base.update(kwargs)
    raises_named(parameter, pam.Pid, **base)


@pytest.mark.parametrize(
    "kwargs, parameter",
    [
        (dict(ts=0.0), "ts"),
        (dict(ts=-1.0), "ts"),
        (dict(ts=NAN), "ts"),
        (dict(position_gains=(NAN, 1.2, 0.04)), "position_kp"),
        (dict(position_gains=(0.21, INF, 0.04)), "position_ki"),
        (dict(position_gains=(0.21, 1.2, -0.04)), "position_kd"),
        (dict(position_derivative_filter=NAN), "position_derivative_filter"),
        (dict(position_derivative_on="x"), "position_derivative_on"),
        (dict(pressure_gains=(INF, 4.0)), "pressure_kp"),
        (dict(pressure_gains=(4.0, NAN)), "pressure_ki"),
        (dict(mean_pressure_bar=NAN), "mean_pressure_bar"),
        (dict(mean_pressure_bar=7.0), "mean_pressure_bar"),  # above the rating
        (dict(max_pressure_bar=-6.0), "max_pressure_bar"),
        (dict(null_voltage=0.0), "null_voltage"),
    ],
)
def test_cascade_parameters_are_named(kwargs, parameter):
    raises_named(parameter, pam.CascadeLoop, **kwargs)


@pytest.mark.parametrize(
    "args, kwargs, parameter",
    [
        ((NAN,), {}, "initial_deg"),
        ((30.0,), dict(ts=0.0), "ts"),
        ((30.0,), dict(ts=-0.002), "ts"),
        ((30.0,), dict(slope_deg_s=0.0), "slope_deg_s"),
        ((30.0,), dict(slope_deg_s=NAN), "slope_deg_s"),
        ((30.0,), dict(steps=[(NAN, 40.0)]), "steps"),
        ((30.0,), dict(steps=[(0.5, INF)]), "steps"),
        ((30.0,), dict(steps=[(1.0, 40.0), (0.5, 30.0)]), "steps"),  # times must not decrease
        ((30.0,), dict(steps=[(float(i), 1.0) for i in range(100)]), "steps"),  # capacity
    ],
)
def test_setpoint_parameters_are_named(args, kwargs, parameter):
    raises_named(parameter, pam.Setpoint, *args, **kwargs)


# ---------------------------------------------------------------------------
# calls


@pytest.mark.parametrize("dt", [0.0, -1e-4, NAN, INF, -INF])
def test_rk4_dt(dt):
    raises_named("dt", pam.Rig().rk4_step, X0, 5.0, 5.0, dt)


@pytest.mark.parametrize("n", [0, 1, 5, 7, 12])
@pytest.mark.parametrize("method", ["derivatives", "rk4_step", "mechanical_energy", "muscle_forces", "contact_force"])
def test_wrong_state_length(method, n):
    rig = pam.Rig()
    args = {"derivatives": (5.0, 5.0), "rk4_step": (5.0, 5.0, 1e-4)}.get(method, ())
    raises_named("state", getattr(rig, method), np.zeros(n), *args)


@pytest.mark.parametrize(
    "args, parameter",
    [((90.0,), "angle_deg"), ((NAN,), "angle_deg"), ((30.0, NAN), "mean_pressure_bar"), ((30.0, -3.0), "mean_pressure_bar")],
)
def test_equilibrium(args, parameter):
    raises_named(parameter, pam.Rig().equilibrium, *args)


def _sim(loop=None, **kw):
    """A short pam.simulate of the default set-up with ``kw`` overriding."""
    kw.setdefault("duration", 0.01)
    return pam.simulate(pam.Rig(), loop or pam.CascadeLoop(), pam.Setpoint(30.0), **kw)


@pytest.mark.parametrize(
    "kwargs, parameter",
    [
        (dict(duration=0.0), "duration"),
        (dict(duration=-1.0), "duration"),
        (dict(duration=NAN), "duration"),
        (dict(duration=INF), "duration"),
        (dict(duration=1e9), "duration"),  # too many ticks for one run
        (dict(plant_dt=0.0), "plant_dt"),
        (dict(plant_dt=-1e-4), "plant_dt"),
        (dict(plant_dt=NAN), "plant_dt"),
        (dict(plant_dt=3e-4), "plant_dt"),  # Ts is not a whole multiple
        (dict(plant_dt=0.01), "plant_dt"),  # longer than Ts
        (dict(initial_angle_deg=NAN), "initial_angle_deg"),
        (dict(initial_angle_deg=80.0), "initial_angle_deg"),
        (dict(pressure_noise_bar=-0.1), "pressure_noise_bar"),
        (dict(pressure_noise_bar=INF), "pressure_noise_bar"),
        (dict(encoder_pulses_per_turn=0), "encoder_pulses_per_turn"),
        (dict(loop=pam.CascadeLoop(ts=0.001)), "setpoint.ts"),  # set-point sampled at another rate
    ],
)
def test_simulate_parameters_are_named(kwargs, parameter):
    raises_named(parameter, _sim, **kwargs)


@pytest.mark.parametrize(
    "kwargs",
    [dict(encoder_pulses_per_turn=-1), dict(seed=-1)],
    ids=["encoder_pulses_per_turn=-1", "seed=-1"],
)
def test_simulate_negative_integers(kwargs):
    with pytest.raises(ValueError):
        _sim(**kwargs)


def test_simulate_tiny_plant_dt_is_rejected_not_run():
    code = textwrap.dedent(
        """
        import sys; sys.path[:0] = %r
        import signal
        import pam
        # The clock starts after the import, which a loaded machine slows:
        # the default SIGALRM action ends the process, whatever it runs.
        signal.alarm(3)
        try:
            pam.simulate(pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0), duration=0.002, plant_dt=1e-300)
        except ValueError:
            print("ValueError")
        """
        % (sys.path,)
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    if out.returncode == -signal.SIGALRM:
        pytest.fail("pam.simulate(plant_dt=1e-300) still running after 3 s")
    assert out.stdout.strip() == "ValueError", out


@pytest.mark.parametrize(
    "kwargs, parameter",
    [
        (dict(opening=1.5), "opening"),
        (dict(opening=-0.1), "opening"),
        (dict(opening=NAN), "opening"),
        (dict(conductance=0.0), "conductance"),
        (dict(conductance=NAN), "conductance"),
        (dict(critical_ratio=1.0), "critical_ratio"),
        (dict(temperature=0.0), "temperature"),
        (dict(temperature=INF), "temperature"),
    ],
)
def test_valve_mass_flow_parameters(kwargs, parameter):
    raises_named(parameter, pam.valve_mass_flow, [7e5], [1e5], **kwargs)


def test_array_length_mismatches():
    raises_named("p_to_pa", pam.valve_mass_flow, [7e5, 6e5], [1e5])
    raises_named("contraction", pam.muscle_force, [3e5, 3e5], [0.1])
    raises_named("measurements", pam.Pid(ts=0.01, kp=1.0).run, [1.0, 2.0], [1.0])
    raises_named("rest_length", pam.muscle_volume, [0.1], rest_length=0.0)
    raises_named("rest_length", pam.muscle_volume, [0.1], rest_length=NAN)


def test_pid_calls():
    p = pam.Pid(ts=0.01, kp=1.0, ki=1.0)
    raises_named("output", p.set_output, NAN)
    raises_named("kp", p.retune, kp=NAN)
    raises_named("ki", p.retune, ki=-1.0)
    raises_named("dp_bar", pam.CascadeLoop().preset_pressure_difference, INF)


# ---------------------------------------------------------------------------
# run-time safety of the cascade


@pytest.mark.parametrize("bad", [NAN, INF, -INF])
@pytest.mark.parametrize("slot", [1, 2, 3])
def test_cascade_bad_measurement_gives_safe_command(slot, bad):
    loop = pam.CascadeLoop()
    loop.step(31.0, 30.0, 3.0, 3.0)
    args = [31.0, 30.0, 3.0, 3.0]
    args[slot] = bad
    a = loop.step(*args)
    if slot == 1:
        # a bad encoder: the default safe state holds the last pressures
        # (docs/safety.md), closing the valves only on a bad pressure reading
        assert (a.pressure_ref_up_bar, a.pressure_ref_down_bar) == pytest.approx((2.79, 3.21))
        assert 0.0 <= a.valve_up <= 10.0 and 0.0 <= a.valve_down <= 10.0
        args[2] = NAN
        a = loop.step(*args)
    assert (a.valve_up, a.valve_down) == (5.0, 5.0)
    assert loop.fault == "non_finite_measurement"
    # latched until reset
    a = loop.step(31.0, 30.0, 3.0, 3.0)
    assert (a.valve_up, a.valve_down) == (5.0, 5.0)
    assert loop.fault == "non_finite_measurement"
    loop.reset()
    assert loop.fault is None
    a = loop.step(31.0, 30.0, 3.0, 3.0)
    assert a.valve_up != 5.0


def test_cascade_bad_setpoint_and_overflowing_command():
    loop = pam.CascadeLoop(null_voltage=4.0)
    a = loop.step(NAN, 30.0, 3.0, 3.0)
    assert (a.valve_up, a.valve_down) == (4.0, 4.0)
    assert loop.fault == "non_finite_setpoint"
    loop = pam.CascadeLoop()
    a = loop.step(1e308, -1e308, 1e308, -1e308)  # finite inputs, overflowing arithmetic
    assert math.isfinite(a.valve_up) and math.isfinite(a.valve_down)
    assert 0.0 <= a.valve_up <= 10.0 and 0.0 <= a.valve_down <= 10.0


@pytest.mark.parametrize("make", [pam.CascadeLoop, pam.HybridLoop, pam.ImpedanceLoop])
@pytest.mark.parametrize(
    "reading",
    [(1e300, 3.0, 3.0), (30.0, 16.0, 3.0), (30.0, 3.0, -2.0)],  # deg, bar, bar
)
def test_readings_beyond_any_sensor_hold_the_valves(make, reading):
    loop = make()
    a = loop.step(30.0, *reading)
    assert (a.valve_up, a.valve_down) == (5.0, 5.0)
    assert loop.fault == "measurement_out_of_range"
    a = loop.step(30.0, 30.0, 3.0, 3.0)  # latched until reset
    assert (a.valve_up, a.valve_down) == (5.0, 5.0)
    loop.reset()
    assert loop.fault is None


# ---------------------------------------------------------------------------
# fuzz: arbitrary floats at every public entry point

SPECIAL = [0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300, 1e300, -1e300, NAN, INF, -INF, 5e-324]
anyf = st.one_of(st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True))


def reasonable(lo, hi):
    """Mostly arbitrary, sometimes valid, so both paths are exercised."""
    return st.one_of(anyf, st.floats(lo, hi))


def check(fn, *args, allowed=None, **kwargs):
    """Calls ``fn``: a result, or a ValueError (naming one of ``allowed``
    when it is a PamError and ``allowed`` is given). Anything else fails,
    including pyo3's PanicException (a BaseException)."""
    try:
        return fn(*args, **kwargs)
    except ValueError as e:
        if allowed is not None and isinstance(e, pam.PamError):
            assert e.parameter in allowed, (e.parameter, allowed)
        return None
    except BaseException as e:  # noqa: BLE001
        pytest.fail(f"{fn.__name__}{args}{kwargs} raised {type(e).__name__}: {e}")


RIG_FLOATS = dict(
    tip_mass=(0, 8), upper_stop_deg=(0, 20), lower_stop_deg=(50, 70), friction=(0, 2), arm_mass=(0.1, 3),
    arm_length=(0.1, 1), arm_width=(0.01, 0.1), stop_stiffness=(1e3, 1e5), stop_damping=(0, 500),
    contact_radius=(0.1, 0.5), supply_bar=(2, 10), polytropic=(1, 1.4), dead_volume_cm3=(0, 30),
    valve_conductance=(1e-9, 1e-7), valve_critical_ratio=(0, 0.9), spool_time_constant=(1e-3, 1e-2),
    valve_dead_band=(0, 1), valve_leak_fraction=(0, 0.05), hysteresis_band_n=(1, 100),
)
RIG_RELATED = {"lower_stop_deg": {"upper_stop_deg"}}


@settings(max_examples=300)
@given(st.fixed_dictionaries({}, optional={k: reasonable(*v) for k, v in RIG_FLOATS.items()}))
def test_fuzz_rig_constructor(kw):
    allowed = set(kw) | {"upper_stop_deg"} if "lower_stop_deg" in kw else set(kw)
    rig = check(pam.Rig, allowed=allowed, **kw)
    if rig is not None:
        assert all(isinstance(v, float) for v in rig.parameters().values())


PID_FLOATS = dict(ts=(1e-4, 0.1), kp=(0, 10), ki=(0, 10), kd=(0, 1), derivative_filter=(0, 0.1),
                  out_min=(-10, 0), out_max=(0, 10), tracking_gain=(0.1, 10))


@settings(max_examples=300)
@given(
    st.fixed_dictionaries({"ts": reasonable(1e-4, 0.1), "kp": reasonable(0, 10)},
                          optional={k: reasonable(*v) for k, v in PID_FLOATS.items() if k not in ("ts", "kp")}),
    st.sampled_from(["clamping", "back_calculation"]),
    st.sampled_from(["error", "measurement"]),
    st.lists(st.tuples(anyf, anyf), max_size=10),
    anyf,
)
def test_fuzz_pid(kw, scheme, on, updates, u0):
    allowed = set(kw) | {"out_min"}  # an inconsistent pair is reported as out_min
    pid = check(pam.Pid, anti_windup=scheme, derivative_on=on, allowed=allowed, **kw)
    if pid is None:
        return
    for r, y in updates:
        check(pid.update, r, y)
    check(pid.run, [r for r, _ in updates], [y for _, y in updates])
    check(pid.set_output, u0, allowed={"output"})
    check(pid.retune, kp=u0, allowed={"kp"})
    pid.reset()


@settings(max_examples=300)
@given(
    st.fixed_dictionaries(
        {},
        optional=dict(
            ts=reasonable(1e-4, 0.01),
            position_gains=st.tuples(reasonable(0, 1), reasonable(0, 2), reasonable(0, 0.1)),
            position_derivative_filter=reasonable(0, 0.05),
            pressure_gains=st.tuples(reasonable(0, 10), reasonable(0, 10)),
            mean_pressure_bar=reasonable(0.5, 4),
            max_pressure_bar=reasonable(4, 8),
            null_voltage=reasonable(1, 6),
        ),
    ),
    st.lists(st.tuples(anyf, anyf, anyf, anyf), min_size=1, max_size=10),
    anyf,
)
def test_fuzz_cascade_never_sends_nan_to_the_valves(kw, ticks, preset):
    names = {
        "ts": {"ts"},
        "position_gains": {"position_kp", "position_ki", "position_kd"},
        "position_derivative_filter": {"position_derivative_filter"},
        "pressure_gains": {"pressure_kp", "pressure_ki"},
        "mean_pressure_bar": {"mean_pressure_bar"},
        "max_pressure_bar": {"max_pressure_bar", "mean_pressure_bar"},
        "null_voltage": {"null_voltage"},
    }
    allowed = set().union(*(names[k] for k in kw)) if kw else set()
    # the closed hold: the held pressures are tests/test_safety.py's
    loop = check(pam.CascadeLoop, allowed=allowed, safe_state="hold_closed", **kw)
    if loop is None:
        return
    check(loop.preset_pressure_difference, preset, allowed={"dp_bar"})
    null = kw.get("null_voltage", 5.0)
    for args in ticks:
        a = check(loop.step, *args)
        assert a is not None
        for v in (a.valve_up, a.valve_down, a.pressure_ref_up_bar, a.pressure_ref_down_bar):
            assert math.isfinite(v)
        assert 0.0 <= a.valve_up <= 2 * null and 0.0 <= a.valve_down <= 2 * null
        if not all(math.isfinite(v) for v in args):
            assert loop.fault is not None
            assert (a.valve_up, a.valve_down) == (null, null)


@settings(max_examples=200)
@given(st.lists(anyf, min_size=6, max_size=6), anyf, anyf, anyf, anyf, anyf)
def test_fuzz_rig_calls(state, u_up, u_down, dt, angle, mean):
    rig = pam.Rig()
    x = np.array(state)
    check(rig.derivatives, x, u_up, u_down)
    check(rig.rk4_step, x, u_up, u_down, dt, allowed={"dt"})
    check(rig.equilibrium, angle, mean, allowed={"angle_deg", "mean_pressure_bar"})
    check(rig.gravity_torque, angle)
    check(rig.mechanical_energy, x)
    check(rig.muscle_forces, x)
    check(rig.contact_force, x)
    check(rig.advance_hysteresis, x)
    check(rig.hysteresis_forces, x)
    check(rig.relax_hysteresis, x)
    check(rig.derivatives, x, u_up, u_down)
    # a non-finite state is never committed: the elements stay usable
    rig.advance_hysteresis(np.array([0.5, 0.0, 3e5, 3e5, 0.0, 0.0]))
    assert all(math.isfinite(f) for f in rig.hysteresis_forces(X0))


@settings(max_examples=200)
@given(
    st.lists(anyf, min_size=1, max_size=8), st.lists(anyf, min_size=1, max_size=8),
    anyf, anyf, anyf, anyf,
)
def test_fuzz_pure_functions(a, b, opening, conductance, ratio, temperature):
    n = min(len(a), len(b))
    check(pam.muscle_force, a[:n], b[:n], allowed={"pressure_pa", "contraction"})
    check(pam.muscle_volume, a, rest_length=opening, allowed={"rest_length", "contraction"})
    check(pam.muscle_volume, a, allowed={"contraction"})
    check(pam.valve_mass_flow, a[:n], b[:n], opening, conductance=conductance, critical_ratio=ratio,
          temperature=temperature,
          allowed={"opening", "conductance", "critical_ratio", "temperature", "p_from_pa", "p_to_pa"})
    check(pam.valve_mass_flow, a[:n], b[:n], allowed={"p_from_pa", "p_to_pa"})
    # element-wise functions work on any finite values and refuse the rest
    if np.all(np.isfinite(a[:n])) and np.all(np.isfinite(b[:n])):
        assert pam.muscle_force(a[:n], b[:n]).shape == (n,)


@pytest.mark.parametrize(
    "call, parameter",
    [
        (lambda: pam.muscle_force([3e5, NAN], [0.1, 0.1]), "pressure_pa"),
        (lambda: pam.muscle_force([3e5], [INF]), "contraction"),
        (lambda: pam.muscle_volume([NAN]), "contraction"),
        (lambda: pam.valve_mass_flow([-INF], [1e5]), "p_from_pa"),
        (lambda: pam.valve_mass_flow([7e5], [NAN]), "p_to_pa"),
        (lambda: pam.muscle_force([3e5, 2e5], [0.1]), "contraction"),
    ],
)
def test_element_wise_functions_refuse_non_finite_input(call, parameter):
    with pytest.raises(pam.PamError) as info:
        call()
    assert info.value.parameter == parameter


def test_element_wise_functions_keep_the_shape():
    assert pam.muscle_force(3e5, 0.1).shape == ()
    grid = pam.muscle_force(np.full((2, 3), 3e5), np.full((2, 3), 0.1))
    assert grid.shape == (2, 3)
    np.testing.assert_allclose(grid, pam.muscle_force([3e5], [0.1])[0])


@settings(max_examples=200)
@given(anyf, reasonable(1e-3, 0.01), reasonable(1, 100), st.lists(st.tuples(anyf, anyf), max_size=4))
def test_fuzz_setpoint(initial, ts, slope, steps):
    sp = check(pam.Setpoint, initial, ts=ts, slope_deg_s=slope, steps=steps,
               allowed={"initial_deg", "ts", "slope_deg_s", "steps"})
    if sp is not None:
        assert sp.values(5).shape == (5,)


small_duration = st.one_of(st.sampled_from([0.0, -0.0, -1.0, NAN, INF, -INF, 1e-300, 1e9, 1e300]), st.floats(0.0, 0.02))
plant_dt = st.one_of(st.sampled_from([0.0, -1e-4, NAN, INF, -INF, 1e300, 1e-4, 2e-4, 3e-4, 1e-3]), st.floats(1e-5, 0.01))


@settings(max_examples=60)
@given(
    small_duration, plant_dt, st.one_of(st.none(), anyf), anyf,
    reasonable(0, 8), st.integers(1, 10**6), st.integers(0, 2**64 - 1),
)
def test_fuzz_simulate(duration, dt, initial, noise, tip, pulses, seed):
    """Durations are kept short (a valid long one just runs) and plant_dt
    away from tiny positive values (test_simulate_tiny_plant_dt_is_rejected_not_run covers those)."""
    rig = check(pam.Rig, tip_mass=tip, allowed={"tip_mass"})
    if rig is None:
        return
    out = check(
        pam.simulate, rig, pam.CascadeLoop(), pam.Setpoint(30.0, slope_deg_s=20.0, steps=[(0.005, 32.0)]),
        duration=duration, plant_dt=dt, initial_angle_deg=initial, pressure_noise_bar=noise,
        encoder_pulses_per_turn=pulses, seed=seed,
        allowed={"duration", "plant_dt", "initial_angle_deg", "pressure_noise_bar", "tip_mass"},
    )
    if out is not None:
        assert np.all(np.isfinite(out["valve_up"])) and np.all(np.isfinite(out["valve_down"]))


def test_a_plant_dt_rk4_cannot_resolve_is_refused_and_a_divergence_is_named():
    """A 30 us spool at RK4's 0.1 ms plant step used to end in NaN angles
    with fault 'measurement_out_of_range'; it is refused up front with the
    numbers, and a plant that diverges anyway (stops far stiffer than the
    step resolves) is named as such, not as a sensor fault. The default,
    error-controlled stepping shortens its steps for both."""
    step = pam.Setpoint(30.0, slope_deg_s=20.0, steps=[(0.1, 40.0)])
    fast = pam.Rig(spool_time_constant=3e-5)
    with pytest.raises(pam.PamError, match=r"`plant_dt` is 1\.000e-4 s, above 7\.500e-5 s") as e:
        pam.simulate(fast, pam.CascadeLoop(), step, duration=0.4, plant_dt=1e-4)
    assert e.value.parameter == "plant_dt"
    for options in ({"plant_dt": 5e-5}, {}):
        run = pam.simulate(fast, pam.CascadeLoop(), step, duration=0.4, **options)
        assert run.fault is None and np.isfinite(run.angle_deg).all()
    stiff = pam.Rig(stop_stiffness=1e13, stop_damping=0.0, lower_stop_deg=40.0)
    into = pam.Setpoint(30.0, slope_deg_s=20.0, steps=[(0.1, 50.0)])
    with pytest.raises(pam.PamError, match="state diverged") as e:
        pam.simulate(stiff, pam.CascadeLoop(), into, duration=1.5, plant_dt=1e-4)
    assert e.value.parameter == "plant_dt"
    run = pam.simulate(stiff, pam.CascadeLoop(), into, duration=1.5)
    assert np.isfinite(run.angle_deg).all() and run.angle_deg.max() < 40.01
