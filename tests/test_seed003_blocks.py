"""The seed 003 blocks through Python: the valve flow law and its inverse,
flatness-based pressure control, the torque-to-pressure allocation, the
locally calibrated torque model and the disturbance observer, each against
the numpy references of ``reference_seed003`` (written from the doc
comments' equations) and by their defining properties; the flatness loop
closed on the kernel's own chamber model; bad input named."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import pam
import reference_seed003 as r3

finite = dict(allow_nan=False, allow_infinity=False)

ARM = pam.Arm.seed003()
MUSCLE_JOINTS = [i for i, kind in enumerate(ARM.joint_kinds) if kind == "muscle"]
VALVE = r3.Valve()
SUPPLY, ATM = VALVE.supply, VALVE.atmosphere
BAR = 1e5


def raises_named(parameter, fn, *args, **kwargs):
    with pytest.raises(pam.PamError) as info:
        fn(*args, **kwargs)
    assert info.value.parameter == parameter, (info.value.parameter, str(info.value))
    assert parameter in str(info.value)


def command(mdot, p, **kw):
    c = pam.valve_command_for_flow(np.atleast_1d(mdot), np.atleast_1d(p), **kw)
    return float(c["volts"][0]), float(c["spool"][0]), bool(c["saturated"][0])


def flow_back(volts, p):
    """The net flow the command gives, by the reference law."""
    return float(VALVE.flow(p, VALVE.spool_command(volts)))


# ---------------------------------------------------------------------------
# valve: forward law and inverse

pressures = st.floats(0.3e5, 9e5, **finite)  # below atmosphere to above supply


@settings(max_examples=150)
@given(st.lists(st.tuples(pressures, st.floats(-1.0, 1.0, **finite)), min_size=1, max_size=20))
def test_the_forward_flow_law_matches_numpy(cases):
    p = np.array([c[0] for c in cases])
    s = np.array([c[1] for c in cases])
    np.testing.assert_allclose(pam.valve_chamber_flow(p, s), VALVE.flow(p, s), rtol=1e-9, atol=1e-15)


@settings(max_examples=150)
@given(p=st.floats(1.02 * ATM, 0.98 * SUPPLY, **finite), u=st.floats(0.0, 1.0, **finite))
def test_the_inverse_round_trips_within_authority(p, u):
    """Any flow between the full-exhaust and full-fill flows at this
    pressure: the command's settled spool gives it back through the
    forward law, and the spool is the bisection's."""
    lo, hi = VALVE.authority(p)
    mdot = lo + u * (hi - lo)
    volts, spool, saturated = command(mdot, p)
    scale = hi - lo
    assert not saturated or min(u, 1 - u) < 1e-12
    assert flow_back(volts, p) == pytest.approx(mdot, abs=1e-9 * scale)
    want, _ = VALVE.command_for_flow(mdot, p)
    assert spool == pytest.approx(want, abs=1e-9)
    assert volts == pytest.approx(VALVE.volts_for_spool(spool), abs=1e-12)
    assert 0.0 <= volts <= 10.0


@settings(max_examples=100)
@given(p=st.floats(1.02 * ATM, 0.98 * SUPPLY, **finite), excess=st.floats(1e-4, 10.0, **finite), up=st.booleans())
def test_beyond_authority_the_spool_goes_to_its_stop(p, excess, up):
    lo, hi = VALVE.authority(p)
    mdot = hi + excess * (hi - lo) if up else lo - excess * (hi - lo)
    volts, spool, saturated = command(mdot, p)
    assert saturated
    assert (spool, volts) == ((1.0, 10.0) if up else (-1.0, 0.0))


@settings(max_examples=100)
@given(p=st.floats(1.02 * ATM, 0.98 * SUPPLY, **finite), tiny=st.floats(1e-12, 1e-7, **finite), sign=st.sampled_from([-1.0, 1.0]))
def test_near_zero_flow_the_inverse_crosses_the_dead_band(p, tiny, sign):
    """The closed valve's leak balance is the null voltage (or, for a
    round-off's worth of spool, the edge of the dead band: the same spool);
    a demand just beside it moves the spool a little (continuous) and the
    voltage just outside the dead band (compensated), on the side asked."""
    closed = float(VALVE.flow(p, 0.0))
    volts, spool, saturated = command(closed, p)
    assert not saturated and abs(spool) < 1e-12 and abs(volts - 5.0) <= VALVE.dead_band + 1e-9
    assert VALVE.spool_command(volts) == pytest.approx(0.0, abs=1e-12)
    volts, spool, saturated = command(closed + sign * tiny, p)
    lo, hi = VALVE.authority(p)
    side = (hi - closed) if sign > 0 else (closed - lo)  # the full opening's flow on that side
    assert not saturated
    assert sign * spool == pytest.approx(tiny / side, rel=1e-6)
    assert sign * (volts - 5.0) == pytest.approx(VALVE.dead_band + abs(spool) * (VALVE.span - VALVE.dead_band), rel=1e-12)
    assert flow_back(volts, p) == pytest.approx(closed + sign * tiny, rel=1e-6, abs=1e-15)
    # zero net flow is in authority everywhere between atmosphere and supply
    volts, spool, saturated = command(0.0, p)
    assert not saturated and abs(flow_back(volts, p)) < 1e-12


