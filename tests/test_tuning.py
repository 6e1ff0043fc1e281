"""The ISTE cost and the Nelder-Mead options on scipy's simplex (seed 001 section 3)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from pam.tuning import iste, nelder_mead


def rosen(x: np.ndarray) -> float:
    return float((1 - x[0]) ** 2 + 100 * (x[1] - x[0] ** 2) ** 2)


def test_finds_the_rosenbrock_minimum() -> None:
    r = nelder_mead(rosen, [-1.2, 1.0], step=0.5, x_tol=1e-8, f_tol=1e-14, max_iterations=2000)
    assert r.success
    np.testing.assert_allclose(r.x, [1.0, 1.0], atol=1e-5)


def test_options_reach_scipy() -> None:
    """The initial simplex is x0 plus one vertex per axis offset by `step`,
    evaluated first; the iteration cap holds; `progress` sees the iterations."""
    seen: list[np.ndarray] = []

    def cost(x: np.ndarray) -> float:
        seen.append(x.copy())
        return rosen(x)

    calls: list[tuple[int, float]] = []
    r = nelder_mead(cost, [-1.2, 1.0], step=[0.5, -0.25], max_iterations=7, progress=lambda i, f: calls.append((i, f)))
    np.testing.assert_array_equal(np.array(seen[:3]), [[-1.2, 1.0], [-0.7, 1.0], [-1.2, 0.75]])
    assert r.nit == 7 and not r.success
    # scipy skips the callback of the iteration that hits the cap
    assert [i for i, _ in calls] == list(range(1, r.nit))
    assert calls[-1][1] >= r.fun
    assert all(b <= a for (_, a), (_, b) in zip(calls, calls[1:]))  # the best never worsens
    direct = minimize(rosen, [-1.2, 1.0], method="Nelder-Mead",
                      options={"initial_simplex": [[-1.2, 1.0], [-0.7, 1.0], [-1.2, 0.75]], "maxiter": 7})
    np.testing.assert_array_equal(r.x, direct.x)


def test_non_finite_costs_are_rejected_not_propagated() -> None:
    r = nelder_mead(lambda x: float("nan") if x[0] < 0 else float((x[0] - 2) ** 2), [1.0], step=-2.0,
                    x_tol=1e-9, f_tol=1e-14)
    assert r.x[0] == pytest.approx(2.0, abs=1e-6)
    assert np.isfinite(r.fun)


def test_iste_matches_the_integral() -> None:
    t = np.linspace(0.0, 2.0, 200_001)
    # e = 1: integral of t^2 from 0 to 2 is 8/3
    assert iste(t, np.ones_like(t)) == pytest.approx(8.0 / 3.0, rel=1e-4)
    with pytest.raises(ValueError):
        iste([0.0], [1.0])
