//! Bindings of the linear toolkit (seeds 001, 002): polynomials in z^-1,
//! the Diophantine pole-placement solver, loop frequency responses and ARX
//! identification. Conversion and forwarding only.

use numpy::{AllowTypeChange, Complex64, IntoPyArray, PyArray1, PyArrayLike1};
use pam_core::linear::diophantine::{Diophantine, SYLVESTER_CAPACITY};
use pam_core::linear::freq;
use pam_core::linear::poly::Poly;
use pyo3::prelude::*;

use crate::convert::whole;
use crate::{bad, KernelError};

/// Polynomial capacity on the Python side: the solver's Sylvester size.
pub(crate) const N: usize = SYLVESTER_CAPACITY;

/// A kernel polynomial from Python coefficients `[c0, c1, ...]`.
pub(crate) fn poly(
    name: &'static str,
    coeffs: PyArrayLike1<'_, f64, AllowTypeChange>,
) -> PyResult<Poly<f64, N>> {
    let c = coeffs.as_array();
    let c: Vec<f64> = c.iter().copied().collect();
    if c.is_empty() {
        return Err(bad(name, "needs at least one coefficient"));
    }
    Poly::from_slice(&c).map_err(|e| KernelError(e.renamed(name)).into())
}

/// A polynomial's coefficients as a numpy array.
pub(crate) fn coeffs<'py>(py: Python<'py>, p: &Poly<f64, N>) -> Bound<'py, PyArray1<f64>> {
    p.coeffs().to_vec().into_pyarray(py)
}

pub(crate) fn with_integrator(
    name: &'static str,
    a: Poly<f64, N>,
    integrator: bool,
) -> PyResult<Poly<f64, N>> {
    if !integrator {
        return Ok(a);
    }
    let diff = Poly::<f64, N>::difference().map_err(KernelError)?;
    a.mul::<N, N>(&diff)
        .map_err(|e| KernelError(e.renamed(name)).into())
}

/// A design's error as Python sees it: when the solver finds `a` (the
/// integrator included) and `b` not coprime, the message names the pair of
/// roots closest to common, so that the caller knows what to cancel.
pub(crate) fn design_error(e: pam_core::Error, a: &Poly<f64, N>, b: &Poly<f64, N>) -> PyErr {
    if e != pam_core::Error::Inconsistent("b") {
        return KernelError(e).into();
    }
    let (mut ra, mut rb) = ([(0.0, 0.0); N], [(0.0, 0.0); N]);
    let (na, nb) = match (a.roots(&mut ra), b.roots(&mut rb)) {
        (Ok(na), Ok(nb)) => (na, nb),
        _ => return KernelError(e).into(),
    };
    let closest = ra
        .iter()
        .take(na)
        .flat_map(|x| rb.iter().take(nb).map(move |y| (*x, *y)))
        .map(|(x, y)| (x, y, (x.0 - y.0).hypot(x.1 - y.1)))
        .min_by(|p, q| p.2.total_cmp(&q.2));
    let show = |z: (f64, f64)| {
        // the root finder leaves rounding-level imaginary parts on real roots
        if z.1.abs() <= 1e-12 * z.0.abs().max(1.0) {
            format!("{}", z.0)
        } else {
            format!("{}{:+}j", z.0, z.1)
        }
    };
    match closest {
        Some((x, y, d)) => bad(
            "b",
            &format!(
                "shares (nearly) a root with `a` (the integrator included): a's z = {}, b's z = {} \
                 ({d:.1e} apart), so the design is ill-conditioned; cancel the common factor \
                 from both or move one root",
                show(x),
                show(y)
            ),
        ),
        None => KernelError(e).into(),
    }
}

/// z-plane roots of `c0 + c1 z^-1 + ... + cn z^-n`.
#[pyfunction]
fn poly_roots<'py>(
    py: Python<'py>,
    coefficients: PyArrayLike1<'py, f64, AllowTypeChange>,
) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
    let p = poly("coefficients", coefficients)?;
    let mut out = [(0.0, 0.0); N];
    let n = p
        .roots(&mut out)
        .map_err(|e| KernelError(e.renamed("coefficients")))?;
    Ok(out
        .iter()
        .take(n)
        .map(|&(re, im)| Complex64::new(re, im))
        .collect::<Vec<_>>()
        .into_pyarray(py))
}

