"""A simulated run: the kernel's SI signals plus metrics and plots in the
units control engineers read (degrees, bar)."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pam import _pam
from pam.progress import Progress

FloatArray = NDArray[np.float64]

PA_PER_BAR = 1e5

#: The unit of every signal a run records (the kernel's SI; gauge Pa).
UNITS: dict[str, str] = {
    "time": "s", "fault_code": "1",
    "angle": "rad", "measured_angle": "rad", "setpoint": "rad",
    "velocity": "rad/s", "setpoint_velocity": "rad/s",
    "pressure_up": "Pa", "pressure_down": "Pa", "pressure_ref_up": "Pa", "pressure_ref_down": "Pa",
    "valve_up": "V", "valve_down": "V",
    "contact": "1", "contact_force": "N", "force_estimate": "N", "force_reference": "N",
    "tool_force_estimate": "N",
    "muscle_torque": "N m", "torque_pressure": "N m", "torque_newton": "N m", "torque_estimate": "N m",
    "actuator_torque": "N m", "feedforward_torque": "N m", "disturbance_torque": "N m",
    "motor_torque_command": "N m",
    "contact_wrench": "N, N m",
}
#: ``Run.save``'s file format: its name and version in the file's metadata.
RUN_FORMAT = ("pam-run", 1)
#: The fault codes of the ``fault_code`` signal (0: none; the C ABI's numbers).
FAULT_CODES = {
    1: "non_finite_measurement", 2: "non_finite_setpoint", 3: "non_finite_command",
    4: "measurement_out_of_range", 5: "angle_jump", 6: "frozen_sensor",
}
#: A bar's total is the run's ticks; a duration the kernel will refuse
#: (non-finite, beyond its tick bound) gets an empty bar instead.
MAX_PROGRESS_TOTAL = 2**53
#: Runs longer than this many ticks show a progress bar by default.
PROGRESS_TICKS = 200_000


@dataclass(frozen=True)
class Injection:
    """A fault as a run injected it: on the first tick at or after
    ``fault.at`` (``start``, s) until the first tick at or after
    ``fault.until`` (``end``, s; None: to the end of the run)."""

    fault: _pam.Fault
    start: float
    end: float | None


@dataclass(frozen=True)
class FaultEvent:
    """What the loop did about one injected fault."""

    injection: Injection
    detected: float | None
    """Time (s) of the first tick from the injection on at which the loop
    held a latched fault (possibly after the fault ended: a stale angle
    is caught by the jump when the reading comes back); None if it never
    did before the next reset (``reset_at``) or the end of the run."""
    latency_ticks: int | None
    """Ticks from the injection to the detection (0: on the injection's tick)."""
    code: str | None
    """The latched fault (``loop.fault``'s spelling)."""


@dataclass(frozen=True)
class StepMetrics:
    """Step-response figures, in degrees and seconds."""

    rise_time: float
    """10 % to 90 % of the set-point change (s); nan if never reached."""
    overshoot: float
    """Peak excursion beyond the final set-point, in the step's direction (deg, >= 0)."""
    steady_state_error: float
    """|mean angle over the final window - final set-point| (deg)."""
    settling_time: float
    """Time after the set-point starts moving until the angle stays within the band (s)."""

    def summary(self) -> str:
        return (
            f"rise time {self.rise_time * 1e3:.0f} ms, overshoot {self.overshoot:.3f} deg, "
            f"steady-state error {self.steady_state_error:.4f} deg, "
            f"settling time {self.settling_time * 1e3:.0f} ms"
        )


@dataclass(frozen=True)
class Run:
    """Signals of one closed-loop simulation.

    ``run["angle"]`` gives the kernel's SI array (rad); the properties give
    the same signals in degrees and bar.
    """

    signals: dict[str, FloatArray]
    fault: str | None
    title: str = "pam run"
    extras: dict[str, Any] = field(default_factory=dict)
    """Scalar results of the loop, e.g. a CalibrationLoop's
    ``tip_mass_estimate`` (kg, None if it saw too few rest samples) and
    ``calibration_samples``."""
    injected: tuple[Injection, ...] = ()
    """The faults injected (``simulate(..., faults=...)``), in order."""
    resets: tuple[float, ...] = ()
    """Times (s) at which the loop was reset (``reset_at``)."""

    def fault_events(self) -> list[FaultEvent]:
        """Per injected fault, when the loop latched a fault (from the
        ``fault_code`` signal) and the latency in ticks. A fault latched
        before the injection counts only if it was still held then."""
        code, t = self.signals["fault_code"], self.time
        events = []
        for inj in self.injected:
            first = int(np.searchsorted(t, inj.start - 1e-9))
            stops = [r for r in self.resets if r > inj.start]
            last = len(t) if not stops else int(np.searchsorted(t, min(stops) - 1e-9))
            held = np.flatnonzero(code[first:last] != 0)
            if held.size:
                k = first + int(held[0])
                events.append(FaultEvent(inj, float(t[k]), k - first, FAULT_CODES[int(code[k])]))
            else:
                events.append(FaultEvent(inj, None, None, None))
        return events

    def __getitem__(self, name: str) -> FloatArray:
        return self.signals[name]

    def save(self, path: str | Path) -> Path:
        """Writes the run to ``path`` (``.npz`` appended if missing): a
        numpy ``.npz`` archive holding one array per signal under its name
        (SI, as ``run[name]``) and ``__meta__``, a JSON string with the
        format's name and version, the title, the fault, the extras (which
        must be JSON numbers, strings, booleans or None) and the units.
        ``pam.load_run`` reads it back. Returns the path written. The
        injected faults and the reset times go into ``__meta__`` too
        (``injected``, ``resets``)."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        meta = {
            "format": RUN_FORMAT[0],
            "version": RUN_FORMAT[1],
            "title": self.title,
            "fault": self.fault,
            "extras": self.extras,
            "units": {k: UNITS.get(k, "") for k in self.signals},
            "injected": [
                {"target": i.fault.target, "kind": i.fault.kind, "at": i.fault.at, "until": i.fault.until,
                 "value": i.fault.value, "start": i.start, "end": i.end}
                for i in self.injected
            ],
            "resets": list(self.resets),
        }
        try:
            text = json.dumps(meta, allow_nan=True)
        except TypeError as e:
            raise _pam.PamError(f"`extras` must hold JSON values to be saved ({e})") from e
        arrays: dict[str, Any] = {"__meta__": np.array(text), **self.signals}
        np.savez_compressed(path, **arrays)
        return path

    def to_pandas(self) -> Any:
        """The signals as a ``pandas.DataFrame`` indexed by time (s), one
        column per signal named with its unit (``"angle [rad]"``), a
        per-joint signal one column per joint (``"angle[2] [rad]"``).
        Needs pandas (not a dependency of pam)."""
        try:
            import pandas as pd  # type: ignore[import-untyped]
        except ImportError as e:
            raise ImportError("Run.to_pandas needs pandas: pip install pandas") from e
        columns: dict[str, FloatArray] = {}
        for name, values in self.signals.items():
            if name == "time":
                continue
            unit = UNITS.get(name, "")
            if values.ndim == 1:
                columns[f"{name} [{unit}]"] = values
            else:
                for j in range(values.shape[1]):
                    columns[f"{name}[{j}] [{unit}]"] = values[:, j]
        return pd.DataFrame(columns, index=pd.Index(self.time, name="time [s]"))

    def keys(self) -> list[str]:
        return list(self.signals)

    @property
    def time(self) -> FloatArray:
        return self.signals["time"]

    @property
    def angle_deg(self) -> FloatArray:
        return np.degrees(self.signals["angle"])

    @property
    def setpoint_deg(self) -> FloatArray:
        return np.degrees(self.signals["setpoint"])

    @property
    def pressure_up_bar(self) -> FloatArray:
        return self.signals["pressure_up"] / PA_PER_BAR

    @property
    def pressure_down_bar(self) -> FloatArray:
        return self.signals["pressure_down"] / PA_PER_BAR

    @property
    def pressure_ref_up_bar(self) -> FloatArray:
        return self.signals["pressure_ref_up"] / PA_PER_BAR

    @property
    def pressure_ref_down_bar(self) -> FloatArray:
        return self.signals["pressure_ref_down"] / PA_PER_BAR

    def steps(self) -> list[tuple[int, int]]:
        """The set-point's moves as ``(first, last)`` sample indices: each
        run of samples over which it keeps changing in one direction (a
        step, or a slope-limited ramp). A move whose ``last`` is the run's
        last sample may be unfinished."""
        r = self.setpoint_deg
        change = np.sign(np.diff(r))
        moves: list[tuple[int, int]] = []
        for k in np.flatnonzero(change):
            if moves and moves[-1][1] == k and change[k] == change[k - 1]:
                moves[-1] = (moves[-1][0], int(k) + 1)
            else:
                moves.append((int(k) + 1, int(k) + 1))
        return moves

    def step_metrics(self, band_deg: float = 0.2, final_window: float = 0.5, *, step: int = 0) -> StepMetrics:
        """Rise time, overshoot, steady-state error and settling time of
        move ``step`` of the set-point (0 the first, -1 the last; see
        ``steps``), measured from its start to the next move's start (or
        the run's end) against the value the move ends at. Raises
        ``ValueError`` for a set-point that never changes, a ``step`` it
        does not have, or a move still under way at the run's end."""
        t, y, r = self.time, self.angle_deg, self.setpoint_deg
        moves = self.steps()
        if not moves:
            raise ValueError("step_metrics needs a set-point that changes")
        if not -len(moves) <= step < len(moves):
            raise ValueError(f"step {step} does not exist: the set-point makes {len(moves)} moves")
        first, last = moves[step]
        if last == len(r) - 1:
            raise ValueError(
                f"step {step} of the set-point (from {r[first - 1]:g} deg at {t[first]:g} s) is still "
                f"moving when the run ends (at {r[last]:g} deg): run longer"
            )
        follows = [m[0] for m in moves if m[0] > last]
        end = follows[0] if follows else len(r)
        t, y = t[:end], y[:end]
        start, target = float(r[first - 1]), float(r[last])
        change = target - start
        sign = np.sign(change)
        t0 = float(t[first])
        progress = (y - start) / change

        def first_time(level: float) -> float:
            idx = np.flatnonzero((t >= t0) & (progress >= level))
            return float(t[idx[0]]) if idx.size else float("nan")

        rise = first_time(0.9) - first_time(0.1)
        after = t >= t0
        overshoot = max(0.0, float(np.max(sign * (y[after] - target))))
        window = t >= t[-1] - final_window
        sse = abs(float(np.mean(y[window])) - target)
        outside = np.flatnonzero(after & (np.abs(y - target) > band_deg))
        settle = float(t[outside[-1]] - t0) if outside.size else 0.0
        return StepMetrics(rise, overshoot, sse, settle)

    @property
    def joints(self) -> int:
        """Number of joints: 1 for the rig, N for an arm."""
        angle = self.signals["angle"]
        return 1 if angle.ndim == 1 else int(angle.shape[1])

    def summary(self) -> str:
        """One line of step-response figures for the rig, of the largest
        joint errors for an arm (or the fault)."""
        if self.fault is not None:
            return f"FAULT: the loop latched {self.fault}"
        if self.signals["angle"].ndim == 2:
            err = np.max(np.abs(self.angle_deg - self.setpoint_deg), axis=0)
            return "largest |error| per joint (deg): " + ", ".join(f"{e:.3f}" for e in err)
        r = self.setpoint_deg
        parts = []
        for i, (first, last) in enumerate(self.steps()):
            label = f"move {i + 1} ({r[first - 1]:g} -> {r[last]:g} deg)"
            if last == len(r) - 1:
                parts.append(f"{label}: still under way at the end of the run")
            else:
                parts.append(f"{label}: {self.step_metrics(step=i).summary()}")
        if not parts:
            return f"set-point holds {r[0]:g} deg; largest |error| {np.max(np.abs(self.angle_deg - r)):.3f} deg"
        return "; ".join(parts)

    def plot(self, path: str | Path | None = None) -> Any:
        """Angle against set-point, pressures against references, valve
        commands (for an arm: joint errors, muscle pressures, motor torque
        commands); writes a PNG to ``path`` when given. Returns the figure."""
        from pam.plot import plot_arm_run, plot_run

        if self.signals["angle"].ndim == 2:
            return plot_arm_run(self, path)
        return plot_run(self, path)


def simulate(
    plant: _pam.Rig | _pam.Arm,
    loop: _pam.CascadeLoop | _pam.HybridLoop | _pam.ImpedanceLoop | _pam.CalibrationLoop | _pam.JointLoop
    | _pam.HybridTaskLoop,
    setpoint: _pam.Setpoint | _pam.JointTrajectory | _pam.TaskPath,
    *,
    duration: float,
    title: str = "pam run",
    faults: Sequence[_pam.Fault] = (),
    reset_at: Sequence[float] = (),
    progress: bool | None = None,
    **options: Any,
) -> Run:
    """Runs ``loop`` against ``plant`` from rest at equilibrium at the
    set-point's initial angle (or ``initial_angle_deg`` / ``initial_deg``).
    The kernel runs with the GIL released. ``options`` go to the kernel:
    for the rig ``plant_dt``, ``tolerance``, ``every``, ``columns``,
    ``initial_angle_deg``, ``encoder_pulses_per_turn``,
    ``pressure_noise_bar``, ``seed``; for an
    arm (a ``pam.Arm`` under a ``pam.JointLoop`` along a
    ``pam.JointTrajectory``, or under a ``pam.HybridTaskLoop`` along a
    ``pam.TaskPath`` from ``initial_deg``) ``plant_dt``, ``every``, ``cold_start``,
    ``initial_deg``, ``mean_pressure_bar``, ``encoder_bits``,
    ``pressure_noise_bar``, ``wrench_noise``, ``seed``, ``wrenches``
    (``(time s, site, (fx, fy, fz, mx, my, mz))`` pushes on the arm). An
    arm's signals are ``(rows, N)``, the tool force estimate ``(rows,
    3)``.

    The rig is integrated by error-controlled Dormand-Prince 5(4), each
    step's local error within ``tolerance`` (default 1e-10; absolute below
    magnitude 1, relative above, in SI), no step across a control tick,
    the valve spools in closed form, each step ending where the arm turns
    round (so that the muscle hysteresis sees every extremum of the
    angle), where a hysteresis element breaks away and where a spool
    crosses its closed position (kinks the error estimate does not see),
    and none longer than ``plant_dt`` if given. ``plant_dt`` without ``tolerance`` integrates
    by classical RK4 at that fixed step, as ``plant_dt=1e-4`` did by
    default before (docs/performance-sim.md). An arm is integrated by RK4
    at ``plant_dt`` (default 1e-4 s). For long runs ``every=k`` keeps every
    k-th tick and ``columns=[...]`` only the signals named (``time`` is
    always kept); the kept values are those of the full run (a decimated
    run's ``fault_events`` count latencies in kept rows, and need
    ``fault_code``).

    ``faults`` (``pam.Fault``; on an arm each names its ``joint``, and
    only sensors fail) are injected on schedule and at each time of
    ``reset_at`` (s) the loop is reset and restarted bumplessly
    (docs/safety.md, "Fault injection"); ``run.fault_code``
    records the latched fault tick by tick, ``run.fault_events()`` the
    detection latencies. ``progress``: a bar on stderr while the run goes
    (tqdm's if installed); None shows it for runs of more than
    ``PROGRESS_TICKS`` ticks, True always, False never. Ctrl-C stops a run
    with ``KeyboardInterrupt``."""
    ticks = duration / loop.ts if isinstance(duration, (int, float)) else 0.0
    show = progress if progress is not None else ticks > PROGRESS_TICKS
    total = int(ticks) if math.isfinite(ticks) and 0 <= ticks < MAX_PROGRESS_TOTAL else 0
    with Progress(total, title, show, unit="tick") as bar:
        callback = bar if show else None
        if isinstance(plant, _pam.Arm):
            # the kernel names a loop or set-point an arm cannot run
            raw = _pam.simulate_arm(
                plant, loop, setpoint, duration=duration, faults=list(faults), reset_at=list(reset_at),
                progress=callback, **options,
            )
        else:
            raw = _pam.simulate(
                plant, loop, setpoint, duration=duration, faults=list(faults),  # type: ignore[arg-type]
                reset_at=list(reset_at), progress=callback, **options,
            )
    fault = raw.pop("fault")
    windows = raw.pop("fault_windows", [])
    resets = tuple(raw.pop("reset_times", []))
    extras: dict[str, Any] = {key: raw.pop(key) for key in ("tip_mass_estimate", "calibration_samples") if key in raw}
    injected = tuple(Injection(f, start, end) for f, (start, end) in zip(faults, windows))
    return Run(signals=raw, fault=fault, title=title, extras=extras, injected=injected, resets=resets)



def load_run(path: str | Path) -> Run:
    """A run written by ``Run.save``. Raises ``PamError`` naming ``path``
    for a file that is not one."""
    with np.load(Path(path), allow_pickle=False) as data:
        if "__meta__" not in data.files:
            raise _pam.PamError(f"`path` {path} is not a saved pam run (no __meta__)")
        meta = json.loads(str(data["__meta__"]))
        if (meta.get("format"), meta.get("version")) != RUN_FORMAT:
            raise _pam.PamError(f"`path` {path} holds {meta.get('format')} version {meta.get('version')}, not {RUN_FORMAT}")
        signals = {k: data[k] for k in data.files if k != "__meta__"}
    injected = tuple(
        Injection(_pam.Fault(i["target"], i["kind"], at=i["at"], until=i["until"], value=i["value"]), i["start"], i["end"])
        for i in meta.get("injected", [])
    )
    return Run(signals, meta["fault"], meta["title"], meta["extras"], injected, tuple(meta.get("resets", [])))