def test_choked_flow_is_inverted_up_to_the_full_opening():
    """With the chamber below b * supply the fill flow is choked (independent
    of the chamber pressure), above atmosphere / b the exhaust flow is: the
    full opening's flow is reached exactly at the stop, 0.1 % more is
    beyond authority."""
    c_rho = VALVE.conductance * 1.185
    leak = VALVE.leak_fraction
    for p in (1.2e5, 1.6e5, 0.29 * SUPPLY):  # fill side choked
        full_fill = SUPPLY * c_rho
        assert float(VALVE.flow(p, 1.0)) == pytest.approx(full_fill * (1 + leak) - float(r3.ref.mass_flow(p, ATM, leak)), rel=1e-12)
        hi = VALVE.authority(p)[1]
        assert command(hi, p)[1:] == pytest.approx((1.0, False))
        assert command(hi * 1.001, p)[1:] == (1.0, True)
    for p in (3.5e5, 5e5, 6.5e5):  # exhaust side choked
        full_exhaust = p * c_rho
        lo = VALVE.authority(p)[0]
        assert float(r3.ref.mass_flow(p, ATM)) == pytest.approx(full_exhaust, rel=1e-12)
        volts, spool, saturated = command(lo, p)
        assert spool == pytest.approx(-1.0, abs=1e-12) and not saturated
        assert command(lo * 1.001, p)[1:] == (-1.0, True)


def null(cmd):
    """The closed valve: spool 0 up to round-off, so null or the dead
    band's edge."""
    volts, spool, saturated = cmd
    return not saturated and abs(spool) < 1e-12 and abs(volts - 5.0) <= VALVE.dead_band + 1e-9


@pytest.mark.parametrize("temperature", [273.15, 293.15, 330.0])
def test_at_supply_no_fill_and_at_atmosphere_no_exhaust(temperature):
    """Where the law is flat: at supply pressure the fill orifice passes
    nothing, so any flow above the closed valve's (its exhaust leak) is
    beyond authority; exhausting is still possible. At atmosphere the
    mirror image."""
    kw = dict(temperature=temperature)
    valve = r3.Valve(temperature=temperature)
    leak_out = float(valve.flow(SUPPLY, 0.0))
    assert leak_out < 0.0 and float(valve.flow(SUPPLY, 1.0)) == pytest.approx(leak_out, rel=1e-12)
    for mdot in (0.0, 0.5 * leak_out, 1e-3):
        assert command(mdot, SUPPLY, **kw) == (10.0, 1.0, True)
    assert null(command(leak_out, SUPPLY, **kw))
    mdot = 0.5 * valve.authority(SUPPLY)[0]
    volts, _, saturated = command(mdot, SUPPLY, **kw)
    assert not saturated and float(valve.flow(SUPPLY, valve.spool_command(volts))) == pytest.approx(mdot, rel=1e-9)

    leak_in = float(valve.flow(ATM, 0.0))
    assert leak_in > 0.0 and float(valve.flow(ATM, -1.0)) == pytest.approx(leak_in, rel=1e-12)
    for mdot in (0.0, 0.5 * leak_in, -1e-3):
        assert command(mdot, ATM, **kw) == (0.0, -1.0, True)
    assert null(command(leak_in, ATM, **kw))
    mdot = 0.5 * valve.authority(ATM)[1]
    volts, _, saturated = command(mdot, ATM, **kw)
    assert not saturated and float(valve.flow(ATM, valve.spool_command(volts))) == pytest.approx(mdot, rel=1e-9)


@pytest.mark.parametrize("p, mdot", [(7.5e5, 0.0), (0.8e5, 0.0)])
def test_outside_supply_and_atmosphere_the_stop_is_the_best_one(p, mdot):
    """Above supply every opening lowers the net flow (the fill orifice flows
    back to supply) and below atmosphere every opening raises it (the
    exhaust draws air in), so for a demand above (below) the closed valve's
    flow the closed valve is the nearest the valve can come."""
    volts, spool, saturated = command(mdot, p)
    assert (volts, spool, saturated) == (5.0, 0.0, True)
    nearest = min(abs(float(VALVE.flow(p, s)) - mdot) for s in np.linspace(-1.0, 1.0, 401))
    assert abs(flow_back(volts, p) - mdot) <= nearest + 1e-12


def test_valve_arrays_keep_their_shape():
    p = np.full((2, 3), 3e5)
    m = np.linspace(-5e-3, 5e-3, 6).reshape(2, 3)
    c = pam.valve_command_for_flow(m, p)
    assert c["volts"].shape == (2, 3) and c["saturated"].dtype == np.bool_
    assert pam.valve_chamber_flow(p, c["spool"]).shape == (2, 3)


# ---------------------------------------------------------------------------
# flatness-based pressure control


def flatness(joint=0, **kw):
    ctrl = pam.FlatnessPressure(ARM, joint, **kw)
    return ctrl, r3.FlatnessRef(ctrl.parameters())


