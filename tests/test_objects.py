"""Every pam class explains itself (a repr), reads back its configuration
(``config()``, rebuilding an equal object), and travels: a pickled or
deep-copied object has the same configuration and behaves bit for bit as
the original did from its start (docs/architecture.md, "Objects: repr,
config, copies"). The classes are enumerated from the module, so a new class
without an example here fails."""

import copy
import inspect
import math
import pickle
from typing import Any, Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pam
from pam import _pam

POSE = [0.0, 30.0, 0.0, 45.0, 0.0, 20.0, 0.0]
READINGS = [(40.0, 35.2, 3.4, 2.6), (40.0, 35.9, 3.6, 2.5), (40.0, 36.8, 3.9, 2.3), (40.0, 38.0, 4.1, 2.2)]


def chain2() -> _pam.Chain:
    link = {"mass": 1.5, "com": (0.1, 0.0, 0.0), "inertia": np.diag([0.01, 0.02, 0.02])}
    return pam.Chain(
        [
            {"kind": "revolute", "axis": (0, 0, 1), "xyz": (0, 0, 0.1), "rpy": (0.1, 0, 0), **link},
            {"kind": "revolute", "axis": (0, 1, 1), "xyz": (0.3, 0, 0), **link},
        ],
        gravity=(0.0, -9.81, 0.0),
    )


#: Seed 001's arm shape (links along x, axes -y), for the task-space loops.
PLANAR_LINK = {"mass": 1.5, "com": (0.15, 0.0, 0.0), "inertia": np.diag([0.002, 0.01, 0.01])}
PLANAR_CHAIN = pam.Chain([{"kind": "revolute", "axis": (0, -1, 0), **PLANAR_LINK},
                          {"kind": "revolute", "axis": (0, -1, 0), "xyz": (0.3, 0.0, 0.0), **PLANAR_LINK}])


def calibrated() -> _pam.CalibratedTorque:
    q = np.tile(np.linspace(-30.0, 30.0, 200), 3)
    mean = np.repeat([2.0, 3.0, 4.0], 200)
    d = 0.01 * q + 0.05 * mean**2
    return pam.CalibratedTorque.fit(-30.0, 30.0, q, mean - d, mean + d, 5.0 * (mean + d) - 4.0 * (mean - d), points=5)


