//! Bindings of the linear toolkit (seeds 001, 002): polynomials in z^-1,
//! the Diophantine pole-placement solver, loop frequency responses and ARX
//! identification. Conversion and forwarding only.

use numpy::{AllowTypeChange, Complex64, IntoPyArray, PyArray1, PyArray2, PyArrayLike1};
use pam_core::diophantine::{Diophantine, SYLVESTER_CAPACITY};
use pam_core::freq;
use pam_core::identify::{
    identify_arx as kernel_identify_arx, ArxModel, ArxRls, ArxStructure, Forgetting, RlsConfig,
    RlsOutcome,
};
use pam_core::poly::Poly;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::{bad, KernelError};

/// Polynomial capacity on the Python side: the solver's Sylvester size.
pub(crate) const N: usize = SYLVESTER_CAPACITY;
/// ARX parameter capacity (na + nb + offset).
const PARAMS: usize = 12;
/// ARX history capacity (max(na, delay + nb - 1)).
const HISTORY: usize = 16;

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

fn with_integrator(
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
    np: usize,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    f64,
    f64,
)> {
    let a = with_integrator("a", poly("a", a)?, integrator)?;
    let problem = Diophantine::new(a, poly("b", b)?, poly("t", t)?).map_err(KernelError)?;
    let solution = match order {
        "minimum" => problem.min_order(),
        "high" => problem.high_order(np),
        _ => return Err(bad("order", "must be 'minimum' or 'high'")),
    }
    .map_err(KernelError)?;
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

fn structure(na: usize, nb: usize, delay: usize, offset: bool) -> PyResult<ArxStructure> {
    ArxStructure::new(na, nb, delay, offset).map_err(|e| KernelError(e).into())
}

fn model_dict<'py>(py: Python<'py>, m: &ArxModel<f64, PARAMS>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("a", m.a().to_vec().into_pyarray(py))?;
    d.set_item("b", m.b().to_vec().into_pyarray(py))?;
    d.set_item("d", m.offset())?;
    Ok(d)
}

/// Batch least-squares ARX fit (seed 001 eq. 1, seed 002 eq. 11):
/// `y(k) = -a1 y(k-1) - ... + b0 u(k-delay) + ... + d`. Returns a dict with
/// `a`, `b`, `d`, `rms` (residual) and `rows`.
#[pyfunction]
#[pyo3(signature = (u, y, *, na, nb, delay, offset = false, forgetting = 1.0))]
#[allow(clippy::too_many_arguments)]
fn identify_arx<'py>(
    py: Python<'py>,
    u: PyArrayLike1<'py, f64, AllowTypeChange>,
    y: PyArrayLike1<'py, f64, AllowTypeChange>,
    na: usize,
    nb: usize,
    delay: usize,
    offset: bool,
    forgetting: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let s = structure(na, nb, delay, offset)?;
    let (u, y): (Vec<f64>, Vec<f64>) = (u.as_array().to_vec(), y.as_array().to_vec());
    let fit = py
        .detach(|| kernel_identify_arx::<f64, PARAMS>(s, &u, &y, forgetting))
        .map_err(|e| {
            KernelError(e.renamed(match e.parameter() {
                "lambda" => "forgetting",
                other => other,
            }))
        })?;
    let d = model_dict(py, &fit.model)?;
    d.set_item("rms", fit.rms_residual())?;
    d.set_item("rows", fit.rows)?;
    Ok(d)
}

/// On-line ARX identification by square-root (UD) recursive least squares
/// with seed 002's variable forgetting factor (or a constant one).
#[pyclass(name = "Rls", module = "pam._pam")]
struct PyRls {
    inner: ArxRls<f64, PARAMS, HISTORY>,
}

