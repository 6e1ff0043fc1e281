//! Bindings of the RST pole-placement controller (seeds 001, 002) and
//! seed 002's adaptive pole-placement loop. Conversion and forwarding only.

use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayLike1};
use pam_core::control::adaptive::{AdaptiveConfig, Regressors};
use pam_core::control::rst::{demand_filter, DesignOrder, RstConfig, RstController, RstLaw};
use pam_core::estimate::identify::{ArxModel, ArxStructure};
use pam_core::presets::seed002::Seed002Adaptive;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::whole;
use crate::linear::{coeffs, design_error, poly, with_integrator, N};
use crate::objects::{kwargs, object_pymethods, Built};
use crate::{bad, KernelError};

/// Polynomial capacity of seed 002's adaptive loop (its `Seed002Adaptive` alias).
const ADAPTIVE_N: usize = 12;
/// Parameter capacity of seed 002's adaptive loop (its `Seed002Adaptive` alias).
const ADAPTIVE_P: usize = 7;

/// The design order; `np` up to `capacity - 1` (the polynomials'
/// capacity holds `np + 1` coefficients).
fn order_from(order: &str, np: i128, capacity: usize) -> PyResult<DesignOrder> {
    match order {
        "minimum" => Ok(DesignOrder::Minimum),
        "high" => Ok(DesignOrder::High {
            np: whole("np", np, 0, capacity - 1)?,
        }),
        _ => Err(bad("order", "must be 'minimum' or 'high'")),
    }
}

/// An RST pole-placement controller `R u = H r - G y` designed for the
/// plant `A y = B u` and the closed-loop polynomial `t` (seed 002 eq.
/// 12-17), optionally with seed 001's demand filter (a first-order low-pass
/// of `demand_filter_hz`, which shapes only the response to measurement
/// noise).
#[pyclass(name = "RstController", module = "pam._pam")]
pub(crate) struct PyRstController {
    pub(crate) inner: RstController<f64, N>,
    built: Built,
}

object_pymethods!(PyRstController {
    #[new]
    #[pyo3(signature = (a, b, t, *, ts, integrator = false, order = "minimum", np = 2,
        demand_filter_hz = None, u_min = f64::NEG_INFINITY, u_max = f64::INFINITY),
        text_signature = "(a, b, t, *, ts, integrator=False, order=\"minimum\", np=2, demand_filter_hz=None, \
        u_min=-math.inf, u_max=math.inf)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        a: PyArrayLike1<'_, f64, AllowTypeChange>,
        b: PyArrayLike1<'_, f64, AllowTypeChange>,
        t: PyArrayLike1<'_, f64, AllowTypeChange>,
        ts: f64,
        integrator: bool,
        order: &str,
        np: i128,
        demand_filter_hz: Option<f64>,
        u_min: f64,
        u_max: f64,
    ) -> PyResult<Self> {
        let (a, b, t) = (poly("a", a)?, poly("b", b)?, poly("t", t)?);
        let built = Built::new(kwargs!(
            py,
            a = a.coeffs().to_vec(),
            b = b.coeffs().to_vec(),
            t = t.coeffs().to_vec(),
            ts,
            integrator,
            order,
            np,
            demand_filter_hz,
            u_min,
            u_max,
        ))?;
        let order = order_from(order, np, N)?;
        let law = match demand_filter_hz {
            None => RstLaw::from_design(&a, &b, &t, order, integrator),
            Some(hz) => {
                let filter = demand_filter(hz, ts).map_err(|e| {
                    KernelError(e.renamed(match e.parameter() {
                        "cutoff_hz" => "demand_filter_hz",
                        other => other,
                    }))
                })?;
                RstLaw::with_demand_filter(&a, &b, &t, &filter, order, integrator)
            }
        }
        .map_err(|e| match with_integrator("a", a, integrator) {
            Ok(a_r) => design_error(e, &a_r, &b),
            Err(other) => other,
        })?;
        let config = RstConfig::builder(ts, law)
            .limits(u_min, u_max)
            .build()
            .map_err(|e| {
                KernelError(e.renamed(match e.parameter() {
                    "out_min" | "min" => "u_min",
                    "out_max" | "max" => "u_max",
                    other => other,
                }))
            })?;
        Ok(Self {
            inner: RstController::new(config),
            built,
        })
    }

    /// One sample: reference and measurement in, command out.
    fn step(&mut self, r: f64, y: f64) -> f64 {
        self.inner.step(r, y)
    }

    /// Bumpless start holding the command `u`.
    fn preset(&mut self, u: f64) -> PyResult<()> {
        Ok(self
            .inner
            .preset(u)
            .map_err(|e| KernelError(e.renamed("u")))?)
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    /// F (monic).
    #[getter]
    fn f<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        coeffs(py, self.inner.config().law().f())
    }

    /// G.
    #[getter]
    fn g<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        coeffs(py, self.inner.config().law().g())
    }

    /// H (a constant, or the scaled demand filter).
    #[getter]
    fn h<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        coeffs(py, self.inner.config().law().h())
    }

    /// R = (1 - z^-1) F with the integrator, F without.
    #[getter]
    fn r<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        coeffs(py, self.inner.config().law().r())
    }

    /// H(1), the static gain from the reference.
    #[getter]
    fn reference_gain(&self) -> f64 {
        self.inner.config().law().reference_gain()
    }
});

