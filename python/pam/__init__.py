"""pam: control kernel for joints driven by pneumatic artificial muscles.

The kernel is Rust (``pam._pam``); this package adds scenario scripting,
metrics and plots. Quick look::

    import pam
    run = pam.scenarios.fig8_step()
    print(run.step_metrics())
    run.plot("fig8.png")
"""

from pam._pam import (
    DMSP20_FORCE_D,
    DMSP20_FORCE_PHI,
    Actuation,
    AdaptiveController,
    ArxPlant,
    CascadeLoop,
    Joint001,
    PamError,
    Pid,
    PwmElbow,
    Rig,
    Rls,
    RstController,
    Setpoint,
    identify_arx,
    loop_gain,
    muscle_force,
    muscle_volume,
    poly_mul,
    poly_roots,
    solve_diophantine,
    valve_mass_flow,
)
from pam import scenarios
from pam.run import Run, StepMetrics, simulate

__all__ = [
    "DMSP20_FORCE_D",
    "DMSP20_FORCE_PHI",
    "Actuation",
    "AdaptiveController",
    "ArxPlant",
    "CascadeLoop",
    "Joint001",
    "PamError",
    "Pid",
    "PwmElbow",
    "Rig",
    "Rls",
    "RstController",
    "Run",
    "Setpoint",
    "StepMetrics",
    "identify_arx",
    "loop_gain",
    "muscle_force",
    "muscle_volume",
    "poly_mul",
    "poly_roots",
    "scenarios",
    "simulate",
    "solve_diophantine",
    "valve_mass_flow",
]
