"""The linear toolkit (seeds 001, 002) against plain numpy, by Hypothesis.

Every reference below is written from the mathematical definition only
(numpy convolution / ``np.roots`` / Horner evaluation / ``np.linalg.lstsq``),
never from the kernel's algorithm:

* ``poly_mul`` is a convolution;
* ``poly_roots`` returns the roots of ``c0 z^n + c1 z^(n-1) + ... + cn``
  (``np.roots(c)``) and ``np.poly`` of them gives ``c`` back;
* ``solve_diophantine`` solves ``A' F + B G = T`` (``A' = (1 - z^-1) A``
  with the integrator), the high-order member minimising ``sum G^2``;
* ``loop_gain`` is ``B G / (A' F)`` at ``z^-1 = exp(-2 j pi f Ts)``;
* ``identify_arx`` is (weighted) least squares on the regressor rows
  ``k = depth .. N-1``;
* ``Rls`` with a constant forgetting factor is the exponentially weighted,
  prior-regularised least-squares solution.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import pam

finite = dict(allow_nan=False, allow_infinity=False)
EPS = np.finfo(float).eps


# ---------------------------------------------------------------------------
# Shared helpers and strategies.


def horner_inverse(c: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``sum_k c_k w^k`` (``w = z^-1``)."""
    return np.polyval(np.asarray(c, dtype=float)[::-1], w)


def conv_matrix(c: np.ndarray, cols: int, rows: int) -> np.ndarray:
    """``M @ p == np.convolve(c, p)`` (padded to ``rows``) for ``len(p) == cols``."""
    m = np.zeros((rows, cols))
    for j in range(cols):
        m[j : j + len(c), j] = c
    return m


def pad(x: np.ndarray, n: int) -> np.ndarray:
    out = np.zeros(n)
    out[: len(x)] = x
    return out


