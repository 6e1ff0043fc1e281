"""Muscle force (seed 000 eq. 2-3) and braid volume: kernel vs numpy reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import pam
import reference as ref

D = pam.DMSP20_FORCE_D
PHI = pam.DMSP20_FORCE_PHI

#: Pure functions evaluated in a different order (powers vs Horner): the
#: polynomial's terms reach ~2e3 N, so the rounding floor is ~1e-12 N.
RTOL = 1e-9
ATOL_N = 1e-8

finite = dict(allow_nan=False, allow_infinity=False)
pressures = st.floats(-3e5, 9e5, **finite)  # gauge Pa, includes vacuum and over-rating
contractions = st.floats(-0.1, 0.35, **finite)  # includes both clamps


def force_ref(p, q):
    return ref.muscle_force(p, q, D, PHI)


def test_coefficients_are_the_fitted_ones():
    """The kernel publishes 3 + 5 finite coefficients; they are the
    least-squares fit whose gap-fill check value is quoted to 2 decimals: the
    two coefficient sets give the same force within 0.1 N over the valid
    range (the quartic's coefficients are ill-conditioned individually)."""
    assert len(D) == 3 and len(PHI) == 5
    assert all(math.isfinite(c) for c in D + PHI)
    spec_d = (261.96, -990.59, 633.07)
    spec_phi = (-112.24, -7116.95, 85110.87, -394912.58, 589337.60)
    np.testing.assert_allclose(D, spec_d, atol=0.05)
    p, q = np.meshgrid(np.linspace(0, 6e5, 13), np.linspace(0, 0.2, 41))
    diff = ref.muscle_force(p, q, D, PHI) - ref.muscle_force(p, q, spec_d, spec_phi)
    assert np.abs(diff).max() < 0.1, np.abs(diff).max()


@settings(max_examples=200)
@given(st.data())
def test_force_matches_reference(data):
    n = data.draw(st.integers(1, 64))
    p = data.draw(arrays(np.float64, n, elements=pressures))
    q = data.draw(arrays(np.float64, n, elements=contractions))
    got = pam.muscle_force(p, q)
    assert got.shape == (n,)
    np.testing.assert_allclose(got, force_ref(p, q), rtol=RTOL, atol=ATOL_N)


@settings(max_examples=100)
@given(pressures, contractions)
def test_force_scalar_reference_agrees(p, q):
    """The rig's scalar reference path is the same law as the vectorised one."""
    a = ref.muscle_force_scalar(p, q, D, PHI)
    b = float(force_ref(p, q))
    assert a == pytest.approx(b, rel=1e-12, abs=1e-9)


def test_force_clamps_and_edges():
    q = np.array([0.0, 0.25, -0.05, 0.3, 0.1, 0.1, 0.15])
    p = np.array([3e5, 3e5, 3e5, 3e5, -1e5, 0.0, 0.0])
    got = pam.muscle_force(p, q)
    np.testing.assert_allclose(got, force_ref(p, q), rtol=RTOL, atol=ATOL_N)
    # q below 0 / above 0.25 evaluate as 0 / 0.25; vacuum as 0 bar
    assert got[2] == pytest.approx(got[0], rel=1e-15)
    assert got[3] == pytest.approx(got[1], rel=1e-15)
    assert got[4] == got[5]
    assert np.all(got >= 0.0)
    assert got[6] == 0.0  # phi(0.15) < 0 at 0 bar: clamped, a muscle cannot push


def test_force_rejects_mismatched_lengths():
    with pytest.raises(ValueError):
        pam.muscle_force([1e5, 2e5], [0.1])


@settings(max_examples=100)
@given(st.data())
def test_volume_matches_reference(data):
    n = data.draw(st.integers(1, 64))
    q = data.draw(arrays(np.float64, n, elements=st.floats(0.0, 0.3, **finite)))
    length = data.draw(st.floats(0.05, 1.0, **finite))
    got = pam.muscle_volume(q, rest_length=length)
    np.testing.assert_allclose(got, ref.muscle_volume(q, rest_length=length), rtol=1e-12, atol=1e-18)


def test_volume_check_values():
    """gap fill, docs/model.md: about 63 cm^3 at q = 0 and 112 cm^3 at q = 0.2 (L0 = 200 mm)."""
    v = pam.muscle_volume([0.0, 0.2]) * 1e6
    assert v[0] == pytest.approx(63.0, abs=1.0)
    assert v[1] == pytest.approx(112.0, abs=1.0)
    # closed form at q = 0: a cylinder of D0 = 20 mm and L0 = 200 mm
    assert pam.muscle_volume([0.0])[0] == pytest.approx(math.pi * 0.01**2 * 0.2, rel=1e-12)


def test_braid_geometry_is_consistent():
    """Reference self-check: L(0) = L0, D(0) = D0, L(q) = (1 - q) L0."""
    b = ref.Braid()
    q = np.linspace(0, 0.25, 11)
    np.testing.assert_allclose(b.length(q), (1 - q) * 0.2, rtol=1e-13)
    assert float(b.diameter(0.0)) == pytest.approx(0.020, rel=1e-13)


@settings(max_examples=60)
@given(st.floats(0.0, 0.25, **finite))
def test_volume_slope_is_the_derivative_of_the_kernel_volume(q):
    """The kernel does not expose dV/dq to Python; the reference's slope
    (chain rule through the braid angle) matches a central difference of the
    kernel's volume, and the scalar form matches the trigonometric one."""
    h = 1e-6
    fd = (pam.muscle_volume([q + h])[0] - pam.muscle_volume([q - h])[0]) / (2 * h)
    slope = float(ref.muscle_volume_slope(q))
    assert slope == pytest.approx(fd, rel=1e-6, abs=1e-12)
    rig = ref.RigRef(ref.default_rig_params(), D, PHI)
    assert rig.volume_slope(q) == pytest.approx(slope, rel=1e-11, abs=1e-18)
    assert rig.volume(q) == pytest.approx(float(ref.muscle_volume(q)), rel=1e-12)


@settings(max_examples=100)
@given(
    theta=st.floats(0.0, 1.4, **finite),
    p_up=st.floats(0.5e5, 9e5, **finite),
    p_down=st.floats(0.5e5, 9e5, **finite),
)
def test_rig_muscle_forces_match_reference(rig_pair, theta, p_up, p_down):
    rig, rr = rig_pair
    x = np.array([theta, 0.0, p_up, p_down, 0.0, 0.0])
    got = rig.muscle_forces(x)
    want = rr.muscle_forces(x)
    np.testing.assert_allclose(got, want, rtol=RTOL, atol=ATOL_N)
