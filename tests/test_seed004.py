"""Seed 004 (Yu, Rosen, Li, *PID admittance control for an upper limb
exoskeleton*): the EXO-UL7 preset against a numpy Denavit-Hartenberg
forward kinematics, the simulated human against scipy's zero-order-hold
discretisation of its transfer function, the wall against its spring law,
and the reproductions' numbers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import cont2discrete, lfilter

import pam
from pam import seed004

H = np.pi / 2
#: docs/task-space.md's DH table (modified, Craig): alpha_{i-1}, a_{i-1},
#: d_i, theta_i offset; 1.75 m tall: upper arm 0.186 H, forearm 0.146 H.
UPPER, FORE = 0.186 * 1.75, 0.146 * 1.75
DH = [(H, 0, 0, -H), (H, 0, 0, H), (H, 0, UPPER, H), (H, 0, 0, 0), (-H, 0, FORE, 0), (H, 0, 0, H), (H, 0, 0, 0)]


def dh_frames(q: np.ndarray) -> list[np.ndarray]:
    """Craig's A_i = Rx(alpha) Tx(a) Rz(theta + q) Tz(d), multiplied out."""

    def rx(a: float) -> np.ndarray:
        c, s = np.cos(a), np.sin(a)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])

    def rz(a: float) -> np.ndarray:
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    def t(x: float, z: float) -> np.ndarray:
        m = np.eye(4)
        m[0, 3], m[2, 3] = x, z
        return m

    out, m = [], np.eye(4)
    for (alpha, a, d, theta), qi in zip(DH, q):
        m = m @ rx(alpha) @ t(a, 0) @ rz(theta + qi) @ t(0, d)
        out.append(m)
    return out


def test_the_exo_ul7_chain_is_its_dh_table() -> None:
    arm = pam.Arm.seed004()
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = rng.uniform(-1.5, 1.5, 7)
        ours = np.asarray(arm.chain.forward_kinematics(q))
        for i, frame in enumerate(dh_frames(q)):
            np.testing.assert_allclose(ours[i], frame, atol=1e-12, err_msg=f"link {i + 1}")
    # at rest the arm hangs: elbow and wrist below the shoulder
    frames = dh_frames(np.zeros(7))
    np.testing.assert_allclose(frames[2][:3, 3], [0, 0, -UPPER], atol=1e-12)
    np.testing.assert_allclose(frames[4][:3, 3], [0, 0, -UPPER - FORE], atol=1e-12)
    assert list(arm.joint_kinds) == ["motor"] * 7
    assert len(arm.sites) == 3 and [s[0] for s in arm.sites] == [6, 2, 4]


def test_the_human_pushes_by_the_zoh_discretised_impedance() -> None:
    """The recorded contact force is scipy's ZOH equivalent of
    K_m / (T^2 s^2 + 2 xi T s + 1) run on r(t_k) - x(t_k) of the handle
    (plant step = tick, so every step is in the trace)."""
    arm = pam.Arm.seed004()
    start = seed004.handle(arm, np.radians(seed004.START_DEG))
    path = [(0.0, tuple(start)), (0.3, tuple(start + [0.05, 0.0, 0.03])), (0.6, tuple(start + [0.05, 0.04, 0.0]))]
    k, tm, xi = 250.0, 0.08, 0.5
    human = [{"site": 0, "kind": "human", "path": path, "gain": k, "time_constant": tm, "damping_ratio": xi}]
    loop = seed004.admittance_loop(arm, seed004.admittance_gains("seed004"))
    run = seed004.run_loop(arm, loop, 0.8, "human", environment=human, plant_dt=loop.ts)
    x = seed004.handle(arm, np.asarray(run["angle"]))
    error = seed004.human_target(path, run.time) - x
    b, a, *_ = cont2discrete(([k], [tm * tm, 2 * xi * tm, 1.0]), loop.ts, method="zoh")
    expected = np.stack([lfilter(np.ravel(b), a, error[:, i]) for i in range(3)], axis=1)
    force = np.asarray(run["contact_wrench"])
    np.testing.assert_allclose(force[:, 0:3], expected, atol=1e-9 * k)
    assert np.abs(force[:, 3:]).max() == 0.0  # a force at the point, other sites free
    assert np.abs(force).max() > 1.0  # the human did push


def test_a_wall_pushes_back_by_its_spring_and_damper() -> None:
    arm = pam.Arm.seed004()
    start = seed004.handle(arm, np.radians(seed004.START_DEG))
    wall = {"site": 0, "kind": "wall", "point": tuple(start + [0.0, 0.0, 0.01]), "normal": (0, 0, 1),
            "stiffness": 800.0, "damping": 15.0}
    loop = seed004.admittance_loop(arm, (0.0, 0.0, 0.0))
    run = seed004.run_loop(arm, loop, 0.3, "wall", environment=[wall])
    x = seed004.handle(arm, np.asarray(run["angle"]))
    link, point = arm.sites[0]
    jac = np.asarray([arm.chain.jacobian(q, link, point)[:3] for q in run["angle"]])
    v = np.einsum("nij,nj->ni", jac, np.asarray(run["velocity"]))
    depth = (start[2] + 0.01) - x[:, 2]
    expected = np.where(depth > 0, np.maximum(800.0 * depth - 15.0 * v[:, 2], 0.0), 0.0)
    f = np.asarray(run["contact_wrench"])
    np.testing.assert_allclose(f[:, 2], expected, atol=1e-9)
    np.testing.assert_allclose(f[:, [0, 1]], 0.0, atol=0)
    assert expected[0] == pytest.approx(8.0)