@st.composite
def roots_in_disc(draw, degree: int, rmax: float) -> np.ndarray:
    """``degree`` z-plane roots of modulus ``0`` or in ``[1e-6, rmax]``,
    closed under conjugation (real roots and conjugate pairs).

    Moduli between 0 and 1e-6 are left out on purpose: they reach subnormal
    coefficients (Hypothesis happily draws a root of 2e-313), where the
    kernel's root finder fails, see
    ``test_poly_roots_subnormal_coefficients`` below (strict xfail)."""
    pairs = draw(st.integers(0, degree // 2))
    roots: list[complex] = []
    for _ in range(pairs):
        r = draw(st.floats(1e-3, rmax, **finite))
        ang = draw(st.floats(1e-2, np.pi - 1e-2, **finite))
        z = r * np.exp(1j * ang)
        roots += [z, np.conj(z)]
    for _ in range(degree - 2 * pairs):
        r = draw(st.one_of(st.just(0.0), st.floats(1e-6, rmax, **finite)))
        sign = draw(st.sampled_from([-1.0, 1.0]))
        roots.append(complex(sign * r))
    return np.array(roots, dtype=complex)


def monic_from_roots(roots: np.ndarray) -> np.ndarray:
    """``[1, c1, .., cn]`` whose z-plane roots are ``roots`` (real, since the
    roots are closed under conjugation)."""
    c = np.poly(roots) if len(roots) else np.array([1.0])
    return np.real_if_close(c, tol=1e6).real.astype(float)


def match_roots(got: np.ndarray, want: np.ndarray) -> float:
    """Largest distance of a greedy nearest-pair matching (each root used once)."""
    assert len(got) == len(want)
    d = np.abs(got[:, None] - want[None, :])
    worst = 0.0
    used_g, used_w = set(), set()
    for flat in np.argsort(d, axis=None):
        i, j = np.unravel_index(flat, d.shape)
        if i in used_g or j in used_w:
            continue
        used_g.add(i)
        used_w.add(j)
        worst = max(worst, float(d[i, j]))
    return worst


# ---------------------------------------------------------------------------
# 1. poly_mul == np.convolve.

coef_lists = st.lists(st.floats(-100.0, 100.0, **finite), min_size=1, max_size=8)


@settings(max_examples=300, deadline=None)
@given(a=coef_lists, b=coef_lists)
def test_poly_mul_is_convolution(a: list[float], b: list[float]) -> None:
    got = pam.poly_mul(a, b)
    want = np.convolve(a, b)
    # nominal degrees add, so the length is exact (trailing zeros kept)
    assert got.shape == want.shape == (len(a) + len(b) - 1,)
    # rounding of a sum of products is bounded by eps * sum |a_i b_j|
    scale = np.convolve(np.abs(a), np.abs(b))
    assert np.all(np.abs(got - want) <= 1e-12 * np.abs(want) + 1e-12 * scale)


# ---------------------------------------------------------------------------
# 2. poly_roots == np.roots, and np.poly(roots) gives the polynomial back.


def root_condition(c: np.ndarray, roots: np.ndarray) -> float:
    """Largest absolute condition number ``sum_k |c_k| |r|^(n-k) / |p'(r)|`` of
    the (true) roots: the root error of a backward-stable solver is about
    ``eps`` times it."""
    n = len(c) - 1
    worst = 0.0
    for i, r in enumerate(roots):
        dp = c[0] * np.prod([r - s for j, s in enumerate(roots) if j != i])
        num = np.sum(np.abs(c) * np.abs(r) ** np.arange(n, -1, -1))
        worst = max(worst, float(num / max(abs(dp), 1e-300)))
    return worst


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(
    data=st.integers(1, 8).flatmap(lambda n: roots_in_disc(n, rmax=0.99)),
    scale=st.one_of(st.just(1.0), st.floats(0.25, 4.0, **finite), st.floats(-4.0, -0.25, **finite)),
)
def test_poly_roots_match_numpy_and_reexpand(data: np.ndarray, scale: float) -> None:
    monic = monic_from_roots(data)
    # the drawn roots must be well-conditioned for a 1e-6 comparison
    # (clustered roots are ill-posed for any solver, numpy included)
    assume(root_condition(monic, data) < 1e7)
    c = scale * monic
    got = pam.poly_roots(c)
    assert got.dtype == np.complex128
    want = np.roots(c)  # convention: roots of c0 z^n + ... + cn
    assert len(got) == len(want) == len(c) - 1
    assert match_roots(got, want) < 1e-6
    assert match_roots(got, data) < 1e-6
    # documented order: decreasing modulus (the kernel's |z| is a hypot,
    # numpy's may differ by an ulp, so equal moduli can look swapped)
    assert np.all(np.diff(np.abs(got)) <= 1e-12)
    # a real polynomial's roots come in exact conjugate pairs (poly.rs)
    assert np.array_equal(np.sort_complex(got), np.sort_complex(np.conj(got)))
    # re-expansion: c0 * prod(z - r_i) == c, to what the kernel promises:
    # each root is accepted once |p(z)| <= 4 (n + 1) eps sum |c_j| |z|^(n-j)
    # (a per-root backward error, poly.rs), so its forward error is at
    # most that times its condition, and a coefficient of the product
    # moves by at most n 2^(n-1) |c0| times the worst root error (roots in
    # the unit disc). A clustered set (condition near the 1e7 allowed
    # above) re-expands to about 1e-8; numpy's eigenvalue roots are
    # backward stable as a set and re-expand to rounding.
    n = len(c) - 1
    eps = np.finfo(float).eps
    cond = root_condition(monic, data)
    tol = 1e-12 + 4 * (n + 1) * eps * cond * n * 2.0 ** (n - 1) * abs(c[0])
    back = c[0] * np.poly(got)
    np.testing.assert_allclose(np.real(back), c, rtol=0.0, atol=tol)
    assert np.max(np.abs(np.imag(back))) < tol


def test_poly_roots_convention_is_z_plane_not_z_inverse() -> None:
    # 1 - 0.5 z^-1: pole at z = 0.5 (not at z^-1 = 0.5, i.e. z = 2)
    np.testing.assert_allclose(pam.poly_roots([1.0, -0.5]), [0.5], atol=1e-15)


@pytest.mark.xfail(
    strict=True,
    raises=pam.PamError,
    reason=(
        "kernel discrepancy: poly_roots raises PamError('coefficients' out of "
        "range, i.e. Aberth non-convergence) for polynomials whose constant "
        "term is subnormal, e.g. [2, 2e-313] (np.roots: -1e-313) or "
        "[0.5, 1e-313] ([1, 1e-313] happens to converge exactly). "
        "linear/poly.rs aberth() accepts a root once |p(z)| <= 4 (k+1) eps "
        "sum|d_j||z|^(k-j); that bound underflows to 0 at subnormal scale, so "
        "a one-ulp residual is never accepted and the 500 sweeps run out"
    ),
)
@pytest.mark.parametrize(
    "c",
    [
        [2.0, 2e-313],  # degree 1: the root is -1e-313
        [0.5, 1e-313],
        # found by Hypothesis: roots 0.4728 +- 0.7363j, 0, -2.2e-313, scaled by -2
        [-2.0, 1.89105807, -1.53125, -3.40714434e-313, 0.0],
    ],
)
def test_poly_roots_subnormal_coefficients(c: list[float]) -> None:
    got = pam.poly_roots(c)
    want = np.roots(c)
    assert match_roots(got, want) < 1e-6


# ---------------------------------------------------------------------------
# 3. solve_diophantine: A' F + B G = T, minimum and high order.


_nonzero = st.tuples(st.floats(0.1, 2.0, **finite), st.sampled_from([-1.0, 1.0])).map(
    lambda t: t[0] * t[1]
)
#: |x| in [0.1, 2], sometimes exactly 0 (no subnormal leading coefficient,
#: whose roots overflow in any solver)
sane_coefs = st.one_of(_nonzero, _nonzero, _nonzero, st.just(0.0))


@st.composite
def diophantine_problems(draw):
    integrator = draw(st.booleans())
    na = draw(st.integers(1, 3))
    a = np.array([1.0] + draw(st.lists(st.floats(-2.0, 2.0, **finite), min_size=na, max_size=na)))
    delay = draw(st.integers(1, 3))
    nbc = draw(st.integers(1, 3))
    bc = np.array(draw(st.lists(sane_coefs, min_size=nbc, max_size=nbc)))
    assume(np.any(bc != 0.0))
    b = np.concatenate([np.zeros(delay), bc])
    a_prime = np.convolve(a, [1.0, -1.0]) if integrator else a
    # A' and B must be coprime with some margin (z-plane roots; B's delay
    # gives no finite root and A'(0) = 1 has none at infinity)
    ra, rb = np.roots(a_prime), np.roots(b)
    if len(ra) and len(rb):
        assume(np.min(np.abs(ra[:, None] - rb[None, :])) > 0.05)
    nt_max = (len(a_prime) - 1) + (len(b) - 1) - 1
    nt = draw(st.integers(0, nt_max))
    t = monic_from_roots(draw(roots_in_disc(nt, rmax=0.9)))
    return a, b, t, a_prime, integrator


def identity_error(a_prime, b, t, f, g) -> float:
    lhs = np.convolve(a_prime, f)
    rhs = np.convolve(b, g)
    n = max(len(lhs), len(rhs), len(t))
    return float(np.max(np.abs(pad(lhs, n) + pad(rhs, n) - pad(t, n))))


def size(*polys) -> float:
    return 1.0 + max(float(np.max(np.abs(p))) for p in polys)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(problem=diophantine_problems())
def test_minimum_order_diophantine_identity(problem) -> None:
    a, b, t, a_prime, integrator = problem
    f, g, h, residual = pam.solve_diophantine(a, b, t, integrator=integrator, order="minimum")
    # minimum-order degrees: deg G = deg A' - 1, deg F = deg B - 1
    # (deg T <= deg A' + deg B - 1 here, the classical case)
    assert len(g) == len(a_prime) - 1
    assert len(f) == len(b) - 1
    tol = 1e-8 * size(f, g) * size(a_prime, b)
    assert identity_error(a_prime, b, t, f, g) <= tol
    assert 0.0 <= residual <= tol
    # B(0) = 0 (delay) so F(0) = T(0) / A'(0) = 1
    assert f[0] == pytest.approx(1.0, abs=1e-10)
    assert h == pytest.approx(np.sum(g), rel=1e-12, abs=1e-12 * size(g))
    if integrator:
        # (1 - z^-1) vanishes at z = 1: B(1) H = T(1), the unit static gain
        assert np.sum(b) * h == pytest.approx(np.sum(t), abs=tol)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(problem=diophantine_problems(), n_p=st.integers(1, 3))
def test_high_order_diophantine_identity_and_least_squares_g(problem, n_p: int) -> None:
    a, b, t, a_prime, integrator = problem
    f0, g0, h0, _ = pam.solve_diophantine(a, b, t, integrator=integrator, order="minimum")
    f, g, h, residual = pam.solve_diophantine(
        a, b, t, integrator=integrator, order="high", np=n_p
    )
    tol = 1e-8 * size(f, g, f0, g0) * size(a_prime, b)
    assert identity_error(a_prime, b, t, f, g) <= tol
    assert 0.0 <= residual <= tol
    assert f[0] == pytest.approx(1.0, abs=1e-10)
    assert h == pytest.approx(np.sum(g), rel=1e-12, abs=1e-12 * size(g))
    if integrator:
        # every member of the family has the same G(1)
        assert h == pytest.approx(h0, abs=tol)
    # it lowers (never raises) the sum of squares of G
    assert np.sum(g**2) <= np.sum(g0**2) * (1.0 + 1e-9) + 1e-12
    # numpy reference: G = G0 - A' P, F = F0 + B P, P minimising |G|^2
    rows = max(len(g0), len(a_prime) + n_p)
    c = conv_matrix(a_prime, n_p + 1, rows)
    p, *_ = np.linalg.lstsq(c, pad(g0, rows), rcond=None)
    g_ref = pad(g0, rows) - c @ p
    f_ref = pad(f0, max(len(f0), len(b) + n_p))
    f_ref[: len(b) + n_p] += np.convolve(b, p)
    assert len(g) == len(g_ref) and len(f) == len(f_ref)
    np.testing.assert_allclose(g, g_ref, rtol=0.0, atol=1e-8 * size(g_ref))
    np.testing.assert_allclose(f, f_ref, rtol=0.0, atol=1e-8 * size(f_ref))


# ---------------------------------------------------------------------------
# 4. loop_gain == B G / (A' F) on the unit circle.

small_polys = st.lists(st.floats(-3.0, 3.0, **finite), min_size=1, max_size=6).filter(
    lambda c: max(abs(x) for x in c) > 1e-3
)


@settings(max_examples=200, deadline=None)
@given(
    b=small_polys,
    g=small_polys,
    a=small_polys,
    f=small_polys,
    ts=st.floats(1e-3, 0.1, **finite),
    fractions=st.lists(st.floats(1e-3, 0.999, **finite), min_size=1, max_size=12),
    integrator=st.booleans(),
)
def test_loop_gain_matches_direct_evaluation(b, g, a, f, ts, fractions, integrator) -> None:
    hz = np.array(fractions) * 0.5 / ts  # strictly between 0 and Nyquist
    a_prime = np.convolve(a, [1.0, -1.0]) if integrator else np.array(a)
    w = np.exp(-2j * np.pi * hz * ts)  # z^-1 on the unit circle
    num = horner_inverse(b, w) * horner_inverse(g, w)
    den = horner_inverse(a_prime, w) * horner_inverse(f, w)
    den_scale = np.sum(np.abs(a_prime)) * np.sum(np.abs(f))
    num_scale = np.sum(np.abs(b)) * np.sum(np.abs(g))
    # an exact unit-circle zero of the denominator is an error by design
    assume(np.all(np.abs(den) > 1e-12 * den_scale))
    got = pam.loop_gain(b, g, a, f, hz, ts=ts, integrator=integrator)
    assert got.dtype == np.complex128 and got.shape == hz.shape
    want = num / den
    ok = np.abs(den) > 1e-6 * den_scale  # skip nearly singular points
    assume(np.any(ok))
    # relative 1e-9, plus 1e3 x the Horner rounding of a tiny numerator
    tol = 1e-9 * np.abs(want) + 1e-12 * num_scale / np.abs(den)
    assert np.all(np.abs(got - want)[ok] <= tol[ok])


# ---------------------------------------------------------------------------
# 5. identify_arx == np.linalg.lstsq on the regressor rows.


@st.composite
def arx_data(draw):
    na = draw(st.integers(1, 3))
    nb = draw(st.integers(1, 3))
    delay = draw(st.integers(1, 3))
    offset = draw(st.booleans())
    a = monic_from_roots(draw(roots_in_disc(na, rmax=0.9)))[1:]
    b = np.array(draw(st.lists(sane_coefs, min_size=nb, max_size=nb)))
    assume(np.any(b != 0.0))
    d = draw(st.floats(-1.0, 1.0, **finite)) if offset else 0.0
    n = draw(st.integers(60, 400))
    sigma = draw(st.floats(1e-3, 0.3, **finite))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    u = rng.normal(0.0, 1.0, n) + draw(st.floats(-1.0, 1.0, **finite))
    noise = sigma * rng.normal(0.0, 1.0, n)
    y = np.zeros(n)
    for k in range(n):
        acc = d + noise[k]
        for i in range(1, na + 1):
            if k - i >= 0:
                acc -= a[i - 1] * y[k - i]
        for j in range(nb):
            if k - delay - j >= 0:
                acc += b[j] * u[k - delay - j]
        y[k] = acc
    return dict(na=na, nb=nb, delay=delay, offset=offset), u, y


def regression(u, y, na, nb, delay, offset):
    """Rows ``phi(k)^T = [-y(k-1)..-y(k-na), u(k-delay)..u(k-delay-nb+1), (1)]``
    and targets ``y(k)`` for ``k = depth .. N-1``."""
    depth = max(na, delay + nb - 1)
    rows = []
    for k in range(depth, len(y)):
        phi = [-y[k - i] for i in range(1, na + 1)]
        phi += [u[k - delay - j] for j in range(nb)]
        if offset:
            phi.append(1.0)
        rows.append(phi)
    return np.array(rows), np.asarray(y[depth:]), depth


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(case=arx_data(), forgetting=st.one_of(st.just(1.0), st.floats(0.95, 1.0, **finite)))
def test_identify_arx_matches_lstsq(case, forgetting: float) -> None:
    s, u, y = case
    phi, target, depth = regression(u, y, **s)
    weights = forgetting ** np.arange(len(target) - 1, -1, -1.0)  # lambda^(N-1-k)
    sw = np.sqrt(weights)
    theta, *_ = np.linalg.lstsq(phi * sw[:, None], target * sw, rcond=None)
    fit = pam.identify_arx(u, y, forgetting=forgetting, **s)
    na, nb = s["na"], s["nb"]
    got = np.concatenate([fit["a"], fit["b"], [fit["d"]] if s["offset"] else []])
    assert len(fit["a"]) == na and len(fit["b"]) == nb
    if not s["offset"]:
        assert fit["d"] == 0.0
    assert fit["rows"] == len(y) - depth
    np.testing.assert_allclose(got, theta, rtol=1e-8, atol=1e-8 * size(theta))
    loss = float(np.sum(weights * (target - phi @ theta) ** 2))
    assert fit["rms"] == pytest.approx(np.sqrt(loss / len(target)), rel=1e-7)


# ---------------------------------------------------------------------------
# 6. Rls (constant forgetting) == regularised weighted least squares.


def rls_reference(phi, target, theta0, p0, lam):
    """argmin sum_k lam^(M-1-k) (y_k - phi_k^T th)^2
    + lam^M (th - th0)^T (th - th0) / p0 over the M rows, as a stacked
    least-squares problem (no normal equations)."""
    m, n = phi.shape
    sw = np.sqrt(lam ** np.arange(m - 1, -1, -1.0))
    prior = np.sqrt(lam**m / p0)
    big = np.vstack([phi * sw[:, None], prior * np.eye(n)])
    rhs = np.concatenate([target * sw, prior * np.asarray(theta0)])
    theta, *_ = np.linalg.lstsq(big, rhs, rcond=None)
    return theta


def max_trace(phi, p0, lam) -> float:
    """Largest trace of P(k) = (lam^k / p0 I + sum lam^(k-i) phi_i phi_i^T)^-1:
    the kernel caps it at n p0 (then its forgetting deviates on purpose)."""
    n = phi.shape[1]
    info = np.eye(n) / p0
    worst = 0.0
    for row in phi:
        info = lam * info + np.outer(row, row)
        worst = max(worst, float(np.trace(np.linalg.inv(info))))
    return worst


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(
    case=arx_data(),
    lam=st.one_of(st.just(1.0), st.floats(0.95, 1.0, **finite)),
    log_p0=st.floats(1.0, 4.0, **finite),
    theta0_seed=st.integers(0, 2**32 - 1),
    cut=st.floats(0.0, 1.0, **finite),
)
def test_rls_constant_forgetting_is_weighted_regularised_least_squares(
    case, lam: float, log_p0: float, theta0_seed: int, cut: float
) -> None:
    s, u, y = case
    p0 = 10.0**log_p0
    phi, target, depth = regression(u, y, **s)
    n = phi.shape[1]
    theta0 = np.random.default_rng(theta0_seed).uniform(-1.0, 1.0, n)
    assume(max_trace(phi, p0, lam) <= n * p0 * (1.0 - 1e-9))

    rls = pam.Rls(initial=list(theta0), p0=p0, forgetting=lam, **s)
    assert rls.forgetting_factor == lam
    history = rls.run(u, y)
    assert history.shape == (len(y), n)
    # no update while the history fills (samples 0 .. depth-1)
    np.testing.assert_array_equal(history[:depth], np.tile(theta0, (depth, 1)))
    np.testing.assert_array_equal(rls.theta, history[-1])

    want = rls_reference(phi, target, theta0, p0, lam)
    np.testing.assert_allclose(rls.theta, want, rtol=1e-6, atol=1e-6 * size(want))
    # and at an intermediate sample k: rows depth .. k only
    k = depth + int(cut * (len(y) - 1 - depth))
    mid = rls_reference(phi[: k - depth + 1], target[: k - depth + 1], theta0, p0, lam)
    np.testing.assert_allclose(history[k], mid, rtol=1e-6, atol=1e-6 * size(mid))

    # the same through update(): "filling" exactly for the first depth samples
    step = pam.Rls(initial=list(theta0), p0=p0, forgetting=lam, **s)
    status = [step.update(float(uk), float(yk)) for uk, yk in zip(u[: depth + 3], y[: depth + 3])]
    assert status == ["filling"] * depth + ["updated"] * 3
    np.testing.assert_allclose(step.theta, history[depth + 2], rtol=1e-14, atol=1e-14)


def test_a_nearly_common_root_is_named_not_solved():
    """A's root 0.5 and B's 0.5 + 1e-13: the solver used to return G of
    order 1e12 missing T by 4e-4, and RstController placed the poles 0.07
    off; both now refuse, naming the two roots."""
    a = np.poly([0.5, 0.3])
    b = np.r_[0.0, np.poly([0.5 + 1e-13])]
    t = np.poly([0.2, 0.1, 0.05])
    for call in (
        lambda: pam.solve_diophantine(a, b, t, integrator=False),
        lambda: pam.solve_diophantine(a, b, t, integrator=False, order="high"),
        lambda: pam.RstController(a, b, t, ts=0.01),
    ):
        with pytest.raises(pam.PamError, match=r"a's z = 0\.5, b's z = 0\.5000000000001 \(1\.0e-13 apart\)") as e:
            call()
        assert e.value.parameter == "b"
    # 1e-3 apart the design is well posed: the identity holds to rounding
    b = np.r_[0.0, np.poly([0.501])]
    f, g, _, residual = pam.solve_diophantine(a, b, t, integrator=False)
    assert residual < 1e-12
    np.testing.assert_allclose(np.polyadd(np.convolve(a, f), np.convolve(b, g)), t, atol=1e-12)
