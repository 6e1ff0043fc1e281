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

    def plot(self, path: str | Path | None = None, *, show: bool = False) -> Any:
        import matplotlib

        if not show:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(10, 4))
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
        return _finish(fig, path, show)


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

    def band_peak_db(self, lo: float = 10.0, hi: float = 20.0) -> tuple[float, float]:
        band = (self.hz >= lo) & (self.hz <= hi)
        return (
            float(20 * np.log10(np.max(np.abs(self.minimum[band])))),
            float(20 * np.log10(np.max(np.abs(self.high[band])))),
        )

    def summary(self) -> str:
        lo, hi = self.band_peak_db()
        return (
            f"peak loop gain over 10-20 Hz: minimum order {lo:+.1f} dB, high order {hi:+.1f} dB "
            f"({lo - hi:.1f} dB lower with the high-order controller)"
        )

    def plot(self, path: str | Path | None = None, *, show: bool = False) -> Any:
        import matplotlib

        if not show:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (ax_n, ax_b) = plt.subplots(1, 2, figsize=(11, 4.5))
        for gain, label, color in [(self.minimum, "minimum order", "C0"), (self.high, "high order", "C1")]:
            ax_n.plot(gain.real, gain.imag, color=color, label=label)
            ax_b.semilogx(self.hz, 20 * np.log10(np.abs(gain)), color=color, label=label)
        ax_n.plot([-1], [0], "r+", ms=12, mew=2, label="-1")
        ax_n.set_xlim(-3, 2)
        ax_n.set_ylim(-3, 2)
        ax_n.set_aspect("equal")
        ax_n.set_xlabel("Re")
        ax_n.set_ylabel("Im")
        ax_n.set_title("Nyquist of the loop gain")
        ax_n.grid(True, alpha=0.3)
        ax_n.legend(fontsize=8)
        ax_b.axvspan(10, 20, color="0.9")
        ax_b.set_xlabel("frequency (Hz)")
        ax_b.set_ylabel("|B G / ((1 - z^-1) A F)| (dB)")
        ax_b.set_title("Bode magnitude (Ts = 25 ms, Nyquist 20 Hz)")
        ax_b.grid(True, which="both", alpha=0.3)
        ax_b.legend(fontsize=8)
        fig.suptitle("Seed 002 Fig. 6: loop gain of the minimum- and high-order controllers")
        fig.tight_layout()
        return _finish(fig, path, show)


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
    )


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
