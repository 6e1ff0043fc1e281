"""Seed 004: Yu, Rosen, Li, *PID admittance control for an upper limb
exoskeleton*. The paper has no experiments of its own; these are ours, on
the simulated EXO-UL7 (``pam.Arm.seed004()``) worn by a simulated human
(``docs/task-space.md``, "Seed 004"):

* ``seed004-admittance``: the human (a second-order impedance pushing the
  handle towards its own target, section III) reaches out and back; the
  PID admittance front (eq. 14-15) tuned by each rule the paper lists
  (eq. 16, its refs. [16]/[6], Ziegler-Nichols, Cohen-Coon) moves the
  task-space PID's reference (eq. 19, 25); the contact force's RMS per rule,
  and a stiff arm (no admittance) for scale.
* ``seed004-theorem1``: gains from the Theorem 1 checker (eq. 21) drive the
  arm to a task-space set-point from random large initial errors; gains
  that violate eq. (21) for contrast.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from pam import _pam
from pam.plot import save
from pam.run import Run

FloatArray = NDArray[np.float64]

#: The pose the arm starts in (deg): shoulder flexed 30, abducted 20, the
#: elbow at 90, the wrist flexed 10: the handle in front of the chest.
START_DEG: Final = (30.0, 20.0, 0.0, 90.0, 0.0, 10.0, 0.0)

#: The human's hand impedance ``K_m`` (N/m), ``T_m`` (s), ``xi_m``
#: (``pam_core::presets::seed004::seed004_human``) and, for the two
#: process-control rules, a dead time ``tau_m`` (s): the electromechanical
#: delay of human muscle, about 50 ms (Cavanagh & Komi, *Electromechanical
#: delay in human skeletal muscle under concentric and eccentric
#: contractions*, 1979).
HUMAN: Final = {"gain": 300.0, "time_constant": 0.1, "damping_ratio": 0.7}
DEAD_TIME: Final = 0.05

#: The task-space PID behind the admittance (eq. 19 with eq. 25's gravity
#: compensation from the arm's own model): per row x, y, z (N/m, N/(m s),
#: N s/m), the three orientation rows (N m/rad, ...) and the swivel row.
TASK_KP: Final = (2000.0, 2000.0, 2000.0, 60.0, 60.0, 60.0, 20.0)
TASK_KI: Final = (0.0,) * 7
TASK_KD: Final = (100.0, 100.0, 100.0, 2.0, 2.0, 2.0, 1.0)

#: The human's reach: from the start out by ``REACH`` (m, base frame) and
#: back, minimum-jerk segments of ``MOVE`` s with holds, ``DURATION`` s in all.
REACH: Final = (0.10, 0.08, 0.06)
MOVE: Final = 2.0
HOLD: Final = 1.5
DURATION: Final = 0.5 + MOVE + HOLD + MOVE + HOLD
#: Spacing of the path's points (s); the human's filter smooths between them.
PATH_STEP: Final = 0.25
#: The window at the end of each hold over which the residual force is taken (s).
WINDOW: Final = 0.5

#: The tuning rules compared (``pam.admittance_tuning``), and "stiff": no admittance.
RULES: Final = ("seed004", "reference16", "ziegler_nichols", "cohen_coon")
LABELS: Final = {
    "seed004": "eq. (16)",
    "reference16": "refs. [16]/[6]",
    "ziegler_nichols": "Ziegler-Nichols",
    "cohen_coon": "Cohen-Coon",
    "ours": "ours (crossover 6 rad/s)",
    "stiff": "no admittance (stiff)",
}
#: Our admittance, for contrast with the printed rules (none of which the
#: paper applies to numbers): the human's stiffness times the proportional
#: admittance is the crossover of the human-admittance loop, ``K_m B_a =
#: OURS_CROSSOVER`` (rad/s), well below the task PID's bandwidth and above
#: a reach's; an integral time of ``OURS_TI`` s; no derivative.
OURS_CROSSOVER: Final = 6.0
OURS_TI: Final = 1.0


def handle(arm: _pam.Arm, q: FloatArray) -> FloatArray:
    """The handle's base-frame position (m) at joint angles ``q`` (rad), ``(n, 3)`` or ``(3,)``."""
    link, point = arm.sites[0]
    return np.asarray(arm.chain.point_position(q, link, point))


