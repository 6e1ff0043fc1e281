"""The task-space bindings (docs/task-space.md) against independent
references: the admittance filter against scipy's zero-order-hold
discretisation of the same transfer function (``cont2discrete`` then
``lfilter``) and its DC gain ``1/K``.

Tolerance: 1e-9 relative to the response's scale (scipy's ``expm`` and the
kernel's Taylor series agree to rounding; the recursion accumulates it).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.signal import cont2discrete, lfilter
from scipy.spatial.transform import Rotation

import pam


def scipy_zoh(mass: float, damping: float, stiffness: float, ts: float, forces: np.ndarray) -> np.ndarray:
    """``1 / (M s^2 + C s + K)`` by scipy's ZOH discretisation, filtered."""
    den = [mass, damping, stiffness]
    while den[0] == 0.0:
        den = den[1:]
    num, dend, _ = cont2discrete(([1.0], den), ts, method="zoh")
    return lfilter(np.ravel(num), dend, forces)


@settings(max_examples=60, deadline=None)
@given(
    mass=st.one_of(st.just(0.0), st.floats(0.05, 5.0)),
    damping=st.floats(0.5, 300.0),
    stiffness=st.one_of(st.just(0.0), st.floats(1.0, 300.0)),
    ts=st.floats(1e-3, 0.05),
    seed=st.integers(0, 2**16),
)
def test_admittance_filter_is_scipys_zoh(mass, damping, stiffness, ts, seed):
    forces = np.random.default_rng(seed).normal(0.0, 10.0, 300)
    f = pam.AdmittanceFilter(ts=ts, stiffness=stiffness, damping=damping, mass=mass)
    got = f.run(forces)
    want = scipy_zoh(mass, damping, stiffness, ts, forces)
    scale = 1.0 + np.max(np.abs(want))
    assert np.max(np.abs(got - want)) <= 1e-9 * scale


def test_admittance_filter_settles_at_one_over_k_and_names_bad_input():
    # Seed 001 test 2: K = 170 N/m, C = 50 N s/m, no mass; time constant 0.29 s.
    f = pam.AdmittanceFilter(ts=0.01, stiffness=170.0, damping=50.0)
    x = f.run(np.full(1000, 17.0))
    assert abs(x[-1] - 0.1) < 1e-12
    f.reset()
    assert f.step(5.0) == 0.0  # the hold: the first sample has not moved yet
    spring = pam.AdmittanceFilter(ts=0.01, stiffness=250.0, damping=0.0)
    assert spring.step(5.0) == pytest.approx(0.02, rel=1e-15)
    for kwargs, name in [
        (dict(ts=0.0, stiffness=1.0, damping=1.0), "ts"),
        (dict(ts=0.01, stiffness=-1.0, damping=1.0), "stiffness"),
        (dict(ts=0.01, stiffness=0.0, damping=0.0), "stiffness"),
        (dict(ts=0.01, stiffness=1.0, damping=1.0, mass=float("nan")), "mass"),
    ]:
        with pytest.raises(pam.PamError) as e:
            pam.AdmittanceFilter(**kwargs)
        assert e.value.parameter == name


# --- kinematics, fusion, PID admittance, task PID, Theorem 1 ----------------
#
# References, each written from the paper's equation and not from pam's
# code: numpy's pseudo-inverse for seed 004 eq. (4), the chain's RNEA with a
# tool wrench for J^T w, numpy forward kinematics for the two-link IK, a
# numpy rotation/lever-arm sum for the fusion (seed 004 section III), numpy
# eigenvalues of M_x and eq. (21) recomputed for Theorem 1, Pinocchio's
# generalized gravity for eq. (25)'s term, scipy's lfilter of eq. (15)'s
# discrete transfer function for the PID admittance.

ROWS = ("vx", "vy", "vz", "wx", "wy", "wz")
SEED003 = pam.Chain.seed003()
TOOL = (0.0, 0.05, 0.1)  # a point on the last link, m
L1, L2 = 0.3, 0.25


def planar(mass2: float = 1.2) -> pam.Chain:
    """Seed 001's arm shape: two revolute joints about -y, links along x, the
    tool at the end of link 1 (index 1), moving in the x-z plane."""
    link = {"mass": 1.5, "com": (0.15, 0.0, 0.0), "inertia": np.diag([0.002, 0.01, 0.01])}
    link2 = {"mass": mass2, "com": (0.12, 0.0, 0.0), "inertia": np.diag([0.001, 0.008, 0.008])}
    return pam.Chain(
        [
            {"kind": "revolute", "axis": (0, -1, 0), "xyz": (0, 0, 0), **link},
            {"kind": "revolute", "axis": (0, -1, 0), "xyz": (L1, 0, 0), **link2},
        ]
    )


