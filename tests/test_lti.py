"""pam.lti: pam's polynomials in z^-1 <-> python-control transfer functions,
checked against python-control's own evaluation and scipy.signal."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pam
from pam import lti, seed001, seed002

control = pytest.importorskip("control")
signal = pytest.importorskip("scipy.signal")

TS = 0.01
#: Points on the unit circle (rad per sample), away from z = 1.
W = np.array([0.05, 0.4, 1.1, 2.0, 3.0])


@st.composite
def stable_polynomials(draw: st.DrawFn, max_degree: int = 5) -> np.ndarray:
    """Monic A(z^-1) with every root strictly inside the unit circle."""
    n = draw(st.integers(0, max_degree))
    radius = st.floats(0.0, 0.95)
    roots: list[complex] = []
    while len(roots) < n:
        r, angle = draw(radius), draw(st.floats(0.0, np.pi))
        if len(roots) + 2 <= n and draw(st.booleans()):
            roots += [r * np.exp(1j * angle), r * np.exp(-1j * angle)]
        else:
            roots.append(draw(st.floats(-0.95, 0.95)))
    # prod(1 - p z^-1): the same coefficients as prod(z - p) in descending z
    return np.real(np.poly(roots)) if roots else np.ones(1)


coefficients = st.lists(st.floats(-3, 3), min_size=1, max_size=5).map(np.array).filter(lambda c: np.any(c != 0))


def z_inverse_ratio(num: np.ndarray, den: np.ndarray, w: np.ndarray) -> np.ndarray:
    zi = np.exp(-1j * w)
    return np.polyval(num[::-1], zi) / np.polyval(den[::-1], zi)


@settings(max_examples=60, deadline=None)
@given(coefficients, stable_polynomials(), st.integers(0, 4))
def test_to_transfer_function_evaluates_like_the_polynomials(num: np.ndarray, den: np.ndarray, delay: int) -> None:
    tf = lti.to_transfer_function(num, den, ts=TS, delay=delay)
    assert tf.dt == TS
    got = np.array([tf(np.exp(1j * w)) for w in W])
    b = np.concatenate([np.zeros(delay), num])
    _, scipy_h = signal.freqz(b, den, worN=W)
    np.testing.assert_allclose(got, z_inverse_ratio(b, den, W), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(got, scipy_h, rtol=1e-9, atol=1e-12)
    # and back: pam's coefficients, the delay as leading zeros, den monic
    num_back, den_back = lti.from_transfer_function(tf, ts=TS)
    np.testing.assert_allclose(den_back, np.trim_zeros(den / den[0], "b"), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(num_back, np.trim_zeros(b / den[0], "b"), rtol=1e-12, atol=1e-14)


@settings(max_examples=60, deadline=None)
@given(stable_polynomials(4), stable_polynomials(4), st.floats(0.1, 5.0), st.integers(0, 3))
def test_a_python_control_system_reads_back_as_pam_coefficients(
    zeros_poly: np.ndarray, poles_poly: np.ndarray, gain: float, extra_poles: int
) -> None:
    """A system built in python-control's convention (descending powers of
    z, relative degree >= 0) reads back so that scipy.signal.freqz, in
    powers of z^-1, gives python-control's own values."""
    den = np.concatenate([poles_poly, np.zeros(extra_poles)]) * 2.0  # not monic, poles at 0 too
    tf = control.tf(gain * zeros_poly, den, TS)
    if len(zeros_poly) > len(den):
        with pytest.raises(pam.PamError, match="improper"):
            lti.from_transfer_function(tf)
        return
    b, a = lti.from_transfer_function(tf)
    assert a[0] == 1.0
    _, h = signal.freqz(b, a, worN=W)
    np.testing.assert_allclose(h, [tf(np.exp(1j * w)) for w in W], rtol=1e-9, atol=1e-12)
    assert np.sum(b) / np.sum(a) == pytest.approx(complex(tf(1.0)).real, rel=1e-9)


def test_sample_time_and_kind_are_checked() -> None:
    tf = lti.to_transfer_function([0.0, 1.0], [1.0, -0.5], ts=TS)
    with pytest.raises(pam.PamError, match="dt = 0.01 s") as e:
        lti.from_transfer_function(tf, ts=0.02, name="plant")
    assert e.value.parameter == "plant"
    with pytest.raises(pam.PamError, match="continuous-time") as e:
        lti.from_transfer_function(control.tf([1.0], [1.0, 1.0]), name="plant")
    assert e.value.parameter == "plant"
    with pytest.raises(pam.PamError, match="SISO"):
        lti.from_transfer_function(control.tf([[[1.0], [1.0]]], [[[1.0, 0.5], [1.0, 0.2]]], TS))
    with pytest.raises(pam.PamError, match="TransferFunction"):
        lti.from_transfer_function(np.ones(3))  # type: ignore[arg-type]
    with pytest.raises(pam.PamError) as e:
        lti.to_transfer_function([1.0], [0.0, 1.0], ts=TS)
    assert e.value.parameter == "den"
    with pytest.raises(pam.PamError) as e:
        lti.to_transfer_function([1.0], ts=0.0)
    assert e.value.parameter == "ts"


