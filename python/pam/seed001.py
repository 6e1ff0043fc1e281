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
from scipy.optimize import OptimizeResult  # type: ignore[import-untyped]

from pam import _pam
from pam.plot import save
from pam.tuning import iste, nelder_mead

FloatArray = NDArray[np.float64]

#: Sample time (s): not given by the paper; 10 ms chosen (gap fill, docs/model.md).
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
    search: OptimizeResult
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
                f"kd {kd:.4f}; ISTE {r.search.fun:.2e} (start {r.initial_cost:.2e}, "
                f"{r.search.nfev} runs); overshoot +{up:.0f} % / -{down:.0f} %; "
                f"asymmetry {r.asymmetry * 1e3:.1f} mrad"
            )
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        from matplotlib.figure import Figure

        t = np.arange(STEP_SAMPLES) * TS
        fig = Figure(figsize=(11, 4))
        axes = fig.subplots(1, 2, sharey=True)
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
        return save(fig, path)


def pid_study(initial: tuple[float, float, float] = (1.0, 0.5, 0.02)) -> PidStudy:
    """Tunes the joint PID by Nelder-Mead (scipy's) on ISTE without and
    with the linearising element (each from the same initial gains)."""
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



#: Section 4: desired closed-loop poles.
RST_POLES = (0.3 + 0.05j, 0.3 - 0.05j)
#: Section 4: the demand filter's cut-off (Hz).
DEMAND_FILTER_HZ = 6.0
#: Eq. (1): A = 1 - 1.76 z^-1 + 0.76 z^-2, B = 0.0845 z^-2.
EQ1_A = np.array([1.0, -1.76, 0.76])
EQ1_B = np.array([0.0, 0.0, 0.0845])