PLANAR = planar()
joints7 = st.lists(st.floats(-1.2, 1.2), min_size=7, max_size=7).map(np.array)


def close(got, want, tol=1e-9):
    got, want = np.asarray(got), np.asarray(want)
    assert got.shape == want.shape
    assert np.max(np.abs(got - want)) <= tol * (1.0 + np.max(np.abs(want)))


@settings(max_examples=25, deadline=None)
@given(q=joints7, b=st.lists(st.floats(-1.0, 1.0), min_size=7, max_size=7).map(np.array))
def test_augmented_jacobian_and_projector_are_numpys(q, b):
    j1 = SEED003.jacobian(q, -1, TOOL)  # all six rows: seed 004's 6-row task
    assume(np.linalg.cond(j1) < 1e4)  # away from the singular poses (straight arm)
    close(pam.task_jacobian(SEED003, q, axes=ROWS, point=TOOL), j1)
    p = pam.null_space_projector(SEED003, q, axes=ROWS, point=TOOL)
    close(p, np.eye(7) - np.linalg.pinv(j1) @ j1, 1e-8)
    close(p @ p, p, 1e-8)  # a projector
    close(j1 @ p, np.zeros((6, 7)), 1e-8)  # J_1 N = 0
    j = pam.augmented_jacobian(SEED003, q, axes=ROWS, b=[b], point=TOOL)
    close(j, np.vstack([j1, (p @ b)[None, :]]), 1e-8)
    # Three rows of a 7-joint task: J_1 is their rows, P their projector.
    rows = ("vx", "vz", "wy")
    close(pam.task_jacobian(SEED003, q, axes=rows, point=TOOL), j1[[0, 2, 4]])


@settings(max_examples=25, deadline=None)
@given(q=joints7, w=st.lists(st.floats(-50.0, 50.0), min_size=6, max_size=6).map(np.array))
def test_joint_torques_are_the_jacobian_transpose_and_the_rnea_wrench(q, w):
    tau = pam.joint_torques(SEED003, q, w, point=TOOL)
    close(tau, SEED003.jacobian(q, -1, TOOL).T @ w)
    # Independently: the RNEA of a static pose with the wrench on the tool is
    # g(q) - J^T w (docs/dynamics.md's ExternalWrench).
    wrench = {"link": 6, "point": TOOL, "force": w[:3], "moment": w[3:]}
    zero = np.zeros(7)
    close(SEED003.gravity_torques(q) - SEED003.inverse_dynamics(q, zero, zero, wrench=wrench), tau, 1e-8)


def fk_point(chain, q, link, point):
    """numpy: the link's homogeneous transform applied to the point."""
    return (chain.forward_kinematics(q)[link] @ np.append(point, 1.0))[:3]


@settings(max_examples=40, deadline=None)
@given(r=st.floats(L1 - L2 + 1e-3, L1 + L2 - 1e-3), angle=st.floats(-np.pi, np.pi))
def test_two_link_ik_round_trips_for_both_elbows(r, angle):
    tip = (L2, 0.0, 0.0)
    target = np.array([r * np.cos(angle), 0.0, r * np.sin(angle)])
    solutions = {}
    for elbow in ("positive", "negative"):
        q = pam.two_link_ik(PLANAR, target, elbow=elbow, point=tip)
        close(fk_point(PLANAR, q, 1, tip), target, 1e-9)
        assert np.all(np.abs(q) <= np.pi)
        solutions[elbow] = q
    # Distinct branches, mirror images about the line to the target.
    assert solutions["positive"][1] * solutions["negative"][1] <= 1e-12
    near = pam.two_link_ik(PLANAR, target, elbow="nearest", current=solutions["negative"] + 0.01, point=tip)
    close(near, solutions["negative"], 1e-12)


def test_two_link_ik_names_bad_input():
    for kwargs, name in [
        (dict(target=(2.0, 0.0, 0.0)), "target"),
        (dict(target=(0.3, 0.0, 0.1), elbow="up"), "elbow"),
        (dict(target=(0.3, 0.0, 0.1), elbow="nearest"), "current"),
    ]:
        with pytest.raises(pam.PamError) as e:
            pam.two_link_ik(PLANAR, point=(L2, 0, 0), **kwargs)
        assert e.value.parameter == name
    with pytest.raises(pam.PamError) as e:
        pam.two_link_ik(SEED003, (0.3, 0.0, 0.1), point=TOOL)
    assert e.value.parameter == "chain"


