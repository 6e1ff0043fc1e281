"""Arms with several joints: the multi-joint scenarios.

* ``arm7-hold``: seed 003's 7-axis hybrid electric/pneumatic arm (Kastner et
  al., *Modeling and control of a seven axes hybrid electric/pneumatic robot
  arm*) holds a pose against gravity under decentralised cascade control,
  with and without the model-based gravity feed-forward, then moves one
  joint; the joint errors, the sag and the coupling into the other joints.
* ``arm2-passive``: seed 001's two-link arm (Richardson et al., links 2 and
  3 in a vertical plane) swinging freely in the simulator; the energy drift
  of the integration.

The arms' numbers are our choices where the papers give none
(``docs/arm.md``, ``docs/dynamics.md``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from pam import _pam
from pam.plot import save
from pam.run import Run, simulate

FloatArray = NDArray[np.float64]

MODELS = Path(__file__).resolve().parent / "models"

# --- arm7-hold ------------------------------------------------------------------------------

#: The pose held (deg): shoulder pitched 30 deg forward, elbow bent 45 deg,
#: wrist pitched 20 deg; inside every joint's travel.
HOLD_POSE_DEG = (0.0, 30.0, 0.0, 45.0, 0.0, 20.0, 0.0)
#: The move after the hold: joint 2 (the shoulder pitch, index 1) +10 deg.
MOVED_JOINT = 1
MOVE_DEG = 10.0
#: When the move starts (s) and how long its minimum-jerk profile takes (s).
MOVE_TIME = 3.0
MOVE_DURATION = 0.5
HOLD_DURATION = 6.0
#: The window before the move over which the steady-state error is taken (s).
STEADY_WINDOW = 0.5
FeedForwardName = Literal["none", "gravity", "full"]
FEEDFORWARDS: tuple[FeedForwardName, ...] = ("none", "gravity", "full")


def joint_errors_deg(run: Run) -> FloatArray:
    """Angle minus set-point per joint (deg), shape ``(ticks, N)``."""
    return np.degrees(run["angle"] - run["setpoint"])


@dataclass(frozen=True)
class HoldMetrics:
    """What one arm7-hold run shows (deg)."""

    sag: float
    """Largest |error| of any joint while holding (before the move)."""
    sag_joint: int
    """The joint (1-based) with that error."""
    steady_state: float
    """Largest |mean error| of any joint over the last 0.5 s before the move."""
    steady_joint: int
    coupling: float
    """Largest deviation of any other joint from its error at the move's
    start, during and after the move."""
    coupling_joint: int
    moved_error: float
    """The moved joint's |error| 1.5 s after its move began."""
    ripple: float
    """Largest peak-to-peak error of any joint over the last second: a
    limit cycle where it is more than the encoder's few counts."""
    ripple_joint: int


def hold_metrics(run: Run) -> HoldMetrics:
    """The :class:`HoldMetrics` of an arm7-hold run."""
    err = joint_errors_deg(run)
    t = run.time
    before = t < MOVE_TIME
    steady = (t >= MOVE_TIME - STEADY_WINDOW) & before
    after = ~before
    sag_per_joint = np.max(np.abs(err[before]), axis=0)
    steady_per_joint = np.abs(np.mean(err[steady], axis=0))
    start = err[np.flatnonzero(after)[0]]
    others = [j for j in range(err.shape[1]) if j != MOVED_JOINT]
    coupling_per_joint = np.max(np.abs(err[after][:, others] - start[others]), axis=0)
    late = np.flatnonzero(t >= MOVE_TIME + 1.5)[0]
    ripple_per_joint = np.ptp(err[t >= t[-1] - 1.0], axis=0)
    return HoldMetrics(
        sag=float(sag_per_joint.max()),
        sag_joint=int(sag_per_joint.argmax()) + 1,
        steady_state=float(steady_per_joint.max()),
        steady_joint=int(steady_per_joint.argmax()) + 1,
        coupling=float(coupling_per_joint.max()),
        coupling_joint=others[int(coupling_per_joint.argmax())] + 1,
        moved_error=float(abs(err[late, MOVED_JOINT])),
        ripple=float(ripple_per_joint.max()),
        ripple_joint=int(ripple_per_joint.argmax()) + 1,
    )