def reach_path(start: FloatArray) -> list[tuple[float, tuple[float, float, float]]]:
    """The human's target path: minimum-jerk out, hold, back, hold (time s, point m)."""

    def smooth(s: float) -> float:
        s = min(max(s, 0.0), 1.0)
        return 10 * s**3 - 15 * s**4 + 6 * s**5

    out_at, back_at = 0.5, 0.5 + MOVE + HOLD
    points = []
    for t in np.arange(0.0, DURATION + 1e-9, PATH_STEP):
        share = smooth((t - out_at) / MOVE) - smooth((t - back_at) / MOVE)
        p = start + share * np.asarray(REACH)
        points.append((float(t), (float(p[0]), float(p[1]), float(p[2]))))
    return points


def human_target(path: list[tuple[float, tuple[float, float, float]]], time: FloatArray) -> FloatArray:
    """The path interpolated linearly at ``time`` (s), as the kernel's human does, ``(n, 3)``."""
    times = np.array([t for t, _ in path])
    points = np.array([p for _, p in path])
    return np.stack([np.interp(time, times, points[:, k]) for k in range(3)], axis=1)


def admittance_gains(rule: str) -> tuple[float, float, float]:
    """``(B_a, D_a, M_a)`` of eq. (15) from a tuning rule on the human model
    (as printed), or ``"ours"`` (``OURS_CROSSOVER``)."""
    if rule == "ours":
        b = OURS_CROSSOVER / HUMAN["gain"]
        return (b, b / OURS_TI, 0.0)
    if rule in ("seed004", "reference16"):
        g = _pam.admittance_tuning(rule, gain=HUMAN["gain"], time_constant=HUMAN["time_constant"],
                                   damping_ratio=HUMAN["damping_ratio"])
    else:
        g = _pam.admittance_tuning(rule, gain=HUMAN["gain"], time_constant=HUMAN["time_constant"],
                                   dead_time=DEAD_TIME)
    return (float(g["proportional"]), float(g["integral"]), float(g["derivative"]))


def run_loop(
    arm: _pam.Arm,
    loop: _pam.PidAdmittanceLoop,
    duration: float,
    title: str,
    **options: Any,
) -> Run:
    """``simulate_arm`` of ``loop`` holding ``START_DEG`` (or ``initial_deg``), as a ``Run``."""
    trajectory = _pam.JointTrajectory(list(START_DEG), ts=loop.ts)
    raw = _pam.simulate_arm(arm, loop, trajectory, duration=duration, **options)
    fault = raw.pop("fault")
    for key in ("fault_windows", "reset_times"):
        raw.pop(key, None)
    return Run(signals=raw, fault=fault, title=title, extras={}, injected=(), resets=())


# --- seed004-admittance ----------------------------------------------------------------