@settings(max_examples=25, deadline=None)
@given(
    q=joints7,
    readings=st.lists(st.floats(-20.0, 20.0), min_size=18, max_size=18).map(lambda v: np.reshape(v, (3, 6))),
    rpy=st.lists(st.floats(-np.pi, np.pi), min_size=3, max_size=3),
)
def test_fusion_is_the_rotated_weighted_lever_arm_sum(q, readings, rpy):
    # Seed 004's three sensors: upper arm, forearm (moments moved to the
    # base origin), hand (its own moment).
    sensors = [
        {"link": 2, "xyz": (0.0, 0.05, -0.1), "rpy": rpy, "force_weight": 0.5, "moment_weight": 0.3},
        {"link": 4, "xyz": (0.02, 0.0, 0.1), "force_weight": 0.5, "moment_weight": 0.3},
        {"link": 6, "rpy": (0.0, 0.3, 0.0), "force_weight": 1.0, "moment_weight": 0.4, "transfer": False},
    ]
    links = SEED003.forward_kinematics(q)
    force, moment = np.zeros(3), np.zeros(3)
    for s, w in zip(sensors, readings):
        mount = np.eye(4)
        mount[:3, :3] = Rotation.from_euler("xyz", s.get("rpy", (0, 0, 0))).as_matrix()  # URDF fixed axes
        mount[:3, 3] = s.get("xyz", (0, 0, 0))
        pose = links[s["link"]] @ mount
        f = pose[:3, :3] @ w[:3]
        tau = pose[:3, :3] @ w[3:]
        if s.get("transfer", True):
            tau = tau + np.cross(pose[:3, 3], f)
        force += s["force_weight"] * f
        moment += s["moment_weight"] * tau
    close(pam.fuse_wrenches(SEED003, q, readings, sensors=sensors), np.concatenate([force, moment]))


def test_fusion_names_bad_input():
    with pytest.raises(pam.PamError) as e:
        pam.fuse_wrenches(SEED003, np.zeros(7), np.zeros((1, 6)), sensors=[{"link": 7}])
    assert e.value.parameter == "sensors"
    with pytest.raises(pam.PamError) as e:
        pam.fuse_wrenches(SEED003, np.zeros(7), np.zeros((2, 6)), sensors=[{"link": 1}])
    assert e.value.parameter == "readings"


def theorem_reference(chain, lower, upper, samples, model=None):
    """Eq. (21)'s bounds recomputed in numpy on the same grid: eigenvalues
    of M_x = J^-T M J^-1 (eq. 5) and the Lipschitz constant of g_x = J^-T g
    (or of g_x - g^_x) as the largest spectral norm of (dg_x/dq) J^-1."""
    axes = [np.linspace(lo, hi, samples) for lo, hi in zip(lower, upper)]
    lam_min, lam_max, k_g = np.inf, 0.0, 0.0

    def gx(q):
        jinv = np.linalg.inv(pam.task_jacobian(chain, q, axes=("vx", "vz"), point=(L2, 0, 0)))
        g = chain.gravity_torques(q) - (model.gravity_torques(q) if model else 0.0)
        return jinv.T @ g, jinv

    for q in itertools.product(*axes):
        q = np.array(q)
        _, jinv = gx(q)
        lam = np.linalg.eigvalsh(jinv.T @ chain.mass_matrix(q) @ jinv)
        lam_min, lam_max = min(lam_min, lam[0]), max(lam_max, lam[-1])
        h = 1e-6
        d = np.column_stack([(gx(q + h * e)[0] - gx(q - h * e)[0]) / (2 * h) for e in np.eye(2)])
        k_g = max(k_g, np.linalg.norm(d @ jinv, 2))
    return lam_min, lam_max, k_g


