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
        assert r.search.converged
        assert r.search.cost < r.initial_cost / 3
        assert np.all(r.search.x > 0)


def test_tuned_responses_settle_on_target(pid_study: seed001.PidStudy) -> None:
    for r in (pid_study.plain, pid_study.linearised):
        assert abs(r.up[-1] - seed001.STEP_RAD) < 1e-3
        assert abs(r.down[-1] + seed001.STEP_RAD) < 1e-3


def test_linearising_makes_positive_and_negative_steps_alike(pid_study: seed001.PidStudy) -> None:
    """Seed 001 section 3: with the linearising element the overshoot and
    oscillation are almost identical for positive and negative steps."""
    assert pid_study.linearised.asymmetry < 0.8 * pid_study.plain.asymmetry
