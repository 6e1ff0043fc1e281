"""Seed 001 (Richardson, Brown, Bhakta & Levesley, *Impedance control for a
pneumatic robot-based around pole-placement joint space controllers*) on
the simulated two-joint robot (``Arm.seed001()``, docs/arm.md "Seed 001's
robot"): each joint identified as in section 4 and given the 0.3 +/- 0.05i
pole placement with the 6 Hz demand filter; Fig. 8-9's extend-and-retract
path through the inverse kinematics; Fig. 11-15's impedance tests 1-5 with
and without the force feed-forward (docs/task-space.md).

Coordinates: the paper's x-y plane is the chain's x-z plane. The paper's
``y`` (the extension, 0.62 -> 0.70 m) is our ``x``; its ``x`` is our ``z``
(the hand 0.27 m below joint 2)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pam import _pam, seed001
from pam.plot import save

FloatArray = NDArray[np.float64]

#: Fig. 8: the hand's reach (our x, m) retracted and extended, and its height (our z, m).
RETRACTED_M = 0.62
EXTENDED_M = 0.70
HEIGHT_M = -0.27
#: The move: extended at its mid-point, back at its end (s; Fig. 11-15's 30 s).
MOVE_S = 30.0
#: Potentiometer noise (rad), as on the single joint.
NOISE_STD = seed001.NOISE_STD
#: The pose about which each joint is identified: the path's middle (m).
IDENTIFY_AT_M = 0.66
#: Tests 1-5 of section 6: (K N/m, C N s/m, force amplitude N).
TESTS: tuple[tuple[float, float, float], ...] = (
    (50.0, 50.0, 8.0),
    (170.0, 50.0, 8.0),
    (50.0, 170.0, 8.0),
    (250.0, 250.0, 15.0),
    (130.0, 130.0, 12.0),
)
#: Joint 2's pole pair real part (each +/- 0.05i): seed 001's 0.3 makes its
#: valve chatter between the +/-1 V limits (29 % of ticks: the joint is 12
#: times slower per volt than joint 3, so the law's gain is large and the
#: 2 mrad noise drives it); 0.6 is the fastest of ``seed001``'s spec sweep at
#: which it stays off the limit (0.1 % of ticks). Joint 3 keeps 0.3.
JOINT_REAL_PARTS = (0.6, seed001.RST_POLES[0].real)
#: Seconds the readings' velocity is averaged over in the plot.
VELOCITY_AVERAGE_S = 0.1
#: Frequencies of the applied forces along x and z (Hz): chosen (the paper's
#: forces came from a person), different so the two axes' fits are apart.
FORCE_HZ = (0.5, 0.6)
#: Seconds left out of the fits (the start-up).
FIT_SKIP_S = 2.0


def planned_path(ts: float = seed001.TS, duration: float = MOVE_S) -> FloatArray:
    """Fig. 8's planned hand path ``(ticks, 3)`` (m): out from 0.62 m to
    0.70 m and back, a raised cosine over ``duration``, at constant height."""
    t = np.arange(round(duration / ts)) * ts
    reach = RETRACTED_M + 0.5 * (EXTENDED_M - RETRACTED_M) * (1.0 - np.cos(2.0 * np.pi * t / duration))
    return np.c_[reach, np.zeros_like(t), np.full_like(t, HEIGHT_M)]


def hand(arm: _pam.Arm, q: FloatArray) -> FloatArray:
    """The hand's base-frame positions (m) at joint angles ``q`` ``(ticks, 2)`` (rad)."""
    link, point = arm.sites[0]
    return np.array([arm.chain.point_position(row, link, point) for row in q])