def test_theorem1_bounds_are_numpys_and_eq21():
    lower, upper, samples = np.array([-0.6, 0.4]), np.array([0.6, 1.6]), 4
    kp, ki, kd = np.array([400.0, 300.0]), np.array([20.0, 50.0]), np.array([30.0, 40.0])
    model = planar(mass2=1.0)  # a gravity model 0.2 kg light on link 2
    got = pam.check_theorem1(
        PLANAR, kp=kp, ki=ki, kd=kd, lower=lower, upper=upper, axes=("vx", "vz"),
        samples=samples, point=(L2, 0, 0), model=model,
    )
    lam_min, lam_max, k_g = theorem_reference(PLANAR, lower, upper, samples)
    close(got["inertia_min"], lam_min, 1e-9)
    close(got["inertia_max"], lam_max, 1e-9)
    plain = got["plain"]
    close(plain["k_g"], k_g, 1e-5)  # central differences on both sides
    # Eq. (21) from the paper, with pam's k_g so that the rest is exact.
    beta = np.sqrt(lam_min * kp.min() / 3.0)
    close(plain["beta"], beta)
    bounds = {"kp": 1.5 * plain["k_g"], "ki": beta * kp.min() / lam_max, "kd": beta + lam_max}
    margins = {"kp": kp.min() - bounds["kp"], "ki": bounds["ki"] - ki.max(), "kd": kd.min() - bounds["kd"]}
    for k in ("kp", "ki", "kd"):
        close(plain["bounds"][k], bounds[k])
        close(plain["margins"][k], margins[k])
        assert plain["holds"][k] == (margins[k] >= 0.0)
    assert plain["hold"] == all(m >= 0.0 for m in margins.values())
    kp_small = 1.5 * plain["k_g"]
    beta_small = np.sqrt(lam_min * kp_small / 3.0)
    close(plain["smallest"]["kp"], kp_small)
    close(plain["smallest"]["ki_max"], beta_small * kp_small / lam_max)
    close(plain["smallest"]["kd"], beta_small + lam_max)
    # Remark 2: k~_g of g_x - g^_x, and the K_i bound (3 beta / 2) k~_g / lambda_M.
    comp = got["compensated"]
    _, _, k_tilde = theorem_reference(PLANAR, lower, upper, samples, model=model)
    close(comp["k_g"], k_tilde, 1e-5)
    assert comp["k_g"] < plain["k_g"]
    close(comp["bounds"]["ki"], 1.5 * beta * comp["k_g"] / lam_max)
    assert pam.check_theorem1(
        PLANAR, kp=kp, ki=ki, kd=kd, lower=lower, upper=upper, axes=("vx", "vz"), samples=2, point=(L2, 0, 0)
    )["compensated"] is None


def test_theorem1_names_bad_input():
    good = dict(kp=[1.0, 1.0], ki=[1.0, 1.0], kd=[1.0, 1.0], lower=[0.0, 0.5], upper=[0.1, 0.6], axes=("vx", "vz"))
    for change, name in [
        (dict(kp=[0.0, 1.0]), "kp"),
        (dict(lower=[0.2, 0.5]), "lower"),
        (dict(samples=0), "samples"),
        (dict(axes=("vz", "vx")), "axes"),
        (dict(model=SEED003), "model"),
    ]:
        with pytest.raises(pam.PamError) as e:
            pam.check_theorem1(PLANAR, **{**good, **change})
        assert e.value.parameter == name


def test_task_space_pid_is_jacobian_transpose_of_pid_plus_pinocchio_gravity():
    pin = pytest.importorskip("pinocchio")
    from test_chain_pinocchio import pin_model

    q = np.array([0.3, 0.9])
    j = pam.task_jacobian(PLANAR, q, axes=("vx", "vz"), point=(L2, 0, 0))
    g_x = PLANAR.task_space_gravity(q, j)  # eq. (25)'s g^_x = J^-T g
    model = pin_model(PLANAR.parameters(), PLANAR.gravity)
    g_pin = pin.computeGeneralizedGravity(model, model.createData(), q)
    kp = np.array([200.0, 150.0])
    pid = pam.TaskSpacePid(ts=0.01, kp=kp, ki=[0.0, 0.0], kd=[0.0, 0.0])
    x = fk_point(PLANAR, q, 1, (L2, 0, 0))[[0, 2]]
    # At the target the command is the gravity compensation alone: u = g(q).
    close(pid.update(x, x, j, added=g_x), g_pin, 1e-9)
    desired = x + np.array([0.01, -0.02])
    u = pid.update(desired, x, j, added=g_x)
    close(pid.task_command, kp * (desired - x) + g_x)  # eq. (17), P only
    close(u, j.T @ pid.task_command)  # eq. (18)
    held = pid.update([np.nan, desired[1]], x, j, added=g_x)  # NaN holds its axis
    close(held, u)
    with pytest.raises(pam.PamError) as e:
        pid.update(x, x, np.eye(3))
    assert e.value.parameter == "jacobian"


