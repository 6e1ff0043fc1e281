//! Bindings of seed 003's locally calibrated torque model
//! (`pam_core::estimate::torque_model`) as `pam.CalibratedTorque`. Degrees
//! and bar (gauge) as `pam.Arm`: `A` and `B` in N m/bar, `C` in N m. The
//! number of grid angles `K` is a const generic in the kernel: the class
//! holds an enum over [`POINTS`].

use crate::convert::{elementwise3, owned_finite, same_shape};
use crate::objects::{kwargs, object_pymethods, Built};
use crate::{bad, KernelError, PA_PER_BAR};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayDyn, PyArrayLikeDyn};
use pam_core::estimate::torque_model::{CalibratedTorque, TorqueSample};
use pam_core::Error;
use pyo3::prelude::*;

/// The grid sizes `points` may take.
const POINTS: [usize; 6] = [5, 9, 13, 17, 25, 33];

/// A calibrated model of one of the [`POINTS`] grid sizes.
#[derive(Clone, Copy)]
enum AnyCalibrated {
    K5(CalibratedTorque<f64, 5>),
    K9(CalibratedTorque<f64, 9>),
    K13(CalibratedTorque<f64, 13>),
    K17(CalibratedTorque<f64, 17>),
    K25(CalibratedTorque<f64, 25>),
    K33(CalibratedTorque<f64, 33>),
}

/// Runs `$body` with `$m` bound to the model, whatever its grid size.
macro_rules! calibrated_dispatch {
    ($value:expr, $m:ident => $body:expr) => {
        match $value {
            AnyCalibrated::K5($m) => $body,
            AnyCalibrated::K9($m) => $body,
            AnyCalibrated::K13($m) => $body,
            AnyCalibrated::K17($m) => $body,
            AnyCalibrated::K25($m) => $body,
            AnyCalibrated::K33($m) => $body,
        }
    };
}

/// Seed 003's "locally calibrated" torque model of a muscle joint, `Q =
/// A(q) p_down - B(q) p_up + C(q)`, identified from samples `(q, p_up,
/// p_down, Q)`: at `points` grid angles evenly spread over `min..max` a
/// hat-weighted local-linear least-squares fit over the samples within one
/// grid spacing; linear between the grid angles, held outside. Build it
/// with `CalibratedTorque.fit`; its `config()` is that call's arguments
/// (the samples), and a copy fits them again (bit for bit the same model).
#[pyclass(name = "CalibratedTorque", module = "pam._pam", frozen)]
pub(crate) struct PyCalibratedTorque {
    inner: AnyCalibrated,
    range_deg: (f64, f64),
    points: usize,
    built: Built,
}

fn fit_k<const K: usize>(
    min: f64,
    max: f64,
    samples: &[TorqueSample<f64>],
) -> Result<CalibratedTorque<f64, K>, Error> {
    CalibratedTorque::fit(min, max, samples.iter().copied())
}

