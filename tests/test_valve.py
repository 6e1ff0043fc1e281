"""ISO 6358 valve mass flow: kernel vs numpy reference."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import pam
import reference as ref

finite = dict(allow_nan=False, allow_infinity=False)

#: Same law, same operation order for the ratio; rounding floor ~1e-17 kg/s
#: on flows of ~1e-2 kg/s.
RTOL = 1e-9
ATOL = 1e-15


def kernel(p_from, p_to, opening=1.0, **kw):
    return pam.valve_mass_flow(np.atleast_1d(p_from), np.atleast_1d(p_to), opening, **kw)


orifices = st.fixed_dictionaries(
    dict(
        conductance=st.floats(1e-10, 1e-6, **finite),
        critical_ratio=st.floats(0.0, 0.99, **finite),
        temperature=st.floats(200.0, 400.0, **finite),
    )
)


@settings(max_examples=200)
@given(
    p_from=st.floats(1e3, 2e7, **finite),
    ratio=st.one_of(
        st.floats(0.0, 1.3, **finite),  # everything, reverse above 1
        st.floats(0.995, 1.005, **finite),  # around the linearised band and ratio 1
    ),
    opening=st.floats(0.0, 1.0, **finite),
    orifice=orifices,
)
def test_mass_flow_matches_reference(p_from, ratio, opening, orifice):
    p_to = ratio * p_from
    got = kernel(p_from, p_to, opening, **orifice)[0]
    want = float(ref.mass_flow(p_from, p_to, opening, **orifice))
    assert got == pytest.approx(want, rel=RTOL, abs=ATOL)
    scalar = ref.mass_flow_scalar(p_from, p_to, opening, orifice["conductance"], orifice["critical_ratio"], orifice["temperature"])
    assert scalar == pytest.approx(want, rel=1e-12, abs=1e-18)


@settings(max_examples=100)
@given(
    st.lists(st.tuples(st.floats(0.0, 1e7, **finite), st.floats(0.0, 1e7, **finite)), min_size=1, max_size=50)
)
def test_vectorised_and_reverse(pairs):
    a = np.array([p for p, _ in pairs])
    b = np.array([q for _, q in pairs])
    got = pam.valve_mass_flow(a, b)
    np.testing.assert_allclose(got, ref.mass_flow(a, b), rtol=RTOL, atol=ATOL)
    # reverse flow is the negated forward flow
    np.testing.assert_array_equal(pam.valve_mass_flow(b, a), -got)


@settings(max_examples=100)
@given(st.floats(1e4, 1e7, **finite), st.floats(0.0, 0.99, **finite), st.floats(0.0, 1.0, **finite))
def test_regimes(p_from, b, r):
    """Choked for r <= b (independent of the downstream pressure), the
    subsonic factor above, zero at r = 1."""
    f = lambda r_: kernel(p_from, r_ * p_from, critical_ratio=b)[0]  # noqa: E731
    full = p_from * 2.7e-8 * ref.RHO0
    if r <= b:
        assert f(r) == pytest.approx(full, rel=1e-12)
    elif r <= ref.LINEAR_RATIO:
        want = full * np.sqrt(1 - ((r - b) / (1 - b)) ** 2)
        assert f(r) == pytest.approx(want, rel=1e-9, abs=1e-15)
    assert f(1.0) == 0.0


@settings(max_examples=50)
@given(st.floats(1e4, 1e7, **finite), st.floats(0.0, 0.95, **finite))
def test_continuous_at_the_linearisation_point(p_from, b):
    eps = 1e-12
    lo = kernel(p_from, (ref.LINEAR_RATIO - eps) * p_from, critical_ratio=b)[0]
    hi = kernel(p_from, (ref.LINEAR_RATIO + eps) * p_from, critical_ratio=b)[0]
    assume(lo > 0)
    assert hi == pytest.approx(lo, rel=1e-6)


@settings(max_examples=50)
@given(st.floats(1e4, 1e7, **finite), st.floats(0.05, 0.9, **finite))
def test_continuous_at_the_critical_ratio(p_from, b):
    eps = 1e-9
    lo = kernel(p_from, (b - eps) * p_from, critical_ratio=b)[0]
    hi = kernel(p_from, (b + eps) * p_from, critical_ratio=b)[0]
    assert hi == pytest.approx(lo, rel=1e-6)


def test_nominal_flow_and_zero_cases():
    """gap fill, docs/model.md: about 700 l/min (ANR) at 6 bar gauge in with a 1 bar drop."""
    q_anr = kernel(7e5, 6e5)[0] / ref.RHO0 * 60_000.0
    assert q_anr == pytest.approx(700.0, abs=40.0)
    assert kernel(5e5, 5e5)[0] == 0.0
    assert kernel(7e5, 1e5, 0.0)[0] == 0.0
    assert kernel(0.0, 0.0)[0] == 0.0
    assert kernel(1e5, 7e5)[0] < 0.0
    # temperature scaling sqrt(T0/Tu)
    hot = kernel(7e5, 1e5, temperature=4 * ref.T0)[0]
    assert hot == pytest.approx(0.5 * kernel(7e5, 1e5)[0], rel=1e-12)