@dataclass(frozen=True)
class HoldStudy:
    """arm7-hold: one run per feed-forward, same arm, pose and move."""

    runs: dict[str, Run]

    def metrics(self) -> dict[str, HoldMetrics]:
        return {name: hold_metrics(run) for name, run in self.runs.items()}

    def summary(self) -> str:
        m = self.metrics()
        lines = []
        for name, x in m.items():
            lines.append(
                f"{name:>7} feed-forward: sag {x.sag:.3f} deg (joint {x.sag_joint}), "
                f"steady-state {x.steady_state:.4f} deg (joint {x.steady_joint}), "
                f"coupling of the joint-2 move {x.coupling:.3f} deg (joint {x.coupling_joint}), "
                f"joint 2 at +1.5 s {x.moved_error:.3f} deg, "
                f"ripple in the last second {x.ripple:.3f} deg p-p (joint {x.ripple_joint})"
                + (" [not settled before the move: the coupling figure includes the recovery]" if x.steady_state > 0.5 else "")
            )
        none, grav = m["none"], m["gravity"]
        lines.append(
            f"gravity feed-forward cuts the largest steady-state error {none.steady_state / grav.steady_state:.0f}-fold "
            f"({none.steady_state:.3f} -> {grav.steady_state:.4f} deg) and the coupling into the other joints "
            f"{none.coupling / grav.coupling:.1f}-fold ({none.coupling:.3f} -> {grav.coupling:.3f} deg)"
        )
        if none.ripple > 10 * grav.ripple:
            lines.append(
                f"without feed-forward the integrators wind up slowly through the muscles' hysteresis band and "
                f"joint {none.ripple_joint} limit-cycles ({none.ripple:.2f} deg p-p at the end); with it the loop "
                "only corrects what the model misses"
            )
        lines.append(
            "seed 003 reports that model-based feed-forward clearly improved the controller (section 2) "
            "but prints no numbers: these are the simulated arm's (our dimensions, docs/arm.md)"
        )
        faults = {name: run.fault for name, run in self.runs.items() if run.fault is not None}
        if faults:
            lines.append(f"FAULT: {faults}")
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """Joint errors (deg) per feed-forward, one panel each (own scale);
        writes a PNG to ``path`` when given. Returns the figure (a
        ``matplotlib.figure.Figure``: no pyplot backend is touched)."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(9.5, 2.9 * len(self.runs) + 0.6))
        axes = fig.subplots(len(self.runs), 1, sharex=True)
        for ax, (name, run) in zip(np.atleast_1d(axes), self.runs.items()):
            err = joint_errors_deg(run)
            for j in range(err.shape[1]):
                style = "-" if j == MOVED_JOINT else ("--" if j in (2, 4) else "-")
                ax.plot(run.time, err[:, j], style, lw=1.1 if j != MOVED_JOINT else 1.6, label=f"joint {j + 1}")
            ax.axvspan(MOVE_TIME, MOVE_TIME + MOVE_DURATION, color="0.85", zorder=0)
            ax.set_ylabel("angle error (deg)")
            ax.set_title(f"{name} feed-forward", fontsize=10, loc="left")
            ax.grid(True, alpha=0.3)
        handles, labels = np.atleast_1d(axes)[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
        np.atleast_1d(axes)[-1].set_xlabel("time (s)")
        fig.suptitle(
            "arm7-hold: seed 003 7-axis arm, cold start holding a pose, then joint 2 +10 deg (grey: the move); "
            "dashed: motor joints 3, 5",
            fontsize=10,
        )
        fig.tight_layout(rect=(0, 0.03, 1, 1))
        return save(fig, path)


def arm7_hold(feedforwards: Sequence[FeedForwardName] = FEEDFORWARDS, *, duration: float = HOLD_DURATION, **_: object) -> HoldStudy:
    """Seed 003 7-axis arm: hold a pose, then move joint 2; gravity feed-forward on and off.

    Cold start (the loop's integrators at zero, the arm at rest held by the
    pressures in its muscles), decentralised cascade control at 0.5 ms
    with the seed 000 gains scaled to each joint; joint 2 moves +10 deg in
    0.5 s at t = 3 s."""
    arm = _pam.Arm.seed003()
    target = list(HOLD_POSE_DEG)
    target[MOVED_JOINT] += MOVE_DEG
    trajectory = _pam.JointTrajectory(list(HOLD_POSE_DEG), moves=[(MOVE_TIME, MOVE_DURATION, target)])
    runs: dict[str, Run] = {}
    for ff in feedforwards:
        loop = _pam.JointLoop(arm, pose_deg=list(HOLD_POSE_DEG), feedforward=ff)
        runs[ff] = simulate(
            arm,
            loop,
            trajectory,
            duration=duration,
            cold_start=True,
            title=f"arm7-hold, {ff} feed-forward",
        )
    return HoldStudy(runs)


# --- arm2-passive ---------------------------------------------------------------------------

#: Released from rest here (deg): the upper link 20 deg below the
#: horizontal, the forearm raised 30 deg against it; it swings through the
#: hanging pose and back without going over the top.
RELEASE_DEG = (-20.0, 30.0)
PASSIVE_DURATION = 10.0
#: Plant steps (s), coarse to the default: the drift's order shows it is RK4's.
PASSIVE_STEPS = (5e-4, 2.5e-4, 1e-4)


def passive_two_link() -> _pam.Arm:
    """Seed 001's two-link chain (``models/seed001_2link.urdf``) with no
    actuators, no friction and limits far beyond any swing: a double
    pendulum."""
    chain = _pam.Chain.from_urdf(MODELS / "seed001_2link.urdf")
    free = {"kind": "passive", "limits_deg": (-3600.0, 3600.0)}
    return _pam.Arm(chain, [free, free])


@dataclass(frozen=True)
class PassiveSwing:
    """arm2-passive: the same release at each plant step."""

    runs: dict[float, Run]
    energy: dict[float, FloatArray]
    """Kinetic plus potential energy (J) per tick."""

    def drift(self) -> dict[float, float]:
        """Largest |E(t) - E(0)| (J) over the run, per plant step."""
        return {dt: float(np.max(np.abs(e - e[0]))) for dt, e in self.energy.items()}

    def orders(self) -> list[tuple[float, float, float]]:
        """``(dt_coarse, dt_fine, p)`` for consecutive plant steps: the
        observed order ``p`` of the drift, ``log(d1 / d2) / log(dt1 / dt2)``
        (RK4's truncation error gives about 4)."""
        d = self.drift()
        steps = sorted(d, reverse=True)
        return [(a, b, float(np.log(d[a] / d[b]) / np.log(a / b))) for a, b in zip(steps, steps[1:])]

    def summary(self) -> str:
        d = self.drift()
        potential = np.asarray(passive_two_link().chain.potential_energy(self.runs[max(d)]["angle"]))
        parts = ", ".join(f"{drift:.2e} J at plant_dt {dt * 1e3:.2f} ms" for dt, drift in sorted(d.items(), reverse=True))
        orders = ", ".join(f"{p:.1f} ({a * 1e3:.2f} -> {b * 1e3:.2f} ms)" for a, b, p in self.orders())
        return (
            f"seed 001 two-link arm swinging freely for {PASSIVE_DURATION:g} s (its potential energy swings "
            f"through {np.ptp(potential):.1f} J): energy drift {parts}; observed order {orders}: RK4's "
            "fourth-order truncation error, not a model inconsistency"
        )

    def plot(self, path: str | Path | None = None) -> Any:
        """Joint angles (deg) and the energy drift |E - E0| (J, log scale);
        writes a PNG to ``path`` when given. Returns the figure."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(8.5, 6.4))
        ax_q, ax_e = fig.subplots(2, 1, sharex=True)
        first = self.runs[max(self.runs)]
        q = np.degrees(first["angle"])
        ax_q.plot(first.time, q[:, 0], lw=1.2, label="joint 2 (upper link, from horizontal)")
        ax_q.plot(first.time, q[:, 1], lw=1.2, label="joint 3 (forearm, relative)")
        ax_q.set_ylabel("angle (deg)")
        ax_q.grid(True, alpha=0.3)
        low, high = float(np.min(q)), float(np.max(q))
        ax_q.set_ylim(low - 0.05 * (high - low), high + 0.45 * (high - low))
        ax_q.legend(loc="upper right", ncol=2, fontsize=8)
        for dt, e in self.energy.items():
            drift = np.abs(e - e[0])
            ax_e.semilogy(self.runs[dt].time[1:], drift[1:], lw=1.0, label=f"plant_dt {dt * 1e3:.2f} ms")
        ax_e.set_ylabel("|E(t) - E(0)| (J)")
        ax_e.set_xlabel("time (s)")
        ax_e.grid(True, which="both", alpha=0.3)
        ax_e.legend(loc="lower right", fontsize=8)
        fig.suptitle("arm2-passive: seed 001 two-link arm released from rest, no actuators, no friction", fontsize=10)
        fig.tight_layout()
        return save(fig, path)


def arm2_passive(steps: Sequence[float] = PASSIVE_STEPS, *, duration: float = PASSIVE_DURATION, **_: object) -> PassiveSwing:
    """Seed 001 two-link arm swinging freely: energy drift of the integration.

    The links released from rest (upper link 20 deg below the horizontal,
    forearm 30 deg up against it) with no actuator and no friction: the
    total energy must stay constant, so its drift is the simulator's
    integration error."""
    arm = passive_two_link()
    chain = arm.chain
    runs: dict[float, Run] = {}
    energy: dict[float, FloatArray] = {}
    for dt in steps:
        loop = _pam.JointLoop(arm, pose_deg=list(RELEASE_DEG))
        trajectory = _pam.JointTrajectory(list(RELEASE_DEG), ts=loop.ts)
        run = simulate(
            arm,
            loop,
            trajectory,
            duration=duration,
            plant_dt=dt,
            pressure_noise_bar=0.0,
            title=f"arm2-passive, plant_dt {dt:g} s",
        )
        runs[dt] = run
        energy[dt] = np.asarray(chain.kinetic_energy(run["angle"], run["velocity"])) + np.asarray(
            chain.potential_energy(run["angle"])
        )
    return PassiveSwing(runs, energy)


#: Scenario name -> function, merged into ``pam.scenarios.SCENARIOS``.
STUDIES: dict[str, Callable[..., Any]] = {
    "arm7-hold": arm7_hold,
    "arm2-passive": arm2_passive,
}
