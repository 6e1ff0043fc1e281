"""Seed 001's robot (docs/arm.md, "Seed 001's robot"): the cylinder joints
against numpy, and the Fig. 8-9 and Fig. 11-15 reproductions
(python/pam/seed001_arm.py)."""

import numpy as np
import pytest

import pam
from pam import _pam, seed001
from pam import seed001_arm as s


def sin_c3(p: dict, angle: float) -> float:
    """Fig. 3's triangle: the pins at d (on the link before) and r (on the
    driven link), ``beta`` between them; the sine of the angle between the
    line of action and the driven link (numpy, from the pins' coordinates)."""
    beta = np.radians(p["base_angle_deg"]) + angle
    a = np.array([p["base_distance"], 0.0])
    b = p["rod_distance"] * np.array([np.cos(beta), np.sin(beta)])
    line = b - a
    cross = line[0] * b[1] - line[1] * b[0]
    return float(abs(cross) / (np.linalg.norm(line) * np.linalg.norm(b)))


@pytest.fixture(scope="module")
def fig9() -> s.Fig9Study:
    return s.fig9_study()


@pytest.fixture(scope="module")
def impedance() -> s.ImpedanceStudy:
    return s.impedance_study()


def test_cylinder_torque_is_area_times_pressure_difference_times_moment_arm() -> None:
    arm = pam.Arm.seed001()
    params = arm.parameters()
    state = np.zeros((6, 2))
    state[0] = (0.12, -1.05)
    state[2] = (4.1e5, 2.2e5)
    state[3] = (1.6e5, 3.9e5)
    got = arm.actuator_torques(state)
    for j, p in enumerate(params):
        area = p["force_gain"] / (2.0 * p["pressure_gain_bar"] * 1e5)
        want = area * (state[2, j] - state[3, j]) * p["rod_distance"] * sin_c3(p, state[0, j])
        assert got[j] == pytest.approx(want, rel=1e-12)
        assert arm.linearising_gains(np.degrees(state[0]))[j] == pytest.approx(1.0 / sin_c3(p, state[0, j]), rel=1e-12)
    # joint 3 is Joint001's geometry: the same linearising gain
    assert arm.linearising_gains([0.0, 10.0])[1] == pytest.approx(_pam.Joint001().linearising_gain(np.radians(10.0)))


def test_equilibrium_holds_the_chains_residual_gravity() -> None:
    arm = pam.Arm.seed001()
    q = s.inverse(arm, np.array([0.66, 0.0, -0.27]))
    state, hold = arm.equilibrium(np.degrees(q))
    need = arm.chain.gravity_torques(q)
    assert np.allclose(arm.actuator_torques(state), need, rtol=1e-9)
    for j, p in enumerate(arm.parameters()):
        u = need[j] / (p["force_gain"] * p["rod_distance"] * sin_c3(p, q[j]))
        assert hold[j] == pytest.approx(u, rel=1e-9)
        k, pe = p["pressure_gain_bar"] * 1e5, p["equilibrium_pressure_bar"] * 1e5
        assert state[2, j] == pytest.approx(pe + k * u) and state[3, j] == pytest.approx(pe - k * u)
    # with the links level the residual is the rods' and counter-masses'
    # moments (2.0 kg over 0.45 m less 5.0 kg at 0.33 m; 1.5 kg over 0.40 m
    # less 1.5 kg at 0.165 m): about 2.0 and 0.5 N m
    m3c3 = 1.5 * 0.20 - 1.5 * 0.165
    want = 9.81 * np.array([2.0 * 0.225 - 5.0 * 0.33 + 3.0 * 0.45 + m3c3, m3c3])
    assert arm.chain.gravity_torques([0.0, 0.0]) == pytest.approx(want, rel=1e-12)
    with pytest.raises(pam.PamError) as e:
        arm.equilibrium([0.0, -120.0])
    assert e.value.parameter == "q_deg"


def test_kinematics_put_fig8s_path_inside_the_travel() -> None:
    arm = pam.Arm.seed001()
    path = s.planned_path()
    q = s.inverse(arm, path)
    assert np.allclose(s.hand(arm, q[::100]), path[::100], atol=1e-12)
    (lo2, hi2), (lo3, hi3) = np.radians(arm.limits_deg)
    # room for the impedance tests' 5 cm either way
    for dx in (-0.05, 0.05):
        for dz in (-0.05, 0.05):
            shifted = s.inverse(arm, path + [dx, 0.0, dz])
            assert np.all(np.isfinite(shifted))
            assert lo2 < shifted[:, 0].min() and shifted[:, 0].max() < hi2
            assert lo3 < shifted[:, 1].min() and shifted[:, 1].max() < -0.3


