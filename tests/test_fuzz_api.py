"""Hostile arguments at every public entry point of ``pam._pam``, found by
introspection (so a new function or method is fuzzed without a line here):
each parameter in turn gets a non-finite, negative, huge or wrongly typed
value, the others their defaults or a valid value. Every outcome must be a
result, a ``PamError`` (a ``ValueError``) or, for an argument of the wrong
Python type, the ``TypeError`` pyo3 raises when it cannot convert it;
anything else fails, pyo3's ``PanicException`` (a ``BaseException``)
included, and an abort kills the run. Integers stay within 2**127, the
widest integer the bindings take (an int beyond it is an ``OverflowError``
from Python's conversion, before pam sees it). The matrix is enumerated
whole (every parameter x every hostile value), so it is the same in CI and
locally, and bounded: about 10 000 calls in some 20 s."""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pam
from pam import _pam

NAN, INF = float("nan"), float("inf")
HOSTILE: list[Any] = [
    NAN, INF, -INF, -1.0, 0.0, -0.0, 1e300, -1e300, 5e-324,
    -1, 0, 2**40, -(2**70), 2**126,
    None, "", "nonsense", [], [NAN], [1e300] * 3, [[1.0, 2.0], [3.0]], {}, (1.0,),
    np.array([]), np.full(3, NAN), np.zeros((2, 2, 2)), object(),
]

# Valid values by parameter name, for the parameters a call needs before
# the one under test can be reached; everything else keeps its default.
ARM = _pam.Arm.seed003()
RIG_ARM = _pam.Arm.seed003_rig()
CHAIN = ARM.chain
POSE = [0.0, 20.0, 0.0, 35.0, 0.0, 20.0, 0.0]
VALID: dict[str, Any] = {
    "arm": RIG_ARM, "chain": CHAIN, "joint": 0, "pose_deg": [0.0], "ts": 0.002, "kp": 1.0,
    "na": 2, "nb": 1, "delay": 1, "a": [1.0, -0.5], "b": [0.0, 1.0], "t": [1.0, -0.2],
    "g": [1.0], "f": [1.0], "hz": [1.0], "u": [0.0, 1.0, 0.0, 1.0, 1.0], "y": [0.0, 0.1, 0.2, 0.1, 0.3],
    "model": "seed001", "initial_deg": 30.0, "start_deg": [0.0], "q": [0.0], "angle_deg": 30.0,
    "pressure_pa": [3e5], "contraction": [0.1], "p_from_pa": [6e5], "p_to_pa": [3e5],
    "mass_flow": [1e-3], "spool": [0.5], "coefficients": [1.0, -0.5], "joints": CHAIN.parameters(),
    "geometry": "lever",
    "muscle_temperature": 313.15,
    "tolerance": 1e-9, "every": 1, "columns": ["angle"],
}
#: Where one entry point needs another valid value than the table's (the
#: task-space ones a chain on which their defaults, the tool at the last
#: link's origin, are regular).
LINK = {"mass": 1.0, "com": (0.1, 0.0, 0.0), "inertia": np.diag([0.001, 0.01, 0.01])}
PLANAR = _pam.Chain([{"kind": "revolute", "axis": (0, -1, 0), **LINK},
                     {"kind": "revolute", "axis": (0, -1, 0), "xyz": (0.3, 0.0, 0.0), **LINK}])
