"""The seed 000 rig: parameters, derivatives, one RK4 step, equilibrium and
energy, kernel vs numpy reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pam
import reference as ref
from conftest import params_from_pam, ref_rig

finite = dict(allow_nan=False, allow_infinity=False)

#: Per-component absolute floors for comparing derivatives
#: [rad/s, rad/s^2, Pa/s, Pa/s, 1/s, 1/s]: pressure rates reach ~1e7 Pa/s
#: and are differences of fill and exhaust flows; the reference evaluates
#: eq. (15) in polar form, so the acceleration differs by rounding.
DERIV_ATOL = np.array([1e-12, 1e-9, 1e-4, 1e-4, 1e-9, 1e-9])
RTOL = 1e-9


# ---------------------------------------------------------------------------
# strategies

rig_kwargs = st.fixed_dictionaries(
    {},
    optional=dict(
        tip_mass=st.floats(0.0, 8.0, **finite),
        plane=st.sampled_from(["vertical", "horizontal"]),
        friction=st.floats(0.0, 3.0, **finite),
        arm_mass=st.floats(0.2, 3.0, **finite),
        arm_length=st.floats(0.2, 0.8, **finite),
        arm_width=st.floats(0.01, 0.1, **finite),
        stop_stiffness=st.floats(1e3, 1e5, **finite),
        stop_damping=st.floats(0.0, 500.0, **finite),
        contact_radius=st.floats(0.1, 0.5, **finite),
        supply_bar=st.floats(3.0, 10.0, **finite),
        polytropic=st.floats(1.0, 1.4, **finite),
        dead_volume_cm3=st.floats(0.0, 30.0, **finite),
        valve_conductance=st.floats(5e-9, 1e-7, **finite),
        valve_critical_ratio=st.floats(0.1, 0.6, **finite),
        spool_time_constant=st.floats(1e-3, 1e-2, **finite),
        valve_dead_band=st.floats(0.0, 0.5, **finite),
        valve_leak_fraction=st.floats(0.0, 0.05, **finite),
        hysteresis=st.booleans(),
        hysteresis_band_n=st.floats(1.0, 100.0, **finite),
        geometry=st.sampled_from(["pulley", "lever"]),
    ),
)


@st.composite
def states(draw):
    """Anywhere in (and a little beyond) the 5..65 deg range, so the stops
    engage; pressures from below atmosphere to above the rating."""
    return np.array(
        [
            math.radians(draw(st.floats(0.0, 70.0, **finite))),
            draw(st.floats(-6.0, 6.0, **finite)),
            draw(st.floats(0.3e5, 8.5e5, **finite)),
            draw(st.floats(0.3e5, 8.5e5, **finite)),
            draw(st.floats(-1.0, 1.0, **finite)),
            draw(st.floats(-1.0, 1.0, **finite)),
        ]
    )


volts = st.floats(-1.0, 11.0, **finite)


def assert_derivatives_close(got, want):
    scale = np.maximum(np.abs(want), 1.0)
    err = np.abs(np.asarray(got) - want)
    ok = err <= RTOL * scale + DERIV_ATOL
    assert ok.all(), f"got {got}\nwant {want}\nerr {err}"


# ---------------------------------------------------------------------------
# parameters


def test_parameters_keys_and_seed000_defaults():
    """Every number the binding reports is the docs/model.md default the
    reference was written with (a drift in either shows up here)."""
    p = pam.Rig().parameters()
    mine = ref.default_rig_params()
    mapped = params_from_pam(p)
    assert set(mapped) == set(mine)
    for k, v in mine.items():
        if isinstance(v, bool):
            assert mapped[k] is v, k
        else:
            assert mapped[k] == pytest.approx(v, rel=1e-12), k
    # hysteresis on by default, a 40 N band (gap fill, docs/model.md: +/- 30-45 N)
    assert mine["hysteresis"] and p["hysteresis_band"] == pytest.approx(40.0, rel=1e-12)
    assert p["linearise_above_ratio"] == ref.LINEAR_RATIO
    assert p["inertia"] == pytest.approx(ref.RigRef(mine, pam.DMSP20_FORCE_D, pam.DMSP20_FORCE_PHI).inertia, rel=1e-14)


@settings(max_examples=50)
@given(rig_kwargs)
def test_constructor_arguments_reach_the_model(kw):
    rig = pam.Rig(**kw)
    p = params_from_pam(rig.parameters())
    conv = dict(
        upper_stop_deg=("upper_stop", math.radians),
        lower_stop_deg=("lower_stop", math.radians),
        supply_bar=("supply", lambda b: b * 1e5),
        dead_volume_cm3=("dead_volume", lambda v: v * 1e-6),
    )
    on = kw.get("hysteresis", True)
    assert p["hysteresis"] is on
    assert rig.parameters()["hysteresis_band"] == pytest.approx(kw.get("hysteresis_band_n", 40.0) if on else 0.0, rel=1e-12)
    if on:
        assert sum(p["hysteresis_break_away"]) == pytest.approx(kw.get("hysteresis_band_n", 40.0), rel=1e-12)
        # the band scales the forces, not the break-away displacements
        slips = [w / k for w, k in zip(p["hysteresis_break_away"], p["hysteresis_stiffness"])]
        np.testing.assert_allclose(slips, ref.HYSTERESIS_SLIP, rtol=1e-12)
    assert p["lever_geometry"] is (kw.get("geometry") == "lever")
    for k, v in kw.items():
        if k == "geometry":
            continue
        if k == "plane":
            assert p["gravity"] == (9.81 if v == "vertical" else 0.0)
            continue
        if k in ("hysteresis", "hysteresis_band_n"):
            continue
        name, f = conv.get(k, (k, lambda x: x))
        assert p[name] == pytest.approx(f(v), rel=1e-12), k
    assert rig.inertia == pytest.approx(ref_rig(rig).inertia, rel=1e-13)


# ---------------------------------------------------------------------------
# derivatives and RK4


@settings(max_examples=200)
@given(rig_kwargs, states(), volts, volts)
def test_derivatives_match_reference(kw, x, u_up, u_down):
    rig = pam.Rig(**kw)
    got = rig.derivatives(x, u_up, u_down)
    want = ref_rig(rig).derivatives(x, u_up, u_down)
    assert got.shape == (6,)
    assert_derivatives_close(got, want)


@settings(max_examples=100)
@given(rig_kwargs, states(), volts, volts, st.floats(1e-6, 2e-4, **finite))
def test_rk4_step_matches_reference(kw, x, u_up, u_down, dt):
    rig = pam.Rig(**kw)
    got = rig.rk4_step(x, u_up, u_down, dt)
    want = ref_rig(rig).rk4_step(x, u_up, u_down, dt)
    # the step adds dt * (derivative error) to identical states
    atol = np.array([1e-12, 1e-12, 1e-5, 1e-5, 1e-12, 1e-12])
    err = np.abs(got - want)
    assert (err <= 1e-11 * np.maximum(np.abs(want), 1.0) + atol).all(), f"{got}\n{want}\n{err}"


def test_rk4_step_many_substeps_track_reference():
    """100 RK4 steps of 0.1 ms (ten control ticks' worth) with the valves
    open in opposite directions, the hysteresis unloaded at the start and
    committed after each step: the two integrations stay together."""
    rig = pam.Rig()
    rr = ref_rig(rig)
    x = k = np.array([math.radians(30), 0.0, 3.5e5, 4.0e5, 0.0, 0.0])
    rig.relax_hysteresis(x)
    rr.relax_hysteresis(k)
    for _ in range(100):
        x = rig.rk4_step(x, 7.5, 3.0, 1e-4)
        k = rr.rk4_step(k, 7.5, 3.0, 1e-4)
        rig.advance_hysteresis(x)
        rr.advance_hysteresis(k)
    np.testing.assert_allclose(x, k, rtol=1e-10, atol=1e-9)
    # the arm moved (0.06 deg) and loaded the elements elastically (~2 N)
    assert min(abs(f) for f in rig.hysteresis_forces(x)) > 1.0
    np.testing.assert_allclose(rig.hysteresis_forces(x), rr.hysteresis_forces(k), rtol=1e-9, atol=1e-8)


@settings(max_examples=100)
@given(
    rig_kwargs,
    st.lists(st.floats(0.0, 70.0, **finite), min_size=1, max_size=30),
    states(),
    volts,
    volts,
)
def test_derivatives_after_a_history_match_reference(kw, path_deg, x, u_up, u_down):
    """Commit a random path of angles, then evaluate at a random state: the
    kernel's committed hysteresis is the reference's."""
    rig = pam.Rig(**kw)
    rr = ref_rig(rig)
    for a in path_deg:
        s = np.array([math.radians(a), 0.0, 3e5, 3e5, 0.0, 0.0])
        rig.advance_hysteresis(s)
        rr.advance_hysteresis(s)
    np.testing.assert_allclose(rig.hysteresis_forces(x), rr.hysteresis_forces(x), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(rig.muscle_forces(x), rr.muscle_forces(x), rtol=1e-9, atol=1e-8)
    assert_derivatives_close(rig.derivatives(x, u_up, u_down), rr.derivatives(x, u_up, u_down))


@settings(max_examples=50)
@given(states())
def test_gravity_contact_and_forces(x):
    for plane in ("vertical", "horizontal"):
        rig = pam.Rig(plane=plane, tip_mass=4.0)
        rr = ref_rig(rig)
        assert rig.gravity_torque(x[0]) == pytest.approx(rr.gravity_torque(x[0]), rel=1e-12, abs=1e-12)
        assert rig.contact_force(x) == pytest.approx(rr.contact_force(x), rel=1e-12, abs=1e-9)
        np.testing.assert_allclose(rig.muscle_forces(x), rr.muscle_forces(x), rtol=1e-9, atol=1e-8)
    assert pam.Rig(plane="horizontal").gravity_torque(x[0]) == 0.0


def test_spool_command_dead_band_and_saturation(rig_pair):
    """Spool rate from rest = command / tau: zero inside the dead band,
    full beyond 0 and 10 V."""
    rig, rr = rig_pair
    x = np.array([0.5, 0.0, 3e5, 3e5, 0.0, 0.0])
    tau = rr.p["spool_time_constant"]
    for u, want in [(5.0, 0.0), (5.04, 0.0), (4.96, 0.0), (10.0, 1.0), (20.0, 1.0), (0.0, -1.0), (-3.0, -1.0)]:
        assert rig.derivatives(x, u, u)[4] * tau == pytest.approx(want, abs=1e-12)
        assert rr.spool_command(u) == pytest.approx(want, abs=1e-12)


# ---------------------------------------------------------------------------
# equilibrium and energy


@settings(max_examples=80)
@given(
    tip=st.floats(0.0, 8.0, **finite),
    angle=st.floats(5.0, 65.0, **finite),
    mean=st.floats(1.5, 4.5, **finite),
    geometry=st.sampled_from(["pulley", "lever"]),
)
def test_equilibrium_gives_zero_acceleration_in_the_reference(tip, angle, mean, geometry):
    rig = pam.Rig(tip_mass=tip, geometry=geometry)
    rr = ref_rig(rig)
    try:
        x, dp_bar = rig.equilibrium(angle, mean)
    except pam.PamError as e:
        # the reference agrees that no dP in [-P0, P0] balances gravity
        assert e.parameter in ("angle_deg", "mean_pressure_bar")
        theta = math.radians(angle)
        q_up, q_down = rr.contractions(theta)
        need = rr.gravity_torque(theta)
        p0 = mean * 1e5
        f = lambda dp: rr.lifting_torque(  # noqa: E731
            theta,
            ref.muscle_force_scalar(p0 - dp, q_up, rr.force_d, rr.force_phi),
            ref.muscle_force_scalar(p0 + dp, q_down, rr.force_d, rr.force_phi),
        ) - need
        assert f(-p0) < 0 or f(p0) > 0
        return
    atm = rr.p["atmosphere"]
    assert x[0] == pytest.approx(math.radians(angle), rel=1e-15)
    assert x[1] == 0.0 and x[4] == 0.0 and x[5] == 0.0
    assert x[2] - atm == pytest.approx((mean - dp_bar) * 1e5, rel=1e-12)
    assert x[3] - atm == pytest.approx((mean + dp_bar) * 1e5, rel=1e-12)
    # the equilibrium balances the static forces: a rest state once the
    # hysteresis is unloaded there (the new rig has it unloaded at 35 deg)
    rr.relax_hysteresis(x)
    accel = rr.derivatives(x, 5.0, 5.0)[1]
    # bisection to the last bit: the residual is rounding of ~30 N*m torques
    assert abs(accel) < 1e-10, accel
    _, dp_ref = rr.equilibrium(math.radians(angle), mean * 1e5)
    assert dp_bar == pytest.approx(dp_ref / 1e5, rel=1e-9, abs=1e-12)


def test_equilibrium_flagship_start():
    rig = pam.Rig()
    rr = ref_rig(rig)
    x, dp = rig.equilibrium(30.0)
    xr, dpr = rr.equilibrium(math.radians(30.0))
    np.testing.assert_allclose(x, xr, rtol=1e-12)
    assert dp == pytest.approx(dpr / 1e5, rel=1e-12)
    # not at rest while the elements are loaded (unloaded at 35 deg, the
    # arm 5 deg higher: 2 x 40 N x 32 mm = 2.56 N*m less lifting torque) ...
    accel = rig.derivatives(x, 5.0, 5.0)[1]
    assert accel * rig.inertia == pytest.approx(2 * 40.0 * 0.032, rel=1e-6)
    # ... at rest once they are unloaded there
    rig.relax_hysteresis(x)
    rr.relax_hysteresis(x)
    assert rig.hysteresis_forces(x) == (0.0, 0.0)
    assert abs(rig.derivatives(x, 5.0, 5.0)[1]) < 1e-12
    assert abs(rr.derivatives(x, 5.0, 5.0)[1]) < 1e-12


@settings(max_examples=100)
@given(rig_kwargs, states())
def test_mechanical_energy_matches_reference(kw, x):
    rig = pam.Rig(**kw)
    rr = ref_rig(rig)
    assert rig.mechanical_energy(x) == pytest.approx(rr.mechanical_energy(x), rel=1e-12, abs=1e-12)


@settings(max_examples=100)
@given(rig_kwargs, states(), volts, volts)
def test_energy_rate_is_the_power_of_the_non_conservative_torques(kw, x, u_up, u_down):
    """dE/dt along the kernel's own derivatives = omega * (muscle lifting
    torque against theta, friction, stops): gravity is conservative and the
    kernel's potential energy is consistent with its gravity torque."""
    rig = pam.Rig(**kw)
    rr = ref_rig(rig)
    dx = rig.derivatives(x, u_up, u_down)
    h = 1e-5  # E depends on (theta, omega) only: quadratic in omega, smooth in theta
    de_dt = (rig.mechanical_energy(x + h * dx) - rig.mechanical_energy(x - h * dx)) / (2 * h)
    f_up, f_down = rig.muscle_forces(x)
    upper, lower = rr.stop_pushes(x[0], x[1])
    torque = -rr.lifting_torque(x[0], f_up, f_down) - rr.p["friction"] * x[1] + upper - lower
    power = x[1] * torque
    scale = abs(x[1]) * (abs(torque) + abs(rig.gravity_torque(x[0])) + 1.0) + 1e-3
    assert de_dt == pytest.approx(power, abs=1e-6 * scale + 1e-8)