def inverse(arm: _pam.Arm, p: FloatArray) -> FloatArray:
    """Joint angles (rad) of the hand at ``p`` (m, the chain's plane) on the
    branch with the elbow above the hand (joint 3 negative), by the law of
    cosines (an independent check of the kernel's ``TwoLinkPlanar``)."""
    link, point = arm.sites[0]
    l2 = float(np.linalg.norm(arm.chain.point_position([0.0, 0.0], 1, (0.0, 0.0, 0.0))))
    l3 = float(np.linalg.norm(point))
    x, z = p[..., 0], p[..., 2]
    q3 = -np.arccos((x**2 + z**2 - l2**2 - l3**2) / (2.0 * l2 * l3))
    q2 = np.arctan2(z, x) - np.arctan2(l3 * np.sin(q3), l2 + l3 * np.cos(q3))
    return np.stack([q2, q3], axis=-1)


def run_loop(
    arm: _pam.Arm, loop: _pam.AdmittanceLoop, path: FloatArray, *, forces: FloatArray | None = None, seed: int = 5
) -> dict[str, Any]:
    """``simulate_arm`` along ``path`` with the potentiometer noise, ``forces``
    ``(ticks, 3)`` (N) applied at the hand one per tick."""
    wrenches = [] if forces is None else [(k * loop.ts, 0, (*f, 0.0, 0.0, 0.0)) for k, f in enumerate(forces)]
    return _pam.simulate_arm(
        arm,
        loop,
        path,
        duration=len(path) * loop.ts,
        angle_noise_rad=NOISE_STD,
        seed=seed,
        wrenches=wrenches,
    )


def joint_log(arm: _pam.Arm, run: dict[str, Any], demand: FloatArray, joint: int) -> seed001.JointLog:
    """Joint ``joint`` of an arm run as a ``seed001.JointLog``: the control
    voltage ``u`` (V, from the regulators' voltages about their 5 V null)
    and ``U_des = u sin(C3)`` at the reading, the input the linearising
    element turned into ``u`` (its saturated value when ``u`` is at the
    limit)."""
    reading = run["measured_angle"][:, joint]
    u = run["valve_up"][:, joint] - arm.parameters()[joint]["null_voltage"]
    gain = np.array([arm.linearising_gains(np.degrees(q))[joint] for q in run["measured_angle"]])
    return seed001.JointLog(demand=demand, reading=reading, command=u / gain, valve=u)


@dataclass(frozen=True)
class Identified:
    """One joint's section 4 identification on the arm."""

    joint: int
    gains: FloatArray
    """the PID's kp, ki, kd (V/rad ...) it ran under"""
    log: seed001.JointLog = field(repr=False)
    fit: seed001.Fit


def eq1_acceleration() -> float:
    """Acceleration per volt (rad/s^2/V) of eq. (1)'s joint, read as
    ``K_v / (s (tau s + 1))`` (the factoring ``Joint001`` is built on):
    ``tau = -Ts / ln(0.76)``, ``K_v = 0.0845 / (0.24 Ts)``, ``K_v / tau``."""
    pole = float(seed001.EQ1_A[2])
    tau = -seed001.TS / np.log(pole)
    return float(seed001.EQ1_B[2] / ((1.0 - pole) * seed001.TS) / tau)


def identification_gains(arm: _pam.Arm, pose: FloatArray, tuned: FloatArray) -> list[FloatArray]:
    """Per joint, the PID tuned on ``Joint001`` scaled by eq. (1)'s
    acceleration per volt over the joint's (``K_F r / M_jj`` at ``pose``),
    so that each joint's loop has the tuned one's speed where its inertia
    dominates."""
    inertia = np.diag(np.asarray(arm.chain.mass_matrix(pose)))
    return [
        tuned * eq1_acceleration() / (p["force_gain"] * p["rod_distance"] / m)
        for p, m in zip(arm.parameters(), inertia)
    ]