#: Per class, builders of a few different objects of it.
EXAMPLES: dict[str, list[Callable[[], Any]]] = {
    "Actuation": [lambda: pam.CascadeLoop().step(*READINGS[0]), lambda: pam.Actuation(1.0, 9.5, 3.3, 0.123)],
    "AdaptiveController": [
        pam.AdaptiveController,
        lambda: pam.AdaptiveController(order="minimum", regressors="levels"),
        lambda: pam.AdaptiveController(initial=[-2.65, 2.35, -0.703, 0.019, -0.0195, 0.0091, 0.0]),
    ],
    "AdmittanceFilter": [
        lambda: pam.AdmittanceFilter(ts=0.01, stiffness=50.0, damping=50.0),
        lambda: pam.AdmittanceFilter(ts=0.002, stiffness=250.0, damping=20.0, mass=1.5),
    ],
    "AdmittanceLoop": [
        lambda: pam.AdmittanceLoop(pam.Arm.seed001(), [pam.Pid(ts=0.01, kp=2.0, ki=1.0), pam.Pid(ts=0.01, kp=1.0)]),
        lambda: pam.AdmittanceLoop(
            pam.Arm.seed001(),
            [pam.RstController([1.0, -1.8, 0.8], [0.0, 0.0, 0.01], [1.0, -0.6, 0.09], ts=0.01, demand_filter_hz=6.0, u_min=-1.0, u_max=1.0),
             pam.Pid(ts=0.01, kp=1.0)],
            stiffness=(170.0, 50.0),
            damping=(50.0, 130.0),
            force_feedforward=False,
        ),
    ],
    "Arm": [
        pam.Arm.seed001,
        lambda: pam.Arm(pam.Arm.seed001().chain, [{"kind": "cylinder", "base_angle_deg": 60.0, "limits_deg": (-20.0, 60.0)}, {"kind": "cylinder", "limits_deg": (-85.0, 30.0)}]),
        pam.Arm.seed003_rig,
        pam.Arm.seed003,
        pam.Arm.seed004,
        lambda: pam.Arm(chain2(), [{"kind": "muscle", "limits_deg": (-40.0, 40.0)}, {"kind": "motor", "torque_limit": 5.0}], sites=[(1, (0.2, 0.0, 0.0))]),
    ],
    "ArxPlant": [lambda: pam.ArxPlant("seed001"), lambda: pam.ArxPlant("seed002", equation_noise=0.01, measurement_noise=0.002, seed=7)],
    "CaldwellMuscle": [pam.CaldwellMuscle],
    "CalibratedTorque": [calibrated],
    "CalibrationLoop": [pam.CalibrationLoop, lambda: pam.CalibrationLoop(model=pam.RigModel(tip_mass=2.0), cascade=pam.CascadeLoop(mean_pressure_bar=3.5), min_samples=100)],
    "CascadeLoop": [pam.CascadeLoop, lambda: pam.CascadeLoop(position_gains=(0.3, 1.0, 0.05), safe_state="vent", frozen_time=0.5)],
    "Chain": [
        chain2,
        pam.Chain.seed003,
        lambda: pam.Arm.seed003_rig().chain,
        lambda: pam.Chain.from_dh([{"kind": "revolute", "a": 0.3}, {"kind": "prismatic", "alpha": 0.5}], links=[{"mass": 1.0}, {"mass": 0.5}]),
        lambda: pam.Chain.from_urdf(pam.arms.MODELS / "seed003_7axis.urdf"),
    ],
    "DisturbanceObserver": [lambda: pam.DisturbanceObserver(chain2()), lambda: pam.DisturbanceObserver(pam.Chain.seed003(), gains=10.0, friction=[0.1] * 7)],
    "Fault": [
        lambda: pam.Fault("angle", "nan", at=0.1),
        lambda: pam.Fault("pressure_up", "bias", at=0.05, until=0.2, value=0.3, joint=1),
        lambda: pam.Fault("valve_down", "stuck", at=0.1, value=8.0),
    ],
    "FlatnessPressure": [lambda: pam.FlatnessPressure(pam.Arm.seed003_rig(), 0), lambda: pam.FlatnessPressure(pam.Arm.seed003(), 3, gain=40.0)],
    "HybridEstimator": [pam.HybridEstimator, lambda: pam.HybridEstimator(pam.RigModel(tip_mass=2.0), cutoff_hz=8.0, enter_samples=5)],
    "HybridLoop": [
        pam.HybridLoop,
        lambda: pam.HybridLoop(
            estimator=pam.HybridEstimator(pam.RigModel(tip_mass=2.0)),
            cascade=pam.CascadeLoop(position_gains=(0.3, 1.0, 0.05)),
            force_setpoint=[(0.0, 20.0)],
            force_schedule=[(62.0, (0.1, 0.5, 0.0)), (60.0, (0.1, 0.5, 0.0)), (58.0, (0.1, 0.5, 0.0)), (56.0, (0.1, 0.5, 0.0))],
            safe_state="hold_closed",
        ),
    ],
    "ImpedanceLoop": [pam.ImpedanceLoop, lambda: pam.ImpedanceLoop(stiffness=2.0, damping=0.1, torque_gains=[0.1, 0.5, 0.0], safe_state="vent")],
    "Joint001": [pam.Joint001, lambda: pam.Joint001(linearising=False, measurement_noise=0.001, seed=3)],
    "JointLoop": [
        lambda: pam.JointLoop(pam.Arm.seed003_rig(), pose_deg=[10.0]),
        lambda: pam.JointLoop(pam.Arm.seed003(), pose_deg=POSE, feedforward="gravity", observer_gain=20.0, tool=(6, (0.0, 0.0, 0.1))),
        lambda: pam.JointLoop(pam.Arm.seed003(), pose_deg=POSE, safe_state="vent"),
    ],
    "JointTrajectory": [
        lambda: pam.JointTrajectory([0.0, 10.0], moves=[(0.01, 0.02, [5.0, 20.0])]),
        lambda: pam.JointTrajectory.sampled(np.linspace([0.0, 0.0], [5.0, -5.0], 20), ts=0.001),
    ],
    "Pid": [lambda: pam.Pid(ts=0.01, kp=1.0), lambda: pam.Pid(ts=0.01, kp=2.0, ki=0.5, kd=0.01, derivative_filter=0.02, out_min=-1.0, out_max=1.0, anti_windup="back_calculation")],
    "PidAdmittanceLoop": [
        lambda: pam.PidAdmittanceLoop(pam.Arm.seed004(), admittance=(0.005, 0.004, 0.0), kp=[500.0] * 3 + [20.0] * 4,
                                      ki=[0.0] * 7, kd=[40.0] * 3 + [1.0] * 4),
        lambda: pam.PidAdmittanceLoop(pam.Arm.seed004(), admittance=[(0.01, 0.0, 0.0)] * 6, kp=[300.0] * 7,
                                      ki=[1.0] * 7, kd=[20.0] * 7, gravity=False, force_weights=[1.0, 0.0, 0.0]),
    ],
    "PidAdmittance": [
        lambda: pam.PidAdmittance(ts=0.01, proportional=0.02, integral=0.1, derivative=0.001),
        lambda: pam.PidAdmittance(ts=0.002, proportional=0.01, derivative=0.002, derivative_filter=0.01),
    ],
    "PwmElbow": [
        pam.PwmElbow,
        lambda: pam.PwmElbow(supply_kpa=250.0, load=1.0, sensor_noise=0.01, seed=4, muscle_temperature=313.15),
    ],
    "Rig": [pam.Rig, lambda: pam.Rig(tip_mass=2.0, lower_stop_deg=61.5, hysteresis=False, plane="horizontal", geometry="lever")],
    "RigModel": [pam.RigModel, lambda: pam.RigModel(lever=0.3, geometry="lever").with_tip_mass(1.0)],
    "Rls": [lambda: pam.Rls(na=2, nb=2, delay=1), lambda: pam.Rls(na=1, nb=2, delay=2, offset=True, initial=[0.5, 0.1, 0.2, 0.0], p0=100.0, forgetting=0.99)],
    "RstController": [
        lambda: pam.RstController([1.0, -0.9], [0.1], [1.0, -0.5], ts=0.01),
        lambda: pam.RstController([1.0, -1.5, 0.56], [0.1, 0.05], [1.0, -0.6], ts=0.025, integrator=True, order="high", demand_filter_hz=2.0, u_min=0.0, u_max=1.0),
    ],
    "Setpoint": [lambda: pam.Setpoint(30.0), lambda: pam.Setpoint(30.0, ts=0.001, slope_deg_s=20.0, steps=[(0.5, 40.0), (1.0, 35.0)])],
    "HybridTaskLoop": [
        lambda: pam.HybridTaskLoop(PLANAR_CHAIN, ts=0.001, point=(0.25, 0, 0), stiffness=[300, 500], damping=[40, 60],
                                   inertia=[1.5, 2.5]),
        lambda: pam.HybridTaskLoop(PLANAR_CHAIN, ts=0.002, point=(0.25, 0, 0), stiffness=[0, 500], damping=[40, 60],
                                   inertia=[1.5, 2.5], force_axes=["vx"], force_kp=0.5, force_ki=2.0, site=1, link=1),
    ],
    "TaskPath": [
        lambda: pam.TaskPath(np.linspace([0.4, 0.2], [0.45, 0.2], 5), ts=0.001),
        lambda: pam.TaskPath(np.zeros((3, 2)), ts=0.002, force=np.ones((3, 2))),
    ],
    "TaskSpacePid": [
        lambda: pam.TaskSpacePid(ts=0.01, kp=[200.0, 150.0], ki=[5.0, 5.0], kd=[10.0, 10.0]),
        lambda: pam.TaskSpacePid(ts=0.002, kp=[1.0], ki=[0.0], kd=[0.5], derivative_filter=0.01),
    ],
}