@settings(max_examples=120)
@given(
    joint=st.sampled_from(MUSCLE_JOINTS),
    gain=st.floats(5.0, 200.0, **finite),
    angle=st.floats(-0.6, 0.6, **finite),  # fraction of the travel
    velocity_deg_s=st.floats(-150.0, 150.0, **finite),
    refs=st.tuples(st.floats(0.0, 6.0, **finite), st.floats(0.0, 6.0, **finite)),
    rates=st.tuples(st.floats(-30.0, 30.0, **finite), st.floats(-30.0, 30.0, **finite)),
    gauge=st.tuples(st.floats(0.0, 6.0, **finite), st.floats(0.0, 6.0, **finite)),
)
def test_the_desired_flow_matches_numpy(joint, gain, angle, velocity_deg_s, refs, rates, gauge):
    ctrl, want = flatness(joint, gain=gain)
    angle_deg = angle * ARM.limits_deg[joint][1]
    got = ctrl.desired_flow(*refs, angle_deg, *gauge, velocity_deg_s, rate_up_bar_s=rates[0], rate_down_bar_s=rates[1])
    expected = want.desired_flow(
        np.array(refs) * BAR, np.array(rates) * BAR, math.radians(angle_deg), np.array(gauge) * BAR, math.radians(velocity_deg_s)
    )
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-15)
    # the flow makes the chamber model's pressure follow p' = p_ref' + K_p e
    pair = want.pair
    for flow, (v, vr), ref_, rate, g in zip(got, pair.volumes(math.radians(angle_deg), math.radians(velocity_deg_s)), refs, rates, gauge):
        p_rate = pair.pressure_rate(g * BAR + ATM, v, vr, flow)
        assert p_rate == pytest.approx((rate + gain * (ref_ - g)) * BAR, rel=1e-9, abs=1e-6)


@settings(max_examples=40)
@given(
    joint=st.sampled_from(MUSCLE_JOINTS),
    reference_filter=st.sampled_from([0.0, 0.002, 0.01]),
    samples=st.lists(
        st.tuples(
            st.floats(0.5, 5.5, **finite), st.floats(0.5, 5.5, **finite),  # references
            st.floats(-20.0, 20.0, **finite), st.floats(-100.0, 100.0, **finite),  # angle, velocity
            # gauge pressures from atmosphere to just below supply (5.987 bar)
            st.floats(0.0, 5.95, **finite), st.floats(0.0, 5.95, **finite),
        ),
        min_size=1, max_size=30,
    ),
)
def test_the_step_matches_numpy(joint, reference_filter, samples):
    """Reference filter, flat inverse and valve inverse together, sample by
    sample; reset starts the filter again."""
    ctrl, want = flatness(joint, reference_filter=reference_filter)
    for _ in range(2):
        for ru, rd, a, v, pu, pd in samples:
            act = ctrl.step(ru, rd, a, pu, pd, v)
            up, down = want.step(np.array([ru, rd]) * BAR, math.radians(a), np.array([pu, pd]) * BAR, math.radians(v))
            assert (act.valve_up, act.valve_down) == pytest.approx((up, down), abs=1e-7)
            assert (act.pressure_ref_up_bar, act.pressure_ref_down_bar) == pytest.approx((ru, rd), rel=1e-15)
        ctrl.reset()
        want.reset()


def rig_and_controller(**kw):
    """The seed 000 rig (the kernel's plant, no hysteresis) and a flatness
    controller whose model is the same muscle pair, built as a 1-joint
    pam.Arm from the rig's own parameters."""
    rig = pam.Rig(hysteresis=False)
    p = rig.parameters()
    chain = pam.Chain([dict(kind="revolute", axis=(0, 0, 1), mass=1.0)])
    joint = dict(
        kind="muscle", rest_length=p["rest_length"], lever_radius=p["lever_radius"],
        neutral_angle_deg=math.degrees(p["neutral_angle"]), neutral_contraction=p["neutral_contraction"],
        supply_bar=p["supply"] / BAR, hysteresis=False,
    )
    ctrl = pam.FlatnessPressure(pam.Arm(chain, [joint]), 0, **kw)
    model = ctrl.parameters()
    for key, value in model.items():
        if key in p:  # the controller's model is the plant
            assert value == pytest.approx(p[key], rel=1e-12), key
    return rig, ctrl


def track(rig, ctrl, reference, angle, duration, substeps=5):
    """Closes ``ctrl`` on the rig's chambers with the joint's motion
    prescribed: before each RK4 step the rig's angle and velocity are set
    to ``angle(t)``, so only the kernel's chamber and spool dynamics
    evolve. Returns times, references and measured gauge pressures (bar)."""
    atm = rig.parameters()["atmosphere"]
    ts = ctrl.ts
    q0, _ = angle(0.0)
    r0 = reference(0.0)
    x = np.array([q0, 0.0, r0[0] * BAR + atm, r0[1] * BAR + atm, 0.0, 0.0])
    n = int(round(duration / ts))
    out = np.empty((n, 5))
    for k in range(n):
        t = k * ts
        q, qd = angle(t)
        gauge = (x[2:4] - atm) / BAR
        ref_ = reference(t)
        act = ctrl.step(ref_[0], ref_[1], math.degrees(q), gauge[0], gauge[1], math.degrees(qd))
        out[k] = (t, *ref_, *gauge)
        for i in range(substeps):
            q, qd = angle(t + i * ts / substeps)
            x[0], x[1] = q, qd
            x = rig.rk4_step(x, act.valve_up, act.valve_down, ts / substeps)
    return out


