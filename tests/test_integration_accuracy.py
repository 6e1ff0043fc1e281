"""The simulator's integration against a reference run with RK4 at 1 us,
on the flagship (seed 000 Fig. 8) and on a collision with the stop
(Fig. 9's hybrid loop; both with muscle hysteresis, the rig's default):
the default (error-controlled Dormand-Prince 5(4) at 1e-10) stays within
the errors measured for it and is closer to the reference than the
former default (RK4 at 0.1 ms) on every figure, and the error falls with
the tolerance, with hysteresis and without (docs/performance-sim.md)."""

from __future__ import annotations

import numpy as np
import pytest

import pam
from pam import scenarios, seed000

REFERENCE_DT = 1e-6
#: Largest |angle error| (rad) and |pressure error| (Pa) of the default
#: against the reference, measured (docs/performance-sim.md) and rounded
#: up by 10 %: a worse integrator fails here.
DEFAULT_BOUNDS = {"fig8": (1.85e-10, 0.0014), "collision": (3.7e-8, 0.0083)}
#: RK4 at 0.1 ms, the default before: the errors it was measured at.
RK4_ERRORS = {"fig8": (4.57e-9, 0.051), "collision": (1.67e-5, 14.3)}
#: The loosest tolerance measured at which every figure beats RK4 at 0.1 ms
#: (``make instructions``' ``flagship_second_dp5_rk4_accuracy`` row).
RK4_ACCURACY_TOLERANCE = 1e-9


def fig8(**options) -> pam.Run:
    return scenarios.fig8_step(**options)


def collision(**options) -> pam.Run:
    """Fig. 9's hybrid collision up to 1.5 s: the impact (about 0.33 s),
    the rebound and the settling on the stop."""
    return pam.simulate(
        seed000.rig(3.0), seed000.hybrid_loop(3.0), seed000.collision_setpoint(), duration=1.5, **options
    )


SCENARIOS = {"fig8": fig8, "collision": collision}


def errors(run: pam.Run, reference: pam.Run) -> tuple[float, float]:
    """Largest |angle error| (rad) and |pressure error| (Pa) over the run."""
    angle = float(np.max(np.abs(run["angle"] - reference["angle"])))
    pressure = max(float(np.max(np.abs(run[k] - reference[k]))) for k in ("pressure_up", "pressure_down"))
    return angle, pressure


@pytest.fixture(scope="module")
def references() -> dict[str, pam.Run]:
    return {name: scenario(plant_dt=REFERENCE_DT) for name, scenario in SCENARIOS.items()}


def rig(hysteresis: bool) -> pam.Rig:
    return pam.Rig(tip_mass=3.0, hysteresis=hysteresis)


@pytest.fixture(scope="module")
def reference_without_hysteresis() -> pam.Run:
    return fig8(rig=rig(False), plant_dt=REFERENCE_DT)


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_default_stays_within_its_measured_error(name, references):
    angle, pressure = errors(SCENARIOS[name](), references[name])
    bound = DEFAULT_BOUNDS[name]
    assert angle <= bound[0] and pressure <= bound[1], f"{name}: {angle:.3e} rad, {pressure:.3e} Pa vs {bound}"


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_default_beats_rk4_at_the_former_default_step(name, references):
    """Through the impact RK4's fixed 0.1 ms step is what limits its
    accuracy; in free motion the error-controlled steps end where the arm
    turns, so the hysteresis slides see each extremum of the angle."""
    rk4 = errors(SCENARIOS[name](plant_dt=1e-4), references[name])
    assert rk4 == pytest.approx(RK4_ERRORS[name], rel=0.01)
    default = errors(SCENARIOS[name](), references[name])
    assert default[0] < rk4[0] and default[1] < rk4[1], f"{name}: default {default} vs RK4 {rk4}"


@pytest.mark.parametrize("hysteresis", [True, False])
def test_a_tighter_tolerance_moves_toward_the_reference(hysteresis, references, reference_without_hysteresis):
    reference = references["fig8"] if hysteresis else reference_without_hysteresis
    angle = [errors(fig8(rig=rig(hysteresis), tolerance=tol), reference)[0] for tol in (1e-7, 1e-9, 1e-11)]
    assert angle[0] > angle[1] > angle[2], angle


def test_the_rk4_accuracy_tolerance_beats_rk4_on_every_figure(references, reference_without_hysteresis):
    """The instruction count's "same accuracy" row: at this tolerance both
    scenarios with hysteresis, and the flagship without, are closer to the
    reference than RK4 at 0.1 ms in angle and in pressure."""
    runs = [(SCENARIOS[name], references[name], {}) for name in SCENARIOS]
    runs.append((fig8, reference_without_hysteresis, {"rig": rig(False)}))
    for scenario, reference, options in runs:
        rk4 = errors(scenario(plant_dt=1e-4, **options), reference)
        loose = errors(scenario(tolerance=RK4_ACCURACY_TOLERANCE, **options), reference)
        assert loose[0] < rk4[0] and loose[1] < rk4[1], f"{loose} vs RK4 {rk4}"


def test_bad_tolerances_are_named():
    for bad in (0.0, 1e-20, 0.5, float("nan")):
        with pytest.raises(pam.PamError, match="`tolerance`"):
            fig8(tolerance=bad)
    with pytest.raises(pam.PamError, match="`plant_dt`.*longest error-controlled step"):
        fig8(tolerance=1e-9, plant_dt=-1.0)
