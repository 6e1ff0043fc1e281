"""Muscle hysteresis (Maxwell-slip, gap fill, docs/model.md): the kernel's elements, driven
through ``pam.Rig``, against the numpy reference :class:`reference.MaxwellSlipRef`
on random displacement histories, and the reference's own loop properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pam
import reference as ref
from conftest import ref_rig

finite = dict(allow_nan=False, allow_infinity=False)

#: Joint angle moves (deg): mostly inside the elements' 0.5..2 deg
#: break-away range, sometimes far beyond it.
moves = st.lists(
    st.one_of(st.floats(-0.6, 0.6, **finite), st.floats(-12.0, 12.0, **finite)),
    min_size=1,
    max_size=60,
)


def state(angle_deg: float) -> np.ndarray:
    return np.array([math.radians(angle_deg), 0.0, 3.2e5, 2.8e5, 0.0, 0.0])


def seed000_element(x0: float = 0.0) -> ref.MaxwellSlipRef:
    k = [w / d for w, d in zip(ref.HYSTERESIS_BREAK_AWAY, ref.HYSTERESIS_SLIP)]
    return ref.MaxwellSlipRef(k, ref.HYSTERESIS_BREAK_AWAY, x0)


@settings(max_examples=200)
@given(
    start=st.floats(10.0, 60.0, **finite),
    path=moves,
    probes=st.lists(st.floats(-3.0, 3.0, **finite), min_size=1, max_size=4),
    band=st.one_of(st.just(40.0), st.floats(1.0, 100.0, **finite)),
)
def test_kernel_elements_follow_the_reference(start, path, probes, band):
    """Unload at ``start``, commit each angle of a random path, and after
    each commit evaluate (without committing) at a few nearby angles."""
    rig = pam.Rig(hysteresis_band_n=band)
    rr = ref_rig(rig)
    rig.relax_hysteresis(state(start))
    rr.relax_hysteresis(state(start))
    a = start
    for move in path:
        a = min(max(a + move, 0.0), 70.0)
        rig.advance_hysteresis(state(a))
        rr.advance_hysteresis(state(a))
        for p in probes:
            got = rig.hysteresis_forces(state(a + p))
            want = rr.hysteresis_forces(state(a + p))
            np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * band)
            assert max(abs(f) for f in got) <= band * (1 + 1e-12)
            np.testing.assert_allclose(rig.muscle_forces(state(a + p)), rr.muscle_forces(state(a + p)), rtol=1e-9, atol=1e-8)


@settings(max_examples=100)
@given(path=moves)
def test_static_rig_has_no_hysteresis(path):
    rig = pam.Rig(hysteresis=False)
    a = 35.0
    for move in path:
        a = min(max(a + move, 0.0), 70.0)
        rig.advance_hysteresis(state(a))
        assert rig.hysteresis_forces(state(a)) == (0.0, 0.0)
    q_up, q_down = ref_rig(rig).contractions(math.radians(a))
    x = state(a)
    atm = rig.parameters()["atmosphere"]
    want = pam.muscle_force([x[2] - atm, x[3] - atm], [q_up, q_down])
    np.testing.assert_allclose(rig.muscle_forces(x), want, rtol=1e-12)


@settings(max_examples=100)
@given(start=st.floats(10.0, 60.0, **finite), path=moves)
def test_relax_unloads_and_sign_opposes_the_motion(start, path):
    rig = pam.Rig()
    a = start
    for move in path:
        a = min(max(a + move, 0.0), 70.0)
        rig.advance_hysteresis(state(a))
    rig.relax_hysteresis(state(a))
    assert rig.hysteresis_forces(state(a)) == (0.0, 0.0)
    # the arm goes down (theta up) by 3 deg, beyond every element: the up
    # muscle lengthens and pulls 40 N more, the down muscle 40 N less
    rig.advance_hysteresis(state(a + 3.0))
    h_up, h_down = rig.hysteresis_forces(state(a + 3.0))
    assert h_up == pytest.approx(40.0, abs=1e-9) and h_down == pytest.approx(-40.0, abs=1e-9)


# ---------------------------------------------------------------------------
# the reference element on its own


def test_reference_loop_width_and_corners():
    """Cycle +/- 5 mm: the branches sit at +/- 40 N (the loop is twice the
    band wide), and after a reversal the force crosses the band over twice
    the largest break-away displacement, 2 x 1.12 mm (4 deg at the rig)."""
    h = seed000_element()
    xs = np.concatenate([np.linspace(-5e-3, 5e-3, 401), np.linspace(5e-3, -5e-3, 401)])
    for _ in range(2):
        f = []
        for x in xs:
            h.advance(x)
            f.append(h.force(x))
    f = np.array(f)
    assert f[200] == pytest.approx(40.0) and f[601] == pytest.approx(-40.0)
    # descending from +5 mm: back at -40 N once 2.24 mm below the turn
    h.advance(5e-3)
    h.advance(5e-3 - 2.23e-3)
    assert h.force(5e-3 - 2.23e-3) > -40.0 + 1e-3
    h.advance(5e-3 - 2.25e-3)
    assert h.force(5e-3 - 2.25e-3) == pytest.approx(-40.0)
    # elastic start: slope sum(k_i) = 4 x 14.29 kN/m
    g = seed000_element()
    assert g.force(1e-4) == pytest.approx(4 * 4.0 / 0.28e-3 * 1e-4)


@settings(max_examples=100)
@given(
    xs=st.lists(st.floats(-5e-3, 5e-3, **finite), min_size=1, max_size=40),
    cuts=st.lists(st.floats(0.0, 1.0, **finite), min_size=1, max_size=6),
)
def test_reference_is_rate_independent(xs, cuts):
    """A monotone stretch in one commit or subdivided: the same forces."""
    coarse, fine = seed000_element(), seed000_element()
    last = 0.0
    for x in xs:
        for c in sorted(cuts):
            fine.advance(last + c * (x - last))
        fine.advance(x)
        coarse.advance(x)
        assert fine.force(x) == pytest.approx(coarse.force(x), abs=1e-9)
        last = x


def test_reference_quasi_static_cycle_dissipates_the_loop_area():
    """Work per cycle of amplitude A = sum 4 W_i (A - d_i) (each element's
    parallelogram): 2 mm gives 4 (4 x 1.72 + 8 x 1.44 + 12 x 1.16 + 16 x 0.88) mJ."""
    h = seed000_element()
    a = 2e-3
    xs = a * np.sin(np.linspace(0.0, 4 * math.pi, 40001))
    work, last_x, last_f = 0.0, 0.0, 0.0
    for i, x in enumerate(xs):
        h.advance(x)
        f = h.force(x)
        if i > len(xs) // 2:
            work += 0.5 * (f + last_f) * (x - last_x)
        last_x, last_f = x, f
    want = sum(4 * w * (a - d) for w, d in zip(ref.HYSTERESIS_BREAK_AWAY, ref.HYSTERESIS_SLIP))
    # the force opposes the motion: the work done on the element is positive
    assert work == pytest.approx(want, rel=1e-3)