@settings(max_examples=12)
@given(
    mean=st.tuples(st.floats(1.5, 4.5, **finite), st.floats(1.5, 4.5, **finite)),
    amplitude=st.tuples(st.floats(0.0, 1.0, **finite), st.floats(0.0, 1.0, **finite)),
    frequency=st.floats(0.2, 2.0, **finite),
    swing_deg=st.floats(0.0, 20.0, **finite),
    swing_hz=st.floats(0.2, 1.5, **finite),
)
def test_the_flatness_loop_tracks_within_the_valves_authority(mean, amplitude, frequency, swing_deg, swing_hz):
    """Closed on the kernel's chamber model (polytropic chambers, ISO 6358
    valves with spool lag and leak), the joint swinging: sinusoidal pressure
    references inside 0.5..5.5 bar at up to 12.6 bar/s are followed to
    within the error the spool's lag and the reference filter leave."""
    rig, ctrl = rig_and_controller()
    q_mid = rig.parameters()["neutral_angle"]
    w, wq, swing = 2 * math.pi * frequency, 2 * math.pi * swing_hz, math.radians(swing_deg)

    def reference(t):
        return (mean[0] + amplitude[0] * math.sin(w * t), mean[1] - amplitude[1] * math.sin(w * t))

    def angle(t):
        return q_mid + swing * math.sin(wq * t), swing * wq * math.cos(wq * t)

    out = track(rig, ctrl, reference, angle, duration=0.6)
    settled = out[:, 0] > 0.05
    err = np.abs(out[settled, 3:5] - out[settled, 1:3]).max(axis=0)
    max_rate = np.array(amplitude) * w  # bar/s
    # about 1.1 ms of lag at the largest rate and a few mbar with the joint
    # swinging at up to 3.3 rad/s, in the worst cases seen
    np.testing.assert_array_less(err, 0.008 + 0.0025 * max_rate)


@pytest.mark.parametrize("gain", [30.0, 60.0])
def test_the_flatness_loop_follows_a_step_at_the_gain(gain):
    """A pressure step within authority: with the model exact the error
    dynamics are e' = -K_p e, and the spool's lag T makes them T e'' + e' +
    K_p e = 0, whose slow pole (1 - sqrt(1 - 4 K_p T)) / (2 T) the error
    decays at (73/s for K_p = 60/s): measured on the kernel's chambers,
    after the saturated start, within 10 %."""
    rig, ctrl = rig_and_controller(gain=gain)
    q = rig.parameters()["neutral_angle"]
    out = track(rig, ctrl, lambda t: (3.0, 3.0) if t < 0.05 else (3.5, 2.5), lambda t: (q, 0.0), duration=0.3)
    t = out[:, 0]
    assert np.abs(out[t < 0.05, 3:5] - 3.0).max() < 1e-3  # holds before the step
    tau = ctrl.parameters()["spool_time_constant"]
    pole = (1.0 - math.sqrt(1.0 - 4.0 * gain * tau)) / (2.0 * tau)
    for side in (0, 1):
        err = np.abs(out[:, 3 + side] - out[:, 1 + side])
        window = (t > 0.07) & (err < 2e-2) & (err > 1e-3)
        slope = np.polyfit(t[window], np.log(err[window]), 1)[0]
        assert -slope == pytest.approx(pole, rel=0.1), (side, -slope, pole)
    assert np.abs(out[t > 0.25, 3:5] - out[t > 0.25, 1:3]).max() < 1e-3


# ---------------------------------------------------------------------------
# torque coefficients and allocation


@settings(max_examples=100)
@given(joint=st.sampled_from(MUSCLE_JOINTS), angle=st.floats(-1.0, 1.0, **finite),
       p_up=st.floats(0.5, 6.0, **finite), p_down=st.floats(0.5, 6.0, **finite))
def test_the_torque_coefficients_match_the_muscle_model(joint, angle, p_up, p_down):
    angle_deg = angle * ARM.limits_deg[joint][1]
    a, b, c = pam.muscle_torque_coefficients(ARM, joint, angle_deg)
    pair = r3.MusclePair(pam.FlatnessPressure(ARM, joint).parameters())
    want = pair.torque_coefficients(math.radians(angle_deg), pam.DMSP20_FORCE_D, pam.DMSP20_FORCE_PHI)
    np.testing.assert_allclose((a / BAR, b / BAR, c), want, rtol=1e-9, atol=1e-12)
    # and they are the pair's torque r (F_down - F_up) where both muscles pull
    h_up, h_down = pair.contractions(math.radians(angle_deg))
    f_up = float(r3.ref.muscle_force(p_up * BAR, h_up, pam.DMSP20_FORCE_D, pam.DMSP20_FORCE_PHI))
    f_down = float(r3.ref.muscle_force(p_down * BAR, h_down, pam.DMSP20_FORCE_D, pam.DMSP20_FORCE_PHI))
    if f_up > 0 and f_down > 0 and 0 <= h_up <= 0.25 and 0 <= h_down <= 0.25:
        r = pair.params["lever_radius"]
        assert a * p_down - b * p_up + c == pytest.approx(r * (f_down - f_up), rel=1e-9, abs=1e-9)