def loop_steps(loop: Any) -> list[Any]:
    out = []
    for r in READINGS + [(40.0, math.nan, 4.0, 2.0), READINGS[0]]:  # the encoder dies once
        a = loop.step(*r)
        out.append((a.valve_up, a.valve_down, a.pressure_ref_up_bar, a.pressure_ref_down_bar, loop.fault))
    return out + [loop.report()]


def rig_run(rig: Any) -> Any:
    run = pam.simulate(rig, pam.CascadeLoop(), pam.Setpoint(30.0, slope_deg_s=40.0, steps=[(0.05, 40.0)]), duration=0.3)
    return run.signals


def arm_run(arm: Any) -> Any:
    if "cylinder" in arm.joint_kinds:
        loop = pam.AdmittanceLoop(arm, [pam.Pid(ts=0.01, kp=1.0)] * 2) if arm.sites else None
        if loop is None:
            return [arm.parameters(), arm.linearising_gains([10.0, -40.0]), arm.equilibrium([10.0, -40.0])]
        return _pam.simulate_arm(arm, loop, np.tile([0.66, 0.0, -0.27], (20, 1)), duration=0.2, angle_noise_rad=0.002)
    pose = [0.0] * arm.dof
    run = pam.simulate(arm, pam.JointLoop(arm, pose_deg=pose), pam.JointTrajectory(pose), duration=0.02, wrenches=[(0.0, 0, (0, 0, -2.0, 0, 0, 0))] if arm.sites else [])
    return run.signals