@settings(max_examples=30)
@given(st.floats(-3.0, 3.0, **finite), st.floats(0.0, 8.0, **finite))
def test_gravity_torque_is_minus_the_potential_gradient(theta, tip):
    rig = pam.Rig(tip_mass=tip)
    h = 1e-6
    x = lambda a: np.array([a, 0.0, 1e5, 1e5, 0.0, 0.0])  # noqa: E731
    grad = (rig.mechanical_energy(x(theta + h)) - rig.mechanical_energy(x(theta - h))) / (2 * h)
    assert rig.gravity_torque(theta) == pytest.approx(-grad, abs=1e-6)


# ---------------------------------------------------------------------------
# seed 000's lever (section 2, Fig. 2, eq. 4; docs/model.md §5)

RANGE_DEG = st.floats(5.0, 65.0, **finite)


@pytest.fixture(scope="module")
def lever_rig():
    return pam.Rig(geometry="lever")


@settings(max_examples=100)
@given(angle=st.floats(0.0, 70.0, **finite), p_up=st.floats(0.0, 6e5, **finite), p_down=st.floats(0.0, 6e5, **finite))
def test_lever_length_moment_arm_and_torque_match_eq_4(lever_rig, angle, p_up, p_down):
    """The kernel's lever against the reference's law of cosines (length)
    and eq. (4)'s sines (moment arms); ``tau_pres`` of a ``RigModel`` on the
    lever is eq. (4) on the static forces, with moment arms that differ
    from the pulley's radius (the torques themselves can coincide: the
    two muscles' differences can cancel at some pressures)."""
    rr = ref_rig(lever_rig)
    theta = math.radians(angle)
    (q_up, q_down), (h_up, h_down) = lever_rig.muscle_geometry(theta)
    span, l0 = rr.p["rest_span"], rr.p["rest_length"]
    for q, alpha in zip((q_up, q_down), ref.lever_alphas(theta)):
        assert span - l0 * q == pytest.approx(ref.lever_span(alpha, rr.p["lever_radius"]), rel=1e-13)
    np.testing.assert_allclose((h_up, h_down), rr.moment_arms(theta), rtol=1e-12)
    force = [ref.muscle_force_scalar(p, q, rr.force_d, rr.force_phi) for p, q in ((p_up, q_up), (p_down, q_down))]
    want = rr.lifting_torque(theta, *force)
    model = pam.RigModel(geometry="lever")
    got = float(model.pressure_torque(theta, p_up, p_down))
    assert got == pytest.approx(want, rel=1e-12, abs=1e-10)
    _, pulley_arms = pam.Rig().muscle_geometry(theta)
    assert max(abs(h - r) for h, r in zip((h_up, h_down), pulley_arms)) > 1e-3 * max(pulley_arms)