@settings(max_examples=300)
@given(
    joint=st.sampled_from(MUSCLE_JOINTS),
    angle=st.floats(-1.0, 1.0, **finite),
    torque=st.floats(-80.0, 80.0, **finite),
    mean_fraction=st.floats(0.0, 1.0, **finite),
    max_bar=st.floats(2.0, 8.0, **finite),
)
def test_the_allocation(joint, angle, torque, mean_fraction, max_bar):
    k = pam.muscle_torque_coefficients(ARM, joint, angle * ARM.limits_deg[joint][1])
    mean = mean_fraction * max_bar
    x = pam.allocate_torque(k, torque, mean, max_bar)
    up, down = x["pressure_up_bar"], x["pressure_down_bar"]
    eps = 1e-12 * max_bar
    # both pressures inside the limits, the co-contraction condition
    assert -eps <= up <= max_bar + eps and -eps <= down <= max_bar + eps
    assert x["mean_bar"] == pytest.approx((up + down) / 2, abs=1e-12)
    # the reported torque is what the pressures give by the model
    assert x["torque"] == pytest.approx(r3.allocation_torque(k, up, down), abs=1e-9 * (1 + abs(torque)))
    interval = r3.feasible_means(k, torque, max_bar)
    if interval is not None:
        lo, hi = interval
        assert x["torque"] == pytest.approx(torque, abs=1e-9 * (1 + abs(torque)))
        # the requested mean when feasible, else the nearest feasible one
        assert x["mean_bar"] == pytest.approx(min(max(mean, lo), hi), abs=1e-9 * max_bar)
    else:
        # beyond authority: the limits that give the most torque toward it
        best_up, best_down = r3.allocation_torque(k, 0.0, max_bar), r3.allocation_torque(k, max_bar, 0.0)
        assert torque > best_up or torque < best_down
        assert (up, down) == pytest.approx((0.0, max_bar) if torque > best_up else (max_bar, 0.0), abs=1e-12)
        assert x["torque"] == pytest.approx(best_up if torque > best_up else best_down, rel=1e-12)


# ---------------------------------------------------------------------------
# locally calibrated torque model


def sample_grid(angles_deg, pairs):
    q = np.repeat(angles_deg, len(pairs))
    up = np.tile([p[0] for p in pairs], len(angles_deg))
    down = np.tile([p[1] for p in pairs], len(angles_deg))
    return q, up, down


PAIRS = [(2.0, 2.6), (3.0, 3.4), (4.2, 3.5), (3.9, 2.2), (1.5, 1.0)]  # bar