def test_arx_model_with_its_delay() -> None:
    """Seed 002 Table 3 as identified by pam: z^-3 (b0 + b1 z^-1 + b2 z^-2) / A."""
    model = {"a": seed002.A[1:], "b": seed002.B[3:]}
    tf = lti.arx_transfer_function(model, delay=3, ts=seed002.TS)
    expected = control.tf(seed002.B[3:], np.concatenate([seed002.A, [0.0, 0.0]]), seed002.TS)
    for w in W:
        z = np.exp(1j * w)
        assert tf(z) == pytest.approx(expected(z), rel=1e-12)
    # three samples of pure delay: the impulse response starts at k = 3 with b0
    pulse = np.eye(1, 6)[0]
    _, h = control.forced_response(tf, T=np.arange(6) * seed002.TS, U=pulse)
    np.testing.assert_allclose(np.ravel(h)[:4], [0.0, 0.0, 0.0, seed002.B[3]], atol=1e-15)


def test_rst_parts_close_the_loop_at_the_placed_poles() -> None:
    """Seed 001 section 4: R u = T r - S y on B/A; python-control's own
    feedback of the converted parts has the placed poles 0.3 +/- 0.05i."""
    am = np.real(np.poly(seed001.RST_POLES))
    c = pam.RstController(seed001.EQ1_A, seed001.EQ1_B, am, ts=seed001.TS)
    parts = lti.rst_transfer_functions(c, ts=seed001.TS)
    plant = lti.to_transfer_function(seed001.EQ1_B, seed001.EQ1_A, ts=seed001.TS)
    closed = parts["T"] * control.feedback(plant / parts["R"], parts["S"])
    poles = closed.poles()
    for p in seed001.RST_POLES:
        assert np.min(np.abs(poles - p)) < 1e-6
    assert np.all(np.abs(poles) < 1.0)
    # pam's T = H makes the static gain one: T(1) B(1) = A(1) R(1) + B(1) S(1)
    assert complex(closed(1.0)).real == pytest.approx(1.0, rel=1e-9)


def test_loop_gain_takes_transfer_functions_and_matches_python_control_and_scipy() -> None:
    d = seed002.design()
    hz = np.array([0.3, 2.0, 11.0, 17.5])
    ts = seed002.TS
    arrays = pam.loop_gain(seed002.B, d.minimum.g, seed002.A, d.minimum.f, hz, ts=ts)
    fir = {n: lti.to_transfer_function(p, ts=ts) for n, p in
           (("b", seed002.B), ("g", d.minimum.g), ("a", seed002.A), ("f", d.minimum.f))}
    np.testing.assert_allclose(pam.loop_gain(fir["b"], fir["g"], fir["a"], fir["f"], hz), arrays, rtol=1e-12)
    loop = lti.loop_transfer_function(seed002.B, d.minimum.g, seed002.A, d.minimum.f, ts=ts)
    z = np.exp(2j * np.pi * hz * ts)
    np.testing.assert_allclose([loop(zk) for zk in z], arrays, rtol=1e-9)
    num, den = lti.from_transfer_function(loop, ts=ts)
    _, h = signal.freqz(num, den, worN=hz, fs=1.0 / ts)
    np.testing.assert_allclose(h, arrays, rtol=1e-9)
    with pytest.raises(pam.PamError) as e:
        pam.loop_gain(fir["b"], fir["g"], fir["a"], fir["f"], hz, ts=0.01)
    assert e.value.parameter == "b"
    with pytest.raises(pam.PamError, match="FIR") as e:
        pam.loop_gain(loop, fir["g"], fir["a"], fir["f"], hz)
    assert e.value.parameter == "b"
    with pytest.raises(pam.PamError) as e:
        pam.loop_gain(seed002.B, d.minimum.g, seed002.A, d.minimum.f, hz)
    assert e.value.parameter == "ts"


def test_solve_diophantine_takes_transfer_functions() -> None:
    ts = seed002.TS
    tfs = [lti.to_transfer_function(p, ts=ts) for p in (seed002.A, seed002.B, seed002.TD)]
    for order in ("minimum", "high"):
        f, g, h, r = pam.solve_diophantine(*tfs, order=order)
        f0, g0, h0, r0 = pam.solve_diophantine(seed002.A, seed002.B, seed002.TD, order=order)
        np.testing.assert_array_equal(f, f0)
        np.testing.assert_array_equal(g, g0)
    other = lti.to_transfer_function(seed002.TD, ts=2 * ts)
    with pytest.raises(pam.PamError) as e:
        pam.solve_diophantine(tfs[0], tfs[1], other)
    assert e.value.parameter == "t"


def test_without_python_control_the_message_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "control", None)
    with pytest.raises(ImportError, match=r"pam\[control\]"):
        lti.to_transfer_function([1.0], ts=TS)
    with pytest.raises(ImportError, match=r"pam\[control\]"):
        pam.linearize(pam.Rig(), angle_deg=30.0)
    # the array forms need no python-control
    assert pam.solve_diophantine(seed002.A, seed002.B, seed002.TD)[2] == pytest.approx(0.0425, abs=1e-4)