def identify(arm: _pam.Arm, tuned: FloatArray, *, seed: int = 3) -> list[Identified]:
    """Each joint under its PID (``identification_gains``), the other held,
    on ``seed001-rst-plant``'s square wave, eq. (1)'s structure fitted."""
    pose = inverse(arm, np.array([IDENTIFY_AT_M, 0.0, HEIGHT_M]))
    gains = identification_gains(arm, pose, tuned)
    laws = [seed001.joint_pid(g) for g in gains]
    out = []
    for j in range(2):
        demand = seed001.square_wave(seed001.ID_DEMAND_RAD, seed001.STEP_SAMPLES, seed001.ID_PERIODS)
        q = np.tile(pose, (len(demand), 1))
        q[:, j] += demand
        loop = _pam.AdmittanceLoop(arm, laws, force_feedforward=False)
        run = run_loop(arm, loop, hand(arm, q), seed=seed + j)
        log = joint_log(arm, run, q[:, j], j)
        out.append(Identified(joint=j, gains=gains[j], log=log, fit=seed001.fit_arx(log, nb=1)))
    return out


def rst_laws(
    identified: list[Identified], real_parts: tuple[float, float] = JOINT_REAL_PARTS
) -> list[_pam.RstController]:
    """Section 4's design on each joint's estimate: poles ``real_parts[j]
    +/- 0.05i``, the 6 Hz demand filter, +/-1 V."""
    return [seed001.rst_design(i.fit, r, filtered=True) for i, r in zip(identified, real_parts)]


def velocity(p: FloatArray, ts: float) -> FloatArray:
    """Central differences of positions (m/s), as the paper differentiated
    its potentiometers."""
    out: FloatArray = np.gradient(p, ts, axis=0)
    return out


