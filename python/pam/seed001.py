"""Seed 001 (Richardson et al.): joint-space control of a pneumatic-cylinder
robot joint. Section 3: a PID tuned by downhill simplex on ISTE, with and
without the linearising element (Fig. 4-5). Section 4: ARX identification
and pole placement with the demand filter H (eq. 1-2, Fig. 6-7)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pam import _pam
from pam.tuning import SimplexResult, iste, nelder_mead

FloatArray = NDArray[np.float64]

#: Sample time (s): not given by the paper; 10 ms chosen (SPEC §3).
TS = 0.01
#: Step size of the Fig. 4 test (rad), both directions from rest at 0.
STEP_RAD = 0.3
#: Samples per step response (2 s).
STEP_SAMPLES = 200
#: Valve command limits (V).
U_LIMIT = 1.0


def step_response(gains: FloatArray, *, linearising: bool, target: float) -> FloatArray:
    """Joint angle (rad) over ``STEP_SAMPLES`` under a PID with ``gains``
    (kp V/rad, ki V/(rad s), kd V s/rad) after a step from rest at 0."""
    kp, ki, kd = (float(g) for g in gains)
    joint = _pam.Joint001(linearising=linearising)
    joint.rest_at(0.0)
    pid = _pam.Pid(ts=TS, kp=kp, ki=ki, kd=kd, derivative_filter=TS, out_min=-U_LIMIT, out_max=U_LIMIT)
    angle = joint.angle
    y = np.empty(STEP_SAMPLES)
    for k in range(STEP_SAMPLES):
        angle = joint.step(pid.update(target, angle))
        y[k] = angle
    return y


def iste_cost(gains: FloatArray, *, linearising: bool) -> float:
    """ISTE of the positive plus the negative step (seed 001 section 3)."""
    if np.any(np.asarray(gains) < 0):
        return float("inf")
    t = np.arange(STEP_SAMPLES) * TS
    return sum(
        iste(t, target - step_response(gains, linearising=linearising, target=target))
        for target in (STEP_RAD, -STEP_RAD)
    )


@dataclass(frozen=True)
class TunedPid:
    linearising: bool
    search: SimplexResult
    initial_cost: float
    up: FloatArray = field(repr=False)
    down: FloatArray = field(repr=False)

    @property
    def overshoot_percent(self) -> tuple[float, float]:
        return (
            100 * max(0.0, float(np.max(self.up - STEP_RAD))) / STEP_RAD,
            100 * max(0.0, float(np.max(-STEP_RAD - self.down))) / STEP_RAD,
        )

    @property
    def asymmetry(self) -> float:
        """Largest |y_up(t) + y_down(t)| (rad): 0 for mirror-image responses."""
        return float(np.max(np.abs(self.up + self.down)))


@dataclass(frozen=True)
class PidStudy:
    """Seed 001 Fig. 4: optimised PID with and without linearisation."""

    plain: TunedPid
    linearised: TunedPid

    def summary(self) -> str:
        lines = []
        for r in (self.plain, self.linearised):
            kp, ki, kd = r.search.x
            up, down = r.overshoot_percent
            lines.append(
                f"{'with' if r.linearising else 'without'} linearising element: kp {kp:.3f}, ki {ki:.3f}, "
                f"kd {kd:.4f}; ISTE {r.search.cost:.2e} (start {r.initial_cost:.2e}, "
                f"{r.search.evaluations} runs); overshoot +{up:.0f} % / -{down:.0f} %; "
                f"asymmetry {r.asymmetry * 1e3:.1f} mrad"
            )
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None, *, show: bool = False) -> Any:
        import matplotlib

        if not show:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        t = np.arange(STEP_SAMPLES) * TS
        fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
        for ax, r in zip(axes, (self.plain, self.linearised)):
            ax.plot(t, r.up, color="C0", label="positive step")
            ax.plot(t, -r.down, color="C3", label="negative step (mirrored)")
            ax.axhline(STEP_RAD, color="0.4", ls="--", lw=1)
            ax.set_title(f"{'with' if r.linearising else 'without'} linearising element")
            ax.set_xlabel("time (s)")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8, loc="lower right")
        axes[0].set_ylabel("joint 3 angle (rad)")
        fig.suptitle("Seed 001 Fig. 4: PID tuned by downhill simplex on ISTE, +/-0.3 rad steps")
        fig.tight_layout()
        return _finish(fig, path, show)


def pid_study(initial: tuple[float, float, float] = (1.0, 0.5, 0.02)) -> PidStudy:
    """Tunes the joint PID by Nelder-Mead on ISTE without and with the
    linearising element (each from the same initial gains)."""
    results = []
    for linearising in (False, True):

        def cost(x: FloatArray, lin: bool = linearising) -> float:
            return iste_cost(x, linearising=lin)

        search = nelder_mead(cost, initial, step=[0.5, 0.5, 0.02], x_tol=1e-4, f_tol=1e-10, max_iterations=400)
        results.append(
            TunedPid(
                linearising=linearising,
                search=search,
                initial_cost=cost(np.asarray(initial)),
                up=step_response(search.x, linearising=linearising, target=STEP_RAD),
                down=step_response(search.x, linearising=linearising, target=-STEP_RAD),
            )
        )
    return PidStudy(plain=results[0], linearised=results[1])


def _finish(fig: Any, path: str | Path | None, show: bool) -> Any:
    import matplotlib.pyplot as plt

    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110)
    if show:
        plt.show()
    else:
        plt.close(fig)
    return fig