def test_bad_environment_and_loop_input_name_the_keyword() -> None:
    arm = pam.Arm.seed004()
    loop = seed004.admittance_loop(arm, (0.0, 0.0, 0.0))
    trajectory = pam.JointTrajectory(list(seed004.START_DEG), ts=loop.ts)
    with pytest.raises(pam.PamError) as e:
        pam._pam.simulate_arm(arm, loop, trajectory, duration=0.01, environment=[{"site": 0, "kind": "ghost"}])
    assert e.value.parameter == "environment"
    with pytest.raises(pam.PamError) as e:
        pam._pam.simulate_arm(arm, loop, trajectory, duration=0.01, environment=[{"site": 5, "kind": "wall"}])
    assert e.value.parameter == "site"
    human = {"site": 0, "kind": "human", "path": [(1.0, (0, 0, 0)), (0.5, (0, 0, 0))], "gain": 1.0,
             "time_constant": 0.1, "damping_ratio": 0.5}
    with pytest.raises(pam.PamError) as e:
        pam._pam.simulate_arm(arm, loop, trajectory, duration=0.01, environment=[human])
    assert e.value.parameter == "path"
    with pytest.raises(pam.PamError) as e:
        pam.PidAdmittanceLoop(pam.Arm.seed003_rig(), admittance=(0, 0, 0), kp=[1] * 7, ki=[0] * 7, kd=[1] * 7)
    assert e.value.parameter == "arm"
    with pytest.raises(pam.PamError) as e:
        pam.PidAdmittanceLoop(arm, admittance=(0, 0, 0), kp=[1] * 6, ki=[0] * 7, kd=[1] * 7)
    assert e.value.parameter == "kp"


@pytest.fixture(scope="module")
def admittance() -> seed004.AdmittanceStudy:
    return seed004.seed004_admittance()


def test_seed004_admittance_lowers_the_contact_force(admittance: seed004.AdmittanceStudy, tmp_path) -> None:
    s = admittance
    assert s.runs["seed004"].fault is None and s.runs["stiff"].fault is None
    # eq. (16) lets the human move the arm: half the stiff arm's force, and the hand follows
    assert s.rms("seed004") < 0.6 * s.rms("stiff")
    # our crossover rule keeps it near zero: well under eq. (16)'s, a fifth of the stiff arm's
    assert s.runs["ours"].fault is None
    assert s.rms("ours") < 0.5 * s.rms("seed004") and s.rms("ours") < 0.2 * s.rms("stiff")
    follow = {k: np.linalg.norm(s.hand[k] - s.target, axis=1).max() for k in ("seed004", "stiff")}
    assert follow["seed004"] < 0.6 * follow["stiff"]
    # the stiff arm hardly moves: its force is the human's spring, K_m |r - x|
    reach = np.linalg.norm(seed004.REACH)
    assert np.linalg.norm(s.force("stiff"), axis=1).max() == pytest.approx(seed004.HUMAN["gain"] * reach, rel=0.25)
    # each rule's gains are the printed formulas (pam.admittance_tuning, tested against them elsewhere)
    for rule, g in s.gains.items():
        assert g == seed004.admittance_gains(rule)
    assert "RMS" in s.summary()
    s.plot(tmp_path / "admittance.png")
    assert (tmp_path / "admittance.png").stat().st_size > 10_000


@pytest.fixture(scope="module")
def theorem() -> seed004.TheoremStudy:
    return seed004.seed004_theorem1()


def test_seed004_theorem1_gains_converge_and_violating_ones_too(theorem: seed004.TheoremStudy, tmp_path) -> None:
    s = theorem
    plain = s.report["plain"]
    # the smallest gains are eq. (21)'s bounds recomputed from the report's numbers
    beta = np.sqrt(s.report["inertia_min"] * plain["smallest"]["kp"] / 3)
    assert plain["smallest"]["kp"] == pytest.approx(1.5 * plain["k_g"])
    assert plain["smallest"]["kd"] == pytest.approx(beta + s.report["inertia_max"])
    assert s.holds == {"theorem": True, "violating": False}
    for key in s.gains:
        ok = [(e, r) for e, r in zip(s.errors[key], s.runs[key]) if r.fault is None]
        assert len(ok) >= seed004.STARTS // 2, key
        for e, r in ok:
            early = e[np.searchsorted(r.time, 2.5)]
            assert e[-1] < 0.5 * early, key  # still closing in: converging, not parked
        assert max(float(e[0]) for e, _ in ok) > 0.05  # the starts are large errors
    # honest contrast: the violating gains also reach 1 cm (eq. 21 is sufficient, not necessary)
    assert np.nanmax(s.final("violating")) < seed004.TOLERANCE
    assert "sufficient, not necessary" in s.summary()
    s.plot(tmp_path / "theorem.png")
    assert (tmp_path / "theorem.png").stat().st_size > 10_000


def test_the_studies_are_scenarios() -> None:
    assert pam.scenarios.SCENARIOS["seed004-admittance"] is seed004.seed004_admittance
    assert pam.scenarios.SCENARIOS["seed004-theorem1"] is seed004.seed004_theorem1