@dataclass(frozen=True)
class Fig9Study:
    """Seed 001 Fig. 8-9 on the simulated robot."""

    identified: list[Identified] = field(repr=False)
    time: FloatArray = field(repr=False)
    planned: FloatArray = field(repr=False)
    """planned hand path (m)"""
    actual: FloatArray = field(repr=False)
    """true hand path (m)"""
    measured: FloatArray = field(repr=False)
    """the hand by the forward kinematics of the noisy readings (m)"""
    valve: FloatArray = field(repr=False)
    """control voltages u (V) per joint"""
    fault: str | None
    real_parts: tuple[float, float]

    @property
    def error(self) -> FloatArray:
        """Distance from the planned to the true hand position (m)."""
        d = self.actual - self.planned
        out: FloatArray = np.hypot(d[:, 0], d[:, 2])
        return out

    @property
    def worst_error(self) -> float:
        return float(np.max(self.error))

    @property
    def saturated(self) -> FloatArray:
        """Fraction of ticks each joint's control voltage is at its limit."""
        out: FloatArray = np.mean(np.abs(self.valve) >= seed001.U_LIMIT - 1e-9, axis=0)
        return out

    def summary(self) -> str:
        ts = self.time[1] - self.time[0]
        v_meas, v_true = velocity(self.measured, ts), velocity(self.actual, ts)
        lines = [
            *(f"joint {i.joint + 2} identified under the PID (kp {i.gains[0]:.3f}, ki {i.gains[1]:.3f}, "
              f"kd {i.gains[2]:.4f}): {i.fit.describe()}" for i in self.identified),
            f"RST with the {seed001.DEMAND_FILTER_HZ:g} Hz demand filter, poles at {self.real_parts[0]} +/- 0.05i "
            f"(joint 2) and {self.real_parts[1]} +/- 0.05i (joint 3, the paper's)",
            f"path: x {RETRACTED_M} -> {EXTENDED_M} -> {RETRACTED_M} m over {MOVE_S:g} s at z = {HEIGHT_M} m (Fig. 8; "
            "the paper's y is our x, its x our z)",
            f"worst tracking error {self.worst_error * 1e3:.1f} mm (paper: about 5 mm), RMS "
            f"{np.sqrt(np.mean(self.error**2)) * 1e3:.1f} mm; fault: {self.fault}",
            f"control voltage at its +/-1 V limit: joint 2 {100 * self.saturated[0]:.0f} %, joint 3 "
            f"{100 * self.saturated[1]:.0f} % of ticks",
            f"velocity from the differentiated readings: RMS noise {np.sqrt(np.mean((v_meas - v_true)[:, [0, 2]] ** 2)):.3f} m/s",
            "departs from the paper: our dimensions, masses and valve lag are chosen (the paper gives none); "
            "the joints are identified on the simulation, so the RST laws are not the paper's; joint 2's poles "
            "are slower than the paper's 0.3 +/- 0.05i (at 0.3 its valve chatters between the limits); no "
            "integrator, so the residual gravity leaves an offset; the potentiometer noise is white",
        ]
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(13, 8))
        axes = fig.subplots(2, 3)
        ts = self.time[1] - self.time[0]
        n = max(1, round(VELOCITY_AVERAGE_S / ts))
        averaged = np.apply_along_axis(lambda v: np.convolve(v, np.ones(n) / n, mode="same"), 0, velocity(self.measured, ts))
        for col, (axis, name) in enumerate(((0, "x (paper's y)"), (2, "z (paper's x)"))):
            ax_p, ax_v = axes[0, col], axes[1, col]
            ax_p.plot(self.time, self.measured[:, axis], color="C1", lw=0.4, label="from the readings")
            ax_p.plot(self.time, self.actual[:, axis], color="C0", lw=0.8, label="actual")
            ax_p.plot(self.time, self.planned[:, axis], "--", color="k", lw=1.2, label="demand (planned)")
            ax_v.plot(self.time, velocity(self.actual, ts)[:, axis], color="C0", lw=0.5, label="actual")
            ax_v.plot(self.time, averaged[:, axis], color="C1", lw=0.8,
                      label=f"readings differentiated, {VELOCITY_AVERAGE_S:g} s average")
            ax_v.plot(self.time, velocity(self.planned, ts)[:, axis], "--", color="k", lw=1.2, label="demand")
            ax_p.set_ylabel(f"hand {name} position (m)")
            ax_v.set_ylabel(f"hand {name} velocity (m/s)")
            ax_p.set_title(f"{name}: position", fontsize=10)
            ax_v.set_title(f"{name}: velocity", fontsize=10)
        ax_e = axes[0, 2]
        ax_e.plot(self.time, self.error * 1e3, color="C3", lw=1)
        ax_e.axhline(5.0, color="k", ls=":", lw=1, label="paper: about 5 mm")
        ax_e.set_ylabel("tracking error |actual - demand| (mm)")
        ax_e.set_title(f"tracking error (worst {self.worst_error * 1e3:.1f} mm)", fontsize=10)
        ax_u = axes[1, 2]
        for j in range(2):
            ax_u.plot(self.time, self.valve[:, j], lw=0.5, color=f"C{j + 4}", label=f"joint {j + 2}")
        for limit in (-seed001.U_LIMIT, seed001.U_LIMIT):
            ax_u.axhline(limit, color="k", ls=":", lw=1)
        ax_u.set_ylabel("control voltage u (V)")
        ax_u.set_title("control voltages (limit +/-1 V dotted)", fontsize=10)
        for ax in axes.flat:
            ax.set_xlabel("time (s)")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, loc="upper right")
        fig.suptitle(
            f"Seed 001 Fig. 8-9 on the simulated robot: joint RST laws ({self.real_parts[0]} and "
            f"{self.real_parts[1]} +/- 0.05i, 6 Hz H) combined through the inverse kinematics",
            fontsize=11,
        )
        fig.tight_layout()
        return save(fig, path)


