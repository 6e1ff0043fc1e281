//! How every pam object explains and copies itself (docs/architecture.md,
//! "Objects: repr, config, copies"), in one place.
//!
//! An object keeps the keyword arguments of whatever built it (its
//! constructor, or a factory such as `Arm.seed003`) as given, units as in
//! the keywords, in a [`Built`]. `config()` returns them, `__repr__` is
//! `pam._repr` of them, and `__reduce__` rebuilds from them through
//! `pam._restore`, so pickling and `copy.deepcopy` give a fresh object with
//! the same configuration. Kept as given rather than read back from the
//! kernel, because a conversion such as degrees to radians and back does
//! not always return the same float, and a copy must behave bit for bit
//! as the original did from its start.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// The builder and keyword arguments of an object.
pub(crate) struct Built {
    /// The factory (a static method of the class), or None for the class
    /// itself.
    factory: Option<&'static str>,
    kwargs: Py<PyDict>,
}

impl Built {
    /// Built by the class's constructor with `kwargs` (deep-copied, so a
    /// caller's later change to a list it passed changes nothing here).
    pub(crate) fn new(kwargs: Bound<'_, PyDict>) -> PyResult<Self> {
        Self::by(None, kwargs)
    }

    /// Built by the class's static method `factory` with `kwargs`.
    pub(crate) fn by(factory: Option<&'static str>, kwargs: Bound<'_, PyDict>) -> PyResult<Self> {
        Ok(Self {
            factory,
            kwargs: deep_copy(kwargs.as_any())?.cast_into::<PyDict>()?.unbind(),
        })
    }

    /// The keyword arguments, a deep copy (nested pam objects copied too).
    pub(crate) fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        Ok(deep_copy(self.kwargs.bind(py).as_any())?.cast_into::<PyDict>()?)
    }

    /// Replaces one keyword's value (a setter that changes the
    /// configuration, e.g. `Pid.retune`).
    pub(crate) fn set<'py>(
        &self,
        py: Python<'py>,
        key: &str,
        value: impl IntoPyObject<'py>,
    ) -> PyResult<()> {
        self.kwargs.bind(py).set_item(key, value)
    }

    /// `(pam._restore, (builder, config), state)` for `__reduce__`; the
    /// state (None for most objects) goes to `__setstate__`.
    pub(crate) fn reduce<'py>(
        &self,
        object: &Bound<'py, PyAny>,
        state: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let py = object.py();
        let class = object.get_type().into_any();
        let builder = match self.factory {
            Some(name) => class.getattr(name)?,
            None => class,
        };
        let restore = py.import("pam")?.getattr("_restore")?;
        let args = PyTuple::new(py, [builder, self.config(py)?.into_any()])?;
        PyTuple::new(py, [restore, args.into_any(), state.into_pyobject(py)?])
    }
}

/// `pam._repr(object)`: the builder and its non-default keywords.
pub(crate) fn repr(object: &Bound<'_, PyAny>) -> PyResult<String> {
    object
        .py()
        .import("pam")?
        .getattr("_repr")?
        .call1((object,))?
        .extract()
}

fn deep_copy<'py>(value: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    value
        .py()
        .import("copy")?
        .getattr("deepcopy")?
        .call1((value,))
}

/// A dict of keyword arguments named as the variables holding them:
/// `kwargs!(py, tip_mass, plane)` is `{"tip_mass": tip_mass, "plane": plane}`;
/// `kwargs!(py, steps = value)` names one explicitly.
macro_rules! kwargs {
    ($py:expr $(, $key:ident $(= $value:expr)?)* $(,)?) => {{
        let d = pyo3::types::PyDict::new($py);
        $( d.set_item(stringify!($key), kwargs!(@value $key $(= $value)?))?; )*
        d
    }};
    (@value $key:ident = $value:expr) => { $value };
    (@value $key:ident) => { &$key };
}
pub(crate) use kwargs;

/// The `#[pymethods]` block of a class keeping its [`Built`] in `built`:
/// its own methods plus the three every object shares, `config`,
/// `__reduce__` (no state) and `__repr__`.
macro_rules! object_pymethods {
    ($class:ty { $($own:tt)* }) => {
        #[pyo3::pymethods]
        impl $class {
            $($own)*

            /// The keyword arguments that rebuild this object, as given
            /// (units as in the keywords): `type(x)(**x.config())`, or
            /// through the factory that built it (docs/architecture.md).
            fn config<'py>(
                &self,
                py: pyo3::Python<'py>,
            ) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::types::PyDict>> {
                self.built.config(py)
            }

            /// Pickling and `copy.deepcopy`: a fresh object from `config()`
            /// (no running state travels).
            fn __reduce__<'py>(
                slf: &pyo3::Bound<'py, Self>,
            ) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::types::PyTuple>> {
                slf.borrow().built.reduce(slf.as_any(), None)
            }

            fn __repr__(slf: &pyo3::Bound<'_, Self>) -> pyo3::PyResult<String> {
                $crate::objects::repr(slf.as_any())
            }
        }
    };
}
pub(crate) use object_pymethods;