def series(rng_seed: int, n: int = 60) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(rng_seed)
    return rng.normal(size=n), rng.normal(size=n)


def chain_terms(c: Any) -> Any:
    q = np.random.default_rng(2).uniform(-1, 1, size=(4, c.dof))
    return [c.mass_matrix(q), c.gravity_torques(q), c.forward_kinematics(q), c.parameters()]


#: Per class, what it does: the same result for an object and its copies.
BEHAVIOUR: dict[str, Callable[[Any], Any]] = {
    "Actuation": lambda a: (a.valve_up, a.valve_down, a.pressure_ref_up_bar, a.pressure_ref_down_bar),
    "AdaptiveController": lambda c: [c.step(r, y) for r, y in zip(*series(1))] + [c.model(), c.counters()],
    "AdmittanceFilter": lambda f: f.run(np.sin(np.linspace(0.0, 6.0, 40))),
    "AdmittanceLoop": lambda loop: [loop.step([0.66, 0.0, -0.27 + 0.001 * k], [9.0, -66.0], [2.0, 0.0, -1.0]) for k in range(5)] + [loop.fault],
    "Arm": arm_run,
    "ArxPlant": lambda p: [p.step(u) for u in series(2)[0]],
    "CaldwellMuscle": lambda m: [m.at_angle(np.linspace(25, 65, 9)), m.force(2.0, np.linspace(25, 65, 9))],
    "CalibratedTorque": lambda m: m.torque(np.linspace(-35, 35, 15), np.full(15, 3.0), np.full(15, 2.5)),
    "CalibrationLoop": lambda loop: pam.simulate(pam.Rig(), loop, pam.Setpoint(30.0), duration=0.1).signals,
    "CascadeLoop": loop_steps,
    "Chain": chain_terms,
    "DisturbanceObserver": lambda o: [o.update(np.full(o.dof, 0.01 * k), np.full(o.dof, 0.1)) for k in range(20)],
    "Fault": lambda f: pam.simulate(pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0), duration=0.3, faults=[f]).signals
    if f.joint is None
    else pam.simulate(
        arm := pam.Arm.seed003(), pam.JointLoop(arm, pose_deg=POSE), pam.JointTrajectory(POSE), duration=0.3, faults=[f]
    ).signals,
    "FlatnessPressure": lambda f: [(a.valve_up, a.valve_down) for a in (f.step(3.0 + 0.1 * k, 2.0, 1.0, 2.9, 2.1) for k in range(10))],
    "HybridEstimator": lambda e: e.run(np.linspace(0.5, 0.7, 50), np.full(50, 3.5e5), np.full(50, 2.5e5)),
    "HybridLoop": loop_steps,
    "ImpedanceLoop": loop_steps,
    "Joint001": lambda j: [j.step(u) for u in series(3)[0]],
    "JointLoop": lambda loop: [loop.step([1.0] * loop.dof, [0.5 * k] * loop.dof, [3.5] * loop.dof, [2.5] * loop.dof) for k in range(5)],
    "JointTrajectory": lambda t: t.values(50),
    "Pid": lambda p: p.run(*series(4)),
    "PidAdmittanceLoop": lambda loop: pam._pam.simulate_arm(
        pam.Arm.seed004(), loop, pam.JointTrajectory([30.0, 20.0, 0.0, 90.0, 0.0, 10.0, 0.0], ts=loop.ts), duration=0.05,
        wrenches=[(0.01, 0, (5.0, 0.0, 0.0, 0.0, 0.0, 0.0))],
    ),
    "PidAdmittance": lambda a: [a.run(np.sin(np.linspace(0.0, 6.0, 40))), a.position],
    "PwmElbow": lambda e: [e.step(d) for d in np.linspace(0, 1, 30)],
    "Rig": rig_run,
    "RigModel": lambda m: [m.static_torque(np.linspace(0, 1, 5)), m.tip_force(np.linspace(0, 1, 5), np.ones(5)), m.inertia],
    "Rls": lambda r: r.run(*series(5)),
    "RstController": lambda c: [c.step(r, y) for r, y in zip(*series(6))],
    "Setpoint": lambda s: s.values(600),
    "HybridTaskLoop": lambda h: [h.step([0.4, 0.2 + 0.01 * k], [0.3, 0.9], force=[5.0, 0.0]) for k in range(5)],
    "TaskPath": lambda p: (len(p), p.axes),
    "TaskSpacePid": lambda p: [p.update(np.full(p.axes, 0.1 * k), np.zeros(p.axes), np.ones((p.axes, 3))) for k in range(5)]
    + [p.task_command],
}

