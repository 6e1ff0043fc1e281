"""Seed 002 Fig. 3: Caldwell's braided muscle over its interweave angle.

Caldwell, Medrano-Cerda & Goodwin, *Control of pneumatic muscle actuators*
(IEEE Control Systems Magazine 1995), eq. (1)-(10) and Table 2: the braid's
length, diameter, surface area and volume follow from the interweave angle
``a`` (eq. 1-7, ``h = 152 mm``, ``f = 14.5 mm``), and the force of the
sealed muscle from the reciprocal pressure-volume law (eq. 8-10). Fig. 3
plots the surface area, the volume and the force, normalised, against the
angle. The kernel's model is ``pam_core::plant::caldwell`` (``pam.CaldwellMuscle``).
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

#: Table 2: (state, length mm, diameter mm, interweave angle deg).
TABLE_2 = (("compressed", 52.0, 14.2, 70.0), ("natural", 79.0, 12.7, 59.3), ("extended", 143.0, 4.8, 20.0))
#: The paper's angles of maximum surface area and volume (deg).
PAPER_AREA_PEAK_DEG = 45.0
PAPER_VOLUME_PEAK_DEG = 54.5
#: "output force ranges from 50N-75N at 200kPa" (N, gauge bar).
PAPER_FORCE_RANGE_N = (50.0, 75.0)
PAPER_FORCE_PRESSURE_BAR = 2.0


@dataclass(frozen=True)
class MuscleStudy:
    """seed002-fig3: the braided muscle's normalised relationships."""

    angle_deg: FloatArray
    """Interweave angles over the braid's geometric range (deg)."""
    surface_area: FloatArray
    """Eq. (6), normalised by its maximum."""
    volume: FloatArray
    """Eq. (7), normalised by its maximum."""
    force_angle_deg: FloatArray
    """The model's range, Table 2's 20..70 deg (deg)."""
    normalised_force: FloatArray
    """Eq. (9) over eq. (8), ``F / Fmin`` of the sealed muscle."""
    table: list[tuple[str, float, float, float, float, float]]
    """Per Table 2 state: (name, length mm, model length mm, diameter mm,
    model diameter mm, angle deg)."""
    force_angles: tuple[float, float]
    """Interweave angles (deg) where eq. (10) at 200 kPa gives 75 and 50 N."""

    def peaks(self) -> tuple[float, float]:
        """Angles (deg) of the largest surface area and volume."""
        return float(self.angle_deg[np.argmax(self.surface_area)]), float(self.angle_deg[np.argmax(self.volume)])

    def summary(self) -> str:
        area, volume = self.peaks()
        lines = [
            f"surface area peaks at {area:.2f} deg (seed 002: {PAPER_AREA_PEAK_DEG:g}), "
            f"volume at {volume:.2f} deg (seed 002: {PAPER_VOLUME_PEAK_DEG:g}; exactly atan(sqrt 2) = 54.74)",
        ]
        for name, length, l_model, dia, d_model, deg in self.table:
            lines.append(
                f"Table 2 {name:<10} at {deg:4.1f} deg: length {length:5.1f} mm (model {l_model:5.1f}), "
                f"diameter {dia:4.1f} mm (model {d_model:4.1f})"
            )
        lo, hi = self.force_angles
        lines.append(
            f"eq. (10) at {100 * PAPER_FORCE_PRESSURE_BAR:.0f} kPa gives {PAPER_FORCE_RANGE_N[1]:.0f} to "
            f"{PAPER_FORCE_RANGE_N[0]:.0f} N between {lo:.1f} and {hi:.1f} deg (the paper's 50-75 N range)"
        )
        lines.append(
            "departures: h and f are the paper's averages of two Table 2 states, so its lengths and diameters "
            "are met to 2 mm and 0.6 mm, not exactly; the volume peak is 54.74 deg, where the paper prints 54.5"
        )
        return "\n  ".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """Fig. 3's normalised surface area, volume and force against the
        interweave angle; writes a PNG when ``path`` is given. Returns the
        figure."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(8.0, 5.0))
        ax = fig.subplots()
        ax.axvspan(20.0, 70.0, color="0.92", label="Table 2's measured range (20-70 deg)")
        ax.plot(self.angle_deg, self.surface_area, "C0-", label="surface area, eq. (6)")
        ax.plot(self.angle_deg, self.volume, "C1-", label="volume, eq. (7)")
        ax.plot(self.force_angle_deg, self.normalised_force, "C2-", label="force F / Fmin, eq. (8)-(9)")
        area, volume = self.peaks()
        ax.axvline(area, color="C0", ls=":", lw=0.8)
        ax.axvline(volume, color="C1", ls=":", lw=0.8)
        ax.set_xlim(0.0, 90.0)
        ax.set_ylim(0.0, 2.6)
        ax.set_xlabel("interweave angle (deg)")
        ax.set_ylabel("normalised output (-)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
        fig.suptitle("seed002-fig3: Caldwell's braided muscle, normalised relationships (Fig. 3)", fontsize=10)
        fig.tight_layout()
        return save(fig, path)


def seed002_fig3(**_: object) -> MuscleStudy:
    """Seed 002 Fig. 3: the braided muscle's area, volume and force against the interweave angle."""
    muscle = _pam.CaldwellMuscle()
    angle = np.linspace(0.0, 90.0, 9001)
    geometry = muscle.at_angle(angle)
    area, volume = geometry["surface_area"], geometry["volume"]
    p = muscle.parameters()
    force_angle = np.linspace(p["min_angle_deg"], p["max_angle_deg"], 1001)
    table = []
    for name, length, dia, deg in TABLE_2:
        at = muscle.at_angle(deg)
        table.append((name, length, float(at["length"]) * 1e3, dia, float(at["diameter"]) * 1e3, deg))
    # eq. (10) in the current pressure over the stretched range, where it falls with the angle
    sweep = np.linspace(25.0, 54.0, 2901)
    force = np.asarray(muscle.signed_force(PAPER_FORCE_PRESSURE_BAR, muscle.at_angle(sweep)["contraction"]))
    angles = [float(np.interp(-f, -force, sweep)) for f in sorted(PAPER_FORCE_RANGE_N, reverse=True)]
    return MuscleStudy(
        angle_deg=angle,
        surface_area=area / area.max(),
        volume=volume / volume.max(),
        force_angle_deg=force_angle,
        normalised_force=muscle.at_angle(force_angle)["normalised_force"],
        table=table,
        force_angles=(angles[0], angles[1]),
    )


#: Scenario name -> function, merged into ``pam.scenarios.SCENARIOS``.
STUDIES = {"seed002-fig3": seed002_fig3}
