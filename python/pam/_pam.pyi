"""Type stubs for the compiled kernel bindings (``pam._pam``).

Units: angles in degrees and pressures in bar (gauge) where a name says so
(``*_deg``, ``*_bar``); everything else is SI (s, rad, Pa, N, m, kg, V).
"""

import math
import os
from collections.abc import Callable, Sequence
from typing import Any, Literal, final

import numpy as np
from numpy.typing import ArrayLike, NDArray
from typing_extensions import Self

__all__ = [
    "AdmittanceLoop",
    "Arm",
    "JointLoop",
    "JointTrajectory",
    "simulate_arm",
    "SEED003_OBSERVER_FEEDBACK",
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
    "Setpoint",
    "identify_arx",
    "loop_gain",
    "poly_mul",
    "poly_roots",
    "solve_diophantine",
    "muscle_force",
    "muscle_volume",
    "simulate",
    "valve_mass_flow",
    "CALIBRATION_PLAN",
    "TABLE_1",
    "CalibrationLoop",
    "HybridEstimator",
    "HybridLoop",
    "ImpedanceLoop",
    "RigModel",
    "impedance_torque",
    "schedule_weights_deg",
    "Chain",
]

_FloatArray = NDArray[np.float64]

class PamError(ValueError):
    """A parameter or input was rejected; ``parameter`` names it."""

    parameter: str

DMSP20_FORCE_D: tuple[float, float, float]
DMSP20_FORCE_PHI: tuple[float, float, float, float, float]

def muscle_force(pressure_pa: ArrayLike, contraction: ArrayLike) -> _FloatArray: ...
def muscle_volume(contraction: ArrayLike, rest_length: float = 0.2) -> _FloatArray: ...
def valve_mass_flow(
    p_from_pa: ArrayLike,
    p_to_pa: ArrayLike,
    opening: float = 1.0,
    *,
    conductance: float = 2.7e-8,
    critical_ratio: float = 0.3,
    temperature: float = 293.15,
) -> _FloatArray: ...