CASES = [pytest.param(name, build, id=f"{name}-{i}") for name, builds in EXAMPLES.items() for i, build in enumerate(builds)]


def same(a: Any, b: Any) -> bool:
    """Equal, NaN equal to NaN, bit for bit; pam objects by type and config."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(map(same, a, b))
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.shape == b.shape and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
    if isinstance(a, float):
        return isinstance(b, float) and (a == b or (math.isnan(a) and math.isnan(b)))
    if type(a).__module__ == "pam._pam":
        return type(a) is type(b) and (same(BEHAVIOUR["Actuation"](a), BEHAVIOUR["Actuation"](b)) if isinstance(a, pam.Actuation) else same(a.config(), b.config()))
    return bool(a == b)


def builder(x: Any) -> Callable[..., Any]:
    """What rebuilds ``x`` from ``x.config()``: its class or the factory that built it."""
    restore, (build, config) = x.__reduce__()[:2]
    assert restore is pam._restore
    return build


def test_every_class_has_examples_and_a_behaviour():
    classes = {n for n, c in vars(_pam).items() if isinstance(c, type) and not issubclass(c, BaseException)}
    assert classes == set(EXAMPLES) == set(BEHAVIOUR)


@pytest.mark.parametrize("name, build", CASES)
def test_repr_is_the_builder_and_its_keywords(name, build):
    x = build()
    text = repr(x)
    assert not text.startswith("<"), text
    assert text.startswith(name), text
    if name != "Actuation":
        b = builder(x)
        assert text.startswith(f"{name}(" if isinstance(b, type) else f"{name}.{b.__name__}(")
        assert len(text) < 2000  # readable for big objects too


@pytest.mark.parametrize("name, build", [c for c in CASES if c.values[0] != "Actuation"])
def test_config_rebuilds_an_equal_configuration(name, build):
    x = build()
    config = x.config()
    b = builder(x)
    again = b(**config)
    assert type(again) is type(x)
    assert same(again.config(), config)
    if b is type(x):  # the constructor's keywords, names and units as the keywords
        assert set(config) == set(inspect.signature(type(x)).parameters)


@pytest.mark.parametrize("name, build", CASES)
@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_a_copy_behaves_bit_for_bit_as_the_original(name, build, how):
    x = build()
    y = pickle.loads(pickle.dumps(x)) if how == "pickle" else copy.deepcopy(x)
    assert type(y) is type(x) and y is not x
    assert same(x, y)
    assert same(BEHAVIOUR[name](x), BEHAVIOUR[name](y))


#: Cases whose keywords with defaults cannot all be left out: a result, and
#: faults whose kind needs a value (a bias, a stuck valve).
NO_PLAIN_BUILD = {"Actuation-0", "Actuation-1", "Fault-1", "Fault-2"}


@pytest.mark.parametrize("name, build", [c for c in CASES if c.id not in NO_PLAIN_BUILD])
def test_the_defaults_shown_are_the_defaults_used(name, build):
    """help() and the stubs show each literal default; built without the
    keyword, the object's config holds exactly that value."""
    x = build()
    b = builder(x)
    params = inspect.signature(b).parameters
    required = {k: v for k, v in x.config().items() if params[k].default is inspect.Parameter.empty}
    plain = b(**required).config()
    listed = lambda v: [listed(e) for e in v] if isinstance(v, (list, tuple)) else v  # noqa: E731
    for k, p in params.items():
        if p.default is not inspect.Parameter.empty:
            assert listed(plain[k]) == listed(p.default), k


