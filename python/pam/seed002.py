"""Seed 002 (Caldwell, Medrano-Cerda & Goodwin 1995): pole-placement design
for the braided-muscle elbow, eq. (16)-(24), and the loop gains of Fig. 6.

The numbers marked PRINTED are the paper's; everything else is computed by
the kernel's Diophantine solver and frequency-response code.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pam import _pam
from pam.plot import save

FloatArray = NDArray[np.float64]

#: Sample time: one PWM valve period (s).
TS = 0.025
#: Table 3: A = 1 + a1 z^-1 + a2 z^-2 + a3 z^-3.
A = np.array([1.0, -2.4463, 2.0028, -0.5529])
#: Table 3: B = z^-3 (b0 + b1 z^-1 + b2 z^-2) (delay 3 samples, 75 ms).
B = np.array([0.0, 0.0, 0.0, 0.0078, 0.0529, -0.0212])
#: Table 3 offset d (V).
D = -0.0237
#: Eq. (16): desired closed-loop polynomial (time constant about 700 ms).
TD = np.array([1.0, -2.64, 2.3228, -0.68112])

PRINTED_F0 = np.array([1.0, 0.8063, 0.6525, 0.4321, -0.3403])  # eq. (18)
PRINTED_G0 = np.array([13.3012, -34.5306, 30.1477, -8.8757])  # eq. (19)
PRINTED_F = np.array([1.0, 0.8063, 0.6525, 0.5229, 0.3253, 0.1086, -0.0286, -0.04335])  # eq. (22)
PRINTED_G = np.array([1.6653, -0.8472, -1.5356, -0.6826, 0.9102, 1.6601, -1.1279])  # eq. (23)
PRINTED_H = 0.0425  # eq. (24)


@dataclass(frozen=True)
class Controller:
    """One RST design: F, G and H = G(1)."""

    name: str
    f: FloatArray
    g: FloatArray
    h: float
    residual: float
    """Largest coefficient of |(1 - z^-1) A F + B G - Td|."""


@dataclass(frozen=True)
class Design:
    """Seed 002 eq. (18)-(24) reproduced."""

    minimum: Controller
    high: Controller

    def deviations(self) -> dict[str, float]:
        """Largest |computed - printed| per printed polynomial."""
        return {
            "F0": float(np.max(np.abs(self.minimum.f - PRINTED_F0))),
            "G0": float(np.max(np.abs(self.minimum.g - PRINTED_G0))),
            "F": float(np.max(np.abs(self.high.f - PRINTED_F))),
            "G": float(np.max(np.abs(self.high.g - PRINTED_G))),
            "H": abs(self.minimum.h - PRINTED_H),
        }

    def closed_loop_poles(self, controller: Controller) -> NDArray[np.complex128]:
        a_int = _pam.poly_mul(A, [1.0, -1.0])
        char = _pam.poly_mul(a_int, controller.f)
        bg = _pam.poly_mul(B, controller.g)
        n = max(len(char), len(bg))
        return _pam.poly_roots(np.pad(char, (0, n - len(char))) + np.pad(bg, (0, n - len(bg))))

    def summary(self) -> str:
        def fmt(x: FloatArray) -> str:
            return "[" + ", ".join(f"{v:.4f}" for v in x) + "]"

        dev = self.deviations()
        lines = [
            f"minimum order F0 = {fmt(self.minimum.f)}  (printed {fmt(PRINTED_F0)}, max dev {dev['F0']:.1e})",
            f"minimum order G0 = {fmt(self.minimum.g)}  (printed {fmt(PRINTED_G0)}, max dev {dev['G0']:.1e})",
            f"high order (np=2) F = {fmt(self.high.f)}  (max dev from eq. 22: {dev['F']:.4f})",
            f"high order (np=2) G = {fmt(self.high.g)}  (max dev from eq. 23: {dev['G']:.4f})",
            f"H = G(1) = {self.minimum.h:.4f} (both controllers; printed {PRINTED_H})",
            "closed-loop poles (min order): "
            + ", ".join(f"{abs(p):.3f}" for p in self.closed_loop_poles(self.minimum) if abs(p) > 0.5)
            + " (Td's), the rest at z = 0",
        ]
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(10, 4))
        axes = fig.subplots(1, 2)
        for ax, name, computed, printed in [
            (axes[0], "F", (self.minimum.f, self.high.f), (PRINTED_F0, PRINTED_F)),
            (axes[1], "G", (self.minimum.g, self.high.g), (PRINTED_G0, PRINTED_G)),
        ]:
            for c, p, label, color in zip(computed, printed, ("minimum order", "high order np=2"), ("C0", "C1")):
                ax.plot(range(len(c)), c, "o-", color=color, label=f"{label} (pam)")
                ax.plot(range(len(p)), p, "x", color="k", ms=8)
            ax.plot([], [], "x", color="k", label="printed, eq. 18-23")
            ax.set_xlabel(f"coefficient of z^-k in {name}")
            ax.set_title(f"{name}(z^-1)")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
        fig.suptitle("Seed 002 pole-placement controllers: computed vs printed")
        fig.tight_layout()
        return save(fig, path)


def design() -> Design:
    """Solves (1 - z^-1) A F + B G = Td for the Table 3 model (eq. 17):
    minimum order (eq. 18-19) and the np = 2 high-order family member
    minimising the sum of squares of G (eq. 20-23)."""
    f0, g0, h0, r0 = _pam.solve_diophantine(A, B, TD, order="minimum")
    f, g, h, r = _pam.solve_diophantine(A, B, TD, order="high", np=2)
    return Design(Controller("minimum order", f0, g0, h0, r0), Controller("high order", f, g, h, r))


@dataclass(frozen=True)
class Frequency:
    """Loop gain B G / ((1 - z^-1) A F) of both controllers (Fig. 6)."""

    hz: FloatArray
    minimum: NDArray[np.complex128]
    high: NDArray[np.complex128]
    design: Design

    def band_peak_db(self, lo: float = 10.0, hi: float = 20.0) -> tuple[float, float]:
        band = (self.hz >= lo) & (self.hz <= hi)
        return (
            float(20 * np.log10(np.max(np.abs(self.minimum[band])))),
            float(20 * np.log10(np.max(np.abs(self.high[band])))),
        )

    def bode(self, controller: Controller) -> tuple[FloatArray, FloatArray]:
        """(magnitude dB, unwrapped phase deg) of ``controller``'s loop gain on
        ``hz`` by scipy.signal.freqz from the same polynomials (in z^-1, the
        order freqz takes), independently of the kernel's evaluation."""
        from scipy.signal import freqz  # type: ignore[import-untyped]

        _, h = freqz(
            _pam.poly_mul(B, controller.g),
            _pam.poly_mul(_pam.poly_mul(A, [1.0, -1.0]), controller.f),
            worN=self.hz,
            fs=1.0 / TS,
        )
        return 20 * np.log10(np.abs(h)), np.degrees(np.unwrap(np.angle(h)))

    def summary(self) -> str:
        lo, hi = self.band_peak_db()
        return (
            f"peak loop gain over 10-20 Hz: minimum order {lo:+.1f} dB, high order {hi:+.1f} dB "
            f"({lo - hi:.1f} dB lower with the high-order controller)"
        )

    def plot(self, path: str | Path | None = None) -> Any:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(12, 6))
        grid = fig.add_gridspec(2, 2, width_ratios=(1, 1.3))
        ax_n = fig.add_subplot(grid[:, 0])
        ax_m = fig.add_subplot(grid[0, 1])
        ax_p = fig.add_subplot(grid[1, 1], sharex=ax_m)
        for gain, c, label, color in [
            (self.minimum, self.design.minimum, "minimum order", "C0"),
            (self.high, self.design.high, "high order", "C1"),
        ]:
            ax_n.plot(gain.real, gain.imag, color=color, label=label)
            magnitude, phase = self.bode(c)
            ax_m.semilogx(self.hz, magnitude, color=color, label=label)
            ax_p.semilogx(self.hz, phase, color=color, label=label)
        ax_n.plot([-1], [0], "r+", ms=12, mew=2, label="-1")
        ax_n.set_xlim(-3, 2)
        ax_n.set_ylim(-3, 2)
        ax_n.set_aspect("equal")
        ax_n.set_xlabel("Re")
        ax_n.set_ylabel("Im")
        ax_n.set_title("Nyquist of the loop gain")
        ax_n.grid(True, alpha=0.3)
        ax_n.legend(fontsize=8)
        for ax in (ax_m, ax_p):
            ax.axvspan(10, 20, color="0.9")
            ax.grid(True, which="both", alpha=0.3)
        ax_m.set_ylabel("|B G / ((1 - z^-1) A F)| (dB)")
        ax_m.set_title("Bode (Ts = 25 ms, Nyquist 20 Hz)")
        ax_m.legend(fontsize=8)
        ax_p.set_ylabel("phase (deg)")
        ax_p.set_xlabel("frequency (Hz)")
        fig.suptitle("Seed 002 Fig. 6: loop gain of the minimum- and high-order controllers")
        fig.tight_layout()
        return save(fig, path)