def pid_admittance_tf(ts, proportional, integral, derivative, tf):
    """Eq. (15) discretised as pam's PID (forward-Euler integral, filtered
    backward difference) and summed by backward Euler, in powers of z^-1:
    X/F = Ts / (1 - z^-1) [B + D Ts z^-1 / (1 - z^-1) + M (1 - z^-1) / (Tf + Ts - Tf z^-1)]."""
    def add(*ps):
        n = max(len(p) for p in ps)
        return sum(np.pad(np.asarray(p, float), (0, n - len(p))) for p in ps)

    one_minus, filt = [1.0, -1.0], [tf + ts, -tf]
    num = add(
        proportional * np.convolve(one_minus, filt),
        integral * ts * np.convolve([0.0, 1.0], filt),
        derivative * np.convolve(one_minus, one_minus),
    )
    den = np.convolve(np.convolve(one_minus, filt), one_minus)
    return ts * num, den


@settings(max_examples=30, deadline=None)
@given(
    proportional=st.floats(1e-4, 0.1),
    integral=st.one_of(st.just(0.0), st.floats(1e-4, 0.5)),
    derivative=st.one_of(st.just(0.0), st.floats(1e-5, 0.01)),
    tf=st.one_of(st.just(0.0), st.floats(1e-3, 0.05)),
    ts=st.floats(1e-3, 0.02),
)
def test_pid_admittance_step_is_scipys_transfer_function(proportional, integral, derivative, tf, ts):
    forces = np.concatenate([[0.0], np.full(200, 5.0)])  # primed at rest, then a 5 N step
    adm = pam.PidAdmittance(ts=ts, proportional=proportional, integral=integral, derivative=derivative,
                            derivative_filter=tf)
    got = adm.run(forces)
    num, den = pid_admittance_tf(ts, proportional, integral, derivative, tf)
    want = lfilter(num, den, forces)
    close(got, want, 1e-9)
    assert adm.position == got[-1]


def test_admittance_tuning_is_each_rule_as_printed():
    t, xi, k, tau = 0.2, 0.7, 50.0, 0.05
    rules = {
        "seed004": (20 * xi * t / k, 15 * xi * t, t**2 / 10),  # eq. (16)
        "reference16": (5 * t * xi / (k * t**3), 2 * t * xi, (t + 0.1 * xi) / (0.8 * t * xi)),
        "ziegler_nichols": (1.2 * t / (k * tau), 2 * tau, 0.5 * tau),
        "cohen_coon": (
            t / (k * tau) * (4 / 3 + tau / (4 * t)),
            tau * (32 * t + 6 * tau) / (13 * t + 8 * tau),
            4 * t * tau / (11 * t + 2 * tau),
        ),
    }
    for rule, (kc, ti, td) in rules.items():
        extra = dict(damping_ratio=xi) if rule in ("seed004", "reference16") else dict(dead_time=tau)
        got = pam.admittance_tuning(rule, gain=k, time_constant=t, **extra)
        close([got["kc"], got["ti"], got["td"]], [kc, ti, td], 1e-14)
        close([got["proportional"], got["integral"], got["derivative"]], [kc, kc / ti, kc * td], 1e-14)
    for kwargs, name in [
        (dict(rule="pi"), "rule"),
        (dict(rule="seed004"), "damping_ratio"),
        (dict(rule="cohen_coon", damping_ratio=0.7), "damping_ratio"),
        (dict(rule="cohen_coon", dead_time=-1.0), "dead_time"),
    ]:
        with pytest.raises(pam.PamError) as e:
            pam.admittance_tuning(gain=k, time_constant=t, **kwargs)
        assert e.value.parameter == name


# --- the hybrid task loop (seed 000 eq. 1 + Raibert-Craig selection) ---------
#
# Reference: eq. (1) written in numpy from the paper's form on the planar
# arm, with the chain's own mass matrix, Jacobian and gravity (the chain is
# checked against Pinocchio elsewhere): per axis a_i = (K_i e_i - B_i v_i +
# F_i + u_i) / M_i, u_i = f_d on a force axis (proportional force gain
# kp: + kp (f_d + F_i)), tau = M J^-1 (a - J' q') + g - J^T F (q' = 0 on a
# loop's first tick, so J' q' = 0 and there are no velocity products).

HYBRID = dict(ts=0.001, point=(0.25, 0.0, 0.0), stiffness=[300.0, 500.0], damping=[40.0, 60.0], inertia=[1.5, 2.5])


