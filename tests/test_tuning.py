"""Downhill simplex and the ISTE cost (seed 001 section 3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pam.tuning import iste, nelder_mead


def test_finds_the_rosenbrock_minimum() -> None:
    def rosen(x: np.ndarray) -> float:
        return float((1 - x[0]) ** 2 + 100 * (x[1] - x[0] ** 2) ** 2)

    r = nelder_mead(rosen, [-1.2, 1.0], step=0.5, x_tol=1e-8, f_tol=1e-14, max_iterations=2000)
    assert r.converged
    np.testing.assert_allclose(r.x, [1.0, 1.0], atol=1e-5)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-5, 5), min_size=1, max_size=4), st.lists(st.floats(0.5, 3), min_size=4, max_size=4))
def test_finds_the_centre_of_a_random_quadratic(centre: list[float], weights: list[float]) -> None:
    c = np.array(centre)
    w = np.array(weights[: c.size])
    r = nelder_mead(lambda x: float(np.sum(w * (x - c) ** 2)), np.zeros_like(c), step=1.0,
                    x_tol=1e-9, f_tol=1e-16, max_iterations=5000)
    np.testing.assert_allclose(r.x, c, atol=1e-6)


def test_non_finite_costs_are_rejected_not_propagated() -> None:
    r = nelder_mead(lambda x: float("nan") if x[0] < 0 else float((x[0] - 2) ** 2), [1.0], step=-2.0,
                    x_tol=1e-9, f_tol=1e-14)
    assert r.x[0] == pytest.approx(2.0, abs=1e-6)


def test_iste_matches_the_integral() -> None:
    t = np.linspace(0.0, 2.0, 200_001)
    # e = 1: integral of t^2 from 0 to 2 is 8/3
    assert iste(t, np.ones_like(t)) == pytest.approx(8.0 / 3.0, rel=1e-4)
    with pytest.raises(ValueError):
        iste([0.0], [1.0])