def frequency(n: int = 400) -> Frequency:
    """Loop gains of both designs from 0.05 Hz to just below Nyquist."""
    d = design()
    nyquist = 0.5 / TS
    # log-spaced for the Bode plot, dense near Nyquist for a smooth Nyquist curve
    hz = np.union1d(np.geomspace(0.05, nyquist * 0.999, n), np.linspace(1.0, nyquist * 0.999, n))
    return Frequency(
        hz=hz,
        minimum=_pam.loop_gain(B, d.minimum.g, A, d.minimum.f, hz, ts=TS),
        high=_pam.loop_gain(B, d.high.g, A, d.high.f, hz, ts=TS),
        design=d,
    )


#: Fig. 7-12 test sequence on the PWM elbow: (start time s, event).
ADAPTIVE_EVENTS = ((32.0, "supply 200 -> 300 kPa"), (64.0, "load +0.325 kg"), (80.0, "load removed"))
ADAPTIVE_DURATION = 96.0
#: Duty cycle that holds the elbow near 1 V at 200 kPa (the first reference).
START_DUTY = 0.22
SQUARE_LOW, SQUARE_HIGH, SQUARE_PERIOD = 1.0, 1.6, 16.0
SINE_HZ = (0.15, 0.31, 0.62)
SINE_MEAN, SINE_AMPLITUDE, SINE_DURATION = 1.3, 0.25, 40.0