#[pymethods]
impl PyRls {
    #[new]
    #[pyo3(signature = (*, na, nb, delay, offset = false, initial = None, p0 = 1e6, forgetting = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        na: usize,
        nb: usize,
        delay: usize,
        offset: bool,
        initial: Option<Vec<f64>>,
        p0: f64,
        forgetting: Option<f64>,
    ) -> PyResult<Self> {
        let s = structure(na, nb, delay, offset)?;
        let theta0 = initial.unwrap_or_else(|| vec![0.0; s.n_params()]);
        if theta0.len() != s.n_params() {
            return Err(bad(
                "initial",
                "must hold na + nb (+ 1 with offset) parameters",
            ));
        }
        if s.n_params() > PARAMS {
            return Err(bad("na", "na + nb + offset must be at most 12 from Python"));
        }
        let mut theta = nalgebra_vector(&theta0);
        theta.iter_mut().skip(s.n_params()).for_each(|v| *v = 0.0);
        let model = ArxModel::new(s, &theta).map_err(|e| KernelError(e.renamed("initial")))?;
        let scheme = match forgetting {
            None => Forgetting::seed_002(),
            Some(l) => Forgetting::Constant(l),
        };
        let cfg = RlsConfig::builder(s.n_params())
            .p0(p0)
            .forgetting(scheme)
            .build()
            .map_err(|e| {
                KernelError(e.renamed(match e.parameter() {
                    "lambda" => "forgetting",
                    other => other,
                }))
            })?;
        let inner = ArxRls::new(cfg, &model).map_err(|e| KernelError(e.renamed("delay")))?;
        Ok(Self { inner })
    }

    /// One sample: `y(k)` and the `u(k)` computed from it. Returns
    /// "filling", "updated", "frozen" or "rejected".
    fn update(&mut self, u: f64, y: f64) -> &'static str {
        match self.inner.update(u, y) {
            None => "filling",
            Some(RlsOutcome::Updated { .. }) => "updated",
            Some(RlsOutcome::Frozen { .. }) => "frozen",
            Some(RlsOutcome::Rejected) => "rejected",
        }
    }

    /// Feeds whole records; returns the parameter history, one row per sample.
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        u: PyArrayLike1<'py, f64, AllowTypeChange>,
        y: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (u, y) = (u.as_array(), y.as_array());
        if u.len() != y.len() {
            return Err(bad("y", "must have as many entries as u"));
        }
        let n = self.inner.model().structure().n_params();
        let mut rows = Vec::with_capacity(u.len());
        for (&uk, &yk) in u.iter().zip(y.iter()) {
            self.inner.update(uk, yk);
            rows.push(
                self.inner
                    .model()
                    .theta()
                    .iter()
                    .take(n)
                    .copied()
                    .collect::<Vec<f64>>(),
            );
        }
        PyArray2::from_vec2(py, &rows).map_err(|e| bad("u", &e.to_string()))
    }

    /// Current parameters `[a1.., b0.., d]`.
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let m = self.inner.model();
        m.theta()
            .iter()
            .take(m.structure().n_params())
            .copied()
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// Current forgetting factor.
    #[getter]
    fn forgetting_factor(&self) -> f64 {
        self.inner.rls().lambda()
    }

    /// The current model as a dict with `a`, `b`, `d`.
    fn model<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        model_dict(py, &self.inner.model())
    }
}

fn nalgebra_vector(values: &[f64]) -> nalgebra::SVector<f64, PARAMS> {
    let mut v = nalgebra::SVector::<f64, PARAMS>::zeros();
    v.iter_mut()
        .zip(values.iter())
        .for_each(|(slot, &x)| *slot = x);
    v
}

/// Registers this module's functions and classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(poly_roots, m)?)?;
    m.add_function(wrap_pyfunction!(poly_mul, m)?)?;
    m.add_function(wrap_pyfunction!(solve_diophantine, m)?)?;
    m.add_function(wrap_pyfunction!(loop_gain, m)?)?;
    m.add_function(wrap_pyfunction!(identify_arx, m)?)?;
    m.add_class::<PyRls>()?;
    Ok(())
}
