"""The kernel's DMSP-20 force coefficients are the least-squares fit of
seed 000 eq. (2)-(3) to the measured force map (gap-fill check values, docs/model.md)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import pam

ROOT = Path(__file__).resolve().parents[1]


def _fit_module():
    spec = importlib.util.spec_from_file_location("fit_force_map", ROOT / "scripts" / "fit_force_map.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


fit_force_map = _fit_module()


@pytest.fixture(scope="module")
def force_map() -> np.ndarray:
    return fit_force_map.load(fit_force_map.DEFAULT_CSV)


def test_kernel_coefficients_are_the_fit(force_map: np.ndarray) -> None:
    f = fit_force_map.fit(force_map)
    np.testing.assert_allclose(pam.DMSP20_FORCE_D, f.d, rtol=1e-8)
    np.testing.assert_allclose(pam.DMSP20_FORCE_PHI, f.phi, rtol=1e-8)


def test_fit_quality_matches_spec(force_map: np.ndarray) -> None:
    f = fit_force_map.fit(force_map)
    assert f.points == 60
    assert f.rms == pytest.approx(3.0, abs=0.05)
    assert f.max_error == pytest.approx(8.5, abs=0.05)
    # gap-fill check values, docs/model.md for the pressure gain.
    np.testing.assert_allclose(f.d, [261.96, -990.59, 633.07], atol=0.05)


def test_kernel_force_reproduces_the_map(force_map: np.ndarray) -> None:
    taut = force_map[:, 3] > 0
    predicted = pam.muscle_force(force_map[taut, 0], force_map[taut, 2])
    residual = predicted - force_map[taut, 3]
    assert np.sqrt(np.mean(residual**2)) < 3.1
    assert np.max(np.abs(residual)) < 8.6