def square_wave(t: FloatArray, *, smoothed: bool = False) -> FloatArray:
    """The square-wave reference (V); smoothed: through a first-order lag of
    0.5 s, as a demand filter would shape it."""
    r = np.where((t // (SQUARE_PERIOD / 2)) % 2 == 0, SQUARE_LOW, SQUARE_HIGH)
    if smoothed:
        from scipy.signal import lfilter

        # y(k) = y(k-1) + alpha (r(k) - y(k-1)), started at rest at r(0)
        alpha = 1.0 - np.exp(-TS / 0.5)
        r = lfilter([alpha], [1.0, alpha - 1.0], r, zi=[(1.0 - alpha) * r[0]])[0]
    return r


def run_adaptive(
    reference: FloatArray,
    *,
    order: str = "high",
    events: bool = True,
    regressors: str = "high_pass",
) -> tuple[FloatArray, FloatArray, _pam.AdaptiveController]:
    """The adaptive loop on the PWM elbow, one 25 ms sample per reference
    entry, with the supply and load changes of ``ADAPTIVE_EVENTS`` when
    ``events``. Returns (sensor volts, duty, controller)."""
    elbow = _pam.PwmElbow(supply_kpa=200.0)
    controller = _pam.AdaptiveController(order=order, regressors=regressors)  # type: ignore[arg-type]
    # start at rest near the first reference: settle open loop at the duty
    # that holds about 1 V, and start the controller bumplessly from it
    y = elbow.settle(START_DUTY, 400, 1)
    controller.preset(START_DUTY)
    ys, us = np.empty_like(reference), np.empty_like(reference)
    changes = {int(round(t0 / TS)): name for t0, name in ADAPTIVE_EVENTS} if events else {}
    for k, r in enumerate(reference):
        event = changes.get(k)
        if event is not None:
            if event.startswith("supply"):
                elbow.set_supply_kpa(300.0)
            elif event.startswith("load +"):
                elbow.set_load(0.325)
            else:
                elbow.set_load(0.0)
        us[k] = controller.step(float(r), y)
        y = elbow.step(us[k])
        ys[k] = y
    return ys, us, controller


@dataclass(frozen=True)
class AdaptiveStudy:
    """Seed 002 Fig. 7-13: the adaptive loop on the simulated PWM elbow."""

    time: FloatArray
    reference: FloatArray
    runs: dict[str, tuple[FloatArray, FloatArray]]
    """name -> (sensor volts, duty) for the square-wave runs."""
    sine_gain: dict[float, float]
    """Closed-loop amplitude ratio at each test frequency."""
    sine_lag_deg: dict[float, float]
    counters: dict[str, dict[str, int]]

    def settled_errors(self, name: str) -> FloatArray:
        """Mean |r - y| over the last 2 s of every half period (V)."""
        y, _ = self.runs[name]
        ref = square_wave(self.time, smoothed=name.endswith("smoothed"))
        half = SQUARE_PERIOD / 2
        errs = []
        for start in np.arange(0.0, ADAPTIVE_DURATION, half):
            window = (self.time >= start + half - 2.0) & (self.time < start + half)
            errs.append(float(np.mean(np.abs(ref[window] - y[window]))))
        return np.array(errs)

    def duty_activity(self, name: str) -> float:
        """RMS sample-to-sample change of the duty cycle: high-frequency
        control activity (the minimum-order design's 10-20 Hz loop gain)."""
        _, u = self.runs[name]
        return float(np.sqrt(np.mean(np.diff(u) ** 2)))

    def summary(self) -> str:
        lines = []
        for name in self.runs:
            e = self.settled_errors(name)
            c = self.counters[name]
            lines.append(
                f"{name}: settled error max {e.max() * 1e3:.1f} mV over {len(e)} half periods "
                f"(supply step, load on/off included); duty activity {self.duty_activity(name) * 1e3:.2f} "
                f"per mille per sample; {c['redesigns']} redesigns, {c['refused']} refused"
            )
        lines.append(
            "sinusoids: "
            + ", ".join(f"{hz} Hz gain {self.sine_gain[hz]:.2f} lag {self.sine_lag_deg[hz]:.0f} deg" for hz in SINE_HZ)
        )
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(11, 7))
        ax_y, ax_u = fig.subplots(2, 1, sharex=True)
        ax_y.plot(self.time, self.reference, "--", color="0.4", lw=1, label="reference")
        for (name, (y, u)), color in zip(self.runs.items(), ("C0", "C1", "C2")):
            ax_y.plot(self.time, y, color=color, lw=1, label=name)
            ax_u.plot(self.time, u, color=color, lw=0.7, label=name)
        for t0, event in ADAPTIVE_EVENTS:
            for ax in (ax_y, ax_u):
                ax.axvline(t0, color="0.6", lw=0.8)
            ax_y.annotate(event, (t0, SQUARE_HIGH + 0.12), fontsize=8, rotation=0, ha="left")
        ax_y.set_ylabel("position sensor (V)")
        ax_y.set_ylim(0.7, SQUARE_HIGH + 0.3)
        ax_y.grid(True, alpha=0.3)
        ax_y.legend(fontsize=8, loc="lower right")
        ax_u.set_ylabel("duty cycle")
        ax_u.set_xlabel("time (s)")
        ax_u.grid(True, alpha=0.3)
        fig.suptitle("Seed 002 Fig. 7-12: adaptive pole placement on the PWM elbow (Ts = 25 ms)")
        fig.tight_layout()
        return save(fig, path)


def adaptive_study() -> AdaptiveStudy:
    """Square-wave (and smoothed) tracking through the supply and load
    changes with the minimum- and high-order designs, then sinusoids at
    0.15, 0.31 and 0.62 Hz (Fig. 13)."""
    t: FloatArray = np.arange(int(round(ADAPTIVE_DURATION / TS)), dtype=np.float64) * TS
    reference = square_wave(t)
    runs: dict[str, tuple[FloatArray, FloatArray]] = {}
    counters: dict[str, dict[str, int]] = {}
    for name, order, smoothed in (
        ("high order", "high", False),
        ("minimum order", "minimum", False),
        ("high order, smoothed", "high", True),
    ):
        y, u, c = run_adaptive(square_wave(t, smoothed=smoothed), order=order)
        runs[name] = (y, u)
        counters[name] = c.counters()
    gains: dict[float, float] = {}
    lags: dict[float, float] = {}
    ts_sine = np.arange(int(round(SINE_DURATION / TS))) * TS
    for hz in SINE_HZ:
        r = SINE_MEAN + SINE_AMPLITUDE * np.sin(2 * np.pi * hz * ts_sine)
        y, _, _ = run_adaptive(r, events=False)
        late = ts_sine >= SINE_DURATION / 2
        basis = np.exp(-2j * np.pi * hz * ts_sine[late])
        ratio = np.sum((y[late] - y[late].mean()) * basis) / np.sum((r[late] - r[late].mean()) * basis)
        gains[hz] = float(abs(ratio))
        lags[hz] = float(-np.degrees(np.angle(ratio)))
    return AdaptiveStudy(t, reference, runs, gains, lags, counters)