def test_chambers_follow_their_set_points_with_the_first_order_lag(fig9: s.Fig9Study) -> None:
    arm = pam.Arm.seed001()
    loop = pam.AdmittanceLoop(arm, s.rst_laws(fig9.identified))
    run = s.run_loop(arm, loop, s.planned_path(duration=1.0))
    lag = arm.parameters()[0]["valve_time_constant"]
    decay = np.exp(-loop.ts / lag)
    for side in ("up", "down"):
        p, ref = run[f"pressure_{side}"], run[f"pressure_ref_{side}"]
        predicted = ref[:-1] + (p[:-1] - ref[:-1]) * decay
        assert np.max(np.abs(p[1:] - predicted)) < 1e-3 * np.max(np.abs(p[1:] - p[:-1]))


def test_fig9_tracks_within_a_few_millimetres(fig9: s.Fig9Study) -> None:
    assert fig9.fault is None
    # the paper's worst is about 5 mm; ours (chosen robot, identified laws)
    assert 3e-3 < fig9.worst_error < 8e-3
    assert float(np.sqrt(np.mean(fig9.error**2))) < 4e-3
    assert np.all(fig9.saturated < 0.01)
    # each joint identifies as eq. (1)'s structure: an integrator and a real pole
    for i in fig9.identified:
        roots = np.roots(i.fit.a)
        assert np.max(np.abs(roots)) == pytest.approx(1.0, abs=0.01)
        assert 0.7 < np.min(np.abs(roots)) < 0.95
    # joint 2 at the paper's 0.3 +/- 0.05i chatters on its limits: the reason for 0.6
    fast = s.fig9_study(real_parts=(0.3, 0.3))
    assert fast.saturated[0] > 0.1


def test_fitted_impedance_follows_the_demand_and_the_feedforward_helps(impedance: s.ImpedanceStudy) -> None:
    runs = impedance.runs
    assert len(runs) == 10 and all(r.fault is None for r in runs)
    with_ff = [r for r in runs if r.feedforward]
    without = [r for r in runs if not r.feedforward]

    def tracking(r: s.ImpedanceRun) -> float:
        return float(np.sqrt(np.mean((r.actual - r.desired)[:, [0, 2]] ** 2)))

    # the feed-forward halves the departure from the desired (impedance) path
    for a, b in zip(with_ff, without):
        assert tracking(a) < 0.7 * tracking(b)
        assert tracking(a) < 4e-3
    # with feed-forward the apparent damping is 50 to 100 % of the demand on
    # both axes in every test, the stiffness 50 to 100 % where the damping
    # does not dominate (C <= K); the tracking lag reads as less of both
    for r in with_ff:
        for k, c in r.apparent:
            assert 0.5 * r.damping < c < r.damping
            if r.damping <= r.stiffness:
                assert 0.5 * r.stiffness < k < r.stiffness
    # without it the apparent impedance departs further: test 3 reads over
    # twice as stiff as demanded
    assert all(k > 2.0 * without[2].stiffness for k, _ in without[2].apparent)


def test_fit_impedance_recovers_a_known_law() -> None:
    t = np.arange(3000) * 0.01
    d = 0.03 * np.sin(2 * np.pi * 0.5 * t) + 0.01 * np.sin(2 * np.pi * 0.2 * t)
    force = 120.0 * d + 40.0 * np.gradient(d, 0.01)
    assert s.fit_impedance(force, d, 0.01) == pytest.approx((120.0, 40.0), rel=1e-9)


def test_admittance_loop_refuses_bad_arms_and_laws() -> None:
    law = seed001.joint_pid(np.array([1.0, 0.0, 0.0]))
    with pytest.raises(pam.PamError) as e:
        pam.AdmittanceLoop(pam.Arm.seed003(), [law, law])
    assert e.value.parameter == "arm"
    with pytest.raises(pam.PamError) as e:
        pam.AdmittanceLoop(pam.Arm.seed001(), [law])
    assert e.value.parameter == "laws"
    with pytest.raises(pam.PamError) as e:
        pam.AdmittanceLoop(pam.Arm.seed001(), [law, _pam.Pid(ts=0.02, kp=1.0)])
    assert e.value.parameter == "laws"
    with pytest.raises(pam.PamError) as e:
        pam.AdmittanceLoop(pam.Arm.seed001(), [law, law], stiffness=(-1.0, 50.0))
    assert e.value.parameter == "stiffness"


def test_the_preset_is_the_urdf_of_rods_and_counter_masses() -> None:
    """The kernel's counterbalanced links against the URDF's rods and point
    masses, merged by the URDF reader's parallel-axis theorem."""
    urdf = pam.Chain.from_urdf(pam.arms.MODELS / "seed001_robot.urdf")
    preset = pam.Arm.seed001().chain
    rng = np.random.default_rng(4)
    for q in rng.uniform(-1.2, 1.0, size=(5, 2)):
        assert np.allclose(urdf.mass_matrix(q), preset.mass_matrix(q), rtol=1e-12, atol=1e-14)
        assert np.allclose(urdf.gravity_torques(q), preset.gravity_torques(q), rtol=1e-12, atol=1e-14)
    limits = pam.urdf.joint_limits(pam.arms.MODELS / "seed001_robot.urdf")
    travel = [(j["lower"], j["upper"]) for j in limits]
    assert np.allclose(np.radians(pam.Arm.seed001().limits_deg), travel)