@dataclass(frozen=True)
class AdmittanceStudy:
    """seed004-admittance: the human reaches out and back wearing the arm,
    under the PID admittance tuned by each rule."""

    target: FloatArray
    """The human's target ``r(t)`` (m), ``(n, 3)``."""
    hand: dict[str, FloatArray]
    """Per rule the handle's position (m), ``(n, 3)``."""
    gains: dict[str, tuple[float, float, float]]
    """Per rule ``(B_a, D_a, M_a)`` (m/(N s), m/(N s^2), m/N read as SI)."""
    runs: dict[str, Run]

    def force(self, key: str) -> FloatArray:
        """The human's force on the handle (N), ``(n, 3)``."""
        return np.asarray(self.runs[key]["contact_wrench"])[:, 0:3]

    def rms(self, key: str) -> float:
        """The contact force's RMS over the run (N, norm; after a fault the
        arm is unpowered, so only a run without one means something)."""
        f = self.force(key)
        return float(np.sqrt(np.mean(np.sum(f * f, axis=1)))) if np.all(np.isfinite(f)) else float("nan")

    def residual(self, key: str) -> float:
        """The mean contact force (N, norm) over the last ``WINDOW`` s of both holds."""
        t = self.runs[key].time
        ends = (0.5 + MOVE + HOLD, DURATION)
        mask = np.zeros(len(t), bool)
        for end in ends:
            mask |= (t >= end - WINDOW) & (t < end)
        return float(np.linalg.norm(self.force(key)[mask], axis=1).mean())

    def summary(self) -> str:
        lines = []
        for key, run in self.runs.items():
            g = self.gains.get(key)
            gains = "" if g is None else f"B_a {g[0]:.3g}, D_a {g[1]:.3g}, M_a {g[2]:.3g}; "
            err = np.linalg.norm(self.hand[key] - self.target, axis=1)
            state = f"FAULT {run.fault}" if run.fault else (
                f"force RMS {self.rms(key):.1f} N, at the end of the holds {self.residual(key):.2f} N, "
                f"hand to target max {err.max() * 1e3:.0f} mm")
            lines.append(f"{LABELS[key]:>22}: {gains}{state}")
        lines.append(
            "units: eq. (16) gives K_c = 20 xi T / K_m in s m/N where eq. (15) needs m/(N s), and refs. [16]/[6]'s "
            "T_d = (T_m + 0.1 xi_m)/(0.8 T_m xi_m) adds seconds to a number; read as SI, the rules give gains that "
            "differ by orders of magnitude, so the comparison ranks the printed formulas in SI, not the rules as "
            "their authors meant them (the paper states no units)"
        )
        lines.append(
            f"eq. (16) as printed halves the stiff arm's contact force but does not keep it near zero "
            f"({self.rms('seed004'):.1f} N RMS); our admittance (B_a = {OURS_CROSSOVER:g} rad/s / K_m, T_i "
            f"{OURS_TI:g} s) keeps it to {self.rms('ours'):.1f} N: the loop can, the printed rules do not"
        )
        lines.append("seed 004 prints no experiment: no number to compare")
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """Contact force norm (N) and the handle's displacement along the reach (mm)
        per rule, a run that latched a fault cut at the fault; writes a PNG when
        ``path`` is given. Returns the figure."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(12.5, 7.0))
        ax_f, ax_x = fig.subplots(2, 1, sharex=True)
        first = next(iter(self.runs.values()))
        u = np.asarray(REACH) / np.linalg.norm(REACH)
        start = self.target[0]
        ax_x.plot(first.time, (self.target - start) @ u * 1e3, "k-", lw=1.8, label="human's target r(t)")
        top = 1.0
        for key, run in self.runs.items():
            f = np.linalg.norm(self.force(key), axis=1)
            code = np.asarray(run["fault_code"])
            end = int(np.argmax(code != 0)) if np.any(code != 0) else len(f)
            if end < len(f):
                label = f"{LABELS[key]} (unstable: safety gate at {run.time[end]:.2f} s, cut there)"
            else:
                label = f"{LABELS[key]} (RMS {self.rms(key):.1f} N)"
            ax_f.plot(run.time[:end], f[:end], lw=1.0, label=label)
            ax_x.plot(run.time[:end], (self.hand[key][:end] - start) @ u * 1e3, lw=1.0, label=LABELS[key])
            top = max(top, float(np.max(f[:end], initial=0.0)))
        ax_f.set_ylabel("contact force |f| (N)")
        ax_f.set_ylim(0, 1.1 * top)
        ax_x.set_ylabel("handle along the reach (mm)")
        ax_x.set_xlabel("time (s)")
        for ax in (ax_f, ax_x):
            ax.grid(True, alpha=0.3)
            # beside the axes: the unstable runs' peaks reach every corner
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.suptitle("seed004-admittance: simulated human reaching with the EXO-UL7, PID admittance per tuning rule",
                     fontsize=10)
        fig.tight_layout()
        return save(fig, path)


def admittance_loop(arm: _pam.Arm, gains: tuple[float, float, float]) -> _pam.PidAdmittanceLoop:
    """The loop with ``gains`` on the three position rows, none on orientation."""
    return _pam.PidAdmittanceLoop(arm, admittance=[gains] * 3 + [(0.0, 0.0, 0.0)] * 3,
                                  kp=list(TASK_KP), ki=list(TASK_KI), kd=list(TASK_KD))


def seed004_admittance(**_: object) -> AdmittanceStudy:
    """Seed 004 eq. (14)-(16): the PID admittance with each tuning rule, a simulated human reaching.

    The human pushes the EXO-UL7's handle towards its own minimum-jerk
    reach and back; the contact force's RMS per rule and a stiff arm."""
    arm = _pam.Arm.seed004()
    start = handle(arm, np.radians(START_DEG))
    path = reach_path(start)
    human = [{"site": 0, "kind": "human", "path": path, **HUMAN}]
    runs, hands, gains = {}, {}, {}
    for key in (*RULES, "ours", "stiff"):
        g = admittance_gains(key) if key != "stiff" else (0.0, 0.0, 0.0)
        if key != "stiff":
            gains[key] = g
        run = run_loop(arm, admittance_loop(arm, g), DURATION, f"seed004-admittance {LABELS[key]}",
                       environment=human, every=5)
        runs[key] = run
        hands[key] = handle(arm, np.asarray(run["angle"]))
    target = human_target(path, next(iter(runs.values())).time)
    return AdmittanceStudy(target, hands, gains, runs)


