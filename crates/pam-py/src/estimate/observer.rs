//! Bindings of seed 003's disturbance torque observer
//! (`pam_core::estimate::observer`) as `pam.DisturbanceObserver`, on a
//! `pam.Chain`. SI as `pam.Chain` (rad, N m, N, m). Python has no const
//! generics: the class holds an enum over `N = 1..=8`.

use nalgebra::{SVector, Vector3};
use numpy::{IntoPyArray, PyArray1};
use pam_core::dynamics::SerialChain;
use pam_core::estimate::estimator::DifferentiatorConfig;
use pam_core::estimate::observer::{DisturbanceObserver, ObserverConfig};
use pam_core::presets::seed003::SEED003_OBSERVER_GAIN;
use pyo3::prelude::*;

use crate::convert::{floats, vector3};
use crate::dynamics::{link_index, AnyChain, PyChain};
use crate::objects::{kwargs, object_pymethods, Built};
use crate::{bad, KernelError};

/// An observer of any supported length.
#[derive(Clone)]
#[allow(clippy::large_enum_variant)]
enum AnyObserver {
    O1(DisturbanceObserver<f64, 1>),
    O2(DisturbanceObserver<f64, 2>),
    O3(DisturbanceObserver<f64, 3>),
    O4(DisturbanceObserver<f64, 4>),
    O5(DisturbanceObserver<f64, 5>),
    O6(DisturbanceObserver<f64, 6>),
    O7(DisturbanceObserver<f64, 7>),
    O8(DisturbanceObserver<f64, 8>),
}

/// Runs `$body` with `$o` bound to the observer, whatever its length.
macro_rules! observer_dispatch {
    ($value:expr, $o:ident => $body:expr) => {
        match $value {
            AnyObserver::O1($o) => $body,
            AnyObserver::O2($o) => $body,
            AnyObserver::O3($o) => $body,
            AnyObserver::O4($o) => $body,
            AnyObserver::O5($o) => $body,
            AnyObserver::O6($o) => $body,
            AnyObserver::O7($o) => $body,
            AnyObserver::O8($o) => $body,
        }
    };
}

/// A per-joint vector: a number (every joint alike) or shape `(N,)`.
fn per_joint<const N: usize>(
    name: &'static str,
    value: &Bound<'_, PyAny>,
) -> PyResult<SVector<f64, N>> {
    if let Ok(x) = value.extract::<f64>() {
        return Ok(SVector::from_element(x));
    }
    Ok(SVector::from_row_slice(&floats(name, value, &[N])?))
}

fn build<const N: usize>(
    chain: &SerialChain<f64, N>,
    gains: Option<&Bound<'_, PyAny>>,
    differentiator: DifferentiatorConfig<f64>,
    friction: Option<&Bound<'_, PyAny>>,
) -> PyResult<DisturbanceObserver<f64, N>> {
    let config = ObserverConfig {
        gains: match gains {
            Some(g) => per_joint("gains", g)?,
            None => SVector::from_element(SEED003_OBSERVER_GAIN),
        },
        differentiator,
    };
    let friction = match friction {
        Some(f) => per_joint("friction", f)?,
        None => SVector::zeros(),
    };
    Ok(
        DisturbanceObserver::new(config, *chain, friction).map_err(|e| {
            KernelError(e.renamed(match e.parameter() {
                "observer_gain" => "gains",
                other => other,
            }))
        })?,
    )
}

/// [`DisturbanceObserver::update`] with the Python arguments checked.
fn sample<const N: usize>(
    o: &mut DisturbanceObserver<f64, N>,
    q: &Bound<'_, PyAny>,
    nominal_torque: &Bound<'_, PyAny>,
) -> PyResult<SVector<f64, N>> {
    let q = SVector::from_row_slice(&floats("q", q, &[N])?);
    let tau = SVector::from_row_slice(&floats("nominal_torque", nominal_torque, &[N])?);
    Ok(o.update(&q, &tau))
}

fn to_py<'py, const N: usize>(py: Python<'py>, v: &SVector<f64, N>) -> Bound<'py, PyArray1<f64>> {
    v.iter().copied().collect::<Vec<_>>().into_pyarray(py)
}

/// The disturbance torque observer of seed 003 section 2 on every joint of
/// `chain`: `Q_dis = K_O integral(M(q) q''^ + h(q, q'^) + d q'^ - Q -
/// Q_dis) dt`, discretised exactly (`alpha = exp(-K_O ts)`), velocities and
/// accelerations from a second-order state-variable filter of each angle
/// (`cutoff_hz`, `damping`). `gains` `K_O` (1/s) and `friction` `d`
/// (N m s/rad) are a number or one per joint; a gain of 0 switches a
/// joint's observer off. Defaults: seed 003's preset (0.5 ms, `gains`
/// None for 20/s on every joint, 30 Hz, critically damped, no friction).
#[pyclass(name = "DisturbanceObserver", module = "pam._pam")]
pub(crate) struct PyDisturbanceObserver {
    inner: AnyObserver,
    ts: f64,
    built: Built,
}

