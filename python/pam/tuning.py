"""Controller tuning by downhill simplex on a time-weighted error cost
(seed 001 section 3: joint PID gains optimised by Nelder-Mead on ISTE)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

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


@dataclass(frozen=True)
class SimplexResult:
    """Outcome of :func:`nelder_mead`."""

    x: FloatArray
    cost: float
    iterations: int
    evaluations: int
    converged: bool


def nelder_mead(
    cost: Callable[[FloatArray], float],
    x0: Sequence[float],
    *,
    step: Sequence[float] | float = 0.1,
    x_tol: float = 1e-6,
    f_tol: float = 1e-9,
    max_iterations: int = 500,
    progress: Callable[[int, float], None] | None = None,
) -> SimplexResult:
    """Minimises ``cost`` by the downhill simplex method (Nelder & Mead
    1965) with the standard coefficients: reflection 1, expansion 2,
    contraction 0.5, shrink 0.5. The initial simplex is ``x0`` plus one
    vertex per axis offset by ``step``. Stops when the simplex spans less
    than ``x_tol`` in every coordinate and its costs less than ``f_tol``,
    or after ``max_iterations``. A non-finite cost counts as +inf (so an
    unstable candidate is simply rejected). ``progress(iteration, best)``
    is called every iteration when given."""
    x0 = np.asarray(x0, dtype=float)
    n = x0.size
    steps = np.broadcast_to(np.asarray(step, dtype=float), (n,))
    evaluations = 0

    def f(x: FloatArray) -> float:
        nonlocal evaluations
        evaluations += 1
        value = float(cost(x))
        return value if np.isfinite(value) else float("inf")

    simplex = np.vstack([x0] + [x0 + np.eye(n)[i] * steps[i] for i in range(n)])
    values = np.array([f(v) for v in simplex])
    converged = False
    iteration = 0
    for iteration in range(1, max_iterations + 1):
        order = np.argsort(values)
        simplex, values = simplex[order], values[order]
        if progress is not None:
            progress(iteration, float(values[0]))
        spread_x = np.max(np.abs(simplex[1:] - simplex[0]))
        spread_f = abs(values[-1] - values[0]) if np.isfinite(values[-1]) else float("inf")
        if spread_x < x_tol and spread_f < f_tol:
            converged = True
            break
        centroid = simplex[:-1].mean(axis=0)
        worst = simplex[-1]
        reflected = centroid + (centroid - worst)
        f_r = f(reflected)
        if f_r < values[0]:
            expanded = centroid + 2.0 * (centroid - worst)
            f_e = f(expanded)
            simplex[-1], values[-1] = (expanded, f_e) if f_e < f_r else (reflected, f_r)
        elif f_r < values[-2]:
            simplex[-1], values[-1] = reflected, f_r
        else:
            outside = f_r < values[-1]
            contracted = centroid + 0.5 * ((reflected if outside else worst) - centroid)
            f_c = f(contracted)
            if f_c < (f_r if outside else values[-1]):
                simplex[-1], values[-1] = contracted, f_c
            else:
                simplex[1:] = simplex[0] + 0.5 * (simplex[1:] - simplex[0])
                values[1:] = [f(v) for v in simplex[1:]]
    best = int(np.argmin(values))
    return SimplexResult(simplex[best].copy(), float(values[best]), iteration, evaluations, converged)