@dataclass(frozen=True)
class RstStudy:
    """Seed 001 section 4: identify eq. (1), place the poles, add H."""

    identified_a: FloatArray
    identified_b: FloatArray
    poles: NDArray[np.complex128]
    """Closed-loop poles of the design on the identified model (no filter)."""
    poles_filtered: NDArray[np.complex128]
    reference: FloatArray = field(repr=False)
    y_plain: FloatArray = field(repr=False)
    y_filtered: FloatArray = field(repr=False)
    u_plain: FloatArray = field(repr=False)
    u_filtered: FloatArray = field(repr=False)
    reference_response_gap: float
    """Largest |y_plain - y_filtered| for the noise-free step (rad)."""
    noise_std: float

    @property
    def settled(self) -> slice:
        return slice(len(self.reference) // 2 + 100, None)

    @property
    def control_noise_ratio(self) -> float:
        """std of u without H / with H, on the settled, noisy part."""
        s = self.settled
        return float(np.std(self.u_plain[s]) / np.std(self.u_filtered[s]))

    def summary(self) -> str:
        a, b = self.identified_a, self.identified_b
        return (
            f"identified A = [1, {a[0]:.4f}, {a[1]:.4f}], B = {b[0]:.4f} z^-2 (eq. 1: -1.76, 0.76, 0.0845)\n"
            f"  closed-loop poles: {', '.join(f'{p.real:.3f}{p.imag:+.3f}j' for p in self.poles if abs(p) > 1e-6)}"
            f"; with H the filter pole joins them at {max(abs(p) for p in self.poles_filtered):.4f}\n"
            f"  noise-free step responses with and without H differ by {self.reference_response_gap:.1e} rad; "
            f"with {self.noise_std * 1e3:.1f} mrad measurement noise the control signal's std drops "
            f"{self.control_noise_ratio:.1f}x with H"
        )

    def plot(self, path: str | Path | None = None) -> Any:
        from matplotlib.figure import Figure

        t = np.arange(len(self.reference)) * TS
        fig = Figure(figsize=(9, 6.5))
        ax_y, ax_u = fig.subplots(2, 1, sharex=True)
        ax_y.plot(t, self.reference, "--", color="0.4", label="demand")
        ax_y.plot(t, self.y_plain, color="C0", lw=1, label="without H filter")
        ax_y.plot(t, self.y_filtered, color="C1", lw=1, label="with H filter (6 Hz)")
        ax_y.set_ylabel("measured joint angle (rad)")
        ax_y.grid(True, alpha=0.3)
        ax_y.legend(fontsize=8)
        ax_u.plot(t, self.u_plain, color="C0", lw=0.8, label="without H filter")
        ax_u.plot(t, self.u_filtered, color="C1", lw=0.8, label="with H filter")
        ax_u.set_ylabel("control signal (V)")
        ax_u.set_xlabel("time (s)")
        ax_u.grid(True, alpha=0.3)
        ax_u.legend(fontsize=8)
        fig.suptitle(
            f"Seed 001 Fig. 7: pole placement (0.3 +/- 0.05i) with and without the demand filter; "
            f"u noise {self.control_noise_ratio:.1f}x lower",
            fontsize=10,
        )
        fig.tight_layout()
        return save(fig, path)


def _closed_loop(
    controller: _pam.RstController, reference: FloatArray, *, noise_std: float, seed: int
) -> tuple[FloatArray, FloatArray]:
    plant = _pam.ArxPlant("seed001", measurement_noise=noise_std, seed=seed)
    y = np.empty_like(reference)
    u = np.empty_like(reference)
    reading = plant.output
    for k, r in enumerate(reference):
        u[k] = controller.step(float(r), reading)
        reading = plant.step(u[k])
        y[k] = reading
    return y, u


def rst_study(*, noise_std: float = 2e-3, samples: int = 2000, seed: int = 3) -> RstStudy:
    """Identifies eq. (1) from PRBS data of the ARX plant, designs the pole
    placement for 0.3 +/- 0.05i on the identified model, and runs a 0.2 rad
    step with and without the 6 Hz demand filter, first noise-free (the
    reference responses must coincide), then with measurement noise."""
    rng = np.random.default_rng(seed)
    plant = _pam.ArxPlant("seed001", equation_noise=1e-4, seed=seed)
    u_id = 0.2 * np.sign(rng.standard_normal(samples))
    y_id = np.empty(samples)
    reading = plant.output
    for k, v in enumerate(u_id):
        y_id[k] = reading
        reading = plant.step(float(v))
    fit = _pam.identify_arx(u_id, y_id, na=2, nb=1, delay=2)
    a = np.concatenate([[1.0], fit["a"]])
    b = np.concatenate([[0.0, 0.0], fit["b"]])
    am = np.real(np.poly(RST_POLES))

    def controller(filtered: bool) -> _pam.RstController:
        return _pam.RstController(a, b, am, ts=TS, demand_filter_hz=DEMAND_FILTER_HZ if filtered else None)

    def characteristic_roots(c: _pam.RstController) -> NDArray[np.complex128]:
        char: FloatArray = np.polynomial.polynomial.polyadd(np.convolve(a, c.r), np.convolve(b, c.g))
        return _pam.poly_roots(char)

    n = 300
    reference = np.where(np.arange(2 * n) < 50, 0.0, 0.2)
    quiet_plain, _ = _closed_loop(controller(False), reference, noise_std=0.0, seed=seed)
    quiet_filtered, _ = _closed_loop(controller(True), reference, noise_std=0.0, seed=seed)
    y_plain, u_plain = _closed_loop(controller(False), reference, noise_std=noise_std, seed=seed)
    y_filtered, u_filtered = _closed_loop(controller(True), reference, noise_std=noise_std, seed=seed)
    return RstStudy(
        identified_a=np.asarray(fit["a"]),
        identified_b=np.asarray(fit["b"]),
        poles=characteristic_roots(controller(False)),
        poles_filtered=characteristic_roots(controller(True)),
        reference=reference,
        y_plain=y_plain,
        y_filtered=y_filtered,
        u_plain=u_plain,
        u_filtered=u_filtered,
        reference_response_gap=float(np.max(np.abs(quiet_plain - quiet_filtered))),
        noise_std=noise_std,
    )
