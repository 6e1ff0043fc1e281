"""Seed 000 eq. (1) with Raibert-Craig selection matrices on a two-link arm.

* ``seed000-wall``: seed 001's two-link chain (Richardson et al., links 2
  and 3 in a vertical plane), driven by torque-controlled motors, pushes a
  vertical wall with a set force along its normal while its hand slides up
  and down along it: position control on the wall's tangent through seed
  000's general impedance law, eq. (1) (Pujana-Arrese et al.,
  *Position/force control of a 1-DoF set-up powered by pneumatic
  muscles*, section 3), force control on the normal (Raibert & Craig,
  *Hybrid position/force control of manipulators*, 1981): the multi-DoF
  form of what the rig's hybrid loop does on its one axis.

Seed 000 prints eq. (1) for the multi-DoF case but runs only its 1-DoF
form, so there is no published figure to compare with: the run checks the
law's own promises (the set force held, the tangent tracked, the approach
speed the target damping gives). The wall, the motors and the gains are
ours (docs/task-space.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pam import _pam
from pam.plot import save
from pam.run import Run, simulate

FloatArray = NDArray[np.float64]

MODELS = Path(__file__).resolve().parent / "models"

TS = 0.001
#: The hand (link 3's end, m) carries the force sensor.
HAND = (0.30, 0.0, 0.0)
#: Start pose (deg): the hand 3 cm in front of the wall.
START_DEG = (10.0, 60.0)
#: The wall: the plane x = WALL_X (m), normal -x (back towards the arm);
#: a stiff, lightly damped surface.
WALL_X = 0.53
WALL_STIFFNESS = 2e4
WALL_DAMPING = 40.0
#: Force set-points (N, pushed on the wall): 10 N, then 20 N from FORCE_STEP s.
FORCES = (10.0, 20.0)
FORCE_STEP = 6.0
#: The slide along the wall (z, m): from the start height down by SLIDE and
#: back, a cosine over SLIDE_TIME s starting at SLIDE_START s, twice.
SLIDE = 0.10
SLIDE_START = 1.5
SLIDE_TIME = 4.0
DURATION = 10.0
#: Target impedance per task axis (x normal, z tangent): mass kg, damping
#: N s/m, stiffness N/m (the normal has none: it is force-controlled).
INERTIA = (1.0, 1.0)
DAMPING = (50.0, 80.0)
STIFFNESS = (0.0, 1500.0)
#: The normal's force PI: proportional (N/N) and integral (1/s) gains.
FORCE_KP = 0.5
FORCE_KI = 8.0
#: Windows that exclude the approach and each force step's transient (s).
SETTLE = 0.8


def wall_arm() -> _pam.Arm:
    """Seed 001's two-link chain (``models/seed001_2link.urdf``) with a
    torque-controlled motor per joint (the kernel's defaults: a 5 ms torque
    lag, gear friction) and a force sensor at the hand."""
    chain = _pam.Chain.from_urdf(MODELS / "seed001_2link.urdf")
    motor = {"kind": "motor", "torque_limit": 40.0, "limits_deg": (-80.0, 80.0)}
    return _pam.Arm(chain, [motor, motor], sites=[(1, HAND)])


def wall_loop(arm: _pam.Arm) -> _pam.HybridTaskLoop:
    """Eq. (1) on z, the force PI on x, the arm's own chain as the model."""
    return _pam.HybridTaskLoop(
        arm.chain,
        ts=TS,
        point=HAND,
        axes=["vx", "vz"],
        force_axes=["vx"],
        inertia=list(INERTIA),
        damping=list(DAMPING),
        stiffness=list(STIFFNESS),
        force_kp=FORCE_KP,
        force_ki=FORCE_KI,
    )