object_pymethods!(PyCalibratedTorque {
    /// Fits the model on `min_deg..max_deg` to the samples: arrays of one
    /// shape of angles (deg), gauge pressures (bar) and torques (N m).
    /// `points` (5, 9, 13, 17, 25 or 33) grid angles. Each grid angle needs
    /// samples within one grid spacing at three or more independent
    /// pressure pairs (several co-contraction levels), all where both
    /// muscles pull.
    #[staticmethod]
    #[pyo3(signature = (min_deg, max_deg, angle_deg, pressure_up_bar, pressure_down_bar, torque, *, points = 13))]
    #[allow(clippy::too_many_arguments)]
    fn fit(
        py: Python<'_>,
        min_deg: f64,
        max_deg: f64,
        angle_deg: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        pressure_up_bar: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        pressure_down_bar: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        torque: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        points: i128,
    ) -> PyResult<Self> {
        let q = owned_finite("angle_deg", angle_deg)?;
        let up = owned_finite("pressure_up_bar", pressure_up_bar)?;
        let down = owned_finite("pressure_down_bar", pressure_down_bar)?;
        let tau = owned_finite("torque", torque)?;
        same_shape("pressure_up_bar", &q, &up)?;
        same_shape("pressure_down_bar", &q, &down)?;
        same_shape("torque", &q, &tau)?;
        let samples: Vec<TorqueSample<f64>> = q
            .iter()
            .zip(up.iter())
            .zip(down.iter())
            .zip(tau.iter())
            .map(|(((q, u), d), t)| TorqueSample {
                angle: q.to_radians(),
                pressure_up: u * PA_PER_BAR,
                pressure_down: d * PA_PER_BAR,
                torque: *t,
            })
            .collect();
        let (min, max) = (min_deg.to_radians(), max_deg.to_radians());
        let fitted = match usize::try_from(points).unwrap_or(0) {
            5 => fit_k(min, max, &samples).map(AnyCalibrated::K5),
            9 => fit_k(min, max, &samples).map(AnyCalibrated::K9),
            13 => fit_k(min, max, &samples).map(AnyCalibrated::K13),
            17 => fit_k(min, max, &samples).map(AnyCalibrated::K17),
            25 => fit_k(min, max, &samples).map(AnyCalibrated::K25),
            33 => fit_k(min, max, &samples).map(AnyCalibrated::K33),
            _ => {
                return Err(bad(
                    "points",
                    &format!("must be one of {POINTS:?} (got {points})"),
                ))
            }
        };
        let inner = fitted.map_err(|e| match e {
            Error::Inconsistent("samples") => bad(
                "angle_deg",
                "leaves a grid angle without samples at three independent pressure pairs \
                 within one grid spacing (vary the co-contraction at every angle)",
            ),
            Error::NonFinite("min") => KernelError(e.renamed("min_deg")).into(),
            Error::NonFinite("max") => KernelError(e.renamed("max_deg")).into(),
            Error::OutOfRange("min") => bad("min_deg", "must be below max_deg"),
            other => KernelError(other).into(),
        })?;
        let built = Built::by(
            Some("fit"),
            kwargs!(
                py,
                min_deg,
                max_deg,
                angle_deg = q.into_pyarray(py),
                pressure_up_bar = up.into_pyarray(py),
                pressure_down_bar = down.into_pyarray(py),
                torque = tau.into_pyarray(py),
                points,
            ),
        )?;
        Ok(Self {
            inner,
            range_deg: (min_deg, max_deg),
            points: points as usize,
            built,
        })
    }

    /// The number of grid angles.
    #[getter]
    fn points(&self) -> usize {
        self.points
    }

    /// The calibrated range `(min, max)` (deg).
    #[getter]
    fn range_deg(&self) -> (f64, f64) {
        self.range_deg
    }

    /// `(A, B, C)` at `angle_deg` (N m/bar, N m/bar, N m).
    fn coefficients(&self, angle_deg: f64) -> PyResult<(f64, f64, f64)> {
        let angle = pam_core::error::finite("angle_deg", angle_deg).map_err(KernelError)?;
        let (a, b, c) = calibrated_dispatch!(&self.inner, m => m.coefficients(angle.to_radians()));
        Ok((a * PA_PER_BAR, b * PA_PER_BAR, c))
    }

    /// The calibrated torque (N m) at `angle_deg` and gauge pressures
    /// (bar), element-wise.
    fn torque<'py>(
        &self,
        py: Python<'py>,
        angle_deg: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        pressure_up_bar: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        pressure_down_bar: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        elementwise3(
            py,
            ["angle_deg", "pressure_up_bar", "pressure_down_bar"],
            angle_deg,
            pressure_up_bar,
            pressure_down_bar,
            |q, up, down| calibrated_dispatch!(&self.inner, m => m.torque(q.to_radians(), up * PA_PER_BAR, down * PA_PER_BAR)),
        )
    }
});

/// Registers `pam.CalibratedTorque`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCalibratedTorque>()?;
    Ok(())
}
