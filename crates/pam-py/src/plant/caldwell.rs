//! Binding of Caldwell's braided muscle (`pam_core::plant::caldwell`, seed
//! 002 eq. 1-10, Table 2, Fig. 3): its geometry over the interweave angle
//! and its force, element-wise over numpy arrays. Angles in degrees,
//! lengths m, areas m^2, volumes m^3, pressures gauge bar, forces N.

use crate::convert::owned_finite;
use crate::objects::{kwargs, object_pymethods, Built};
use crate::{KernelError, PA_PER_BAR};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayDyn, PyArrayLikeDyn};
use pam_core::plant::caldwell::CaldwellMuscle;
use pam_core::plant::muscle::MuscleModel;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Seed 002's braided muscle (Caldwell, Medrano-Cerda & Goodwin 1995):
/// `h = 152 mm`, `f = 14.5 mm` (Table 2), natural length 79 mm, end plates
/// at the natural 12.7 mm diameter, efficiency 0.45, interweave angles
/// 20..70 deg (docs/identification-and-design.md).
#[pyclass(name = "CaldwellMuscle", module = "pam._pam", frozen)]
struct PyCaldwellMuscle {
    inner: CaldwellMuscle<f64>,
    built: Built,
}

/// One of the braid's functions of the interweave angle (rad).
type AtAngle = fn(&CaldwellMuscle<f64>, f64) -> f64;

/// `f` of every element of a finite array, as an array of its shape.
fn map<'py>(
    py: Python<'py>,
    name: &'static str,
    x: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    f: impl Fn(f64) -> f64,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    Ok(owned_finite(name, x)?.mapv(f).into_pyarray(py))
}

object_pymethods!(PyCaldwellMuscle {
    #[new]
    fn new(py: Python<'_>) -> PyResult<Self> {
        Ok(Self {
            inner: CaldwellMuscle::seed002().map_err(KernelError)?,
            built: Built::new(kwargs!(py))?,
        })
    }

    /// The parameters (SI, angles in degrees).
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.inner.params();
        let d = PyDict::new(py);
        d.set_item("helical_length", p.helical_length)?;
        d.set_item("diametric_parameter", p.diametric_parameter)?;
        d.set_item("rest_length", p.rest_length)?;
        d.set_item("end_plate_area", p.end_plate_area)?;
        d.set_item("efficiency", p.efficiency)?;
        d.set_item("min_angle_deg", p.min_angle.to_degrees())?;
        d.set_item("max_angle_deg", p.max_angle.to_degrees())?;
        Ok(d)
    }

    /// The angle of maximum volume, `atan(sqrt 2)` (deg; the paper: 54.5).
    #[getter]
    fn neutral_angle_deg(&self) -> f64 {
        self.inner.neutral_angle().to_degrees()
    }

    /// The maximum volume `V0` (m^3).
    #[getter]
    fn max_volume(&self) -> f64 {
        self.inner.max_volume()
    }

    /// The braid at interweave angles `angle_deg`, element-wise: a dict of
    /// `length` `h cos a` (m, eq. 1), `diameter` `f sin a` (m, eq. 3),
    /// `surface_area` `pi f h sin a cos a` (m^2, eq. 6), `volume`
    /// `(pi/4) f^2 h sin^2 a cos a` (m^3, eq. 7), `normalised_force`, Fig.
    /// 3's `F / Fmin` of the sealed muscle (eq. 8-9: `(V0 / V)(Sa + 2 Ea) /
    /// (Sa0 + 2 Ea)`, 1 at the neutral angle), and `contraction` `1 - h cos
    /// a / L0`.
    fn at_angle<'py>(
        &self,
        py: Python<'py>,
        angle_deg: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let a = owned_finite("angle_deg", angle_deg)?.mapv(f64::to_radians);
        let m = &self.inner;
        let d = PyDict::new(py);
        let columns: [(&str, AtAngle); 6] = [
            ("length", CaldwellMuscle::length_at_angle),
            ("diameter", CaldwellMuscle::diameter_at_angle),
            ("surface_area", CaldwellMuscle::surface_area_at_angle),
            ("volume", CaldwellMuscle::volume_at_angle),
            ("normalised_force", CaldwellMuscle::normalised_force),
            ("contraction", CaldwellMuscle::contraction_at_angle),
        ];
        for (name, f) in columns {
            d.set_item(name, a.mapv(|x| f(m, x)).into_pyarray(py))?;
        }
        Ok(d)
    }

    /// The interweave angle (deg) at contraction `q`, clamped to 20..70.
    fn interweave_angle_deg<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        map(py, "q", q, |q| self.inner.interweave_angle(q).to_degrees())
    }

    /// Eq. (10) in the current gauge pressure, with its sign (positive
    /// contracts): `Ef p [Sa + 2 Ea - (V / V0)(Sa0 + 2 Ea)]` (N); the
    /// simulated muscle pulls with it clamped at 0 (`force`).
    fn signed_force<'py>(
        &self,
        py: Python<'py>,
        pressure_bar: f64,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let p = pam_core::error::finite("pressure_bar", pressure_bar).map_err(KernelError)?;
        map(py, "q", q, |q| self.inner.signed_force(p * PA_PER_BAR, q))
    }

    /// The muscle's pull (N): `signed_force` clamped at 0.
    fn force<'py>(
        &self,
        py: Python<'py>,
        pressure_bar: f64,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let p = pam_core::error::finite("pressure_bar", pressure_bar).map_err(KernelError)?;
        map(py, "q", q, |q| self.inner.force(p * PA_PER_BAR, q))
    }
});

/// Registers the class.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCaldwellMuscle>()
}