# -- running state: what a copy carries --------------------------------------


def test_a_copy_of_a_stepped_loop_starts_fresh():
    loop = pam.CascadeLoop()
    loop.step(40.0, math.nan, 4.0, 2.0)
    assert loop.fault is not None and "fault: non_finite_measurement" in repr(loop)
    clone = copy.deepcopy(loop)
    assert clone.fault is None
    assert same(loop_steps(clone), loop_steps(pam.CascadeLoop()))


def test_a_copied_rls_continues_with_identical_estimates():
    u, y = series(7, 200)
    rls = pam.Rls(na=2, nb=2, delay=1, offset=True)
    rls.run(u[:120], y[:120])
    for clone in (pickle.loads(pickle.dumps(rls)), copy.deepcopy(rls)):
        assert np.array_equal(clone.theta, rls.theta)
        assert clone.forgetting_factor == rls.forgetting_factor
    clone = copy.deepcopy(rls)
    assert np.array_equal(rls.run(u[120:], y[120:]), clone.run(u[120:], y[120:]))
    fresh = pam.Rls(na=2, nb=2, delay=1, offset=True)
    assert not np.array_equal(fresh.run(u[120:], y[120:]), rls.run(u[120:], y[120:]))  # the estimate mattered


@pytest.mark.parametrize("regressors", ["levels", "high_pass"])
def test_a_copied_adaptive_controller_starts_from_its_estimate(regressors):
    c = pam.AdaptiveController(regressors=regressors)
    for r, y in zip(*series(8, 200)):
        c.step(2.0 + r, 2.0 + 0.1 * y)
    clone = pickle.loads(pickle.dumps(c))
    got, want = clone.model(), c.model()
    assert np.array_equal(got["a"], want["a"]) and np.array_equal(got["b"], want["b"])
    assert got["d"] == (want["d"] if regressors == "levels" else 0.0)  # the filtered equation has no offset
    assert not same(pam.AdaptiveController(regressors=regressors).model(), want)


def test_settings_changed_after_construction_are_in_the_config():
    pid = pam.Pid(ts=0.01, kp=1.0)
    pid.retune(ki=0.5)
    assert (pid.config()["kp"], pid.config()["ki"]) == (1.0, 0.5)
    elbow = pam.PwmElbow()
    elbow.set_load(2.0)
    elbow.set_supply_kpa(300.0)
    assert (elbow.config()["load"], elbow.config()["supply_kpa"]) == (2.0, 300.0)
    hybrid = pam.HybridLoop()
    hybrid.set_force_setpoint([(0.0, 10.0)])
    assert hybrid.config()["force_setpoint"] == [(0.0, 10.0)]
    assert same(loop_steps(copy.deepcopy(hybrid)), loop_steps(pam.HybridLoop(force_setpoint=[(0.0, 10.0)])))


def test_config_is_a_copy_the_caller_may_change():
    joints = [{"kind": "muscle"}, {"kind": "motor"}]
    arm = pam.Arm(chain2(), joints)
    joints[0]["kind"] = "motor"  # the caller's list changes, the arm's keywords do not
    config = arm.config()
    config["joints"][1]["kind"] = "passive"
    assert [j["kind"] for j in arm.config()["joints"]] == ["muscle", "motor"]
    once = pam.Arm(chain2(), (dict(j) for j in arm.config()["joints"]))  # an iterator, read once
    assert same(once.config()["joints"], arm.config()["joints"])


# -- a few configurations per class, drawn ------------------------------------

finite = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=15, deadline=None)
@given(tip=st.floats(0.0, 6.0), lower=st.floats(50.0, 70.0), band=st.floats(1.0, 80.0), hysteresis=st.booleans(),
       geometry=st.sampled_from(["pulley", "lever"]))
def test_drawn_rigs_travel(tip, lower, band, hysteresis, geometry):
    rig = pam.Rig(tip_mass=tip, lower_stop_deg=lower, hysteresis_band_n=band, hysteresis=hysteresis, geometry=geometry)
    clone = pickle.loads(pickle.dumps(rig))
    assert same(clone.config(), rig.config()) and same(pam.Rig(**rig.config()).config(), rig.config())
    x, _ = rig.equilibrium(30.0)
    assert np.array_equal(rig.rk4_step(x, 6.0, 4.0, 1e-3), clone.rk4_step(x, 6.0, 4.0, 1e-3))