object_pymethods!(PyDisturbanceObserver {
    #[new]
    #[pyo3(signature = (chain, *, gains = None, ts = 0.0005, cutoff_hz = 30.0, damping = 1.0, friction = None))]
    fn new(
        py: Python<'_>,
        chain: &Bound<'_, PyChain>,
        gains: Option<&Bound<'_, PyAny>>,
        ts: f64,
        cutoff_hz: f64,
        damping: f64,
        friction: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let d = DifferentiatorConfig {
            ts,
            cutoff_hz,
            damping,
        };
        let built = Built::new(kwargs!(py, chain, gains, ts, cutoff_hz, damping, friction))?;
        let inner = match &chain.borrow().inner {
            AnyChain::C1(c) => AnyObserver::O1(build(c, gains, d, friction)?),
            AnyChain::C2(c) => AnyObserver::O2(build(c, gains, d, friction)?),
            AnyChain::C3(c) => AnyObserver::O3(build(c, gains, d, friction)?),
            AnyChain::C4(c) => AnyObserver::O4(build(c, gains, d, friction)?),
            AnyChain::C5(c) => AnyObserver::O5(build(c, gains, d, friction)?),
            AnyChain::C6(c) => AnyObserver::O6(build(c, gains, d, friction)?),
            AnyChain::C7(c) => AnyObserver::O7(build(c, gains, d, friction)?),
            AnyChain::C8(c) => AnyObserver::O8(build(c, gains, d, friction)?),
        };
        Ok(Self { inner, ts, built })
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        observer_dispatch!(&self.inner, o => o.estimate().len())
    }

    /// Sample time (s).
    #[getter]
    fn ts(&self) -> f64 {
        self.ts
    }

    /// The last disturbance estimate `Q_dis` (N m per joint).
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        observer_dispatch!(&self.inner, o => to_py(py, &o.estimate()))
    }

    /// The last velocity estimate `q'^` (rad/s per joint).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        observer_dispatch!(&self.inner, o => to_py(py, &o.velocity()))
    }

    /// One sample: the measured joint positions `q` (rad) and the nominal
    /// joint torques the actuators give (N m), shape `(N,)` each; returns
    /// the disturbance estimate.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        nominal_torque: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        observer_dispatch!(&mut self.inner, o => Ok(to_py(py, &sample(o, q, nominal_torque)?)))
    }

    /// The force (N, base frame) at `point` (link frame, m; the link's
    /// origin by default) on link `link` (from 0, negative from the end)
    /// that explains the current estimate at `q` (rad): damped least
    /// squares `(J_v J_v^T + damping 1)^-1 J_v Q_dis` on the point's
    /// translational Jacobian, `damping` in m^2.
    #[pyo3(
        signature = (q, link = -1, point = None, damping = 0.0),
        text_signature = "(self, /, q, link=-1, point=None, damping=0.0)"
    )]
    fn tool_force<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        link: i128,
        point: Option<&Bound<'py, PyAny>>,
        damping: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p: Vector3<f64> = match point {
            Some(p) => vector3("point", p)?,
            None => Vector3::zeros(),
        };
        let f = observer_dispatch!(&self.inner, o => force(o, q, link, &p, damping)?);
        Ok(f.iter().copied().collect::<Vec<_>>().into_pyarray(py))
    }

    /// Clears the estimate and the filters (the next sample primes them).
    fn reset(&mut self) {
        observer_dispatch!(&mut self.inner, o => o.reset())
    }
});

/// [`DisturbanceObserver::tool_force`] with the Python arguments checked.
fn force<const N: usize>(
    o: &DisturbanceObserver<f64, N>,
    q: &Bound<'_, PyAny>,
    link: i128,
    point: &Vector3<f64>,
    damping: f64,
) -> PyResult<Vector3<f64>> {
    let q = SVector::from_row_slice(&floats("q", q, &[N])?);
    o.tool_force(&q, link_index::<N>(link)?, point, damping)
        .map_err(|e| match e.parameter() {
            "jacobian" => bad(
                "damping",
                "must be > 0 here: the point cannot be pushed in some direction at this q",
            ),
            "lambda" => KernelError(e.renamed("damping")).into(),
            _ => KernelError(e).into(),
        })
}

/// Registers `pam.DisturbanceObserver`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDisturbanceObserver>()?;
    Ok(())
}