/// Product of two polynomials in z^-1.
#[pyfunction]
fn poly_mul<'py>(
    py: Python<'py>,
    a: PyArrayLike1<'py, f64, AllowTypeChange>,
    b: PyArrayLike1<'py, f64, AllowTypeChange>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (a, b) = (poly("a", a)?, poly("b", b)?);
    let p = a.mul::<N, N>(&b).map_err(KernelError)?;
    Ok(coeffs(py, &p))
}

/// Solves `A' F + B G = T` with `A' = (1 - z^-1) A` (integrator, seed 002
/// eq. 17) or `A' = A`. `order` is "minimum" (eq. 18-19) or "high" (eq.
/// 20-23, with `np`). Returns `(F, G, H, residual)` with `H = G(1)`.
#[pyfunction]
#[pyo3(signature = (a, b, t, *, integrator = true, order = "minimum", np = 2))]
#[allow(clippy::type_complexity)]
fn solve_diophantine<'py>(
    py: Python<'py>,
    a: PyArrayLike1<'py, f64, AllowTypeChange>,
    b: PyArrayLike1<'py, f64, AllowTypeChange>,
    t: PyArrayLike1<'py, f64, AllowTypeChange>,
    integrator: bool,
    order: &str,
    np: i128,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    f64,
    f64,
)> {
    let a = with_integrator("a", poly("a", a)?, integrator)?;
    let b = poly("b", b)?;
    let problem = Diophantine::new(a, b, poly("t", t)?).map_err(|e| design_error(e, &a, &b))?;
    let solution = match order {
        "minimum" => problem.min_order(),
        "high" => problem.high_order(whole("np", np, 0, N - 1)?),
        _ => return Err(bad("order", "must be 'minimum' or 'high'")),
    }
    .map_err(|e| design_error(e, &a, &b))?;
    Ok((
        coeffs(py, &solution.f),
        coeffs(py, &solution.g),
        solution.h(),
        problem.residual(&solution),
    ))
}

/// Loop gain `B G / (A' F)` at the frequencies `hz` for sample time `ts`,
/// with `A' = (1 - z^-1) A` when `integrator` (seed 002 Fig. 6).
#[pyfunction]
#[pyo3(signature = (b, g, a, f, hz, *, ts, integrator = true))]
#[allow(clippy::too_many_arguments)]
fn loop_gain<'py>(
    py: Python<'py>,
    b: PyArrayLike1<'py, f64, AllowTypeChange>,
    g: PyArrayLike1<'py, f64, AllowTypeChange>,
    a: PyArrayLike1<'py, f64, AllowTypeChange>,
    f: PyArrayLike1<'py, f64, AllowTypeChange>,
    hz: PyArrayLike1<'py, f64, AllowTypeChange>,
    ts: f64,
    integrator: bool,
) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
    let (b, g, f) = (poly("b", b)?, poly("g", g)?, poly("f", f)?);
    let a = with_integrator("a", poly("a", a)?, integrator)?;
    let hz: Vec<f64> = hz.as_array().iter().copied().collect();
    let n = hz.len();
    let (mut re, mut im, mut magnitude, mut phase) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    freq::loop_gain_grid(
        &b,
        &g,
        &a,
        &f,
        ts,
        &hz,
        freq::Response {
            re: &mut re,
            im: &mut im,
            magnitude: &mut magnitude,
            phase: &mut phase,
        },
    )
    .map_err(KernelError)?;
    Ok(re
        .iter()
        .zip(im.iter())
        .map(|(&r, &i)| Complex64::new(r, i))
        .collect::<Vec<_>>()
        .into_pyarray(py))
}

/// Registers this module's functions and classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(poly_roots, m)?)?;
    m.add_function(wrap_pyfunction!(poly_mul, m)?)?;
    m.add_function(wrap_pyfunction!(solve_diophantine, m)?)?;
    m.add_function(wrap_pyfunction!(loop_gain, m)?)?;
    Ok(())
}