/// Seed 002's adaptive pole-placement loop: per sample read, command,
/// update the ARX model (square-root RLS, variable forgetting), redesign.
///
/// A copy (pickle, `copy.deepcopy`) starts from the estimated model: its
/// RLS at that estimate and its controller designed for it, but with a
/// fresh covariance, filters and counters (the kernel loop has no way in
/// for those), so it does not go on bit for bit as the original would.
#[pyclass(name = "AdaptiveController", module = "pam._pam")]
struct PyAdaptiveController {
    inner: Seed002Adaptive<f64>,
    built: Built,
}

#[pymethods]
impl PyAdaptiveController {
    #[new]
    #[pyo3(signature = (*, order = "high", np = 2, regressors = "high_pass", initial = None))]
    fn new(
        py: Python<'_>,
        order: &str,
        np: i128,
        regressors: &str,
        initial: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let built = Built::new(kwargs!(py, order, np, regressors, initial))?;
        let base = AdaptiveConfig::<f64, ADAPTIVE_N>::seed002().map_err(KernelError)?;
        let regressors = match regressors {
            "high_pass" => Regressors::HighPass { pole: 0.9 },
            "levels" => Regressors::Levels,
            _ => return Err(bad("regressors", "must be 'high_pass' or 'levels'")),
        };
        let config = AdaptiveConfig::builder(base.ts(), *base.td(), *base.rls())
            .order(order_from(order, np, ADAPTIVE_N)?)
            .limits(base.limits().0, base.limits().1)
            .regressors(regressors)
            .safeguards(*base.safeguards())
            .build()
            .map_err(KernelError)?;
        // The starting model: Table 3 (the paper's), or `initial` = `[a1, a2,
        // a3, b0, b1, b2, d]` (e.g. an off-line fit of the plant at hand).
        let start = match initial {
            None => pam_core::presets::seed002::seed002_model().map_err(KernelError)?,
            Some(theta) => {
                let values: [f64; ADAPTIVE_P] = theta.try_into().map_err(|_| {
                    bad(
                        "initial",
                        &format!("must hold {ADAPTIVE_P} parameters [a1, a2, a3, b0, b1, b2, d]"),
                    )
                })?;
                ArxModel::new(ArxStructure::SEED002, &values.into())
                    .map_err(|e| KernelError(e.renamed("initial")))?
            }
        };
        let inner =
            Seed002Adaptive::new(config, &start).map_err(|e| KernelError(e.renamed("initial")))?;
        Ok(Self { inner, built })
    }

    /// The keyword arguments that rebuild this controller's start, as given.
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.built.config(py)
    }

    /// Pickling and `copy.deepcopy`: the configuration and the estimated
    /// model `theta` (`[a1.., b0.., d]`).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let this = slf.borrow();
        let theta = this.inner.model().theta().as_slice().to_vec();
        this.built.reduce(
            slf.as_any(),
            Some(theta.into_pyobject(slf.py())?.into_any()),
        )
    }

    /// Restarts from the estimated model `theta` `__reduce__` saved.
    fn __setstate__(&mut self, theta: Vec<f64>) -> PyResult<()> {
        let structure = self.inner.model().structure();
        let values: [f64; ADAPTIVE_P] = theta
            .try_into()
            .map_err(|_| bad("state", &format!("must hold {ADAPTIVE_P} parameters")))?;
        let model = ArxModel::new(structure, &values.into())
            .map_err(|e| KernelError(e.renamed("state")))?;
        self.inner = Seed002Adaptive::new(*self.inner.config(), &model).map_err(KernelError)?;
        Ok(())
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::objects::repr(slf.as_any())
    }

    /// One 25 ms sample: reference and reading (V) in, duty cycle out.
    fn step(&mut self, r: f64, y: f64) -> f64 {
        self.inner.step(r, y)
    }

    /// Bumpless start holding the duty `u`.
    fn preset(&mut self, u: f64) -> PyResult<()> {
        Ok(self
            .inner
            .preset(u)
            .map_err(|e| KernelError(e.renamed("u")))?)
    }

    /// The estimated model: `a`, `b`, `d`.
    fn model<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.inner.model();
        let d = PyDict::new(py);
        d.set_item("a", m.a().to_vec().into_pyarray(py))?;
        d.set_item("b", m.b().to_vec().into_pyarray(py))?;
        d.set_item("d", m.offset())?;
        Ok(d)
    }

    /// Outcome counts since the start: steps, redesigns, projections,
    /// frozen, refused.
    fn counters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.inner.counters();
        let d = PyDict::new(py);
        d.set_item("steps", c.steps)?;
        d.set_item("redesigns", c.redesigns)?;
        d.set_item("projections", c.projections)?;
        d.set_item("frozen", c.frozen)?;
        d.set_item("refused", c.refused)?;
        Ok(d)
    }

    /// The RLS forgetting factor now.
    #[getter]
    fn forgetting_factor(&self) -> f64 {
        self.inner.rls().lambda()
    }
}

/// Registers this module's classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRstController>()?;
    m.add_class::<PyAdaptiveController>()?;
    Ok(())
}
