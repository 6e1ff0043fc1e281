"""pam.linearize against the kernel's own simulation (docs/identification-and-design.md,
"python-control and scipy")."""

from __future__ import annotations

import numpy as np
import pytest

import pam
from pam import lti

control = pytest.importorskip("control")
scipy_linalg = pytest.importorskip("scipy.linalg")

ANGLE = 30.0
T0, DURATION = 2.0, 3.0
#: Noise-free sensors: the comparison is of the dynamics alone.
QUIET = dict(duration=DURATION, pressure_noise_bar=0.0, encoder_pulses_per_turn=2**32 - 1)


@pytest.fixture(scope="module")
def rig() -> pam.Rig:
    return pam.Rig(hysteresis=False)


@pytest.fixture(scope="module")
def closed(rig: pam.Rig) -> control.StateSpace:
    return pam.linearize(rig, pam.CascadeLoop(), angle_deg=ANGLE)


def test_plant_is_named_continuous_and_matches_the_parameters(rig: pam.Rig) -> None:
    plant = pam.linearize(rig, angle_deg=ANGLE)
    assert plant.dt == 0
    assert plant.state_labels == list(lti.STATE_NAMES)
    assert plant.input_labels == ["valve_up", "valve_down"]
    assert plant.output_labels == ["angle", "pressure_up", "pressure_down"]
    p = rig.parameters()
    # entries the equations give in closed form (seed 000 eq. 8-9, the spool lag)
    assert plant.A[0, 1] == pytest.approx(1.0, rel=1e-9)
    assert plant.A[1, 1] == pytest.approx(-p["friction"] / p["inertia"], rel=1e-6)
    assert plant.A[4, 4] == pytest.approx(-1.0 / p["spool_time_constant"], rel=1e-6)
    gain = 1.0 / (p["spool_time_constant"] * (p["valve_span"] - p["valve_dead_band"]))
    np.testing.assert_allclose(np.diag(plant.B[4:6]), [gain, gain], rtol=1e-6)
    assert plant.B[4, 1] == 0.0 and plant.B[:4].max() == 0.0


def test_plant_predicts_the_kernel_rk4_and_the_error_is_second_order(rig: pam.Rig) -> None:
    """From the rest state, a small change of the valve commands held for
    20 ms: the linear prediction (matrix exponential) against the kernel's
    RK4; the error relative to the change shrinks in proportion to it."""
    plant = pam.linearize(rig, angle_deg=ANGLE)
    op = lti.operating_point(rig, ANGLE)
    n, dt = 200, 1e-4
    phi = scipy_linalg.expm(plant.A * dt)
    gamma = np.linalg.solve(plant.A, (phi - np.eye(6)) @ plant.B)
    errors = []
    for size in (4e-3, 2e-3, 1e-3):
        du = size * np.array([1.0, -0.7])
        x = op["state"].copy()
        dx = np.zeros(6)
        for _ in range(n):
            x = rig.rk4_step(x, *(op["valve"] + du), dt)
            dx = phi @ dx + gamma @ du
        scale = lti.STATE_SCALES
        errors.append(np.max(np.abs(x - op["state"] - dx) / scale) / np.max(np.abs(dx) / scale))
    assert errors[0] < 0.02
    assert errors[1] < 0.6 * errors[0] and errors[2] < 0.6 * errors[1]


def _step(rig: pam.Rig, step_deg: float) -> np.ndarray:
    """pam.simulate's response (deg) to a set-point step of ``step_deg`` at
    T0, minus the same run without it (both start at the rig's rest state;
    the difference removes what is left of their common start)."""
    loop = pam.CascadeLoop()
    base = pam.simulate(rig, loop, pam.Setpoint(ANGLE), **QUIET)
    run = pam.simulate(rig, loop, pam.Setpoint(ANGLE, steps=[(T0, ANGLE + step_deg)]), **QUIET)
    return np.degrees(run["angle"] - base["angle"])[int(round(T0 / loop.ts)):]


def _linear_step(closed: control.StateSpace, n: int) -> np.ndarray:
    t = np.arange(n) * closed.dt
    return np.ravel(control.forced_response(closed, t, np.ones(n)).outputs)


def test_closed_loop_step_matches_simulate_and_the_gap_shrinks_with_the_step(
    rig: pam.Rig, closed: control.StateSpace
) -> None:
    gaps = {}
    for step in (0.01, 0.003, 0.001):
        sim = _step(rig, step)
        lin = step * _linear_step(closed, len(sim))
        gaps[step] = float(np.max(np.abs(sim - lin)) / step)
    # within the valves' linear range (no command crosses into the dead band)
    assert gaps[0.001] < 2e-3
    assert gaps[0.001] < gaps[0.003] / 10 < gaps[0.01] / 10


def test_poles_and_margins_agree_with_the_simulated_step(rig: pam.Rig, closed: control.StateSpace) -> None:
    loop = pam.CascadeLoop()
    poles = closed.poles()
    assert np.all(np.abs(poles) < 1.0)
    gain = pam.linearize(rig, loop, angle_deg=ANGLE, open_loop=True)
    fed_back = control.feedback(gain, 1).poles()
    assert max(np.min(np.abs(fed_back - p)) for p in poles) < 1e-9
    gm, pm, *_ = control.stability_margins(gain, method="frd")
    assert gm > 1.0 and pm > 0.0  # stable by Nyquist, as the poles say
    # the least damped pair predicts the simulated overshoot and peak time
    s = np.log(poles[np.abs(poles.imag) > 1e-6].astype(complex)) / loop.ts
    least = s[np.argmin(-s.real / np.abs(s))]
    zeta = -least.real / abs(least)
    sim = _step(rig, 0.001) / 0.001
    overshoot = sim.max() - 1.0
    assert overshoot == pytest.approx(np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)), abs=0.1)
    assert np.argmax(sim) * loop.ts == pytest.approx(np.pi / abs(least.imag), rel=0.2)
    assert control.step_info(closed)["Overshoot"] == pytest.approx(100 * overshoot, abs=0.5)
    assert control.dcgain(closed) == pytest.approx(1.0, rel=1e-6)


def test_hysteresis_counts_with_its_pre_sliding_stiffness() -> None:
    """With the Maxwell-slip elements on, a step small enough that none
    slides still matches: the linearisation sees the elements as springs."""
    rig = pam.Rig(hysteresis=True)
    closed = pam.linearize(rig, pam.CascadeLoop(), angle_deg=ANGLE)
    stiff = pam.linearize(rig, angle_deg=ANGLE).A[1, 0]
    assert stiff < pam.linearize(pam.Rig(hysteresis=False), angle_deg=ANGLE).A[1, 0]
    sim = _step(rig, 0.001)
    lin = 0.001 * _linear_step(closed, len(sim))
    assert np.max(np.abs(sim - lin)) / 0.001 < 2e-3


def test_bad_arguments_are_named() -> None:
    rig = pam.Rig()
    for kwargs, name in [
        (dict(loop=pam.HybridLoop(estimator=pam.HybridEstimator(pam.RigModel()))), "loop"),
        (dict(open_loop=True), "open_loop"),
    ]:
        with pytest.raises(pam.PamError) as e:
            pam.linearize(rig, angle_deg=ANGLE, **kwargs)
        assert e.value.parameter == name
    with pytest.raises(pam.PamError) as e:
        pam.linearize(rig, angle_deg=80.0)
    assert e.value.parameter == "angle_deg"
    with pytest.raises(pam.PamError, match="kink") as e:
        pam.linearize(pam.Rig(valve_leak_fraction=0.0), angle_deg=ANGLE)
    assert e.value.parameter == "rig"