@settings(max_examples=25, deadline=None)
@given(
    ts=st.floats(1e-4, 0.01),
    gains=st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 5.0), st.floats(0.0, 0.1)),
    filt=st.floats(0.0, 0.05),
    safe=st.sampled_from(["hold_closed", "vent", "hold_pressure"]),
)
def test_drawn_cascades_travel(ts, gains, filt, safe):
    loop = pam.CascadeLoop(ts=ts, position_gains=gains, position_derivative_filter=filt, safe_state=safe)
    clone = copy.deepcopy(loop)
    assert same(clone.config(), loop.config())
    assert same(loop_steps(loop), loop_steps(clone))


@settings(max_examples=25, deadline=None)
@given(
    initial=st.floats(-90.0, 90.0),
    slope=st.one_of(st.just(math.inf), st.floats(1.0, 100.0)),
    steps=st.lists(st.tuples(st.floats(0.0, 1.0), st.floats(-90.0, 90.0)), max_size=4).map(sorted),
)
def test_drawn_setpoints_travel(initial, slope, steps):
    s = pam.Setpoint(initial, slope_deg_s=slope, steps=steps)
    clone = pickle.loads(pickle.dumps(s))
    assert same(clone.config(), s.config()) and np.array_equal(s.values(600), clone.values(600))
    assert repr(clone) == repr(s)


# -- regression: a wrong-length tuple inside a list argument -----------------


@pytest.mark.parametrize(
    "call, parameter, shape",
    [
        (lambda: pam.Setpoint(30.0, steps=[(0.1, 40.0), (0.1,)]), "steps", "(time, target_deg)"),
        (lambda: pam.Setpoint(30.0, steps=[(0.1, 40.0), "ab"]), "steps", "(time, target_deg)"),
        (lambda: pam.JointTrajectory([0.0], moves=[(1.0, 2.0, [3.0]), (1.0, 2.0)]), "moves", "(time, duration, target_deg)"),
        (lambda: pam.JointTrajectory([0.0], moves=[(1.0, 2.0, [3.0]), (1.0, 2.0, 3.0, 4.0)]), "moves", "(time, duration, target_deg)"),
        (lambda: pam.HybridLoop(force_setpoint=[(0.0, 30.0), (1.0, 2.0, 3.0)]), "force_setpoint", "(time, force)"),
    ],
)
def test_a_wrong_length_item_names_the_keyword_the_item_and_the_shape(call, parameter, shape):
    with pytest.raises(pam.PamError) as e:
        call()
    assert e.value.parameter == parameter
    assert "item 1" in str(e.value) and shape in str(e.value)


def test_a_corrupted_state_is_refused_by_name():
    rls = pam.Rls(na=1, nb=1, delay=1)
    _, _, state = rls.__reduce__()
    for key, value in [("lambda", math.nan), ("lambda", 2.0), ("theta", [0.0]), ("history", [(math.nan, 0.0)])]:
        with pytest.raises(pam.PamError) as e:
            pam.Rls(na=1, nb=1, delay=1).__setstate__({**state, key: value})
        assert e.value.parameter == "state", key
    with pytest.raises(pam.PamError) as e:
        pam.AdaptiveController().__setstate__([0.0, 1.0])
    assert e.value.parameter == "state"


@settings(max_examples=25, deadline=None)
@given(
    gains=st.tuples(st.floats(0.0, 10.0), st.floats(0.0, 10.0), st.floats(0.0, 1.0)),
    limit=st.one_of(st.just(math.inf), st.floats(0.1, 10.0)),
    scheme=st.sampled_from(["clamping", "back_calculation"]),
)
def test_drawn_pids_travel(gains, limit, scheme):
    kp, ki, kd = gains
    pid = pam.Pid(ts=0.01, kp=kp, ki=ki, kd=kd, derivative_filter=0.02, out_min=-limit, out_max=limit, anti_windup=scheme)
    clone = pickle.loads(pickle.dumps(pid))
    assert same(clone.config(), pid.config())
    assert np.array_equal(pid.run(*series(9)), clone.run(*series(9)))
