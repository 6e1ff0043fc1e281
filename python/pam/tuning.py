"""Controller tuning on a time-weighted error cost (seed 001 section 3: joint
PID gains optimised by Nelder-Mead on ISTE); the simplex is scipy's."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import OptimizeResult, minimize  # type: ignore[import-untyped]

FloatArray = NDArray[np.float64]


def iste(time: ArrayLike, error: ArrayLike) -> float:
    """Integral of squared time-weighted error, `sum(t_k^2 e_k^2) dt`
    (rectangle rule on a uniform grid; seed 001 names the cost ISTE)."""
    t = np.asarray(time, dtype=float)
    e = np.asarray(error, dtype=float)
    if t.shape != e.shape or t.ndim != 1 or t.size < 2:
        raise ValueError("time and error must be 1-D arrays of the same length (>= 2)")
    dt = float(t[1] - t[0])
    return float(np.sum((t * e) ** 2) * dt)


def nelder_mead(
    cost: Callable[[FloatArray], float],
    x0: Sequence[float],
    *,
    step: Sequence[float] | float = 0.1,
    x_tol: float = 1e-6,
    f_tol: float = 1e-9,
    max_iterations: int = 500,
    progress: Callable[[int, float], None] | None = None,
) -> OptimizeResult:
    """Minimises ``cost`` by ``scipy.optimize.minimize(method="Nelder-Mead")``
    (Nelder & Mead 1965) from the simplex ``x0`` plus one vertex per axis
    offset by ``step``; stops when the simplex spans less than ``x_tol`` in
    every coordinate and its costs less than ``f_tol`` (scipy's ``xatol``,
    ``fatol``), or after ``max_iterations``. A non-finite cost counts as
    +inf, so an unstable candidate is simply rejected (scipy would carry a
    NaN). ``progress(iteration, best)`` is called every iteration."""
    start = np.asarray(x0, dtype=float)
    steps = np.broadcast_to(np.asarray(step, dtype=float), start.shape)

    def f(x: FloatArray) -> float:
        value = float(cost(x))
        return value if np.isfinite(value) else float("inf")

    iteration = 0

    # scipy passes the OptimizeResult to a parameter of this name
    def callback(intermediate_result: OptimizeResult) -> None:
        nonlocal iteration
        iteration += 1
        if progress is not None:
            progress(iteration, float(intermediate_result.fun))

    return minimize(
        f,
        start,
        method="Nelder-Mead",
        callback=callback,
        options={
            "initial_simplex": np.vstack([start, start + np.diag(steps)]),
            "xatol": x_tol,
            "fatol": f_tol,
            "maxiter": max_iterations,
        },
    )