@final
class Pid:
    def __new__(
        cls,
        *,
        ts: float,
        kp: float,
        ki: float = 0.0,
        kd: float = 0.0,
        derivative_filter: float = 0.0,
        derivative_on: Literal["error", "measurement"] = "measurement",
        out_min: float = -math.inf,
        out_max: float = math.inf,
        anti_windup: Literal["clamping", "back_calculation"] = "clamping",
        tracking_gain: float = 1.0,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def update(self, setpoint: float, measurement: float) -> float: ...
    def run(self, setpoints: ArrayLike, measurements: ArrayLike) -> _FloatArray: ...
    def set_output(self, output: float) -> None: ...
    def retune(self, *, kp: float | None = None, ki: float | None = None, kd: float | None = None) -> None: ...
    def reset(self) -> None: ...
    @property
    def output(self) -> float: ...
    @property
    def integral(self) -> float: ...

@final
class Rig:
    def __new__(
        cls,
        *,
        tip_mass: float = 3.0,
        plane: Literal["vertical", "horizontal"] = "vertical",
        upper_stop_deg: float = 5.0,
        lower_stop_deg: float = 65.0,
        friction: float = 0.5,
        arm_mass: float = 0.987,
        arm_length: float = 0.45,
        arm_width: float = 0.04,
        stop_stiffness: float = 5.0e4,
        stop_damping: float = 150.0,
        contact_radius: float = 0.367,
        supply_bar: float = 7.0,
        polytropic: float = 1.2,
        dead_volume_cm3: float = 10.0,
        valve_conductance: float = 2.7e-8,
        valve_critical_ratio: float = 0.3,
        spool_time_constant: float = 2.5e-3,
        valve_dead_band: float = 0.05,
        valve_leak_fraction: float = 0.005,
        hysteresis: bool = True,
        hysteresis_band_n: float = 40.0,
        geometry: Literal["pulley", "lever"] = "pulley",
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def inertia(self) -> float: ...
    def parameters(self) -> dict[str, float]: ...
    def muscle_geometry(self, angle_rad: float) -> tuple[tuple[float, float], tuple[float, float]]: ...
    def torque_coefficients(self, angle_deg: float) -> tuple[float, float, float]: ...
    def derivatives(self, state: ArrayLike, valve_up: float, valve_down: float) -> _FloatArray: ...
    def rk4_step(self, state: ArrayLike, valve_up: float, valve_down: float, dt: float) -> _FloatArray: ...
    def equilibrium(self, angle_deg: float, mean_pressure_bar: float = 3.0) -> tuple[_FloatArray, float]: ...
    def gravity_torque(self, angle_rad: float) -> float: ...
    def mechanical_energy(self, state: ArrayLike) -> float: ...
    def muscle_forces(self, state: ArrayLike) -> tuple[float, float]: ...
    def hysteresis_forces(self, state: ArrayLike) -> tuple[float, float]: ...
    def relax_hysteresis(self, state: ArrayLike) -> None: ...
    def advance_hysteresis(self, state: ArrayLike) -> None: ...
    def contact_force(self, state: ArrayLike) -> float: ...

@final
class Actuation:
    def __new__(cls, valve_up: float, valve_down: float, pressure_ref_up_bar: float, pressure_ref_down_bar: float) -> Self: ...
    @property
    def valve_up(self) -> float: ...
    @property
    def valve_down(self) -> float: ...
    @property
    def pressure_ref_up_bar(self) -> float: ...
    @property
    def pressure_ref_down_bar(self) -> float: ...

@final
class CascadeLoop:
    def __new__(
        cls,
        *,
        ts: float = 0.002,
        position_gains: tuple[float, float, float] = (0.21, 1.2, 0.04),
        position_derivative_filter: float = 0.01,
        position_derivative_on: Literal["error", "measurement"] = "error",
        pressure_gains: tuple[float, float] = (4.0, 4.0),
        mean_pressure_bar: float = 3.0,
        max_pressure_bar: float = 6.0,
        null_voltage: float = 5.0,
        max_joint_speed: float = 20.0,  # pam_core MAX_JOINT_SPEED, rad/s
        frozen_time: float = 0.25,  # pam_core FROZEN_TIME, s
        safe_state: Literal["hold_closed", "vent", "hold_pressure"] = "hold_pressure",
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def ts(self) -> float: ...
    @property
    def fault(self) -> str | None: ...
    def report(self) -> dict[str, float | bool]: ...
    def step(
        self,
        setpoint_deg: float,
        angle_deg: float,
        pressure_up_bar: float,
        pressure_down_bar: float,
    ) -> Actuation: ...
    def preset_pressure_difference(self, dp_bar: float) -> None: ...
    def reset(self) -> None: ...

@final
class Setpoint:
    def __new__(
        cls,
        initial_deg: float,
        *,
        ts: float = 0.002,
        slope_deg_s: float = math.inf,
        steps: Sequence[tuple[float, float]] = (),
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def values(self, n: int) -> _FloatArray: ...

def simulate(
    rig: Rig,
    loop: CascadeLoop | HybridLoop | ImpedanceLoop | CalibrationLoop,
    setpoint: Setpoint,
    *,
    duration: float,
    plant_dt: float | None = None,
    tolerance: float | None = None,
    every: int = 1,
    columns: Sequence[str] | None = None,
    initial_angle_deg: float | None = None,
    encoder_pulses_per_turn: int = 180000,
    pressure_noise_bar: float = 0.002,
    seed: int = 1,
    faults: Sequence[Fault] = ...,
    reset_at: Sequence[float] = ...,
    progress: Callable[[int, int], object] | None = None,
) -> dict[str, Any]:
    """Arrays keyed time, fault_code, setpoint, angle, measured_angle,
    velocity, pressure_up, pressure_down, pressure_ref_up,
    pressure_ref_down, valve_up, valve_down, contact_force, muscle_torque,
    torque_pressure, torque_newton, torque_estimate, force_estimate,
    force_reference, contact (SI, gauge Pa; estimates NaN for a loop
    without an estimator; fault_code 0 or the latched fault's C code),
    plus "fault" (None or the loop's latched fault), "fault_windows" (each
    fault's start and end, s) and "reset_times" (s). A CalibrationLoop adds
    "tip_mass_estimate" (kg or None) and "calibration_samples".
    ``progress(done, ticks)`` is called between chunks of the run.
    The plant is integrated by error-controlled Dormand-Prince 5(4) at
    the local error bound ``tolerance`` (default 1e-10), the valve spools
    in closed form, its steps ending on every tick, where the arm turns
    round (muscle hysteresis), where a hysteresis element breaks away and
    where a spool crosses its closed position, at most ``plant_dt`` long
    (default one tick); ``plant_dt`` without
    ``tolerance`` integrates by classical RK4 at that fixed step (the
    default before, at 1e-4 s). ``every`` keeps every k-th tick,
    ``columns`` only the signals named (time always)."""

@final
class Fault:
    """A scheduled fault for ``simulate``: ``target`` ("angle",
    "pressure_up", "pressure_down", "load_cell", "valve_up", "valve_down",
    "supply") fails as ``kind`` ("nan", "dropout", "stuck", "bias", "jump"
    for a sensor; "stuck" for a valve; "drop" for the supply) from ``at``
    until ``until`` (s; None: the end); ``value`` in deg, bar, N or V. On
    an arm, ``joint`` names the joint whose angle, or (muscle joint)
    pressure sensor or valve, fails; a supply drop is the rig's only."""

    def __new__(
        cls,
        target: str,
        kind: str,
        *,
        at: float,
        until: float | None = None,
        value: float | None = None,
        joint: int | None = None,
    ) -> Self: ...
    @property
    def target(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def at(self) -> float: ...
    @property
    def until(self) -> float | None: ...
    @property
    def value(self) -> float | None: ...
    @property
    def joint(self) -> int | None: ...
    def config(self) -> dict[str, Any]: ...

_ComplexArray = NDArray[np.complex128]

def poly_roots(coefficients: ArrayLike) -> _ComplexArray:
    """z-plane roots of c0 + c1 z^-1 + ... + cn z^-n."""

def poly_mul(a: ArrayLike, b: ArrayLike) -> _FloatArray: ...
def solve_diophantine(
    a: ArrayLike,
    b: ArrayLike,
    t: ArrayLike,
    *,
    integrator: bool = True,
    order: Literal["minimum", "high"] = "minimum",
    np: int = 2,
) -> tuple[_FloatArray, _FloatArray, float, float]:
    """(F, G, H = G(1), residual) solving (1 - z^-1)^i A F + B G = T."""

def loop_gain(
    b: ArrayLike,
    g: ArrayLike,
    a: ArrayLike,
    f: ArrayLike,
    hz: ArrayLike,
    *,
    ts: float,
    integrator: bool = True,
) -> _ComplexArray: ...
def identify_arx(
    u: ArrayLike,
    y: ArrayLike,
    *,
    na: int,
    nb: int,
    delay: int,
    offset: bool = False,
    forgetting: float = 1.0,
) -> dict[str, Any]:
    """Keys a, b (arrays), d, rms (floats), rows (int)."""

@final
class Rls:
    def __new__(
        cls,
        *,
        na: int,
        nb: int,
        delay: int,
        offset: bool = False,
        initial: Sequence[float] | None = None,
        p0: float = 1e6,
        forgetting: float | None = None,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def update(self, u: float, y: float) -> Literal["filling", "updated", "frozen", "rejected"]: ...
    def run(self, u: ArrayLike, y: ArrayLike) -> NDArray[np.float64]: ...
    @property
    def theta(self) -> _FloatArray: ...
    @property
    def forgetting_factor(self) -> float: ...
    def model(self) -> dict[str, Any]: ...

@final
class ArxPlant:
    """Seed 001 eq. (1) or seed 002 Table 3 ARX model with noise."""

    def __new__(
        cls,
        model: Literal["seed001", "seed002"],
        *,
        equation_noise: float = 0.0,
        measurement_noise: float = 0.0,
        seed: int = 1,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def step(self, u: float) -> float: ...
    def start_at_equilibrium(self, y0: float) -> float: ...
    @property
    def output(self) -> float: ...
    @property
    def ts(self) -> float: ...
    def reset(self) -> None: ...

@final
class PwmElbow:
    """Seed 002's elbow: five braided muscles on a 25 ms PWM on/off valve."""

    def __new__(
        cls,
        *,
        supply_kpa: float = 200.0,
        load: float = 0.0,
        sensor_noise: float = 0.0,
        seed: int = 1,
        muscle_temperature: float | None = None,
    ) -> Self:
        """``muscle_temperature``: the air in the muscles (K; None: the
        supply's 293.15 K, a cold muscle; seed002-fig4's warm one is 313.15)."""
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def step(self, duty: float) -> float: ...
    def settle(self, duty: float, settle_periods: int = 400, average_periods: int = 40) -> float: ...
    def set_supply_kpa(self, supply_kpa: float) -> None: ...
    def set_load(self, load: float) -> None: ...
    def reset(self) -> None: ...
    @property
    def volts(self) -> float: ...

@final
class Joint001:
    """Seed 001's cylinder-driven joint 3, sampled at 10 ms."""

    def __new__(cls, *, linearising: bool = True, measurement_noise: float = 0.0, seed: int = 1) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def step(self, u: float) -> float: ...
    def rest_at(self, angle: float) -> None: ...
    def holding_input(self, angle: float) -> float: ...
    def linearising_gain(self, angle: float) -> float:
        """Fig. 5's 1 / sin(C3) at angle (rad), before the valve's +-1 V limit."""
    @property
    def ts(self) -> float: ...
    @property
    def angle(self) -> float: ...

@final
class RstController:
    """RST pole placement R u = H r - G y for A y = B u and closed-loop polynomial t."""

    def __new__(
        cls,
        a: ArrayLike,
        b: ArrayLike,
        t: ArrayLike,
        *,
        ts: float,
        integrator: bool = False,
        order: Literal["minimum", "high"] = "minimum",
        np: int = 2,
        demand_filter_hz: float | None = None,
        u_min: float = -math.inf,
        u_max: float = math.inf,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def step(self, r: float, y: float) -> float: ...
    def preset(self, u: float) -> None: ...
    def reset(self) -> None: ...
    @property
    def f(self) -> _FloatArray: ...
    @property
    def g(self) -> _FloatArray: ...
    @property
    def h(self) -> _FloatArray: ...
    @property
    def r(self) -> _FloatArray: ...
    @property
    def reference_gain(self) -> float: ...

@final
class AdaptiveController:
    """Seed 002's adaptive pole-placement loop (25 ms, duty 0..1)."""

    def __new__(
        cls,
        *,
        order: Literal["minimum", "high"] = "high",
        np: int = 2,
        regressors: Literal["high_pass", "levels"] = "high_pass",
        initial: Sequence[float] | None = None,
    ) -> Self:
        """``initial``: the starting model ``[a1, a2, a3, b0, b1, b2, d]``
        (None: Table 3)."""
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def step(self, r: float, y: float) -> float: ...
    def preset(self, u: float) -> None: ...
    def model(self) -> dict[str, Any]: ...
    def counters(self) -> dict[str, int]: ...
    @property
    def forgetting_factor(self) -> float: ...

# --- seed 000 interaction control -------------------------------------------

TABLE_1: list[tuple[float, tuple[float, float, float]]]
"""Seed 000 Table 1: impact angle (deg) and force PID (kp, ki, kd)."""
CALIBRATION_PLAN: tuple[float, float, list[tuple[float, float]], float]
"""Free-movement plan: (start deg, slope deg/s, [(time s, target deg)], duration s)."""

@final
class RigModel:
    def __new__(
        cls,
        *,
        tip_mass: float = 3.0,
        lever: float = 0.367,
        friction: float = 0.5,
        plane: Literal["vertical", "horizontal"] = "vertical",
        arm_mass: float = 0.987,
        arm_length: float = 0.45,
        arm_width: float = 0.04,
        geometry: Literal["pulley", "lever"] = "pulley",
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def tip_mass(self) -> float: ...
    @property
    def inertia(self) -> float: ...
    @property
    def lever(self) -> float: ...
    def with_tip_mass(self, tip_mass: float) -> RigModel: ...
    def static_torque(self, angle: ArrayLike) -> _FloatArray:
        """S(theta), eq. (15) (N*m), angle in rad."""
    def pressure_torque(self, angle: ArrayLike, pressure_up: ArrayLike, pressure_down: ArrayLike) -> _FloatArray:
        """tau_pres, eq. (4) (N*m, lifting), gauge pressures in Pa."""
    def newton_torque(self, angle: ArrayLike, velocity: ArrayLike, acceleration: ArrayLike) -> _FloatArray:
        """tau_newt, eq. (5) (N*m, lifting)."""
    def tip_force(self, angle: ArrayLike, torque: ArrayLike) -> _FloatArray:
        """Eq. (6): (S(theta) - torque) / lever (N)."""

@final
class HybridEstimator:
    def __new__(
        cls,
        model: RigModel | None = None,
        *,
        ts: float = 0.002,
        cutoff_hz: float = 10.0,
        damping: float = 1.0,
        enter_force: float = 15.0,
        leave_force: float = 8.0,
        enter_samples: int = 3,
        leave_samples: int = 50,
        blend_time: float = 0.0,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def model(self) -> RigModel: ...
    def run(self, angle: ArrayLike, pressure_up: ArrayLike, pressure_down: ArrayLike) -> dict[str, _FloatArray]:
        """A fresh estimator over the samples: velocity, acceleration,
        torque_pressure, torque_newton, torque_estimate, force_estimate,
        residual_force, contact."""

def schedule_weights_deg(angle_deg: float, angles_deg: tuple[float, float, float, float] | None = None) -> _FloatArray:
    """Blend weights of the Table 1 PIDs for an impact at angle_deg."""

def impedance_torque(
    arm_inertia: float,
    static_torque: float,
    angle_error_deg: float,
    velocity_error_deg_s: float,
    interaction: float = 0.0,
    *,
    stiffness: float = 3.1,
    damping: float = 0.0,
    inertia: float = 0.5,
) -> float:
    """Eq. (14): actuator torque (N*m, lifting)."""

@final
class HybridLoop:
    def __new__(
        cls,
        *,
        estimator: HybridEstimator | None = None,
        cascade: CascadeLoop | None = None,
        force_setpoint: Sequence[tuple[float, float]] = ((0.0, 30.0), (5.0, 50.0)),
        force_slope: float = 100.0,
        force_schedule: list[tuple[float, tuple[float, float, float]]] | None = None,
        force_derivative_filter: float = 0.05,
        retract_margin_deg: float = 1.0,
        safe_state: Literal["hold_closed", "vent", "hold_pressure"] | None = None,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def ts(self) -> float: ...
    @property
    def fault(self) -> str | None: ...
    def set_force_setpoint(self, force_setpoint: Sequence[tuple[float, float]]) -> None:
        """Replaces the force set-point schedule from the next tick."""
    @property
    def mode(self) -> Literal["position", "force"]: ...
    def report(self) -> dict[str, float | bool]: ...
    def step(
        self,
        setpoint_deg: float,
        angle_deg: float,
        pressure_up_bar: float,
        pressure_down_bar: float,
    ) -> Actuation: ...
    def preset_pressure_difference(self, dp_bar: float) -> None: ...
    def reset(self) -> None: ...

@final
class ImpedanceLoop:
    def __new__(
        cls,
        *,
        estimator: HybridEstimator | None = None,
        cascade: CascadeLoop | None = None,
        stiffness: float = 3.1,
        damping: float = 0.0,
        inertia: float = 0.5,
        torque_gains: tuple[float, float, float] = (0.12, 0.6, 0.0024),
        torque_derivative_filter: float = 0.01,
        interaction_feedback: bool = False,
        safe_state: Literal["hold_closed", "vent", "hold_pressure"] | None = None,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def ts(self) -> float: ...
    @property
    def fault(self) -> str | None: ...
    def report(self) -> dict[str, float | bool]: ...
    def step(
        self,
        setpoint_deg: float,
        angle_deg: float,
        pressure_up_bar: float,
        pressure_down_bar: float,
    ) -> Actuation: ...
    def preset_pressure_difference(self, dp_bar: float) -> None: ...
    def reset(self) -> None: ...

@final
class CalibrationLoop:
    def __new__(
        cls,
        *,
        model: RigModel | None = None,
        cascade: CascadeLoop | None = None,
        settle_time: float = 0.75,
        rest_velocity_deg_s: float = 0.5,
        min_samples: int = 250,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def ts(self) -> float: ...

# --- serial-chain rigid-body dynamics (docs/dynamics.md) --------------------

@final
class Chain:
    """A serial chain of 1 to 8 revolute/prismatic joints under gravity.

    Arrays: ``q``, ``qd``, ``qdd``, ``tau`` of shape ``(N,)`` or ``(n, N)``;
    Jacobian rows are linear velocity of the point, then angular velocity of
    the link, base-frame axes. ``link`` counts from 0, negative from the end.
    """

    def __new__(cls, joints: Sequence[dict[str, Any]], *, gravity: ArrayLike | None = None) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @staticmethod
    def seed003() -> Chain:
        """The seed 003 7-axis arm's chain as the kernel's preset builds it."""
    @staticmethod
    def from_dh(
        rows: Sequence[dict[str, Any]],
        *,
        convention: Literal["standard", "modified"] = "standard",
        links: Sequence[dict[str, Any]],
        gravity: ArrayLike | None = None,
    ) -> Chain: ...
    @staticmethod
    def from_urdf(
        path_or_xml: str | os.PathLike[str],
        *,
        base: str | None = None,
        tip: str | None = None,
        gravity: ArrayLike | None = None,
    ) -> Chain: ...
    @property
    def dof(self) -> int: ...
    @property
    def gravity(self) -> _FloatArray: ...
    def parameters(self) -> list[dict[str, Any]]: ...
    def forward_kinematics(self, q: ArrayLike) -> _FloatArray: ...
    def point_position(self, q: ArrayLike, link: int = -1, point: ArrayLike | None = None) -> _FloatArray: ...
    def jacobian(self, q: ArrayLike, link: int = -1, point: ArrayLike | None = None) -> _FloatArray: ...
    def inverse_kinematics(
        self,
        targets: ArrayLike,
        start: ArrayLike,
        link: int = -1,
        point: ArrayLike | None = None,
        *,
        active: Sequence[bool] | None = None,
        damping: float = 1e-3,
        tolerance: float = 1e-9,
        max_iterations: int = 100,
    ) -> _FloatArray:
        """Damped least squares: joint positions (rad) putting ``point`` on
        ``link`` at each target (base frame, m), only the ``active`` joints
        moving; ``(N,)`` or ``(n, N)``."""
    def jacobian_bias(
        self, q: ArrayLike, qd: ArrayLike, link: int = -1, point: ArrayLike | None = None
    ) -> _FloatArray: ...
    def inverse_dynamics(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *, wrench: dict[str, Any] | None = None
    ) -> _FloatArray: ...
    def forward_dynamics(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, *, wrench: dict[str, Any] | None = None
    ) -> _FloatArray: ...
    def gravity_torques(self, q: ArrayLike) -> _FloatArray: ...
    def coriolis_torques(self, q: ArrayLike, qd: ArrayLike) -> _FloatArray: ...
    def mass_matrix(self, q: ArrayLike) -> _FloatArray: ...
    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> Any: ...
    def potential_energy(self, q: ArrayLike) -> Any: ...
    def task_space_inertia(self, q: ArrayLike, jacobian: ArrayLike) -> _FloatArray: ...
    def task_space_gravity(self, q: ArrayLike, jacobian: ArrayLike) -> _FloatArray: ...

@final
class Arm:
    """An arm of 1 to 8 joints: a Chain with one actuator per joint.

    Joints are dicts: ``kind`` (``"muscle"``, ``"motor"``, ``"cylinder"``,
    ``"passive"``),
    ``friction`` (N m s/rad), ``limits_deg``, ``limit_stiffness``,
    ``limit_damping``; muscle: ``rest_length``, ``lever_radius``,
    ``neutral_angle_deg``, ``neutral_contraction``, ``hysteresis``,
    ``hysteresis_band_n``, ``supply_bar``; motor: ``torque_limit``,
    ``time_constant``, ``viscous_friction``, ``coulomb_friction``,
    ``friction_velocity``; cylinder: ``base_distance``, ``rod_distance``,
    ``base_angle_deg``, ``force_gain``, ``voltage_limit``,
    ``equilibrium_pressure_bar``, ``pressure_gain_bar``, ``null_voltage``,
    ``valve_time_constant``. ``sites``: up to three ``(link, (x, y, z))``.
    """

    def __new__(
        cls,
        chain: Chain,
        joints: Sequence[dict[str, Any]],
        *,
        sites: Sequence[tuple[int, ArrayLike]] | None = None,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @staticmethod
    def seed001() -> Arm:
        """Seed 001's robot: joints 2 and 3 in a vertical plane, each a
        double-acting cylinder on its linkage, a force sensor at the hand."""
    @staticmethod
    def seed003() -> Arm:
        """The seed 003 7-axis arm as the kernel's preset builds it."""
    @staticmethod
    def seed004() -> Arm:
        """Seed 004's EXO-UL7 worn by a 75 kg, 1.75 m adult: seven motor
        joints, sites 0 handle, 1 upper-arm cuff, 2 forearm cuff."""
    @staticmethod
    def seed003_rig() -> Arm:
        """Seed 003's single-joint test rig (section 2): a 3 kg arm on a
        horizontal axis driven by one muscle pair, a force site at its end."""
    @property
    def sites(self) -> list[tuple[int, tuple[float, float, float]]]: ...
    @property
    def dof(self) -> int: ...
    @property
    def chain(self) -> Chain: ...
    @property
    def joint_kinds(self) -> list[str]: ...
    @property
    def limits_deg(self) -> list[tuple[float, float]]: ...
    def parameters(self) -> list[dict[str, Any]]: ...
    def equilibrium(self, q_deg: ArrayLike, mean_pressure_bar: float = 3.0) -> tuple[_FloatArray, _FloatArray]:
        """``(state (6, N), hold (N,))``: hold is dP (bar) on a muscle joint,
        the holding torque (N m) on a motor joint, the control voltage (V)
        on a cylinder joint."""
    def actuator_torques(self, state: ArrayLike) -> _FloatArray: ...
    def linearising_gains(self, q_deg: ArrayLike) -> _FloatArray:
        """``1 / sin(C3)`` per cylinder joint (NaN on the others)."""
    def mechanical_energy(self, state: ArrayLike) -> float: ...
    def set_external_wrench(self, site: int, wrench: ArrayLike) -> None: ...

@final
class AdmittanceLoop:
    """Seed 001 Fig. 10 on a two-cylinder arm: admittance filters along x
    and z of the hand, inverse kinematics, one law per joint (rad in, V
    out) through the linearising element, optional force feed-forward."""

    def __new__(
        cls,
        arm: Arm,
        laws: Sequence[RstController | Pid],
        *,
        stiffness: tuple[float, float] = (50.0, 50.0),
        damping: tuple[float, float] = (50.0, 50.0),
        mass: tuple[float, float] = (0.0, 0.0),
        force_feedforward: bool = True,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def ts(self) -> float: ...
    @property
    def force_feedforward(self) -> bool: ...
    @property
    def fault(self) -> str | None: ...
    def step(self, planned: ArrayLike, angles_deg: ArrayLike, force: ArrayLike) -> dict[str, _FloatArray]: ...
    def reset(self) -> None: ...

@final
class JointLoop:
    """Decentralised joint-space control of an Arm: the seed 000 cascade per
    muscle joint, a PID per motor joint, gains scaled from the seed 000 rig
    at ``pose_deg``, optional ``"gravity"`` or ``"full"`` feed-forward."""

    def __new__(
        cls,
        arm: Arm,
        *,
        pose_deg: ArrayLike,
        ts: float = 0.0005,
        feedforward: Literal["none", "gravity", "full"] = "none",
        gain_factor: float = 0.5,
        pressure: Literal["pi", "flatness"] = "pi",
        flatness_gain: float = 60.0,
        observer_gain: float | Sequence[float] | None = None,
        tool: tuple[int, Sequence[float]] | None = None,
        co_contraction_bar: float = 3.0,
        observer_feedback: Sequence[bool] | None = None,
        safe_state: Literal["hold_closed", "vent", "hold_pressure"] = "hold_pressure",
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def ts(self) -> float: ...
    @property
    def dof(self) -> int: ...
    @property
    def feedforward(self) -> str: ...
    @property
    def pressure(self) -> str: ...
    @property
    def observer_gain(self) -> list[float] | None: ...
    @property
    def observer_feedback(self) -> list[bool]: ...
    @property
    def tool(self) -> tuple[int, tuple[float, float, float]] | None: ...
    @property
    def fault(self) -> str | None: ...
    def gains(self) -> list[tuple[float, float, float]]: ...
    def report(self) -> dict[str, _FloatArray]: ...
    def step(
        self,
        target_deg: ArrayLike,
        angles_deg: ArrayLike,
        pressure_up_bar: ArrayLike,
        pressure_down_bar: ArrayLike,
        *,
        velocity_deg_s: ArrayLike | None = None,
        acceleration_deg_s2: ArrayLike | None = None,
    ) -> dict[str, _FloatArray]: ...
    def reset(self) -> None: ...

@final
class JointTrajectory:
    """Joint-space minimum-jerk moves ``(time s, duration s, target_deg)``
    from ``start_deg``; a zero duration is a step."""

    def __new__(
        cls,
        start_deg: Sequence[float],
        *,
        ts: float = 0.0005,
        moves: Sequence[tuple[float, float, Sequence[float]]] = (),
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def dof(self) -> int: ...
    @property
    def ts(self) -> float: ...
    def values(self, n: int) -> _FloatArray: ...
    @staticmethod
    def sampled(
        position_deg: ArrayLike,
        *,
        ts: float = 0.0005,
        velocity_deg_s: ArrayLike | None = None,
        acceleration_deg_s2: ArrayLike | None = None,
    ) -> JointTrajectory:
        """A trajectory sampled beforehand, one ``(n, N)`` row per tick
        (derivatives by central differences when absent)."""

def simulate_arm(
    arm: Arm,
    loop: JointLoop | AdmittanceLoop | HybridTaskLoop | PidAdmittanceLoop,
    trajectory: JointTrajectory | TaskPath | ArrayLike,
    *,
    duration: float,
    plant_dt: float = 1e-4,
    every: int = 1,
    cold_start: bool = False,
    initial_deg: Sequence[float] | None = None,
    mean_pressure_bar: float = 3.0,
    encoder_bits: int = 17,
    angle_noise_rad: float = 0.0,
    pressure_noise_bar: float = 0.002,
    wrench_noise: float = 0.1,
    seed: int = 1,
    wrenches: Sequence[tuple[float, int, Sequence[float]]] = ...,
    faults: Sequence[Fault] = ...,
    reset_at: Sequence[float] = ...,
    progress: Callable[[int, int], object] | None = None,
    environment: Sequence[dict[str, Any]] = ...,
) -> dict[str, Any]:
    """``environment``: per entry ``{"site", "kind": "human", "path": [(t s,
    (x, y, z) m)], "gain", "time_constant", "damping_ratio"}`` or ``{"site",
    "kind": "wall", "point", "normal", "stiffness", "damping"}``; the trace's
    ``contact_wrench`` ``(rows, 18)`` holds each site's ``[F; M]``.
    Arrays of shape ``(rows, N)`` keyed setpoint, setpoint_velocity,
    angle, velocity, pressure_up, pressure_down, actuator_torque,
    measured_angle, valve_up, valve_down, pressure_ref_up,
    pressure_ref_down, motor_torque_command, feedforward_torque,
    disturbance_torque; ``tool_force_estimate`` ``(rows, 3)``; ``time``
    ``(rows,)``; ``fault``. ``wrenches``: ``(time s, site, wrench)``
    events applied from that time on; ``faults`` (each naming its joint)
    and ``reset_at`` as for ``simulate``, with ``fault_windows`` and
    ``reset_times``."""

#: The joints of the seed 003 arm whose command takes the observer's
#: estimate back (joints 1, 2, 4; the wrist limit-cycles with it).
SEED003_OBSERVER_FEEDBACK: list[bool]

# --- seed 003 blocks: valve inverse, flatness pressure control, torque ------
# --- allocation, calibrated torque model, disturbance observer --------------

__all__ += [
    "CalibratedTorque",
    "DisturbanceObserver",
    "FlatnessPressure",
    "allocate_torque",
    "muscle_torque_coefficients",
    "valve_chamber_flow",
    "valve_command_for_flow",
]

def valve_command_for_flow(
    mass_flow: ArrayLike,
    pressure_pa: ArrayLike,
    *,
    supply_pa: float = 7.0e5,
    atmosphere_pa: float = 1.013e5,
    temperature: float = 293.15,
    conductance: float = 2.7e-8,
    critical_ratio: float = 0.3,
    dead_band: float = 0.05,
    leak_fraction: float = 0.005,
) -> dict[str, NDArray[Any]]:
    """The MPYE valve command for net mass flow ``mass_flow`` (kg/s) into a
    chamber at absolute ``pressure_pa``, element-wise: arrays ``volts`` (V),
    ``spool`` (-1..1) and ``saturated`` (bool: beyond the valve's authority,
    the spool at its stop)."""

def valve_chamber_flow(
    pressure_pa: ArrayLike,
    spool: ArrayLike,
    *,
    supply_pa: float = 7.0e5,
    atmosphere_pa: float = 1.013e5,
    temperature: float = 293.15,
    conductance: float = 2.7e-8,
    critical_ratio: float = 0.3,
    leak_fraction: float = 0.005,
) -> _FloatArray:
    """Net mass flow (kg/s) into a chamber at absolute ``pressure_pa`` with
    the spool at ``spool`` (-1 exhaust .. 1 fill), element-wise."""

def muscle_torque_coefficients(arm: Arm, joint: int, angle_deg: float) -> tuple[float, float, float]:
    """``(A, B, C)`` of a muscle joint at ``angle_deg``:
    ``Q = A p_down - B p_up + C`` (N m, gauge bar; A, B in N m/bar)."""

def allocate_torque(
    coefficients: ArrayLike, torque: float, mean_bar: float, max_bar: float
) -> dict[str, float]:
    """Pressure references for ``torque`` (N m) by the affine model
    ``(A, B, C)``: keys ``pressure_up_bar``, ``pressure_down_bar``,
    ``torque`` (what they give), ``mean_bar``."""

@final
class FlatnessPressure:
    """Seed 003's flatness-based pressure control of muscle joint ``joint``
    of ``arm`` (degrees, gauge bar)."""

    def __new__(
        cls,
        arm: Arm,
        joint: int,
        *,
        gain: float = 60.0,
        reference_filter: float = 0.002,
        ts: float = 0.0005,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def ts(self) -> float: ...
    @property
    def gain(self) -> float: ...
    @property
    def reference_filter(self) -> float: ...
    def parameters(self) -> dict[str, float]: ...
    def desired_flow(
        self,
        pressure_ref_up_bar: float,
        pressure_ref_down_bar: float,
        angle_deg: float,
        pressure_up_bar: float,
        pressure_down_bar: float,
        velocity_deg_s: float = 0.0,
        *,
        rate_up_bar_s: float = 0.0,
        rate_down_bar_s: float = 0.0,
    ) -> tuple[float, float]:
        """Mass flows ``(up, down)`` (kg/s)."""
    def step(
        self,
        pressure_ref_up_bar: float,
        pressure_ref_down_bar: float,
        angle_deg: float,
        pressure_up_bar: float,
        pressure_down_bar: float,
        velocity_deg_s: float = 0.0,
    ) -> Actuation: ...
    def reset(self) -> None: ...

@final
class CalibratedTorque:
    """Seed 003's locally calibrated torque model ``Q = A p_down - B p_up + C``
    (degrees, gauge bar; A, B in N m/bar)."""

    @staticmethod
    def fit(
        min_deg: float,
        max_deg: float,
        angle_deg: ArrayLike,
        pressure_up_bar: ArrayLike,
        pressure_down_bar: ArrayLike,
        torque: ArrayLike,
        *,
        points: Literal[5, 9, 13, 17, 25, 33] = 13,
    ) -> CalibratedTorque: ...
    @property
    def points(self) -> int: ...
    @property
    def range_deg(self) -> tuple[float, float]: ...
    def coefficients(self, angle_deg: float) -> tuple[float, float, float]: ...
    def torque(self, angle_deg: ArrayLike, pressure_up_bar: ArrayLike, pressure_down_bar: ArrayLike) -> _FloatArray: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments of the ``fit`` that built this model (docs/architecture.md)."""

@final
class DisturbanceObserver:
    """Seed 003's disturbance torque observer on a Chain (rad, N m)."""

    def __new__(
        cls,
        chain: Chain,
        *,
        gains: ArrayLike | None = None,
        ts: float = 0.0005,
        cutoff_hz: float = 30.0,
        damping: float = 1.0,
        friction: ArrayLike | None = None,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def dof(self) -> int: ...
    @property
    def ts(self) -> float: ...
    @property
    def estimate(self) -> _FloatArray: ...
    @property
    def velocity(self) -> _FloatArray: ...
    def update(self, q: ArrayLike, nominal_torque: ArrayLike) -> _FloatArray: ...
    def tool_force(
        self, q: ArrayLike, link: int = -1, point: ArrayLike | None = None, damping: float = 0.0
    ) -> _FloatArray: ...
    def reset(self) -> None: ...

# --- seed 002 Fig. 3: Caldwell's braided muscle ----------------------------

__all__ += ["CaldwellMuscle"]
__all__ += ["Fault"]

@final
class CaldwellMuscle:
    """Seed 002's braided muscle (Caldwell, Medrano-Cerda & Goodwin 1995,
    eq. 1-10, Table 2): geometry over the interweave angle (deg) and the
    force (gauge bar, N), element-wise."""

    def __new__(cls) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def parameters(self) -> dict[str, float]: ...
    @property
    def neutral_angle_deg(self) -> float: ...
    @property
    def max_volume(self) -> float: ...
    def at_angle(self, angle_deg: ArrayLike) -> dict[str, _FloatArray]:
        """``length``, ``diameter`` (m), ``surface_area`` (m^2), ``volume``
        (m^3), ``normalised_force`` (F / Fmin) and ``contraction`` at the
        interweave angles."""
    def interweave_angle_deg(self, q: ArrayLike) -> _FloatArray: ...
    def signed_force(self, pressure_bar: float, q: ArrayLike) -> _FloatArray: ...
    def force(self, pressure_bar: float, q: ArrayLike) -> _FloatArray: ...

# --- task space (docs/task-space.md) ----------------------------------------

__all__ += ["AdmittanceFilter"]

@final
class AdmittanceFilter:
    """Seed 001 eq. (3) / seed 004 eq. (13) on one task axis:
    ``x / F = 1 / (mass s^2 + damping s + stiffness)`` at ``ts`` (s), exact
    zero-order hold. Force (N) in, position offset (m) out."""

    def __new__(cls, *, ts: float, stiffness: float, damping: float, mass: float = 0.0) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def step(self, force: float) -> float: ...
    def run(self, forces: ArrayLike) -> _FloatArray: ...
    def reset(self) -> None: ...

__all__ += [
    "PidAdmittance",
    "HybridTaskLoop",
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
]

_TaskRow = Literal["vx", "vy", "vz", "wx", "wy", "wz"]

def task_jacobian(
    chain: Chain, q: ArrayLike, *, axes: Sequence[_TaskRow], link: int = -1, point: ArrayLike | None = None
) -> _FloatArray:
    """The task Jacobian ``J_1`` (M, N): rows ``axes`` of the tool point's
    geometric Jacobian, in the order vx, vy, vz, wx, wy, wz (seed 004 II)."""

def null_space_projector(
    chain: Chain, q: ArrayLike, *, axes: Sequence[_TaskRow], link: int = -1, point: ArrayLike | None = None
) -> _FloatArray:
    """Seed 004 eq. (4): ``1 - J_1^T (J_1 J_1^T)^-1 J_1`` (N, N)."""

def augmented_jacobian(
    chain: Chain,
    q: ArrayLike,
    *,
    axes: Sequence[_TaskRow],
    b: ArrayLike | None = None,
    link: int = -1,
    point: ArrayLike | None = None,
) -> _FloatArray:
    """Seed 004 eq. (3)-(4): ``[J_1; (P b)^T]`` (N, N), ``b`` of shape (N - M, N)."""

def joint_torques(
    chain: Chain, q: ArrayLike, wrench: ArrayLike, *, link: int = -1, point: ArrayLike | None = None
) -> _FloatArray:
    """``J^T w`` (N,): joint torques (N m) of the wrench ``[F (N), M (N m)]``
    the environment puts on the tool point (base-frame axes)."""

def two_link_ik(
    chain: Chain,
    target: ArrayLike,
    *,
    point: ArrayLike,
    elbow: Literal["positive", "negative", "nearest"] = "positive",
    current: ArrayLike | None = None,
    link: int = -1,
) -> _FloatArray:
    """Closed-form inverse kinematics of a planar two-link chain (rad, in
    (-pi, pi]); ``elbow="nearest"`` picks the branch nearer ``current``."""

def fuse_wrenches(chain: Chain, q: ArrayLike, readings: ArrayLike, *, sensors: Sequence[dict[str, Any]]) -> _FloatArray:
    """Seed 004 section III: readings (K, 6) of 1 to 4 sensors (``link``,
    ``xyz``, ``rpy``, ``force_weight``, ``moment_weight``, ``transfer``)
    fused into one base-frame wrench (6,)."""

def admittance_tuning(
    rule: Literal["seed004", "reference16", "ziegler_nichols", "cohen_coon"],
    *,
    gain: float,
    time_constant: float,
    damping_ratio: float | None = None,
    dead_time: float | None = None,
) -> dict[str, float]:
    """Seed 004's tuning rules: ``kc``, ``ti``, ``td`` and the admittance
    gains ``proportional``, ``integral``, ``derivative`` (eq. 15-16)."""

def check_theorem1(
    chain: Chain,
    *,
    kp: ArrayLike,
    ki: ArrayLike,
    kd: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike,
    axes: Sequence[_TaskRow],
    samples: int = 5,
    b: ArrayLike | None = None,
    link: int = -1,
    point: ArrayLike | None = None,
    model: Chain | None = None,
) -> dict[str, Any]:
    """Seed 004 Theorem 1 (eq. 21) and Remark 2 on a grid: ``inertia_min``,
    ``inertia_max``, ``plain`` and ``compensated`` (``k_g``, ``beta``,
    ``bounds``, ``margins``, ``holds``, ``hold``, ``smallest``)."""

@final
class PidAdmittance:
    """Seed 004 eq. (14)-(15) on one task axis: force (N) in, reference (m)
    out; gains m/(N s), m/(N s^2), m/N."""

    def __new__(
        cls,
        *,
        ts: float,
        proportional: float,
        integral: float = 0.0,
        derivative: float = 0.0,
        derivative_filter: float = 0.0,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def step(self, force: float) -> float: ...
    def run(self, forces: ArrayLike) -> _FloatArray: ...
    @property
    def position(self) -> float: ...
    def reset(self) -> None: ...

@final
class HybridTaskLoop:
    """Seed 000 eq. (1) on the position axes and a force PI on the
    ``force_axes`` of a torque-driven arm of 2 or 3 joints, split by a
    Raibert-Craig selection (docs/task-space.md)."""

    def __new__(
        cls,
        model: Chain,
        *,
        ts: float,
        point: ArrayLike,
        stiffness: Sequence[float],
        damping: Sequence[float],
        inertia: Sequence[float],
        link: int | None = None,
        axes: Sequence[str] | None = None,
        force_axes: Sequence[str] | None = None,
        force_kp: float = 0.0,
        force_ki: float = 0.0,
        site: int = 0,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def ts(self) -> float: ...
    @property
    def dof(self) -> int: ...
    @property
    def fault(self) -> str | None: ...
    def step(
        self,
        position: ArrayLike,
        angles: ArrayLike,
        *,
        velocity: ArrayLike | None = None,
        force: ArrayLike | None = None,
        wrench: ArrayLike | None = None,
    ) -> list[float]: ...
    def reset(self) -> None: ...
    def task_position(self, q: ArrayLike) -> list[float]: ...

@final
class TaskPath:
    """A task-space path for ``simulate_arm``: positions (m), rates (m/s)
    and forces (N), each ``(n, M)``, one row every ``ts``."""

    def __new__(
        cls, position: ArrayLike, *, ts: float, velocity: ArrayLike | None = None, force: ArrayLike | None = None
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def axes(self) -> int: ...
    def __len__(self) -> int: ...

@final
class PidAdmittanceLoop:
    """Seed 004's loop on a 7-joint arm: three sensors fused, a PID
    admittance per task row (eq. 14-15), the task-space PID (eq. 19, 25)."""

    def __new__(
        cls,
        arm: Arm,
        *,
        admittance: ArrayLike,
        kp: Sequence[float],
        ki: Sequence[float],
        kd: Sequence[float],
        ts: float = 0.001,
        derivative_filter: float = 0.0,
        gravity: bool = True,
        force_weights: Sequence[float] = (1.0, 1.0, 1.0),
        moment_weights: Sequence[float] = (1.0, 0.0, 0.0),
        b: Sequence[float] | None = None,
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    @property
    def ts(self) -> float: ...
    @property
    def fault(self) -> str | None: ...
    def reset(self) -> None: ...
    def fused_wrench(self) -> list[float]: ...

@final
class TaskSpacePid:
    """Seed 004 eq. (17)-(19), (25): ``u = J^T (PID(x_d, x) + added)``, one
    PID per task axis (derivative on the measurement)."""

    def __new__(
        cls, *, ts: float, kp: Sequence[float], ki: Sequence[float], kd: Sequence[float], derivative_filter: float = 0.0
    ) -> Self: ...
    def config(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this object (docs/architecture.md)."""
    def update(
        self, desired: ArrayLike, measured: ArrayLike, jacobian: ArrayLike, added: ArrayLike | None = None
    ) -> _FloatArray: ...
    @property
    def task_command(self) -> _FloatArray: ...
    @property
    def axes(self) -> int: ...
    def reset(self) -> None: ...