@settings(max_examples=60)
@given(angle=st.floats(0.0, 70.0, **finite), geometry=st.sampled_from(["pulley", "lever"]))
def test_moment_arms_are_the_rate_of_the_length(angle, geometry):
    """Virtual work: each moment arm is how fast the muscle's length grows
    with the angle, ``h_up = -L0 dq_up/dtheta``, ``h_down = L0
    dq_down/dtheta`` (central differences of the kernel's own contractions);
    the derivatives' pressure rates, which carry ``dq/dt``, are checked
    against the reference above."""
    rig = pam.Rig(geometry=geometry)
    theta, h = math.radians(angle), 1e-6
    (lo_up, lo_down), _ = rig.muscle_geometry(theta - h)
    (hi_up, hi_down), _ = rig.muscle_geometry(theta + h)
    _, (h_up, h_down) = rig.muscle_geometry(theta)
    l0 = rig.parameters()["rest_length"]
    assert -l0 * (hi_up - lo_up) / (2 * h) == pytest.approx(h_up, abs=1e-9)
    assert l0 * (hi_down - lo_down) / (2 * h) == pytest.approx(h_down, abs=1e-9)


def test_lever_reproduces_section_2_and_stays_in_the_valid_range(lever_rig):
    """Section 2's printed ``L = sqrt(175059 + 2841.6 cos(alpha) - 26624
    sin(beta))`` (mm, ``beta = 180 deg - alpha``) is the reference's law of
    cosines with the constant ``r^2 + |A|^2 = 176051 mm^2`` (the printed one
    is 992 mm^2 short): 423.0 mm at alpha = 0, the unpressurised length the
    paper states. Over the 5..65 deg range both contractions stay in
    0..0.2 (the force fit's range) and each moment arm in 20..32 mm; at mid
    range the pair's dP-to-torque gain is within 3 % of the pulley's."""
    rr = ref_rig(lever_rig)
    r = rr.p["lever_radius"]
    alpha = np.radians(np.linspace(0.0, 60.0, 61))
    printed = 2841.6 * np.cos(alpha) - 26624.0 * np.sin(np.pi - alpha)
    constant = (r * 1e3) ** 2 + 44.4**2 + 416.0**2
    mine = [ref.lever_span(a, r) * 1e3 for a in alpha]
    np.testing.assert_allclose(mine, np.sqrt(constant + printed), rtol=1e-12)
    assert np.sqrt(constant + printed[0]) == pytest.approx(423.0, abs=0.05)
    assert np.sqrt(175059.0 + printed[0]) == pytest.approx(421.8, abs=0.05)
    degs = np.linspace(5.0, 65.0, 241)
    q = np.array([lever_rig.muscle_geometry(math.radians(d))[0] for d in degs])
    arms = np.array([lever_rig.muscle_geometry(math.radians(d))[1] for d in degs])
    assert q.min() >= 0.0 and q.max() <= 0.2
    assert q.min() == pytest.approx(0.0002, abs=1e-4) and q.max() == pytest.approx(0.150, abs=1e-3)
    assert arms.min() == pytest.approx(0.0201, abs=2e-4) and arms.max() == pytest.approx(0.0319, abs=2e-4)
    lever_gain = sum(lever_rig.torque_coefficients(35.0)[:2])
    pulley_gain = sum(pam.Rig().torque_coefficients(35.0)[:2])
    assert lever_gain == pytest.approx(pulley_gain, rel=0.03)
    assert lever_gain != pytest.approx(pulley_gain, rel=1e-3)


def test_an_unknown_geometry_is_named_with_its_value():
    for make in (pam.Rig, pam.RigModel):
        with pytest.raises(pam.PamError) as e:
            make(geometry="crank")
        assert e.value.parameter == "geometry"
        assert "'crank'" in str(e.value) and "'pulley' or 'lever'" in str(e.value)
