//! Conversions between numpy arrays and kernel values, with the checks
//! that name the offending argument.

use crate::bad;
use nalgebra::{Matrix3, Vector3};
use numpy::ndarray::{ArrayD, Zip};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayDyn, PyArrayLike1, PyArrayLikeDyn};
use pam_core::control::pid::DerivativeOn;
use pam_core::pipeline::SafeState;
use pam_core::plant::rig::RigState;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::fmt::Display;

/// The most ticks, samples or periods one call runs or allocates for
/// (4000 s at 2 ms; a trace of 19 signals of 8 bytes is about 300 MB).
pub(crate) const MAX_TICKS: usize = 2_000_000;

/// A whole number from Python as a `T` in `min..=max`, or a `PamError`
/// naming `parameter`, the value and the range. Bindings take integers as
/// `i128` so that a negative or huge value reaches this check instead of
/// escaping as an `OverflowError`.
pub(crate) fn whole<T>(parameter: &'static str, value: i128, min: T, max: T) -> PyResult<T>
where
    T: TryFrom<i128> + PartialOrd + Display + Copy,
{
    match T::try_from(value) {
        Ok(v) if min <= v && v <= max => Ok(v),
        _ => Err(bad(
            parameter,
            &format!("must be a whole number from {min} to {max} (got {value})"),
        )),
    }
}

pub(crate) fn state_from(
    parameter: &'static str,
    state: PyArrayLike1<'_, f64, AllowTypeChange>,
) -> PyResult<RigState<f64>> {
    let view = state.as_array();
    if view.len() != 6 {
        return Err(bad(parameter, "must have 6 entries: angle, velocity, p_up, p_down (absolute Pa), spool_up, spool_down"));
    }
    Ok(RigState::from_iterator(view.iter().copied()))
}

pub(crate) fn state_to_py<'py>(py: Python<'py>, x: &RigState<f64>) -> Bound<'py, PyArray1<f64>> {
    x.iter().copied().collect::<Vec<f64>>().into_pyarray(py)
}

pub(crate) fn derivative_on(parameter: &'static str, name: &str) -> PyResult<DerivativeOn> {
    match name {
        "error" => Ok(DerivativeOn::Error),
        "measurement" => Ok(DerivativeOn::Measurement),
        _ => Err(bad(parameter, "must be 'error' or 'measurement'")),
    }
}

/// The `K` numbers of a fixed-length argument (a tuple of gains), or a
/// `PamError` naming `parameter` and the length it got.
pub(crate) fn exactly<const K: usize>(
    parameter: &'static str,
    values: Vec<f64>,
) -> PyResult<[f64; K]> {
    let n = values.len();
    values
        .try_into()
        .map_err(|_| bad(parameter, &format!("must hold {K} numbers (got {n})")))
}

/// Item `index` of the list argument `parameter`: a tuple of `K` entries
/// laid out as `shape` (e.g. `"(time, target_deg)"`), or a `PamError`
/// naming the keyword, the item and the shape.
pub(crate) fn entries_at<'py, const K: usize>(
    parameter: &'static str,
    index: usize,
    item: &Bound<'py, PyAny>,
    shape: &str,
) -> PyResult<[Bound<'py, PyAny>; K]> {
    let wrong = |got: String| {
        bad(
            parameter,
            &format!("item {index} must be {shape} (got {got})"),
        )
    };
    let entries: Vec<Bound<'py, PyAny>> = item
        .extract()
        .map_err(|_| wrong(item.repr().map_or_else(|_| "?".into(), |r| r.to_string())))?;
    let n = entries.len();
    entries
        .try_into()
        .map_err(|_| wrong(format!("{n} entries, not {K}")))
}

/// Item `index` of the list argument `parameter` as `K` numbers (see
/// [`entries_at`]).
pub(crate) fn numbers_at<const K: usize>(
    parameter: &'static str,
    index: usize,
    item: &Bound<'_, PyAny>,
    shape: &str,
) -> PyResult<[f64; K]> {
    let entries = entries_at::<K>(parameter, index, item, shape)?;
    let mut out = [0.0; K];
    for (slot, e) in out.iter_mut().zip(entries) {
        *slot = e.extract().map_err(|_| {
            bad(
                parameter,
                &format!("item {index} must be {shape} of numbers"),
            )
        })?;
    }
    Ok(out)
}

/// A loop's safe state from its Python name (docs/safety.md).
pub(crate) fn safe_state(name: &str) -> PyResult<SafeState> {
    match name {
        "hold_closed" => Ok(SafeState::HoldClosed),
        "vent" => Ok(SafeState::Vent),
        "hold_pressure" => Ok(SafeState::HoldPressure),
        _ => Err(bad(
            "safe_state",
            "must be 'hold_closed', 'vent' or 'hold_pressure'",
        )),
    }
}