# --- seed004-theorem1 ------------------------------------------------------------------

#: The workspace Theorem 1 is checked over: each joint ``START_DEG +/- SPAN_DEG``,
#: ``SAMPLES`` nodes per joint; the starts are drawn from it.
SPAN_DEG: Final = 20.0
SAMPLES: Final = 3
STARTS: Final = 6
SEED: Final = 4
SETTLE: Final = 20.0
#: "Converged": the handle within this of the set-point (m).
TOLERANCE: Final = 0.01
AXES: Final = ("vx", "vy", "vz", "wx", "wy", "wz")
#: The gain sets: from the checker's smallest gains, ``K_p`` times
#: ``kp``, then ``K_d`` times ``kd`` of its bound and ``K_i`` times ``ki`` of its
#: bound at that ``K_p``; "theorem" satisfies eq. (21), "violating" breaks all three.
GAIN_SETS: Final = {"theorem": (1.5, 0.9, 1.2), "violating": (1.5, 5.0, 0.5)}


@dataclass(frozen=True)
class TheoremStudy:
    """seed004-theorem1: PID (eq. 19, no gravity compensation) to a
    task-space set-point from random starts, gains from eq. (21) and gains
    that violate it."""

    report: dict[str, Any]
    """``check_theorem1``'s report of the workspace (the smallest gains)."""
    gains: dict[str, tuple[float, float, float]]
    """Per set ``(K_p, K_i, K_d)``, the same on every row."""
    holds: dict[str, bool]
    """Per set: does eq. (21) hold (the checker on those gains)."""
    errors: dict[str, list[FloatArray]]
    """Per set, per start, the handle's distance to the set-point (m) per row."""
    runs: dict[str, list[Run]]

    def final(self, key: str) -> list[float]:
        """Per start the final error (m); NaN for a run that faulted."""
        return [float(e[-1]) if r.fault is None else float("nan") for e, r in zip(self.errors[key], self.runs[key])]

    def settle(self, key: str) -> list[float]:
        """Per start the time (s) after which the error stays below ``TOLERANCE`` (NaN if never)."""
        out = []
        for e, r in zip(self.errors[key], self.runs[key]):
            above = np.flatnonzero(e >= TOLERANCE)
            if r.fault is not None or (len(above) and above[-1] == len(e) - 1):
                out.append(float("nan"))
            else:
                out.append(float(r.time[above[-1] + 1]) if len(above) else 0.0)
        return out

    def summary(self) -> str:
        plain = self.report["plain"]
        lines = [
            f"over the workspace: lambda_m(M_x) {self.report['inertia_min']:.4g}, lambda_M(M_x) "
            f"{self.report['inertia_max']:.4g}, k_g {plain['k_g']:.4g}; smallest K_p {plain['smallest']['kp']:.4g}, "
            f"K_d {plain['smallest']['kd']:.4g}, K_i at most {plain['smallest']['ki_max']:.4g}"
        ]
        for key, (kp, ki, kd) in self.gains.items():
            final, settle = np.array(self.final(key)), np.array(self.settle(key))
            faults = sum(r.fault is not None for r in self.runs[key])
            start = max(float(e[0]) for e in self.errors[key])
            settled = settle[np.isfinite(settle)]
            reach = (f"all {len(settled)} within {TOLERANCE * 1e3:.0f} mm after {settled.max():.2f} s"
                     if len(settled) == STARTS - faults else f"{STARTS - faults - len(settled)} not within "
                     f"{TOLERANCE * 1e3:.0f} mm in {SETTLE:g} s")
            lines.append(
                f"{key:>9} (K_p {kp:.4g}, K_i {ki:.4g}, K_d {kd:.4g}; eq. (21) {'holds' if self.holds[key] else 'violated'}): "
                f"{STARTS} starts {min(float(e[0]) for e in self.errors[key]) * 1e3:.0f} to {start * 1e3:.0f} mm off, "
                f"worst final error {np.nanmax(final) * 1e3:.1f} mm, {reach}"
                + (f"; {faults} run(s) tripped the safety gate (angle jump: a joint moving faster than the "
                   "gate's plausibility limit), left out" if faults else "")
            )
        lines.append(
            "eq. (21) asks one bound of every row, m and rad alike (lambda_m over all 7 rows); its K_i bound "
            "(beta lambda_m(K_p) / lambda_M(M_x)) is small, so the integral removes the gravity offset slowly: the "
            "theorem's gains converge, but slowly; gains violating the K_i and K_d bounds converge faster here: the "
            "theorem is sufficient, not necessary"
        )
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """The handle's distance to the set-point (mm, log scale) per start and
        gain set; writes a PNG when ``path`` is given. Returns the figure."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(9.5, 6.0))
        axes = fig.subplots(1, len(self.gains), sharey=True)
        for ax, key in zip(np.atleast_1d(axes), self.gains):
            for e, r in zip(self.errors[key], self.runs[key]):
                ax.semilogy(r.time, np.maximum(e, 1e-5) * 1e3, lw=0.9, ls="-" if r.fault is None else ":")
            ax.axhline(TOLERANCE * 1e3, color="k", lw=0.8, ls="--", label=f"{TOLERANCE * 1e3:.0f} mm")
            kp, ki, kd = self.gains[key]
            ax.set_title(f"{key}: K_p {kp:.0f}, K_i {ki:.1f}, K_d {kd:.1f}\neq. (21) "
                         f"{'holds' if self.holds[key] else 'violated'}", fontsize=9)
            ax.set_xlabel("time (s)")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
        np.atleast_1d(axes)[0].set_ylabel("handle to set-point (mm); dotted: run faulted")
        fig.suptitle("seed004-theorem1: task-space PID (eq. 19) on the EXO-UL7 from random starts", fontsize=10)
        fig.tight_layout()
        return save(fig, path)


def seed004_theorem1(**_: object) -> TheoremStudy:
    """Seed 004 Theorem 1 (eq. 21): checker gains to a set-point from random large errors.

    The gains from ``check_theorem1`` over the workspace, and gains that
    violate all three conditions, from the same random starts."""
    arm = _pam.Arm.seed004()
    link, point = arm.sites[0]
    q0 = np.radians(START_DEG)
    span = np.radians(SPAN_DEG)
    box = {"lower": list(q0 - span), "upper": list(q0 + span), "axes": AXES, "samples": SAMPLES,
           "b": [[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]], "link": link, "point": point}

    def check(kp: float, ki: float, kd: float) -> dict[str, Any]:
        return _pam.check_theorem1(arm.chain, kp=[kp] * 7, ki=[ki] * 7, kd=[kd] * 7, **box)

    report = check(1.0, 1.0, 1.0)
    smallest = report["plain"]["smallest"]
    goal = handle(arm, q0)
    rng = np.random.default_rng(SEED)
    starts = [np.asarray(START_DEG) + rng.uniform(-SPAN_DEG, SPAN_DEG, 7) for _ in range(STARTS)]
    gains, holds, errors, runs = {}, {}, {}, {}
    for key, (fp, fi, fd) in GAIN_SETS.items():
        kp = fp * smallest["kp"]
        bounds = check(kp, 1.0, 1.0)["plain"]["bounds"]
        g = (kp, fi * bounds["ki"], fd * bounds["kd"])
        gains[key], holds[key] = g, bool(check(*g)["plain"]["hold"])
        errors[key], runs[key] = [], []
        for start in starts:
            loop = _pam.PidAdmittanceLoop(arm, admittance=(0.0, 0.0, 0.0), kp=[g[0]] * 7, ki=[g[1]] * 7,
                                          kd=[g[2]] * 7, gravity=False)
            run = run_loop(arm, loop, SETTLE, f"seed004-theorem1 {key}", initial_deg=list(start), every=20)
            runs[key].append(run)
            errors[key].append(np.linalg.norm(handle(arm, np.asarray(run["angle"])) - goal, axis=1))
    return TheoremStudy(report, gains, holds, errors, runs)


#: Scenario name -> function, merged into ``pam.scenarios.SCENARIOS``.
STUDIES: dict[str, Callable[..., Any]] = {
    "seed004-admittance": seed004_admittance,
    "seed004-theorem1": seed004_theorem1,
}
