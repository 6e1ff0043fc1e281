#!/usr/bin/env python3
"""Fit seed 000 eq. (2)-(3) to the measured DMSP-20-300 force map.

    F = (D1 + D2 q + D3 q^2) P + a + b q + c q^2 + d q^3 + e q^4

with P the gauge pressure in bar and q the contraction, by linear least
squares on the points with F > 0 (a zero force in the map means the muscle
was slack). The data are Martens & Boblan (2017), Appendix A1, shipped as
``data/dmsp20_300_force_map.csv`` in this repository.

Usage: python scripts/fit_force_map.py [path/to/dmsp20_300_force_map.csv]
Prints the coefficients in the form of ``DMSP20_FORCE`` in
crates/pam-core/src/plant/muscle.rs and the fit's RMS and maximum error.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: The force map, shipped in the repository's data folder.
DEFAULT_CSV = Path(__file__).resolve().parents[1] / "data" / "dmsp20_300_force_map.csv"


@dataclass(frozen=True)
class Fit:
    d: np.ndarray  # D1, D2, D3 (N/bar)
    phi: np.ndarray  # a..e (N)
    rms: float  # N
    max_error: float  # N
    points: int


def load(path: Path) -> np.ndarray:
    """Columns: gauge pressure (Pa), length (m), contraction (-), force (N).
    Comment lines start with '#'; the first other line names the columns."""
    lines = [ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    header = lines[0].split(",")
    if header != ["pressure_pa", "length_m", "contraction", "force_n"]:
        raise ValueError(f"{path}: unexpected columns {header}")
    return np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])


def design_matrix(pressure_bar: np.ndarray, q: np.ndarray) -> np.ndarray:
    p = pressure_bar
    return np.column_stack([p, p * q, p * q**2, np.ones_like(q), q, q**2, q**3, q**4])


def fit(data: np.ndarray) -> Fit:
    taut = data[:, 3] > 0.0
    p_bar = data[taut, 0] / 1e5
    q = data[taut, 2]
    force = data[taut, 3]
    a = design_matrix(p_bar, q)
    coef, *_ = np.linalg.lstsq(a, force, rcond=None)
    residual = a @ coef - force
    return Fit(
        d=coef[:3],
        phi=coef[3:],
        rms=float(np.sqrt(np.mean(residual**2))),
        max_error=float(np.max(np.abs(residual))),
        points=int(taut.sum()),
    )


def main(argv: list[str]) -> int:
    path = Path(argv[1]) if len(argv) > 1 else DEFAULT_CSV
    if not path.exists():
        print(f"force map not found at {path}; pass its path as the first argument", file=sys.stderr)
        return 2
    f = fit(load(path))
    print(f"fitted {f.points} points with force > 0: RMS {f.rms:.2f} N, max {f.max_error:.2f} N")
    print("d:   [" + ", ".join(f"{x:.10g}" for x in f.d) + "]  # N/bar")
    print("phi: [" + ", ".join(f"{x:.10g}" for x in f.phi) + "]  # N")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