@settings(max_examples=40)
@given(
    a=st.tuples(st.floats(2.0, 12.0, **finite), st.floats(-3.0, 3.0, **finite)),
    b=st.tuples(st.floats(2.0, 12.0, **finite), st.floats(-3.0, 3.0, **finite)),
    c=st.tuples(st.floats(-5.0, 5.0, **finite), st.floats(-5.0, 5.0, **finite)),
    points=st.sampled_from([5, 9, 13, 17, 25, 33]),
    probe=st.lists(st.floats(-50.0, 50.0, **finite), min_size=1, max_size=10),
)
def test_the_calibration_recovers_an_affine_joint_exactly(a, b, c, points, probe):
    """A synthetic joint whose A, B, C are affine in the angle (N m/bar per
    rad): the local-linear fit is exact at the grid angles and the
    interpolation between them exact too, so A, B, C come back everywhere
    in range, and are held outside it."""
    lo, hi = -40.0, 40.0
    truth = lambda q_deg: tuple(v0 + v1 * math.radians(q_deg) for v0, v1 in (a, b, c))  # noqa: E731
    q, up, down = sample_grid(np.linspace(lo - 5, hi + 5, 181), PAIRS)
    k = np.array([truth(x) for x in q])
    torque = k[:, 0] * down - k[:, 1] * up + k[:, 2]
    model = pam.CalibratedTorque.fit(lo, hi, q, up, down, torque, points=points)
    assert model.points == points and model.range_deg == (lo, hi)
    for x in probe:
        want = truth(min(max(x, lo), hi))
        np.testing.assert_allclose(model.coefficients(x), want, rtol=1e-9, atol=1e-9)
    got = model.torque(np.array(probe), np.full(len(probe), 3.0), np.full(len(probe), 2.0))
    want = [truth(min(max(x, lo), hi)) for x in probe]
    np.testing.assert_allclose(got, [w[0] * 2.0 - w[1] * 3.0 + w[2] for w in want], rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("joint", MUSCLE_JOINTS[:3])
def test_the_calibration_matches_numpy_on_the_muscle_model(joint):
    """Samples of the (curved) nominal model: the kernel's fit equals the
    numpy least squares at the grid angles, in between and outside; at the
    inner grid angles it is close to the model itself, off by the local
    fit's bias where the coefficients curve (C, from the quartic phi)."""
    lim = ARM.limits_deg[joint][1] * 0.9
    angles = np.linspace(-lim, lim, 121)
    q, up, down = sample_grid(angles, PAIRS)
    k = np.array([pam.muscle_torque_coefficients(ARM, joint, x) for x in q])
    torque = k[:, 0] * down - k[:, 1] * up + k[:, 2]
    model = pam.CalibratedTorque.fit(-lim, lim, q, up, down, torque, points=9)
    grid, coeffs = r3.calibrate(math.radians(-lim), math.radians(lim), 9, np.radians(q), up * BAR, down * BAR, torque)
    for x in np.linspace(-lim - 3, lim + 3, 37):
        want = r3.calibrated_coefficients(grid, coeffs, math.radians(x))
        got = model.coefficients(x)
        np.testing.assert_allclose((got[0] / BAR, got[1] / BAR, got[2]), want, rtol=1e-7, atol=1e-9)
    for x in np.degrees(grid[1:-1]):  # the ends' fits are one-sided, so more biased
        a, b, c = pam.muscle_torque_coefficients(ARM, joint, x)
        fa, fb, fc = model.coefficients(x)
        assert (fa, fb) == pytest.approx((a, b), rel=1e-3)
        assert fc == pytest.approx(c, abs=0.3)  # the hat kernel's bias h^2 C''/12, C'' ~ 60 N m/rad^2


def test_the_calibrated_model_serves_the_allocation():
    """Seed 003's chain: calibrate on the joint, allocate with the
    calibrated coefficients, and the calibrated torque of the pressures
    is the demand."""
    q, up, down = sample_grid(np.linspace(-40, 40, 161), PAIRS)
    k = np.array([pam.muscle_torque_coefficients(ARM, 1, x) for x in q])
    model = pam.CalibratedTorque.fit(-40, 40, q, up, down, k[:, 0] * down - k[:, 1] * up + k[:, 2], points=17)
    for angle, demand in [(-30.0, -15.0), (5.0, 12.0), (33.0, 20.0)]:
        x = pam.allocate_torque(model.coefficients(angle), demand, 3.0, 6.0)
        assert x["torque"] == pytest.approx(demand, abs=1e-12)
        got = model.torque(np.array([angle]), np.array([x["pressure_up_bar"]]), np.array([x["pressure_down_bar"]]))
        assert got[0] == pytest.approx(demand, abs=1e-9)


# ---------------------------------------------------------------------------
# disturbance observer

CHAIN = pam.Chain.seed003()
POSE = np.radians([0.0, 30.0, 0.0, 45.0, 0.0, 20.0, 0.0])


def test_the_observer_matches_numpy_on_a_moving_arm():
    """A moving arm (each joint a sum of sines), nominal torques off the
    needed ones by a slowly varying disturbance: the estimate and the
    velocity follow the numpy reference (filter, residual and exact
    discretisation; the chain's inverse dynamics is pam.Chain's, checked
    against numpy and Pinocchio in test_chain*)."""
    ts, n = 0.5e-3, 600
    t = np.arange(n) * ts
    rng = np.random.default_rng(3)
    amp, freq = rng.uniform(0.05, 0.4, 7), rng.uniform(0.3, 2.0, 7)
    q = POSE + amp * np.sin(2 * np.pi * np.outer(t, freq))
    nominal = rng.normal(0.0, 2.0, (n, 7)) + np.sin(3 * t)[:, None]
    gains = rng.uniform(0.0, 80.0, 7)
    gains[3] = 0.0  # off: stays at zero
    friction = rng.uniform(0.0, 0.5, 7)
    obs = pam.DisturbanceObserver(CHAIN, gains=gains, ts=ts, cutoff_hz=25.0, damping=0.8, friction=friction)
    got = np.array([obs.update(q[k], nominal[k]) for k in range(n)])
    want, qd = r3.observe(q, nominal, lambda a, b, c: CHAIN.inverse_dynamics(a, b, c), gains, ts, 25.0, 0.8, friction)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(obs.velocity, qd[-1], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(obs.estimate, got[-1])
    assert not got[:, 3].any()


@settings(max_examples=40)
@given(
    q=st.lists(st.floats(-1.0, 1.0, **finite), min_size=7, max_size=7),
    d=st.lists(st.floats(-5.0, 5.0, **finite), min_size=7, max_size=7),
    gain=st.floats(1.0, 300.0, **finite),
    ts=st.sampled_from([0.25e-3, 0.5e-3, 1e-3, 2e-3]),
)
def test_a_constant_disturbance_is_reached_at_the_rate_k_o(q, d, gain, ts):
    """At rest the needed torque is g(q); nominal torques g(q) - d leave the
    residual d, and the estimate is d (1 - exp(-K_O t)) at every sample,
    whatever the sample time."""
    q, d = np.array(q), np.array(d)
    obs = pam.DisturbanceObserver(CHAIN, gains=gain, ts=ts, cutoff_hz=min(30.0, 0.1 / ts))
    nominal = CHAIN.gravity_torques(q) - d
    for k in range(1, 61):
        e = obs.update(q, nominal)
        np.testing.assert_allclose(e, d * (1.0 - math.exp(-gain * k * ts)), rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(obs.velocity, np.zeros(7))
    obs.reset()
    np.testing.assert_array_equal(obs.estimate, np.zeros(7))


@settings(max_examples=40)
@given(
    q=st.lists(st.floats(-1.2, 1.2, **finite), min_size=7, max_size=7),
    f=st.lists(st.floats(-20.0, 20.0, **finite), min_size=3, max_size=3),
    point=st.lists(st.floats(-0.1, 0.1, **finite), min_size=3, max_size=3),
    link=st.sampled_from([4, 5, 6, -1]),
    damping=st.sampled_from([0.0, 1e-4, 1e-2]),
)
def test_the_tool_force_round_trips_through_the_jacobian(q, f, point, link, damping):
    """A force f at a point gives the disturbance J_v^T f; the observer's
    estimate of it gives f back (damping 0, where J_v has full rank), and
    the damped least squares of the numpy reference for any damping."""
    q, f = np.array(q), np.array(f)
    jac = CHAIN.jacobian(q, link, point)
    assume(np.linalg.svd(jac[:3], compute_uv=False)[-1] > 0.05)
    obs = pam.DisturbanceObserver(CHAIN, gains=4000.0)  # e^-2 per sample: converged after 30
    for _ in range(30):
        obs.update(q, CHAIN.gravity_torques(q) - jac[:3].T @ f)
    np.testing.assert_allclose(obs.estimate, jac[:3].T @ f, rtol=1e-9, atol=1e-9)
    got = obs.tool_force(q, link, point, damping)
    np.testing.assert_allclose(got, r3.tool_force(jac, obs.estimate, damping), rtol=1e-9, atol=1e-9)
    if damping == 0.0:
        np.testing.assert_allclose(got, f, rtol=1e-7, atol=1e-7)


# ---------------------------------------------------------------------------
# bad input: PamError naming the parameter

M, P = np.array([1e-3]), np.array([3e5])


@pytest.mark.parametrize(
    "fn, args, kwargs, parameter",
    [
        (pam.valve_command_for_flow, (np.array([math.nan]), P), {}, "mass_flow"),
        (pam.valve_command_for_flow, (M, np.array([-1.0])), {}, "pressure_pa"),
        (pam.valve_command_for_flow, (M, np.array([3e5, 4e5])), {}, "pressure_pa"),
        (pam.valve_command_for_flow, (M, P), dict(supply_pa=0.9e5), "supply_pa"),
        (pam.valve_command_for_flow, (M, P), dict(atmosphere_pa=-1.0), "atmosphere_pa"),
        (pam.valve_command_for_flow, (M, P), dict(temperature=0.0), "temperature"),
        (pam.valve_command_for_flow, (M, P), dict(dead_band=3.0), "dead_band"),
        (pam.valve_command_for_flow, (M, P), dict(leak_fraction=0.5), "leak_fraction"),
        (pam.valve_command_for_flow, (M, P), dict(conductance=0.0), "conductance"),
        (pam.valve_chamber_flow, (P, np.array([1.5])), {}, "spool"),
        (pam.valve_chamber_flow, (np.array([math.inf]), np.array([0.0])), {}, "pressure_pa"),
        (pam.valve_chamber_flow, (P, np.array([0.0])), dict(critical_ratio=1.0), "critical_ratio"),
        (pam.muscle_torque_coefficients, (ARM, 2, 0.0), {}, "joint"),  # a motor
        (pam.muscle_torque_coefficients, (ARM, 7, 0.0), {}, "joint"),
        (pam.muscle_torque_coefficients, (ARM, -1, 0.0), {}, "joint"),
        (pam.muscle_torque_coefficients, (ARM, 0, math.nan), {}, "angle_deg"),
        (pam.allocate_torque, ((8.0, 8.0), 1.0, 3.0, 6.0), {}, "coefficients"),
        (pam.allocate_torque, ((8.0, -8.0, 0.0), 1.0, 3.0, 6.0), {}, "coefficients"),
        (pam.allocate_torque, ((8.0, 8.0, math.nan), 1.0, 3.0, 6.0), {}, "coefficients"),
        (pam.allocate_torque, ((8.0, 8.0, 0.0), math.inf, 3.0, 6.0), {}, "torque"),
        (pam.allocate_torque, ((8.0, 8.0, 0.0), 1.0, 7.0, 6.0), {}, "mean_bar"),
        (pam.allocate_torque, ((8.0, 8.0, 0.0), 1.0, 3.0, 0.0), {}, "max_bar"),
        (pam.FlatnessPressure, (ARM, 4), {}, "joint"),
        (pam.FlatnessPressure, (ARM, 0), dict(gain=0.0), "gain"),
        (pam.FlatnessPressure, (ARM, 0), dict(ts=-1.0), "ts"),
        (pam.FlatnessPressure, (ARM, 0), dict(reference_filter=math.nan), "reference_filter"),
        (pam.DisturbanceObserver, (CHAIN,), dict(gains=-1.0), "gains"),
        (pam.DisturbanceObserver, (CHAIN,), dict(gains=[1.0, 2.0]), "gains"),
        (pam.DisturbanceObserver, (CHAIN,), dict(friction=-0.1), "friction"),
        (pam.DisturbanceObserver, (CHAIN,), dict(cutoff_hz=1000.0), "cutoff_hz"),
        (pam.DisturbanceObserver, (CHAIN,), dict(damping=0.0), "damping"),
        (pam.DisturbanceObserver, (CHAIN,), dict(ts=0.0), "ts"),
    ],
)
def test_bad_input_is_named(fn, args, kwargs, parameter):
    raises_named(parameter, fn, *args, **kwargs)


def test_bad_samples_and_readings_are_named():
    ctrl = pam.FlatnessPressure(ARM, 0)
    for i, name in enumerate(["pressure_ref_up_bar", "pressure_ref_down_bar", "angle_deg", "pressure_up_bar",
                              "pressure_down_bar", "velocity_deg_s"]):
        args = [3.0, 3.0, 0.0, 3.0, 3.0, 0.0]
        args[i] = math.nan
        raises_named(name, ctrl.step, *args)
        raises_named(name, ctrl.desired_flow, *args)
    raises_named("rate_up_bar_s", ctrl.desired_flow, 3.0, 3.0, 0.0, 3.0, 3.0, rate_up_bar_s=math.inf)
    # a rejected sample leaves the filter as it was
    fresh = pam.FlatnessPressure(ARM, 0)
    a, b = ctrl.step(3.0, 3.0, 0.0, 3.0, 3.0), fresh.step(3.0, 3.0, 0.0, 3.0, 3.0)
    assert (a.valve_up, a.valve_down) == (b.valve_up, b.valve_down)

    obs = pam.DisturbanceObserver(CHAIN)
    raises_named("q", obs.update, np.zeros(6), np.zeros(7))
    raises_named("q", obs.update, np.full(7, math.nan), np.zeros(7))
    raises_named("nominal_torque", obs.update, np.zeros(7), np.full(7, math.inf))
    raises_named("link", obs.tool_force, np.zeros(7), 7)
    raises_named("point", obs.tool_force, np.zeros(7), -1, (0.0, 0.0))
    raises_named("damping", obs.tool_force, np.zeros(7), -1, None, -1.0)
    # a point that cannot be pushed along some direction (on joint 1's axis)
    raises_named("damping", obs.tool_force, np.zeros(7), 0, (0.0, 0.0, 0.0))
    assert np.all(np.isfinite(obs.tool_force(np.zeros(7), 0, (0.0, 0.0, 0.0), 1e-3)))

    q, up, down = sample_grid(np.linspace(-30, 30, 61), PAIRS)
    tau = np.ones_like(q)
    fit = pam.CalibratedTorque.fit
    raises_named("points", fit, -30, 30, q, up, down, tau, points=7)
    raises_named("points", fit, -30, 30, q, up, down, tau, points=-5)
    raises_named("min_deg", fit, 30, -30, q, up, down, tau)
    raises_named("min_deg", fit, math.nan, 30, q, up, down, tau)
    raises_named("max_deg", fit, -30, math.inf, q, up, down, tau)
    raises_named("torque", fit, -30, 30, q, up, down, tau[:-1])
    raises_named("pressure_up_bar", fit, -30, 30, q, np.where(q > 0, math.nan, up), down, tau)
    # one pressure pair at every angle does not determine A, B, C
    raises_named("angle_deg", fit, -30, 30, q, np.full_like(q, 3.0), np.full_like(q, 3.0), tau)
    # no samples near the ends of the range
    raises_named("angle_deg", fit, -60, 60, q, up, down, tau)
    model = fit(-30, 30, q, up, down, tau)
    raises_named("angle_deg", model.coefficients, math.nan)
    raises_named("pressure_down_bar", model.torque, [0.0, 1.0], [3.0, 3.0], [3.0])


# ---------------------------------------------------------------------------
# fuzz: arbitrary floats give a result or a ValueError, never a crash

SPECIAL = [0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300, 1e300, -1e300, math.nan, math.inf, -math.inf, 5e-324]
anyf = st.one_of(st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True))


def check(fn, *args, **kwargs):
    """A result, or a ValueError; anything else (pyo3's PanicException is a
    BaseException) fails."""
    try:
        return fn(*args, **kwargs)
    except ValueError:
        return None
    except BaseException as e:  # noqa: BLE001
        pytest.fail(f"{fn.__name__}{args}{kwargs} raised {type(e).__name__}: {e}")


@settings(max_examples=300)
@given(st.lists(anyf, min_size=12, max_size=12), st.integers(-10, 10))
def test_fuzz_the_seed003_entry_points(x, joint):
    c = check(pam.valve_command_for_flow, [x[0]], [x[1]], supply_pa=abs(x[2]) if x[2] == x[2] else x[2])
    if c is not None:
        assert np.all((c["volts"] >= 0.0) & (c["volts"] <= 10.0))
    check(pam.valve_chamber_flow, [x[1]], [x[3]], temperature=x[4])
    check(pam.muscle_torque_coefficients, ARM, joint, x[5])
    a = check(pam.allocate_torque, (x[6], x[7], x[8]), x[9], x[10], x[11])
    if a is not None:
        assert all(math.isfinite(v) for v in a.values()), a
    ctrl = check(pam.FlatnessPressure, ARM, joint, gain=x[0], reference_filter=x[1], ts=x[2])
    if ctrl is not None:
        check(ctrl.step, *x[3:9])
        check(ctrl.desired_flow, *x[3:9], rate_up_bar_s=x[9], rate_down_bar_s=x[10])
    obs = check(pam.DisturbanceObserver, CHAIN, gains=x[0], ts=x[1], cutoff_hz=x[2], damping=x[3], friction=x[4])
    if obs is not None:
        check(obs.update, x[5:12], x[:7])
        check(obs.tool_force, x[3:10], joint, x[:3], x[11])
    q = np.array(x[:10])
    check(pam.CalibratedTorque.fit, x[10], x[11], q, q[::-1], np.roll(q, 1), np.roll(q, 2), points=5)