@settings(max_examples=30, deadline=None)
@given(
    q=st.tuples(st.floats(-0.5, 0.8), st.floats(0.4, 1.6)).map(np.array),
    e=st.tuples(st.floats(-0.03, 0.03), st.floats(-0.03, 0.03)).map(np.array),
    f=st.tuples(st.floats(-20, 20), st.floats(-20, 20)).map(np.array),
    fd=st.floats(0.0, 30.0),
    kp=st.floats(0.0, 2.0),
    force_x=st.booleans(),
)
def test_hybrid_task_loop_first_tick_is_numpys_eq1(q, e, f, fd, kp, force_x):
    loop = pam.HybridTaskLoop(PLANAR, **HYBRID, force_axes=["vx"] if force_x else [], force_kp=kp)
    x = np.array(loop.task_position(q))
    wrench = np.array([f[0], 0.0, f[1], 0.0, 0.0, 0.0])
    force = np.array([fd, 0.0])
    tau = loop.step(x + e, q, force=force, wrench=wrench)
    jac = PLANAR.jacobian(q, point=HYBRID["point"])[[0, 2]]
    k, b, m = (np.array(HYBRID[n]) for n in ("stiffness", "damping", "inertia"))
    num = k * e + f
    if force_x:  # the force axis: no stiffness, the set force plus the PI's P
        num[0] = f[0] + fd + kp * (fd + f[0])
    a = num / m
    want = PLANAR.mass_matrix(q) @ np.linalg.solve(jac, a) + PLANAR.gravity_torques(q) - jac.T @ f
    close(tau, want, 1e-9)
    assert loop.fault is None


def test_hybrid_task_loop_in_closed_loop_settles_at_f_over_k_and_names_bad_input():
    # A frictionless motor arm under the loop, a 6 N push along x from 0.2 s:
    # the tool settles F/K away along x (the target spring), z stays.
    motor = {"kind": "motor", "torque_limit": 50.0, "time_constant": 0.001, "coulomb_friction": 0.0,
             "viscous_friction": 0.0, "limits_deg": (-90, 90)}
    arm = pam.Arm(PLANAR, [motor, motor], sites=[(1, HYBRID["point"])])
    loop = pam.HybridTaskLoop(PLANAR, **HYBRID)
    q0 = np.radians([10.0, 60.0])
    x0 = np.array(loop.task_position(q0))
    path = pam.TaskPath(np.tile(x0, (10, 1)), ts=0.001)
    run = pam.simulate(arm, loop, path, duration=3.0, initial_deg=np.degrees(q0).tolist(), wrench_noise=0.0,
                       wrenches=[(0.2, 0, (6.0, 0, 0, 0, 0, 0))])
    x_end = np.array(loop.task_position(run["angle"][-1]))
    assert abs((x_end[0] - x0[0]) - 6.0 / 300.0) < 0.02 * 6.0 / 300.0
    assert abs(x_end[1] - x0[1]) < 2e-4
    assert run.fault is None
    for kwargs, name in [
        (dict(HYBRID, stiffness=[1.0]), "stiffness"),
        (dict(HYBRID, damping=[-1.0, 1.0]), "damping"),
        (dict(HYBRID, axes=["vz", "vx"]), "axes"),
        (dict(HYBRID, axes=["vx", "wy"]), "axes"),
        (dict(HYBRID, force_axes=["vy"]), "force_axes"),
        (dict(HYBRID, force_kp=-1.0), "force_kp"),
        (dict(HYBRID, site=3), "site"),
        (dict(HYBRID, ts=0.0), "ts"),
    ]:
        with pytest.raises(pam.PamError) as err:
            pam.HybridTaskLoop(PLANAR, **kwargs)
        assert err.value.parameter == name, kwargs
    with pytest.raises(pam.PamError) as err:
        pam.HybridTaskLoop(SEED003, **HYBRID)
    assert err.value.parameter == "model"
    with pytest.raises(pam.PamError) as err:
        pam.simulate(arm, loop, path, duration=1.0)
    assert err.value.parameter == "initial_deg"
    with pytest.raises(pam.PamError) as err:
        pam.simulate(arm, loop, pam.TaskPath(np.tile(x0, (10, 1)), ts=0.002), duration=1.0, initial_deg=[10, 60])
    assert err.value.parameter == "trajectory"
    with pytest.raises(pam.PamError) as err:
        pam.TaskPath(np.zeros((4, 2)), ts=0.001, force=np.zeros((3, 2)))
    assert err.value.parameter == "force"