def demand(z0: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Time (s), the tangent's position (m) and rate (m/s), and the normal
    force set-point (N) per tick."""
    t = np.arange(round(DURATION / TS)) * TS
    phase = np.clip((t - SLIDE_START) / SLIDE_TIME, 0.0, 2.0)
    z = z0 - 0.5 * SLIDE * (1.0 - np.cos(2.0 * np.pi * phase))
    rate = np.where((phase > 0.0) & (phase < 2.0), -0.5 * SLIDE * 2.0 * np.pi / SLIDE_TIME * np.sin(2.0 * np.pi * phase), 0.0)
    force = np.where(t < FORCE_STEP, FORCES[0], FORCES[1])
    return t, z, rate, force


@dataclass(frozen=True)
class WallPush:
    """seed000-wall: one run and what it shows."""

    run: Run
    hand: FloatArray
    """The hand's (x, z) per tick (m)."""
    demand_z: FloatArray
    force_set: FloatArray
    """The force set-point (N) per tick."""
    contact: FloatArray
    """The wall's force on the hand along -x, i.e. the force the arm pushes with (N)."""
    contact_time: float
    """When the hand first touched the wall (s)."""
    approach_speed: float
    """The hand's x speed just before contact (m/s)."""
    impact_peak: float
    """The largest contact force in the first 0.2 s of contact (N)."""

    def windows(self) -> list[tuple[float, NDArray[np.bool_]]]:
        """Per set-point, the ticks after its transient."""
        t = self.run.time
        return [
            (FORCES[0], (t > self.contact_time + SETTLE) & (t < FORCE_STEP)),
            (FORCES[1], t > FORCE_STEP + SETTLE),
        ]

    def force_errors(self) -> list[tuple[float, float, float]]:
        """Per set-point ``(set N, mean error N, RMS error N)`` while settled."""
        out = []
        for f, w in self.windows():
            e = self.contact[w] - f
            out.append((f, float(np.mean(e)), float(np.sqrt(np.mean(e**2)))))
        return out

    def slide_error(self) -> float:
        """Largest |z - z_d| (m) after the first contact's transient."""
        w = self.run.time > self.contact_time + SETTLE
        return float(np.max(np.abs(self.hand[w, 1] - self.demand_z[w])))

    def summary(self) -> str:
        forces = "; ".join(
            f"{f:.0f} N set: mean error {m:+.2f} N, RMS {r:.2f} N" for f, m, r in self.force_errors()
        )
        return (
            f"seed 000 eq. (1) + selection on seed 001's two-link arm (motors): the hand reaches the wall at "
            f"{self.contact_time:.2f} s at {self.approach_speed * 1e3:.0f} mm/s and the impact peaks at "
            f"{self.impact_peak:.0f} N (the force PI winds up in free space, where the whole set-point is "
            f"its error: a guarded approach, position control until contact as seed 000's supervisor does, "
            f"would avoid it); {forces}; tangent tracking within {self.slide_error() * 1e3:.2f} mm while "
            f"sliding {SLIDE * 1e3:.0f} mm down and back, twice. Seed 000 runs only the 1-DoF law, so nothing "
            "here is compared with a published figure."
        )

    def plot(self, path: str | Path | None = None) -> Any:
        """The normal (x against the wall), the tangent (z against its
        demand) and the contact force against its set-point, over time;
        writes a PNG to ``path`` when given. Returns the figure."""
        from matplotlib.figure import Figure

        t = self.run.time
        fig = Figure(figsize=(8.5, 8.0))
        ax_x, ax_z, ax_f = fig.subplots(3, 1, sharex=True)
        ax_x.plot(t, self.hand[:, 0] * 1e3, lw=1.2, label="hand x")
        ax_x.axhline(WALL_X * 1e3, color="k", lw=0.8, ls="--", label="wall surface")
        ax_x.set_ylabel("normal x (mm)")
        ax_x.legend(loc="lower right", fontsize=8)
        # the demand wide and pale underneath: the hand is within a fraction of a mm of it
        ax_z.plot(t, self.demand_z * 1e3, lw=4.0, color="0.75", label="demand")
        ax_z.plot(t, self.hand[:, 1] * 1e3, lw=1.2, label="hand z")
        ax_z.set_ylabel("tangent z (mm)")
        ax_z.legend(loc="lower right", fontsize=8)
        ax_f.plot(t, self.force_set, lw=4.0, color="0.75", label="set-point")
        ax_f.plot(t, self.contact, lw=1.0, label="contact force (pushed on the wall)")
        ax_f.set_ylabel("force (N)")
        ax_f.set_xlabel("time (s)")
        ax_f.set_ylim(-2.0, 1.1 * max(self.impact_peak, 1.4 * FORCES[1]))
        ax_f.legend(loc="lower right", fontsize=8)
        for ax in (ax_x, ax_z, ax_f):
            ax.grid(True, alpha=0.3)
        fig.suptitle(
            "seed000-wall: eq. (1) on the tangent, force PI on the normal (Raibert-Craig selection)", fontsize=10
        )
        fig.tight_layout()
        return save(fig, path)


def wall_push(**_: object) -> WallPush:
    """Seed 000 eq. (1) / selection: the 2-link arm pushes a wall while sliding along it.

    Seed 001's chain with motors: x (the wall's normal) force-controlled at
    10 N then 20 N, z (along the wall) position-controlled by eq. (1) on a
    100 mm slide down and back, twice."""
    arm = wall_arm()
    loop = wall_loop(arm)
    q0 = np.radians(START_DEG)
    x0, z0 = loop.task_position(q0)
    t, z, rate, force = demand(z0)
    position = np.column_stack([np.full_like(t, x0), z])
    path = _pam.TaskPath(
        position, ts=TS, velocity=np.column_stack([np.zeros_like(t), rate]),
        force=np.column_stack([force, np.zeros_like(t)]),
    )
    wall = {
        "site": 0, "kind": "wall", "point": (WALL_X, 0.0, 0.0), "normal": (-1.0, 0.0, 0.0),
        "stiffness": WALL_STIFFNESS, "damping": WALL_DAMPING,
    }
    run = simulate(arm, loop, path, duration=DURATION, initial_deg=list(START_DEG), environment=[wall],
                   title="seed000-wall")
    if run.fault is not None:
        raise _pam.PamError(f"`seed000-wall` faulted ({run.fault}): the loop did not hold")
    hand = np.array([arm.chain.point_position(q, 1, HAND)[[0, 2]] for q in run["angle"]])
    contact = -np.asarray(run["contact_wrench"])[:, 0]
    touching = np.flatnonzero(contact > 0.0)
    if touching.size == 0:
        raise _pam.PamError("`seed000-wall`: the hand never reached the wall")
    first = int(touching[0])
    velocity = np.gradient(hand[:, 0], run.time)
    before = max(first - round(0.02 / TS), 0)
    peak = float(np.max(contact[first : first + round(0.2 / TS)]))
    return WallPush(run, hand, z, force, contact, float(run.time[first]), float(velocity[before]), peak)


#: Scenario name -> function, merged into ``pam.scenarios.SCENARIOS``.
STUDIES: dict[str, Callable[..., Any]] = {"seed000-wall": wall_push}
