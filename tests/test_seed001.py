"""Seed 001 reproductions through the Python API."""

from __future__ import annotations

import numpy as np
import pytest

from pam import seed001


@pytest.fixture(scope="module")
def pid_study() -> seed001.PidStudy:
    return seed001.pid_study()


def test_simplex_lowers_iste_for_both(pid_study: seed001.PidStudy) -> None:
    for r in (pid_study.plain, pid_study.linearised):
        assert r.search.success
        assert r.search.fun < r.initial_cost / 3
        assert np.all(r.search.x > 0)


def test_tuned_responses_settle_on_target(pid_study: seed001.PidStudy) -> None:
    for r in (pid_study.plain, pid_study.linearised):
        assert abs(r.up[-1] - seed001.STEP_RAD) < 1e-3
        assert abs(r.down[-1] + seed001.STEP_RAD) < 1e-3


def test_linearising_makes_positive_and_negative_steps_alike(pid_study: seed001.PidStudy) -> None:
    """Seed 001 section 3: with the linearising element the overshoot and
    oscillation are almost identical for positive and negative steps."""
    assert pid_study.linearised.asymmetry < 0.8 * pid_study.plain.asymmetry


@pytest.fixture(scope="module")
def rst_study() -> seed001.RstStudy:
    return seed001.rst_study()


def test_identification_recovers_eq_1(rst_study: seed001.RstStudy) -> None:
    np.testing.assert_allclose(rst_study.identified_a, [-1.76, 0.76], atol=2e-3)
    np.testing.assert_allclose(rst_study.identified_b, [0.0845], rtol=1e-2)


def test_closed_loop_poles_are_placed(rst_study: seed001.RstStudy) -> None:
    placed = sorted((p for p in rst_study.poles if abs(p) > 1e-6), key=lambda p: p.imag)
    np.testing.assert_allclose(placed, [0.3 - 0.05j, 0.3 + 0.05j], atol=1e-6)
    h = np.exp(-2 * np.pi * seed001.DEMAND_FILTER_HZ * seed001.TS)
    assert max(abs(p) for p in rst_study.poles_filtered) == pytest.approx(h, abs=1e-6)


def test_demand_filter_keeps_the_reference_response_and_quiets_the_control(rst_study: seed001.RstStudy) -> None:
    # identical up to the small identification error of the design model
    assert rst_study.reference_response_gap < 1e-4
    assert rst_study.control_noise_ratio > 2.5
    s = rst_study.settled
    assert abs(np.mean(rst_study.y_filtered[s]) - 0.2) < 2e-3
