//! Bindings of ARX identification (seeds 001, 002): batch least squares
//! and square-root recursive least squares.

use crate::convert::whole;
use crate::objects::{kwargs, Built};
use crate::{bad, KernelError};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1};
use pam_core::estimate::identify::{
    identify_arx as kernel_identify_arx, ArxModel, ArxRls, ArxStructure, Forgetting, RlsConfig,
    RlsOutcome, RlsState,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// ARX parameter capacity (na + nb + offset).
const PARAMS: usize = 12;
/// ARX history capacity (max(na, delay + nb - 1)).
const HISTORY: usize = 16;

/// Largest delay (samples) the kernel's ARX structure takes.
const MAX_DELAY: usize = 1 << 16;

/// The ARX structure, each order checked against what Python can hold:
/// `na + nb (+ 1 with offset)` at most [`PARAMS`].
fn structure(na: i128, nb: i128, delay: i128, offset: bool) -> PyResult<ArxStructure> {
    let na = whole("na", na, 0, PARAMS - 1)?;
    let nb = whole("nb", nb, 1, PARAMS)?;
    let delay = whole("delay", delay, 0, MAX_DELAY)?;
    let s = ArxStructure::new(na, nb, delay, offset).map_err(KernelError)?;
    if s.n_params() > PARAMS {
        return Err(bad(
            "na",
            &format!(
                "and nb hold na + nb (+ 1 with offset) = {} parameters, at most {PARAMS}",
                s.n_params()
            ),
        ));
    }
    Ok(s)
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
    na: i128,
    nb: i128,
    delay: i128,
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
///
/// A copy (pickle, `copy.deepcopy`) carries the estimate: `theta`, the UD
/// factors of the covariance, the forgetting factor and the regressor's
/// history, so it goes on exactly as the original would.
#[pyclass(name = "Rls", module = "pam._pam")]
struct PyRls {
    inner: ArxRls<f64, PARAMS, HISTORY>,
    built: Built,
}

#[pymethods]
impl PyRls {
    #[new]
    #[pyo3(signature = (*, na, nb, delay, offset = false, initial = None, p0 = 1e6, forgetting = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        na: i128,
        nb: i128,
        delay: i128,
        offset: bool,
        initial: Option<Vec<f64>>,
        p0: f64,
        forgetting: Option<f64>,
    ) -> PyResult<Self> {
        let built = Built::new(kwargs!(py, na, nb, delay, offset, initial, p0, forgetting))?;
        let s = structure(na, nb, delay, offset)?;
        let theta0 = initial.unwrap_or_else(|| vec![0.0; s.n_params()]);
        if theta0.len() != s.n_params() {
            return Err(bad(
                "initial",
                "must hold na + nb (+ 1 with offset) parameters",
            ));
        }
        let mut theta = nalgebra_vector(&theta0);
        theta.iter_mut().skip(s.n_params()).for_each(|v| *v = 0.0);
        let model = ArxModel::new(s, &theta).map_err(|e| KernelError(e.renamed("initial")))?;
        let scheme = match forgetting {
            None => Forgetting::seed002(),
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
        let inner = ArxRls::new(cfg, &model).map_err(|e| match e {
            pam_core::Error::CapacityExceeded(_) => bad(
                "delay",
                &format!(
                    "needs a history of max(na, delay + nb - 1) = {} samples, at most {HISTORY}",
                    s.na().max(s.delay() + s.nb() - 1)
                ),
            ),
            other => KernelError(other).into(),
        })?;
        Ok(Self { inner, built })
    }

    /// The keyword arguments that rebuild this estimator's start, as given.
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.built.config(py)
    }

    /// Pickling and `copy.deepcopy`: the configuration and the estimate.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let s = this.inner.rls().state();
        let state = PyDict::new(py);
        state.set_item("theta", s.theta.as_slice().to_vec())?;
        state.set_item("u", s.u.as_slice().to_vec())?;
        state.set_item("d", s.d.as_slice().to_vec())?;
        state.set_item("lambda", s.lambda)?;
        let history: Vec<(f64, f64)> = this.inner.regressor().history().collect();
        state.set_item("history", history)?;
        this.built.reduce(slf.as_any(), Some(state.into_any()))
    }

    /// Continues from the estimate `__reduce__` saved.
    fn __setstate__(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let field = |key: &'static str| -> PyResult<Bound<'_, PyAny>> {
            state
                .get_item(key)?
                .ok_or_else(|| bad("state", &format!("lacks {key:?}")))
        };
        let numbers = |key: &'static str, len: usize| -> PyResult<Vec<f64>> {
            let v: Vec<f64> = field(key)?
                .extract()
                .map_err(|_| bad("state", &format!("{key:?} must be numbers")))?;
            if v.len() == len {
                Ok(v)
            } else {
                Err(bad("state", &format!("{key:?} must hold {len} numbers")))
            }
        };
        let saved = RlsState {
            theta: nalgebra::SVector::from_column_slice(&numbers("theta", PARAMS)?),
            u: nalgebra::SMatrix::from_column_slice(&numbers("u", PARAMS * PARAMS)?),
            d: nalgebra::SVector::from_column_slice(&numbers("d", PARAMS)?),
            lambda: field("lambda")?.extract()?,
        };
        let history: Vec<(f64, f64)> = field("history")?.extract()?;
        self.inner
            .resume(saved, &history)
            .map_err(|e| KernelError(e.renamed("state")))?;
        Ok(())
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::objects::repr(slf.as_any())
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
    m.add_function(wrap_pyfunction!(identify_arx, m)?)?;
    m.add_class::<PyRls>()?;
    Ok(())
}