TASK_PID = {"kp": [200.0, 150.0], "ki": [5.0, 5.0], "kd": [10.0, 10.0]}
SEED001_ARM = _pam.Arm.seed001()
SEED001_LAWS = [_pam.Pid(ts=0.01, kp=1.0), _pam.Pid(ts=0.01, kp=1.0)]
VALID_FOR: dict[str, dict[str, Any]] = {
    "Rls.update": {"u": 0.5, "y": 0.1},
    "Fault": {"target": "angle", "kind": "nan"},
    "AdaptiveController": {"initial": [-2.4463, 2.0028, -0.5529, 0.0078, 0.0529, -0.0212, -0.0237]},
    "task_jacobian": {"q": np.zeros(7), "axes": ["vx", "vz"]},
    "null_space_projector": {"q": np.full(7, 0.3), "axes": ["vx", "vy", "vz"]},
    "augmented_jacobian": {"chain": PLANAR, "q": [0.5, 0.5], "axes": ["vx", "wy"]},
    "joint_torques": {"q": np.zeros(7), "wrench": [1.0, 0.0, 0.0, 0.0, 0.0, 2.0]},
    "two_link_ik": {"chain": PLANAR, "target": [0.4, 0.0, 0.1], "point": [0.25, 0.0, 0.0]},
    "fuse_wrenches": {"q": np.zeros(7), "readings": [[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]], "sensors": [{"link": 6}]},
    "admittance_tuning": {"rule": "seed004", "gain": 50.0, "time_constant": 0.2, "damping_ratio": 0.7},
    "PidAdmittance": {"proportional": 0.01},
    "PidAdmittanceLoop": {"arm": _pam.Arm.seed004(), "admittance": (0.005, 0.004, 0.0), "kp": [500.0] * 7,
                          "ki": [0.0] * 7, "kd": [20.0] * 7},
    "TaskSpacePid": TASK_PID,
    "AdmittanceLoop": {"arm": SEED001_ARM, "laws": SEED001_LAWS},
    "AdmittanceLoop.step": {"planned": [0.66, 0.0, -0.27], "angles_deg": [9.0, -66.0], "force": [1.0, 0.0, 0.0]},
    "TaskSpacePid.update": {"desired": [0.0, 0.1], "measured": [0.0, 0.0], "jacobian": np.eye(2)},
    "HybridTaskLoop": {"model": PLANAR, "point": [0.25, 0.0, 0.0], "stiffness": [100.0, 100.0],
                       "damping": [10.0, 10.0], "inertia": [1.0, 1.0]},
    "HybridTaskLoop.step": {"position": [0.4, 0.2], "angles": [0.3, 0.9]},
    "HybridTaskLoop.task_position": {"q": [0.3, 0.9]},
    "TaskPath": {"position": np.zeros((3, 2))},
    "check_theorem1": {"chain": PLANAR, "kp": [400.0, 300.0], "ki": [1.0, 1.0], "kd": [30.0, 30.0],
                       "lower": [0.3, 0.5], "upper": [1.0, 1.5], "axes": ["vx", "wy"], "samples": 3},
}
SKIP = {"simulate", "simulate_arm", "from_urdf", "PamError"}  # fuzzed with a run below / files / the error


def calibrated() -> Any:
    """A calibrated torque model of an affine joint, three co-contractions."""
    q = np.tile(np.linspace(-30.0, 30.0, 200), 3)
    mean = np.repeat([2.0, 3.0, 4.0], 200)
    d = 0.01 * q + 0.05 * mean**2
    return _pam.CalibratedTorque.fit(-30.0, 30.0, q, mean - d, mean + d, 5.0 * (mean + d) - 4.0 * (mean - d), points=5)


#: Instances the defaults cannot build.
INSTANCES: dict[str, Any] = {
    "AdmittanceLoop": _pam.AdmittanceLoop(SEED001_ARM, SEED001_LAWS), "Arm": ARM, "CalibratedTorque": calibrated(),
    "TaskSpacePid": _pam.TaskSpacePid(ts=0.01, **TASK_PID),
    "HybridTaskLoop": _pam.HybridTaskLoop(PLANAR, ts=0.002, point=[0.25, 0.0, 0.0], stiffness=[100.0, 100.0],
                                          damping=[10.0, 10.0], inertia=[1.0, 1.0]),
    "TaskPath": _pam.TaskPath(np.zeros((3, 2)), ts=0.002),
}


def params(fn: Callable[..., Any]) -> list[inspect.Parameter]:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return []
    return [p for p in sig.parameters.values() if p.name not in ("self", "cls", "args", "kwargs")]


def call_with(label: str, fn: Callable[..., Any], values: dict[str, Any]) -> str:
    """``fn`` with the parameters in ``values`` set to them and its other
    required parameters valid: the outcome as for ``call``."""
    chosen = VALID_FOR.get(label, {})
    valid = {**VALID, **chosen}
    kwargs: dict[str, Any] = {}
    positional: list[Any] = []
    for p in params(fn):
        if p.name in values:
            v = values[p.name]
        elif p.default is inspect.Parameter.empty or p.name in chosen:
            # required, or optional but named for this entry point (a rule's own argument)
            v = valid.get(p.name, 1.0)
        else:
            continue
        if p.kind is inspect.Parameter.POSITIONAL_ONLY:
            positional.append(v)
        else:
            kwargs[p.name] = v
    try:
        fn(*positional, **kwargs)
    except ValueError:
        return "value"
    except TypeError:
        return "type"
    except BaseException as e:  # noqa: BLE001
        pytest.fail(f"{label}(**{values!r}) raised {type(e).__name__}: {e}")
    return "ok"


def call(label: str, fn: Callable[..., Any], name: str, value: Any) -> str:
    """``fn`` with ``name`` set to ``value`` and its other required
    parameters valid; positional-or-keyword ones passed by keyword. Returns
    the outcome: "ok", "value" (a ValueError) or "type" (a TypeError)."""
    return call_with(label, fn, {name: value})