def fig9_study(*, seed: int = 5, real_parts: tuple[float, float] = JOINT_REAL_PARTS) -> Fig9Study:
    """Seed 001 Fig. 8-9: the 2-DoF pole-placement position response on the simulated robot.

    Identifies each joint under a PID (section 4), designs the 0.3 +/- 0.05i
    pole placement with the 6 Hz demand filter, and runs Fig. 8's
    extend-and-retract path through the inverse kinematics."""
    arm = _pam.Arm.seed001()
    identified = identify(arm, seed001.tune_pid(linearising=True).search.x)
    loop = _pam.AdmittanceLoop(arm, rst_laws(identified, real_parts), force_feedforward=False)
    path = planned_path(loop.ts)
    run = run_loop(arm, loop, path, seed=seed)
    nulls = np.array([p["null_voltage"] for p in arm.parameters()])
    return Fig9Study(
        identified=identified,
        time=run["time"],
        planned=run["planned_position"],
        actual=hand(arm, run["angle"]),
        measured=hand(arm, run["measured_angle"]),
        valve=run["valve_up"] - nulls,
        fault=run["fault"],
        real_parts=real_parts,
    )


def fit_impedance(force: FloatArray, displacement: FloatArray, ts: float) -> tuple[float, float]:
    """Least squares of ``F = K d + C d'`` (N on m and m/s): the apparent
    stiffness (N/m) and damping (N s/m)."""
    rate = np.gradient(displacement, ts)
    (k, c), *_ = np.linalg.lstsq(np.c_[displacement, rate], force, rcond=None)
    return float(k), float(c)


def test_forces(amplitude: float, time: FloatArray) -> FloatArray:
    """Sinusoidal hand forces ``(ticks, 3)`` (N) along x and z."""
    fx, fz = (amplitude * np.sin(2.0 * np.pi * hz * time) for hz in FORCE_HZ)
    return np.c_[fx, np.zeros_like(time), fz]


@dataclass(frozen=True)
class ImpedanceRun:
    """One test with or without the force feed-forward."""

    stiffness: float
    damping: float
    amplitude: float
    feedforward: bool
    time: FloatArray = field(repr=False)
    force: FloatArray = field(repr=False)
    planned: FloatArray = field(repr=False)
    desired: FloatArray = field(repr=False)
    """planned plus the admittance filters' offsets for the applied force (m)"""
    actual: FloatArray = field(repr=False)
    fault: str | None
    apparent: tuple[tuple[float, float], tuple[float, float]]
    """(K, C) fitted along x and along z"""

    def line(self) -> str:
        (kx, cx), (kz, cz) = self.apparent
        ff = "with feed-forward" if self.feedforward else "without        "
        return (
            f"K {self.stiffness:5.0f}, C {self.damping:5.0f}, +/-{self.amplitude:g} N, {ff}: "
            f"x K {kx:6.1f} C {cx:6.1f}; z K {kz:6.1f} C {cz:6.1f}; "
            f"tracking of the desired RMS {np.sqrt(np.mean((self.actual - self.desired)[:, [0, 2]] ** 2)) * 1e3:.1f} mm; "
            f"fault {self.fault}"
        )


def impedance_run(
    arm: _pam.Arm, laws: list[_pam.RstController], test: tuple[float, float, float], *, feedforward: bool, seed: int
) -> ImpedanceRun:
    k, c, amplitude = test
    loop = _pam.AdmittanceLoop(arm, laws, stiffness=(k, k), damping=(c, c), force_feedforward=feedforward)
    path = planned_path(loop.ts)
    time = np.arange(len(path)) * loop.ts
    forces = test_forces(amplitude, time)
    run = run_loop(arm, loop, path, forces=forces, seed=seed)
    actual = hand(arm, run["angle"])
    desired = path.copy()
    for axis in (0, 2):
        desired[:, axis] += _pam.AdmittanceFilter(ts=loop.ts, stiffness=k, damping=c).run(forces[:, axis])
    keep = time >= FIT_SKIP_S
    d = actual - path
    fits = tuple(fit_impedance(forces[keep, a], d[keep, a], loop.ts) for a in (0, 2))
    return ImpedanceRun(
        stiffness=k,
        damping=c,
        amplitude=amplitude,
        feedforward=feedforward,
        time=time,
        force=forces,
        planned=path,
        desired=desired,
        actual=actual,
        fault=run["fault"],
        apparent=(fits[0], fits[1]),
    )


