"""Scenarios reproduced from the papers, each a function returning a Run."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pam import _pam, arms, faults, seed000, seed000_wall, seed001, seed001_arm, seed002, seed002_muscle, seed003, seed004
from pam.run import Run, simulate

#: Seed 000 Fig. 8 set-up: mid-range 10 deg step at 20 deg/s, 3 kg tip.
FIG8_START_DEG = 30.0
FIG8_STEP_DEG = 10.0
FIG8_SLOPE_DEG_S = 20.0
FIG8_STEP_TIME = 0.5


def fig8_step(
    *,
    tip_mass: float = 3.0,
    duration: float = 3.0,
    loop: _pam.CascadeLoop | None = None,
    rig: _pam.Rig | None = None,
    **options: object,
) -> Run:
    """Seed 000 Fig. 8: 10 deg step at 20 deg/s, 3 kg tip, cascade control.

    Free motion from 30 deg (the middle of the 5..65 deg range), under the
    cascade position controller of Figure 7 with the paper's gains."""
    rig = rig if rig is not None else _pam.Rig(tip_mass=tip_mass)
    loop = loop if loop is not None else _pam.CascadeLoop()
    setpoint = _pam.Setpoint(
        FIG8_START_DEG,
        ts=loop.ts,
        slope_deg_s=FIG8_SLOPE_DEG_S,
        steps=[(FIG8_STEP_TIME, FIG8_START_DEG + FIG8_STEP_DEG)],
    )
    return simulate(
        rig,
        loop,
        setpoint,
        duration=duration,
        title=f"Seed 000 Fig. 8: 10 deg step at 20 deg/s, {tip_mass:g} kg tip, cascade position control",
        **options,  # type: ignore[arg-type]
    )


def seed002_design(**_: object) -> seed002.Design:
    """Seed 002 eq. (18)-(24): pole-placement designs vs the printed ones.

    Minimum- and high-order controllers for the Table 3 model."""
    return seed002.design()


def seed002_frequency(**_: object) -> seed002.Frequency:
    """Seed 002 Fig. 6: Nyquist and Bode magnitude of both loop gains."""
    return seed002.frequency()


def seed001_pid(**_: object) -> seed001.PidStudy:
    """Seed 001 Fig. 4: joint PID tuned by downhill simplex on ISTE, +/- linearising.

    The same search from the same start, without and with the element that
    divides the command by the sine of the cylinder's angle of action."""
    return seed001.pid_study()


def seed001_rst(**_: object) -> seed001.RstStudy:
    """Seed 001 section 4: ARX identification, poles at 0.3 +/- 0.05i, demand filter.

    Eq. (1) is identified from PRBS data, the pole placement is designed on
    the identified model and run with and without the 6 Hz demand filter."""
    return seed001.rst_study()


def seed002_adaptive(**_: object) -> seed002.AdaptiveStudy:
    """Seed 002 Fig. 7-13: adaptive pole placement on the simulated PWM elbow.

    Square-wave tracking with the minimum- and high-order designs through a
    supply step and a load on/off, a smoothed square wave, and sinusoids."""
    return seed002.adaptive_study()


#: Scenario name -> function, for ``python -m pam``. Every result has
#: ``summary()`` and ``plot(path)``.
SCENARIOS: dict[str, Callable[..., Any]] = {
    **seed000.STUDIES,
    **arms.STUDIES,
    **seed003.STUDIES,
    **seed004.STUDIES,
    **seed000_wall.STUDIES,
    **seed002_muscle.STUDIES,
    **seed002.STUDIES,
    **faults.STUDIES,
    **seed001_arm.STUDIES,
    "fig8": fig8_step,
    "seed001-pid": seed001_pid,
    "seed001-rst": seed001_rst,
    "seed001-rst-plant": seed001.rst_plant_study,
    "seed002-adaptive": seed002_adaptive,
    "seed002-design": seed002_design,
    "seed002-frequency": seed002_frequency,
}
