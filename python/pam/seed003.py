"""Seed 003: Kastner, Gattringer, Bremer & Naderer, *Modeling and control of
a seven axes hybrid electric/pneumatic robot arm* (PAMM 2011).

* ``seed003-rig``: section 2's single joint test rig,
  ``J q'' - m g s cos(q - q0) + d q' = Q``, on one reference trajectory
  under (a) PID position control over the pressure loops, (b) plus the
  model-based feed-forward, (c) plus the disturbance observer, and (c)
  with flatness-based pressure control in place of seed 000's PI loops.
* ``seed003-fig2``: Fig. 2, joint 1's nominal torque model, the model
  calibrated on the joint around ``Q1 = 0`` and the true torque over a slow
  left/right movement, with the hysteresis loop.
* ``seed003-iso-path``: section 3 and Fig. 3, an ISO 9283-style path of
  the tool centre point (lines, a rounded rectangle and circles in a plane
  in space, 0.5 m/s peak) on joints 1, 2 and 4, joint references by damped
  least-squares inverse kinematics; the x, y, z tracking errors under
  (a)-(c).
* ``seed003-force``: a known force pushes the tool while the arm holds a
  pose; the observer's sensorless estimate of it, its error and its lag.

The paper prints no numbers for any of these; its findings are qualitative
(feed-forward and observer "clearly improved" the controller; the path
errors are "about 20 times" an industrial robot's). Every dimension, mass
and model error below is our choice (``docs/seed003.md``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from pam import _pam
from pam.plot import save
from pam.run import Run, simulate

FloatArray = NDArray[np.float64]

#: Seed 003's sample time (s).
TS = 0.5e-3

#: The controllers compared, as ``JointLoop`` options: (a) the seed 000
#: cascade (position PID over co-contraction and PI pressure loops), (b)
#: plus the full model-based feed-forward, (c) plus the disturbance
#: observer, and (c) with flatness-based pressure control.
OBSERVER_GAIN = 20.0
CONTROLLERS: dict[str, dict[str, Any]] = {
    "a": {},
    "b": {"feedforward": "full"},
    "c": {"feedforward": "full", "observer_gain": OBSERVER_GAIN},
    "c-flatness": {"feedforward": "full", "observer_gain": OBSERVER_GAIN, "pressure": "flatness"},
}
#: On the 7-axis arm the observer feeds back on the main muscle joints
#: 1, 2, 4 only (``pam_core::presets::seed003::SEED003_OBSERVER_FEEDBACK``:
#: on the wrist's small muscles its feedback limit-cycles, on the motors it
#: chases the gear friction); every joint still estimates.
ARM_OBSERVER = {"observer_feedback": list(_pam.SEED003_OBSERVER_FEEDBACK)}


def arm_controller(key: str) -> dict[str, Any]:
    """``CONTROLLERS[key]`` for the 7-axis arm."""
    options = dict(CONTROLLERS[key])
    if "observer_gain" in options:
        options.update(ARM_OBSERVER)
    return options


LABELS = {
    "a": "(a) PID over the pressure loops",
    "b": "(b) + model-based feed-forward",
    "c": "(c) + disturbance observer",
    "c-flatness": "(c) with flatness-based pressure control",
}


def with_payload(arm: _pam.Arm, mass: float, point: Sequence[float], link: int = -1) -> _pam.Arm:
    """``arm`` carrying a point mass ``mass`` (kg) at ``point`` on ``link``
    (link frame, m): the link's mass, centre of gravity and inertia about
    it (parallel-axis theorem) change; everything else is kept. A payload
    the controller does not know is the model error of these studies."""
    links = arm.chain.parameters()
    body = links[link]
    m0, c0, i0 = body["mass"], np.asarray(body["com"], float), np.asarray(body["inertia"], float)
    p = np.asarray(point, float)
    m = m0 + mass
    c = (m0 * c0 + mass * p) / m

    def shift(mass_: float, r: FloatArray) -> FloatArray:
        return mass_ * (float(r @ r) * np.eye(3) - np.outer(r, r))

    # the inertia about the new centre of gravity: both parts moved there
    inertia = i0 + shift(m0, c0 - c) + shift(mass, p - c)
    links[link] = dict(body, mass=m, com=c, inertia=inertia)
    return _pam.Arm(_pam.Chain(links, gravity=arm.chain.gravity), arm.parameters(), sites=arm.sites)


def rms_and_max(error: FloatArray) -> tuple[FloatArray, FloatArray]:
    """RMS and maximum |error| over the rows (per column)."""
    return np.sqrt(np.mean(error**2, axis=0)), np.max(np.abs(error), axis=0)


# --- seed003-rig -------------------------------------------------------------------------

#: The rig's reference: from horizontal, +30 deg in 0.8 s, then -30 deg in
#: 1.2 s, then back to 0 in 0.8 s (minimum-jerk moves; up to 110 deg/s).
RIG_MOVES = ((0.2, 0.8, 30.0), (1.5, 1.2, -30.0), (3.2, 0.8, 0.0))
RIG_DURATION = 4.5
#: The controller's model is the nominal rig; the plant carries a 0.5 kg
#: payload at the arm's end the controller does not know, so the feed-forward
#: is wrong by its 1.2 N m of gravity and its inertia.
RIG_PAYLOAD_KG = 0.5


@dataclass(frozen=True)
class RigStudy:
    """seed003-rig: one run per controller, same rig and reference."""

    runs: dict[str, Run]

    def errors(self) -> dict[str, FloatArray]:
        """Angle minus reference (deg) per controller."""
        return {k: np.degrees(r["angle"][:, 0] - r["setpoint"][:, 0]) for k, r in self.runs.items()}

    def table(self) -> dict[str, tuple[float, float]]:
        """(RMS, max) tracking error (deg) per controller."""
        out = {}
        for k, e in self.errors().items():
            rms, peak = rms_and_max(e[:, None])
            out[k] = (float(rms[0]), float(peak[0]))
        return out

    def summary(self) -> str:
        t = self.table()
        lines = [f"{LABELS[k]:<42} RMS {rms:6.3f} deg   max {peak:6.3f} deg" for k, (rms, peak) in t.items()]
        a, b, c = t["a"][0], t["b"][0], t["c"][0]
        lines.append(
            f"feed-forward cuts the RMS error {a / b:.1f}-fold, the observer another {b / c:.1f}-fold "
            f"({a / c:.0f}-fold in all); flatness-based pressure control takes (c) from {c:.3f} to "
            f"{t['c-flatness'][0]:.3f} deg RMS"
        )
        lines.append(
            "seed 003 (section 2) reports that feed-forward and observer clearly improved the rig but gives "
            f"no numbers; the simulation agrees in direction (our rig, a {RIG_PAYLOAD_KG:g} kg payload the "
            "controller does not know and the muscles' hysteresis as the model errors)"
        )
        faults = {k: r.fault for k, r in self.runs.items() if r.fault is not None}
        if faults:
            lines.append(f"FAULT: {faults}")
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """Reference and angle (deg), and the tracking error (deg) per
        controller; writes a PNG to ``path`` when given. Returns the figure."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(9.5, 6.8))
        ax_q, ax_e = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [1, 1.4]})
        first = next(iter(self.runs.values()))
        ax_q.plot(first.time, np.degrees(first["setpoint"][:, 0]), "k--", lw=1.2, label="reference")
        for k, run in self.runs.items():
            ax_q.plot(run.time, np.degrees(run["angle"][:, 0]), lw=1.0, label=LABELS[k])
        ax_q.set_ylabel("joint angle (deg)")
        ax_q.set_ylim(-42, 58)
        ax_q.legend(loc="upper right", ncol=2, fontsize=7.5)
        for k, e in self.errors().items():
            ax_e.plot(first.time, e, lw=1.0, label=LABELS[k])
        ax_e.set_ylabel("angle - reference (deg)")
        ax_e.set_xlabel("time (s)")
        for ax in (ax_q, ax_e):
            ax.grid(True, alpha=0.3)
        fig.suptitle(
            f"seed003-rig: single joint J q'' - m g s cos q + d q' = Q, {RIG_PAYLOAD_KG:g} kg unmodelled payload",
            fontsize=10,
        )
        fig.tight_layout()
        return save(fig, path)