@dataclass(frozen=True)
class ImpedanceStudy:
    """Seed 001 Fig. 11-15 on the simulated robot."""

    runs: tuple[ImpedanceRun, ...]

    def summary(self) -> str:
        lines = [
            f"tests 1-5, sinusoidal hand forces at {FORCE_HZ[0]} Hz (x) and {FORCE_HZ[1]} Hz (z) while the hand "
            f"extends and retracts (Fig. 8's path); apparent K (N/m) and C (N s/m) by least squares of F on the "
            f"displacement from the planned path and its rate, after {FIT_SKIP_S:g} s",
            *(r.line() for r in self.runs),
            "departs from the paper: the forces are applied by the simulation (sinusoids at chosen frequencies, "
            "not a person), the force sensor is ideal but for 0.1 N white noise (the paper's suffered from input "
            "torque), and the joints are our simulated cylinders",
        ]
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        from matplotlib.figure import Figure

        tests = [r for r in self.runs if r.feedforward]
        plain = [r for r in self.runs if not r.feedforward]
        fig = Figure(figsize=(14, 3.0 * len(tests)))
        axes = fig.subplots(len(tests), 3, squeeze=False)
        for row, (r, p) in enumerate(zip(tests, plain)):
            for col, (axis, name) in enumerate(((0, "x"), (2, "z"))):
                ax = axes[row, col]
                ax.plot(r.time, r.planned[:, axis], "--", color="0.4", lw=1, label="desired (no external force)")
                ax.plot(r.time, r.desired[:, axis], color="C2", lw=1, label="desired (including external force)")
                ax.plot(r.time, r.actual[:, axis], color="C0", lw=0.9, label="actual, with feed-forward")
                ax.plot(p.time, p.actual[:, axis], color="C3", lw=0.7, alpha=0.7, label="actual, without")
                ax.set_ylabel(f"hand {name} (m)")
                ax.set_title(f"test {row + 1}: K = {r.stiffness:g} N/m, C = {r.damping:g} N s/m, {name}", fontsize=9)
            ax_f = axes[row, 2]
            ax_f.plot(r.time, r.force[:, 0], color="C4", lw=0.8, label="F_x")
            ax_f.plot(r.time, r.force[:, 2], color="C5", lw=0.8, label="F_z")
            ax_f.set_ylabel("applied hand force (N)")
            ax_f.set_title(f"test {row + 1}: forces (+/-{r.amplitude:g} N)", fontsize=9)
        for ax in axes.flat:
            ax.set_xlabel("time (s)")
            ax.grid(True, alpha=0.3)
        handles, labels = axes[0, 0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="upper left", ncol=4, fontsize=8)
        axes[0, 2].legend(fontsize=7, loc="upper right")
        fig.suptitle("Seed 001 Fig. 11-15 on the simulated robot: impedance tests 1-5", fontsize=11, x=0.75)
        fig.tight_layout(rect=(0, 0, 1, 0.97))
        return save(fig, path)


def impedance_study(*, seed: int = 7) -> ImpedanceStudy:
    """Seed 001 Fig. 11-15: impedance tests 1-5 with and without the force feed-forward.

    The joints' RST laws of ``seed001-fig9`` behind the admittance filters;
    sinusoidal hand forces while the arm extends and retracts; the apparent
    stiffness and damping fitted against the demanded."""
    arm = _pam.Arm.seed001()
    laws = rst_laws(identify(arm, seed001.tune_pid(linearising=True).search.x))
    runs = tuple(
        impedance_run(arm, laws, test, feedforward=ff, seed=seed + i)
        for i, test in enumerate(TESTS)
        for ff in (True, False)
    )
    return ImpedanceStudy(runs=runs)


#: Scenario name -> function, for ``python -m pam``.
STUDIES: dict[str, Callable[..., Any]] = {
    "seed001-fig9": fig9_study,
    "seed001-impedance": impedance_study,
}
