"""pam: control kernel for joints driven by pneumatic artificial muscles.

The kernel is Rust (``pam._pam``); this package adds scenario scripting,
metrics and plots. Quick look::

    import pam
    run = pam.scenarios.fig8_step()
    print(run.step_metrics())
    run.plot("fig8.png")
"""

from pam._pam import (
    CALIBRATION_PLAN,
    DMSP20_FORCE_D,
    DMSP20_FORCE_PHI,
    SEED003_OBSERVER_FEEDBACK,
    TABLE_1,
    Actuation,
    AdaptiveController,
    AdmittanceFilter,
    AdmittanceLoop,
    Arm,
    ArxPlant,
    CalibratedTorque,
    CaldwellMuscle,
    CalibrationLoop,
    CascadeLoop,
    Chain,
    DisturbanceObserver,
    Fault,
    FlatnessPressure,
    HybridEstimator,
    HybridLoop,
    HybridTaskLoop,
    ImpedanceLoop,
    Joint001,
    JointLoop,
    JointTrajectory,
    PamError,
    Pid,
    PwmElbow,
    Rig,
    RigModel,
    Rls,
    RstController,
    Setpoint,
    PidAdmittance,
    PidAdmittanceLoop,
    TaskPath,
    TaskSpacePid,
    admittance_tuning,
    augmented_jacobian,
    check_theorem1,
    fuse_wrenches,
    joint_torques,
    null_space_projector,
    task_jacobian,
    two_link_ik,
    allocate_torque,
    identify_arx,
    impedance_torque,
    muscle_force,
    muscle_torque_coefficients,
    muscle_volume,
    poly_mul,
    poly_roots,
    schedule_weights_deg,
    valve_chamber_flow,
    valve_command_for_flow,
    valve_mass_flow,
)
import inspect as _inspect
import reprlib as _reprlib

from pam import arms, lti, scenarios, seed000, seed002_muscle, seed003, seed004, urdf
from pam.lti import linearize, loop_gain, solve_diophantine
from pam.run import Run, StepMetrics, load_run, simulate
from pam.sweeps import SweepResult, sweep

__all__ = [
    "CALIBRATION_PLAN",
    "DMSP20_FORCE_D",
    "DMSP20_FORCE_PHI",
    "SEED003_OBSERVER_FEEDBACK",
    "TABLE_1",
    "Actuation",
    "AdaptiveController",
    "AdmittanceFilter",
    "AdmittanceLoop",
    "Arm",
    "ArxPlant",
    "CalibratedTorque",
    "CaldwellMuscle",
    "CalibrationLoop",
    "CascadeLoop",
    "Chain",
    "DisturbanceObserver",
    "Fault",
    "FlatnessPressure",
    "HybridEstimator",
    "HybridLoop",
    "HybridTaskLoop",
    "ImpedanceLoop",
    "Joint001",
    "JointLoop",
    "JointTrajectory",
    "PamError",
    "Pid",
    "PwmElbow",
    "Rig",
    "RigModel",
    "Rls",
    "RstController",
    "Run",
    "load_run",
    "Setpoint",
    "StepMetrics",
    "SweepResult",
    "PidAdmittance",
    "PidAdmittanceLoop",
    "TaskPath",
    "TaskSpacePid",
    "admittance_tuning",
    "augmented_jacobian",
    "check_theorem1",
    "fuse_wrenches",
    "joint_torques",
    "null_space_projector",
    "task_jacobian",
    "two_link_ik",
    "allocate_torque",
    "arms",
    "identify_arx",
    "impedance_torque",
    "linearize",
    "lti",
    "loop_gain",
    "muscle_force",
    "muscle_torque_coefficients",
    "muscle_volume",
    "poly_mul",
    "poly_roots",
    "scenarios",
    "schedule_weights_deg",
    "seed000",
    "seed002_muscle",
    "seed003",
    "simulate",
    "sweep",
    "urdf",
    "solve_diophantine",
    "valve_chamber_flow",
    "valve_command_for_flow",
    "valve_mass_flow",
]


def _restore(build, config):
    """Rebuilds a pam object from its builder and ``config()`` (``__reduce__``)."""
    return build(**config)


class _Short(_reprlib.Repr):
    """Long lists, dicts and arrays shortened; nested pam objects in full."""

    def repr_ndarray(self, x, level):
        return repr(x) if x.size <= 6 else f"array(shape={x.shape})"


_SHORT = _Short()
_SHORT.maxlist = _SHORT.maxtuple = 4
_SHORT.maxdict, _SHORT.maxstring, _SHORT.maxother, _SHORT.maxlevel = 12, 60, 400, 4


def _same(value, default):
    try:
        return bool(value == default) or (
            isinstance(value, (list, tuple)) and isinstance(default, (list, tuple)) and list(value) == list(default)
        )
    except ValueError:  # an array compared element-wise
        return False


def _repr(obj):
    """``Builder(keyword=value, ...)``, non-default keywords only, long containers shortened."""
    build, config = obj.__reduce__()[1]
    try:
        defaults = {n: p.default for n, p in _inspect.signature(build).parameters.items()}
    except ValueError:
        defaults = {}
    name = build.__name__ if isinstance(build, type) else f"{type(obj).__name__}.{build.__name__}"
    shown = ", ".join(f"{k}={_SHORT.repr(v)}" for k, v in config.items() if not _same(v, defaults.get(k, _inspect.Parameter.empty)))
    fault = getattr(obj, "fault", None)
    return f"{name}({shown})" + (f" [fault: {fault}]" if isinstance(fault, str) else "")