def seed003_rig(**_: object) -> RigStudy:
    """Seed 003 section 2: single joint rig, PID / + feed-forward / + observer / flatness.

    The same minimum-jerk moves (+30, -30, 0 deg) under the seed 000
    cascade scaled to the rig, plus the full model-based feed-forward, plus
    the disturbance observer, and the latter with flatness-based pressure
    control; the plant carries a payload the controller's model lacks."""
    model = _pam.Arm.seed003_rig()
    plant = with_payload(model, RIG_PAYLOAD_KG, (0.5, 0.0, 0.0), link=0)
    trajectory = _pam.JointTrajectory([0.0], moves=[(t, d, [q]) for t, d, q in RIG_MOVES])
    runs = {}
    for key, options in CONTROLLERS.items():
        loop = _pam.JointLoop(model, pose_deg=[0.0], gain_factor=1.0, **options)
        runs[key] = simulate(plant, loop, trajectory, duration=RIG_DURATION, title=f"seed003-rig {LABELS[key]}")
    return RigStudy(runs)


# --- seed003-fig2 -----------------------------------------------------------------------

#: Joint 1 (the base's vertical axis: no gravity torque) moves left/right
#: by this amplitude (deg) about the pose, the other joints hold it.
FIG2_POSE_DEG = (0.0, 20.0, 0.0, 35.0, 0.0, 20.0, 0.0)
FIG2_AMPLITUDE_DEG = 30.0
#: Calibration: one slow period (0.1 Hz) per (co-contraction bar, sideways
#: force at the tool N): two co-contractions without load, and 3 bar with
#: the tool pushed either way, so that the pressures vary apart and the
#: torque away from zero, and A, B and C separate. (Unloaded sweeps alone
#: leave the torque near zero whatever the pressures: a fit to them lowers
#: the model's gain until the hysteresis disappears from it.)
FIG2_CALIBRATION = ((2.0, 0.0), (4.0, 0.0), (3.0, 6.0), (3.0, -6.0))
FIG2_CALIBRATION_HZ = 0.1
#: Validation: seed 003's "slow left/right movement", at 3 bar.
FIG2_VALIDATION = (3.0, 0.05)
#: The plant's joint 1 differs from the controller's model: its neutral
#: angle by this much (deg) and its pulley radius by this factor.
FIG2_NEUTRAL_OFFSET_DEG = 2.0
FIG2_LEVER_FACTOR = 1.05
#: The calibrated model's grid (points over the movement's range).
FIG2_POINTS: Final = 13
#: Rows kept: every 10th tick (5 ms).
FIG2_EVERY = 10