def instance(cls: type) -> Any:
    """A default instance of ``cls``, or None where it needs more than
    valid defaults."""
    if cls.__name__ in INSTANCES:
        return INSTANCES[cls.__name__]
    for make in (lambda: cls(), lambda: cls(**{p.name: VALID.get(p.name, 1.0) for p in params(cls)
                                              if p.default is inspect.Parameter.empty})):
        try:
            return make()
        except (ValueError, TypeError):
            continue
    return None


def entry_points() -> list[tuple[str, Callable[..., Any]]]:
    out: list[tuple[str, Callable[..., Any]]] = []
    for name in sorted(_pam.__all__ if hasattr(_pam, "__all__") else dir(_pam)):
        obj = getattr(_pam, name, None)
        if name.startswith("_") or name in SKIP or obj is None:
            continue
        if inspect.isclass(obj):
            out.append((name, obj))
            inst = instance(obj)
            for m in sorted(dir(obj)):
                if m.startswith("_") or m in SKIP:
                    continue
                attr = getattr(inst if inst is not None else obj, m, None)
                if callable(attr) and not inspect.isclass(attr):
                    out.append((f"{name}.{m}", attr))
        elif callable(obj):
            out.append((name, obj))
    return out


ENTRY_POINTS = entry_points()
TARGETS = [(label, fn, p.name) for label, fn in ENTRY_POINTS for p in params(fn)]


def test_the_fuzz_reaches_every_entry_point():
    labels = {label for label, _ in ENTRY_POINTS}
    for expected in ("Rig", "CascadeLoop.step", "Chain.inverse_kinematics", "JointLoop", "solve_diophantine",
                     "CaldwellMuscle.at_angle", "FlatnessPressure.step", "DisturbanceObserver.update"):
        assert expected in labels, expected
    assert len(TARGETS) > 300


def test_hostile_arguments_give_a_result_or_a_named_error():
    """Every parameter of every entry point with every hostile value: the
    whole matrix, not a sample (about 10 000 calls). So that a wrong valid
    value elsewhere cannot turn an entry point into TypeErrors only, each
    must answer some call with a result or a ValueError."""
    outcomes: dict[str, set[str]] = {}
    for label, fn, name in TARGETS:
        for value in HOSTILE:
            outcomes.setdefault(label, set()).add(call(label, fn, name, value))
    unreached = sorted(label for label, seen in outcomes.items() if seen == {"type"})
    assert not unreached, unreached


#: Entry points with at least two parameters, for the combined fuzz.
MULTI = [(label, fn) for label, fn in ENTRY_POINTS if len(params(fn)) >= 2]


@settings(max_examples=400, deadline=None)
@given(st.data())
def test_several_hostile_arguments_at_once(data):
    """Hypothesis draws an entry point and a hostile or valid value for
    each of its parameters at once (the matrix above varies one at a
    time): still a result or a named error, never a crash."""
    label, fn = data.draw(st.sampled_from(MULTI), label="entry point")
    valid = {**VALID, **VALID_FOR.get(label, {})}
    values = {}
    for p in params(fn):
        choices = [*HOSTILE, valid.get(p.name, 1.0)]
        if data.draw(st.booleans(), label=f"{p.name} set"):
            values[p.name] = data.draw(st.sampled_from(choices), label=p.name)
    call_with(label, fn, values)


RUN_OPTIONS = ["duration", "plant_dt", "tolerance", "every", "columns", "initial_angle_deg", "encoder_pulses_per_turn",
               "pressure_noise_bar", "seed"]
ARM_OPTIONS = ["duration", "plant_dt", "every", "cold_start", "initial_deg", "mean_pressure_bar", "encoder_bits",
               "pressure_noise_bar", "wrench_noise", "seed", "wrenches"]


def finite_valves(run: Any) -> bool:
    # a run that keeps only some columns (`columns`) is judged on those it keeps
    return all(np.isfinite(run[k]).all() for k in ("valve_up", "valve_down") if k in run.keys())


@pytest.mark.parametrize("name", RUN_OPTIONS)
def test_hostile_run_options(name):
    """A short rig run with one option hostile: an error, or finite valves."""
    for value in HOSTILE:
        kwargs: dict[str, Any] = {"duration": 0.01, name: value}
        try:
            run = pam.simulate(pam.Rig(), pam.CascadeLoop(), pam.Setpoint(30.0), **kwargs)
        except (ValueError, TypeError):
            continue
        assert finite_valves(run), (name, value)


@pytest.mark.parametrize("name", ARM_OPTIONS)
def test_hostile_arm_run_options(name):
    """The same for an arm run."""
    for value in HOSTILE:
        kwargs: dict[str, Any] = {"duration": 0.005, name: value}
        loop = _pam.JointLoop(RIG_ARM, pose_deg=[0.0])
        try:
            run = _pam.simulate_arm(RIG_ARM, loop, _pam.JointTrajectory([0.0]), **kwargs)
        except (ValueError, TypeError):
            continue
        assert finite_valves(run), (name, value)