/// Checks that every element is finite, naming `parameter` otherwise.
pub(crate) fn all_finite(parameter: &'static str, values: &ArrayD<f64>) -> PyResult<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(bad(parameter, "must be finite (got NaN or infinity)"))
    }
}

/// Applies `f` element-wise to two arrays of one shape.
pub(crate) fn elementwise<'py>(
    py: Python<'py>,
    names: (&'static str, &'static str),
    a: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    b: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    f: impl Fn(f64, f64) -> f64,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (a, b) = (a.as_array().to_owned(), b.as_array().to_owned());
    all_finite(names.0, &a)?;
    all_finite(names.1, &b)?;
    if a.shape() != b.shape() {
        return Err(bad(
            names.1,
            "must have the same shape as the first argument",
        ));
    }
    Ok(Zip::from(&a)
        .and(&b)
        .map_collect(|&x, &y| f(x, y))
        .into_pyarray(py))
}

pub(crate) fn owned_finite(
    name: &'static str,
    a: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
) -> PyResult<ArrayD<f64>> {
    let a = a.as_array().to_owned();
    if a.iter().all(|v| v.is_finite()) {
        Ok(a)
    } else {
        Err(bad(name, "must be finite (got NaN or infinity)"))
    }
}

pub(crate) fn same_shape(name: &'static str, a: &ArrayD<f64>, b: &ArrayD<f64>) -> PyResult<()> {
    if a.shape() == b.shape() {
        Ok(())
    } else {
        Err(bad(name, "must have the same shape as the first argument"))
    }
}

/// Applies `f` element-wise to three arrays of one shape.
pub(crate) fn elementwise3<'py>(
    py: Python<'py>,
    names: [&'static str; 3],
    a: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    b: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    c: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    f: impl Fn(f64, f64, f64) -> f64,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let [na, nb, nc] = names;
    let (a, b, c) = (
        owned_finite(na, a)?,
        owned_finite(nb, b)?,
        owned_finite(nc, c)?,
    );
    same_shape(nb, &a, &b)?;
    same_shape(nc, &a, &c)?;
    Ok(Zip::from(&a)
        .and(&b)
        .and(&c)
        .map_collect(|&x, &y, &z| f(x, y, z))
        .into_pyarray(py))
}

/// The values of an array-like of shape `shape`, row-major, NaN and
/// infinities kept (readings a loop's safety gate is to judge).
pub(crate) fn values(
    name: &'static str,
    value: &Bound<'_, PyAny>,
    shape: &[usize],
) -> PyResult<Vec<f64>> {
    let array = value
        .extract::<PyArrayLikeDyn<'_, f64, AllowTypeChange>>()
        .map_err(|_| bad(name, "must be an array of numbers"))?;
    let view = array.as_array();
    if view.shape() != shape {
        return Err(bad(
            name,
            &format!("must have shape {shape:?} (got {:?})", view.shape()),
        ));
    }
    Ok(view.iter().copied().collect())
}

/// The finite values of an array-like of shape `shape`, row-major.
pub(crate) fn floats(
    name: &'static str,
    value: &Bound<'_, PyAny>,
    shape: &[usize],
) -> PyResult<Vec<f64>> {
    let out = values(name, value, shape)?;
    if out.iter().all(|v| v.is_finite()) {
        Ok(out)
    } else {
        Err(bad(name, "must be finite (got NaN or infinity)"))
    }
}

pub(crate) fn vector3(name: &'static str, value: &Bound<'_, PyAny>) -> PyResult<Vector3<f64>> {
    Ok(Vector3::from_row_slice(&floats(name, value, &[3])?))
}

pub(crate) fn matrix3(name: &'static str, value: &Bound<'_, PyAny>) -> PyResult<Matrix3<f64>> {
    Ok(Matrix3::from_row_slice(&floats(name, value, &[3, 3])?))
}

pub(crate) fn number(name: &'static str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    let x: f64 = value.extract().map_err(|_| bad(name, "must be a number"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(bad(name, "must be finite (got NaN or infinity)"))
    }
}

/// A dict's entries, refusing keys outside `allowed` (named in the error).
pub(crate) fn entries<'py>(
    what: &'static str,
    value: &Bound<'py, PyAny>,
    allowed: &[&str],
) -> PyResult<Bound<'py, PyDict>> {
    let d = value
        .cast::<PyDict>()
        .map_err(|_| bad(what, "must be a dict"))?
        .clone();
    for key in d.keys() {
        let k: String = key
            .extract()
            .map_err(|_| bad(what, "keys must be strings"))?;
        if !allowed.contains(&k.as_str()) {
            return Err(bad(
                what,
                &format!("has an unknown key {k:?} (expected one of {allowed:?})"),
            ));
        }
    }
    Ok(d)
}

pub(crate) fn required<'py>(
    d: &Bound<'py, PyDict>,
    key: &'static str,
    index: usize,
) -> PyResult<Bound<'py, PyAny>> {
    d.get_item(key)?
        .ok_or_else(|| bad(key, &format!("is missing from entry {index}")))
}