def _slow_sweep(frequency_hz: float, periods: int = 1) -> FloatArray:
    """Joint positions (deg) per tick: joint 1 ``A sin(2 pi f t)`` about
    the pose, its amplitude faded in over the first quarter period so that
    the move starts at rest; ``periods`` full periods after the fade."""
    n = int(round((periods + 0.25) / frequency_hz / TS))
    t = np.arange(n) * TS
    fade_time = 0.25 / frequency_hz
    fade = np.clip(t / fade_time, 0.0, 1.0)
    fade = fade * fade * (3.0 - 2.0 * fade)
    q = np.tile(np.asarray(FIG2_POSE_DEG, float), (n, 1))
    q[:, 0] += FIG2_AMPLITUDE_DEG * fade * np.sin(2.0 * np.pi * frequency_hz * t)
    return q


@dataclass(frozen=True)
class Fig2Study:
    """seed003-fig2: joint 1's torque models over a slow left/right move."""

    angle_deg: FloatArray
    """Joint 1's angle (deg) over the validation run."""
    velocity: FloatArray
    """Its velocity (deg/s)."""
    true_torque: FloatArray
    """The torque the plant's muscles give (N m): their forces with the
    hysteresis, through the plant's own lever."""
    nominal: FloatArray
    """The controller's nominal model on the measured pressures (N m)."""
    calibrated: FloatArray
    """The model calibrated on the joint (``pam.CalibratedTorque``) (N m)."""
    runs: dict[str, Run]

    def model_errors(self) -> dict[str, float]:
        """RMS of each model minus the true torque (N m)."""
        return {
            "nominal": float(np.sqrt(np.mean((self.nominal - self.true_torque) ** 2))),
            "calibrated": float(np.sqrt(np.mean((self.calibrated - self.true_torque) ** 2))),
        }

    def loop_heights(self, window_deg: float = 10.0) -> dict[str, float]:
        """Each curve's mean moving right minus mean moving left within
        ``window_deg`` of the pose (N m): the hysteresis loop's height."""
        near = np.abs(self.angle_deg - FIG2_POSE_DEG[0]) < window_deg
        right, left = near & (self.velocity > 1.0), near & (self.velocity < -1.0)
        out = {}
        for name, y in (("true", self.true_torque), ("nominal", self.nominal), ("calibrated", self.calibrated)):
            out[name] = float(y[right].mean() - y[left].mean())
        return out

    def summary(self) -> str:
        e, h = self.model_errors(), self.loop_heights()
        lines = [
            f"validation: +/-{FIG2_AMPLITUDE_DEG:g} deg at {FIG2_VALIDATION[1]:g} Hz, {FIG2_VALIDATION[0]:g} bar "
            f"co-contraction; true torque RMS {np.sqrt(np.mean(self.true_torque**2)):.3f} N m",
            f"nominal model     RMS error {e['nominal']:.3f} N m   loop height {h['nominal']:+.3f} N m",
            f"calibrated model  RMS error {e['calibrated']:.3f} N m   loop height {h['calibrated']:+.3f} N m",
            f"true torque                             loop height {h['true']:+.3f} N m",
            f"calibrating on the joint ({len(FIG2_CALIBRATION)} slow periods: "
            f"{', '.join(f'{b:g} bar {f:+g} N' for b, f in FIG2_CALIBRATION)} sideways at the tool) takes out the plant's "
            f"{FIG2_NEUTRAL_OFFSET_DEG:g} deg neutral-angle and {100 * (FIG2_LEVER_FACTOR - 1):.0f} % lever "
            f"errors ({e['nominal'] / e['calibrated']:.1f}-fold lower RMS); the hysteresis loop stays in both models",
            "DEPARTS from seed 003 Fig. 2, where the loop shows in all three curves, the measured one too: here the "
            "true torque is the muscles' own (hysteresis included), so its loop is only the bearing's viscous "
            "friction, and the models, which read the pressures, carry the hysteresis as their error",
        ]
        faults = {k: r.fault for k, r in self.runs.items() if r.fault is not None}
        if faults:
            lines.append(f"FAULT: {faults}")
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """Torque (N m) against joint 1's angle (deg) for the three curves
        (Fig. 2's layout), and against time; writes a PNG when ``path`` is
        given. Returns the figure."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(10.0, 5.4))
        ax_loop, ax_time = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.2, 1]})
        time = np.arange(len(self.angle_deg)) * TS * FIG2_EVERY
        curves = (
            ("true torque (plant, with hysteresis)", self.true_torque, "k-", 2.0),
            ("nominal model", self.nominal, "C0-", 0.9),
            ("locally calibrated model", self.calibrated, "C1-", 0.9),
        )
        for label, y, style, lw in curves:
            ax_loop.plot(self.angle_deg, y, style, lw=lw, label=label)
            ax_time.plot(time, y, style, lw=lw, label=label)
        ax_loop.set_xlabel("joint 1 angle (deg)")
        ax_loop.set_ylabel("joint 1 torque (N m)")
        ax_loop.set_title("torque over the angle", fontsize=9)
        ax_time.set_xlabel("time (s)")
        ax_time.set_ylabel("joint 1 torque (N m)")
        ax_time.set_title("torque over time", fontsize=9)
        for ax in (ax_loop, ax_time):
            ax.grid(True, alpha=0.3)
        handles, labels = ax_loop.get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
        fig.suptitle(
            f"seed003-fig2: joint 1 torque models, slow left/right move +/-{FIG2_AMPLITUDE_DEG:g} deg at "
            f"{FIG2_VALIDATION[1]:g} Hz (Fig. 2)",
            fontsize=10,
        )
        fig.tight_layout(rect=(0.0, 0.06, 1.0, 1.0))
        return save(fig, path)


def seed003_fig2(**_: object) -> Fig2Study:
    """Seed 003 Fig. 2: joint 1's nominal, calibrated and true torque over a slow left/right move.

    The plant's joint 1 differs from the controller's model (neutral angle,
    lever); slow sweeps at three co-contractions calibrate the local model
    (``pam.CalibratedTorque``), a slower sweep validates it."""
    model = _pam.Arm.seed003()
    params = model.parameters()
    first = dict(params[0])
    first["neutral_angle_deg"] += FIG2_NEUTRAL_OFFSET_DEG
    first["lever_radius"] *= FIG2_LEVER_FACTOR
    plant = _pam.Arm(model.chain, [first, *params[1:]], sites=model.sites)

    def sweep(name: str, mean_bar: float, frequency: float, force: float = 0.0) -> Run:
        q = _slow_sweep(frequency)
        trajectory = _pam.JointTrajectory.sampled(q, ts=TS)
        loop = _pam.JointLoop(model, pose_deg=list(FIG2_POSE_DEG), feedforward="full", co_contraction_bar=mean_bar)
        push = [(0.0, 0, (0.0, force, 0.0, 0.0, 0.0, 0.0))] if force else []
        return simulate(plant, loop, trajectory, duration=len(q) * TS, every=FIG2_EVERY, wrenches=push, title=name)

    runs = {
        f"calibration {b:g} bar {f:+g} N": sweep(f"seed003-fig2 calibration {b:g} bar, {f:+g} N", b, FIG2_CALIBRATION_HZ, f)
        for b, f in FIG2_CALIBRATION
    }
    angle, up, down, torque = (
        np.concatenate([r[key][:, 0] for r in runs.values()])
        for key in ("measured_angle", "pressure_up", "pressure_down", "actuator_torque")
    )
    angle = np.degrees(angle)
    span = FIG2_AMPLITUDE_DEG + 2.0
    calibrated = _pam.CalibratedTorque.fit(
        FIG2_POSE_DEG[0] - span, FIG2_POSE_DEG[0] + span, angle, up / 1e5, down / 1e5, torque, points=FIG2_POINTS
    )
    run = sweep("seed003-fig2 validation", *FIG2_VALIDATION)
    runs["validation"] = run
    q = np.degrees(run["measured_angle"][:, 0])
    p_up, p_down = run["pressure_up"][:, 0] / 1e5, run["pressure_down"][:, 0] / 1e5
    coefficients = np.array([_pam.muscle_torque_coefficients(model, 0, x) for x in q])
    nominal = coefficients[:, 0] * p_down - coefficients[:, 1] * p_up + coefficients[:, 2]
    return Fig2Study(
        angle_deg=q,
        velocity=np.degrees(run["velocity"][:, 0]),
        true_torque=run["actuator_torque"][:, 0],
        nominal=nominal,
        calibrated=np.asarray(calibrated.torque(q, p_up, p_down)),
        runs=runs,
    )


# --- seed003-iso-path --------------------------------------------------------------------

#: The arm's pose at the path's centre (deg): inside every joint's travel.
ISO_POSE_DEG = (0.0, 20.0, 0.0, 35.0, 0.0, 20.0, 0.0)
#: The joints that move (seed 003 section 3: "the three main joints (1, 2
#: and 4)"), as 0-based flags.
ISO_ACTIVE = (True, True, False, True, False, False, False)
#: Peak path speed (m/s, seed 003 section 3).
ISO_SPEED = 0.5
#: Half the side of the path's square (m), the rounded corners' radius (m)
#: and the small circle's radius (m).
ISO_HALF_SIDE = 0.1
ISO_CORNER = 0.03
ISO_SMALL_RADIUS = 0.05
#: The path's plane through the tool at the pose: sideways (y) and a 45 deg
#: diagonal forward-down in the arm's plane, so that x, y and z all move.
ISO_PLANE = (np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, -1.0]) / np.sqrt(2.0))
#: Rest at the start, between segments and at the end (s).
ISO_REST = (0.3, 0.2, 0.5)
#: The unmodelled payload at the flange (kg), 0.1 m out along its axis.
ISO_PAYLOAD_KG = 0.3
ISO_CONTROLLERS = ("a", "b", "c")


def _min_jerk_arc(length: float, speed: float = ISO_SPEED) -> FloatArray:
    """Arc length (m) per tick of a minimum-jerk traverse of ``length`` whose
    peak speed is ``speed`` (the peak of ``10 u^3 - 15 u^4 + 6 u^5`` is
    1.875 times the mean)."""
    duration = 1.875 * length / speed
    u = np.minimum(np.arange(int(np.ceil(duration / TS)) + 1) * TS / duration, 1.0)
    return length * u**3 * (10.0 - 15.0 * u + 6.0 * u**2)


def _line(a: Sequence[float], b: Sequence[float]) -> tuple[float, Callable[[FloatArray], FloatArray]]:
    p, q = np.asarray(a, float), np.asarray(b, float)
    length = float(np.linalg.norm(q - p))
    return length, lambda s: p + (q - p) * (s / length)[:, None]


def _arc(centre: Sequence[float], radius: float, start: float, sweep: float) -> tuple[float, Callable[[FloatArray], FloatArray]]:
    c = np.asarray(centre, float)

    def at(s: FloatArray) -> FloatArray:
        angle = start + np.sign(sweep) * s / radius
        return c + radius * np.stack([np.cos(angle), np.sin(angle)], axis=1)

    return abs(sweep) * radius, at


def _chain(pieces: Sequence[tuple[float, Callable[[FloatArray], FloatArray]]]) -> tuple[float, Callable[[FloatArray], FloatArray]]:
    """Pieces joined end to end, parametrised by the total arc length."""
    lengths = np.array([p[0] for p in pieces])
    ends = np.cumsum(lengths)

    def at(s: FloatArray) -> FloatArray:
        out = np.empty((len(s), 2))
        which = np.minimum(np.searchsorted(ends, s, side="left"), len(pieces) - 1)
        for i, (_, f) in enumerate(pieces):
            mask = which == i
            if np.any(mask):
                out[mask] = f(s[mask] - (ends[i] - lengths[i]))
        return out

    return float(ends[-1]), at


def iso_path_plane() -> FloatArray:
    """The path in its plane's coordinates (m) per tick, shape ``(n, 2)``:
    from the centre out to the square's right edge, once round the square
    with rounded corners, in to the small circle and once round it, out to
    the big circle (the square's inscribed one) and once round it, back to
    the centre. Each segment is a minimum-jerk traverse of its arc length
    at 0.5 m/s peak, at rest between segments: ISO 9283's path test
    elements (lines, corners, circles), not its exact figure."""
    h, r = ISO_HALF_SIDE, ISO_CORNER
    quarter = np.pi / 2
    square = _chain(
        [
            _line((h, 0), (h, h - r)),
            _arc((h - r, h - r), r, 0.0, quarter),
            _line((h - r, h), (-h + r, h)),
            _arc((-h + r, h - r), r, quarter, quarter),
            _line((-h, h - r), (-h, -h + r)),
            _arc((-h + r, -h + r), r, 2 * quarter, quarter),
            _line((-h + r, -h), (h - r, -h)),
            _arc((h - r, -h + r), r, 3 * quarter, quarter),
            _line((h, -h + r), (h, 0)),
        ]
    )
    small = ISO_SMALL_RADIUS
    segments = [
        _line((0, 0), (h, 0)),
        square,
        _line((h, 0), (small, 0)),
        _arc((0, 0), small, 0.0, 2 * np.pi),
        _line((small, 0), (h, 0)),
        _arc((0, 0), h, 0.0, 2 * np.pi),
        _line((h, 0), (0, 0)),
    ]
    first, between, last = ISO_REST
    parts = [np.zeros((int(round(first / TS)), 2))]
    for length, at in segments:
        points = at(_min_jerk_arc(length))
        parts += [points, np.repeat(points[-1:], int(round(between / TS)), axis=0)]
    parts.append(np.repeat(parts[-1][-1:], int(round(last / TS)), axis=0))
    return np.concatenate(parts)


def iso_path(arm: _pam.Arm) -> tuple[FloatArray, FloatArray]:
    """The tool centre point's path (m, base frame) per tick, ``(n, 3)``,
    and the joint references (rad) ``(n, 7)`` by damped least squares on
    joints 1, 2, 4 (each tick starting from the last). The tool centre
    point is the arm's force site 0."""
    link, tool = arm.sites[0]
    centre = arm.chain.point_position(np.radians(ISO_POSE_DEG), link, tool)
    plane = iso_path_plane()
    u, v = ISO_PLANE
    path = centre + plane[:, :1] * u + plane[:, 1:] * v
    q = arm.chain.inverse_kinematics(path, np.radians(ISO_POSE_DEG), link, tool, active=list(ISO_ACTIVE))
    return path, np.asarray(q)


@dataclass(frozen=True)
class IsoPathStudy:
    """seed003-iso-path: the path, and one run per controller."""

    path: FloatArray
    """Desired tool centre point (m) per tick, ``(n, 3)``."""
    tool: dict[str, FloatArray]
    """Actual tool centre point (m) per tick, per controller."""
    runs: dict[str, Run]

    def errors_mm(self) -> dict[str, FloatArray]:
        """Actual minus desired tool position (mm), ``(n, 3)``, per controller."""
        return {k: (x - self.path[: len(x)]) * 1e3 for k, x in self.tool.items()}

    def table(self) -> dict[str, tuple[FloatArray, FloatArray]]:
        """(RMS, max) error (mm) in x, y, z per controller."""
        return {k: rms_and_max(e) for k, e in self.errors_mm().items()}

    def summary(self) -> str:
        speed = np.linalg.norm(np.gradient(self.path, TS, axis=0), axis=1).max()
        lines = [
            f"path {len(self.path) * TS:.1f} s, peak speed {speed:.3f} m/s, a {ISO_PAYLOAD_KG:g} kg payload the "
            "controller does not know"
        ]
        for k, (rms, peak) in self.table().items():
            lines.append(
                f"{LABELS[k]:<34} RMS x/y/z {rms[0]:5.2f} {rms[1]:5.2f} {rms[2]:5.2f} mm   "
                f"max {peak[0]:5.1f} {peak[1]:5.1f} {peak[2]:5.1f} mm"
            )
        t = self.table()
        norm = {k: float(np.sqrt(np.sum(rms**2))) for k, (rms, _) in t.items()}
        lines.append(
            f"RMS error norm {norm['a']:.1f} -> {norm['b']:.1f} -> {norm['c']:.1f} mm: the feed-forward "
            "mostly helps joint 1 (y); the observer, which also takes out the muscles' hysteresis and the "
            "payload, helps every axis"
        )
        lines.append(
            "seed 003 Fig. 3 shows errors 'about 20 times' those of an industrial robot (Staubli RX130L) and prints "
            "no numbers, so the simulated millimetres cannot be compared; our arm and path are our choices "
            "(docs/seed003.md)"
        )
        faults = {k: r.fault for k, r in self.runs.items() if r.fault is not None}
        if faults:
            lines.append(f"FAULT: {faults}")
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """The path in its plane, and the x, y, z errors (mm) per
        controller (Fig. 3's layout); writes a PNG when ``path`` is given.
        Returns the figure."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(10.0, 8.2))
        grid = fig.add_gridspec(3, 2, width_ratios=[1, 2.3])
        ax_path = fig.add_subplot(grid[:, 0])
        u, v = ISO_PLANE
        centre = self.path[0]
        plane = np.stack([(self.path - centre) @ u, (self.path - centre) @ v], axis=1) * 1e3
        ax_path.plot(plane[:, 0], plane[:, 1], "k-", lw=1.0, label="desired")
        for k, x in self.tool.items():
            actual = np.stack([(x - centre) @ u, (x - centre) @ v], axis=1) * 1e3
            ax_path.plot(actual[:, 0], actual[:, 1], lw=0.8, label=LABELS[k])
        ax_path.set_aspect("equal")
        ax_path.set_xlabel("sideways, y (mm)")
        ax_path.set_ylabel("diagonal forward-down (mm)")
        ax_path.set_title("path in its plane", fontsize=9)
        ax_path.grid(True, alpha=0.3)
        errors = self.errors_mm()
        time = np.arange(len(self.path)) * TS
        for axis, name in enumerate("xyz"):
            ax = fig.add_subplot(grid[axis, 1])
            for k, e in errors.items():
                ax.plot(time[: len(e)], e[:, axis], lw=0.8, label=LABELS[k])
            ax.set_ylabel(f"{name} error (mm)")
            ax.grid(True, alpha=0.3)
            if axis == 2:
                ax.set_xlabel("time (s)")
        fig.suptitle(
            "seed003-iso-path: tool centre point on an ISO 9283-style path, joints 1, 2, 4, 0.5 m/s peak (Fig. 3)",
            fontsize=10,
        )
        handles, labels = ax_path.get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
        fig.tight_layout(rect=(0.0, 0.04, 1.0, 1.0))
        return save(fig, path)


def seed003_iso_path(**_: object) -> IsoPathStudy:
    """Seed 003 section 3, Fig. 3: ISO 9283-style TCP path on joints 1, 2, 4; x/y/z errors.

    Lines, a rounded square and two circles in a plane in space at up to
    0.5 m/s, joint references by damped least-squares inverse kinematics,
    control at 0.5 ms under (a) the cascade, (b) plus feed-forward, (c) plus
    the disturbance observer; the arm carries an unmodelled 0.3 kg payload."""
    model = _pam.Arm.seed003()
    plant = with_payload(model, ISO_PAYLOAD_KG, (0.0, 0.0, 0.1))
    link, tool = model.sites[0]
    path, q = iso_path(model)
    trajectory = _pam.JointTrajectory.sampled(np.degrees(q), ts=TS)
    runs, actual = {}, {}
    for key in ISO_CONTROLLERS:
        loop = _pam.JointLoop(model, pose_deg=list(ISO_POSE_DEG), **arm_controller(key))
        run = simulate(plant, loop, trajectory, duration=len(path) * TS, title=f"seed003-iso-path {LABELS[key]}")
        runs[key] = run
        actual[key] = np.asarray(model.chain.point_position(run["angle"], link, tool))
    return IsoPathStudy(path, actual, runs)


# --- seed003-force -----------------------------------------------------------------------

#: The pose held (deg) and the pushes: (start s, end s, force N in the
#: base frame) at the tool.
FORCE_POSE_DEG = ISO_POSE_DEG
FORCE_PUSHES = ((1.0, 3.0, (0.0, 0.0, -8.0)), (4.0, 6.0, (6.0, 4.0, 0.0)))
FORCE_DURATION = 7.5
#: The window at the end of each push over which its error is taken (s).
FORCE_WINDOW = 0.5


@dataclass(frozen=True)
class ForceStudy:
    """seed003-force: the arm holding a pose with the observer on, pushed
    at the tool, with and without the muscles' hysteresis."""

    runs: dict[str, Run]
    """``"hysteresis"`` (the arm as it is) and ``"no hysteresis"``."""

    def applied(self, run: Run) -> FloatArray:
        """The force applied at the tool (N) per tick, ``(n, 3)``."""
        f = np.zeros((len(run.time), 3))
        for start, end, force in FORCE_PUSHES:
            f[(run.time >= start) & (run.time < end)] = force
        return f

    def push_metrics(self, run: Run) -> list[tuple[float, float]]:
        """Per push: (error of the estimate's mean over the push's last 0.5
        s (N, norm), lag until the estimate covers 63 % of the push along its
        direction (s))."""
        estimate = run["tool_force_estimate"]
        out = []
        for start, end, force in FORCE_PUSHES:
            f = np.asarray(force, float)
            late = (run.time >= end - FORCE_WINDOW) & (run.time < end)
            error = float(np.linalg.norm(estimate[late].mean(axis=0) - f))
            during = np.flatnonzero(run.time >= start)
            along = estimate[during] @ (f / np.linalg.norm(f))
            reached = np.flatnonzero(along >= 0.63 * np.linalg.norm(f))
            lag = float(run.time[during[reached[0]]] - start) if len(reached) else float("nan")
            out.append((error, lag))
        return out

    def summary(self) -> str:
        lines = []
        for name, run in self.runs.items():
            parts = []
            for (start, _, force), (error, lag) in zip(FORCE_PUSHES, self.push_metrics(run)):
                parts.append(f"{np.linalg.norm(force):.0f} N push at {start:g} s: error {error:.2f} N, lag {lag * 1e3:.0f} ms")
            deflection = np.abs(np.degrees(run["angle"]) - np.asarray(FORCE_POSE_DEG)).max(axis=0)
            worst = int(np.argmax(deflection))
            parts.append(f"largest deflection joint {worst + 1}, {deflection[worst]:.1f} deg")
            lines.append(f"{name:>13}: " + "; ".join(parts))
        lines.append(
            f"the estimate follows each push at the observer's rate (K_O = {OBSERVER_GAIN:g}/s, 63 % in about "
            f"{1e3 / OBSERVER_GAIN:.0f} ms plus the encoder filters' lag); its error is the muscles' hysteresis "
            "torque, which the nominal torque model leaves out (seed 003 Fig. 2: 'not yet accounted for')"
        )
        lines.append(
            "without hysteresis the wrist (joint 6, gains scaled to its small inertia, no observer feedback) swings "
            "under the pushes: the estimate stays right because the observer models the motion, but the hold is soft"
        )
        lines.append("seed 003 discusses sensorless force estimation without results: no number to compare")
        faults = {k: r.fault for k, r in self.runs.items() if r.fault is not None}
        if faults:
            lines.append(f"FAULT: {faults}")
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """Applied force and estimate (N) per axis, with and without
        hysteresis; writes a PNG when ``path`` is given. Returns the figure."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(9.5, 6.6))
        axes = fig.subplots(3, 1, sharex=True)
        for axis, (ax, name) in enumerate(zip(axes, "xyz")):
            first = next(iter(self.runs.values()))
            ax.plot(first.time, self.applied(first)[:, axis], "k-", lw=1.6, label="applied")
            for key, run in self.runs.items():
                ax.plot(run.time, run["tool_force_estimate"][:, axis], lw=1.0, label=f"estimate, {key}")
            ax.set_ylabel(f"force {name} (N)")
            ax.set_ylim(-12, 12)
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("time (s)")
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
        fig.suptitle(
            "seed003-force: sensorless tool force from the disturbance observer, 7-axis arm holding a pose",
            fontsize=10,
        )
        fig.tight_layout(rect=(0.0, 0.04, 1.0, 1.0))
        return save(fig, path)


def seed003_force(**_: object) -> ForceStudy:
    """Seed 003: sensorless tool force from the disturbance observer during a hold.

    The arm holds a pose under (c); an 8 N downward push, then a 7 N
    sideways one, act at the tool; the observer's estimate read through the
    Jacobian, with the muscles' hysteresis on and off."""
    arm = _pam.Arm.seed003()
    params = arm.parameters()
    smooth = [dict(p, hysteresis=False) if p["kind"] == "muscle" else p for p in params]
    smooth = [{k: v for k, v in p.items() if k != "hysteresis_band_n"} for p in smooth]
    arms = {"hysteresis": arm, "no hysteresis": _pam.Arm(arm.chain, smooth, sites=arm.sites)}
    wrenches = []
    for start, end, force in FORCE_PUSHES:
        wrenches += [(start, 0, (*force, 0.0, 0.0, 0.0)), (end, 0, (0.0,) * 6)]
    trajectory = _pam.JointTrajectory(list(FORCE_POSE_DEG))
    runs = {}
    for name, plant in arms.items():
        loop = _pam.JointLoop(plant, pose_deg=list(FORCE_POSE_DEG), **arm_controller("c"))
        runs[name] = simulate(
            plant, loop, trajectory, duration=FORCE_DURATION, wrenches=wrenches, title=f"seed003-force, {name}"
        )
    return ForceStudy(runs)


#: Scenario name -> function, merged into ``pam.scenarios.SCENARIOS``.
STUDIES: dict[str, Callable[..., Any]] = {
    "seed003-rig": seed003_rig,
    "seed003-fig2": seed003_fig2,
    "seed003-iso-path": seed003_iso_path,
    "seed003-force": seed003_force,
}
