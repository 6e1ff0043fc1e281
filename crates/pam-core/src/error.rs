//! Errors: a small `Copy` enum that names the offending parameter.

use crate::real::Real;
use core::fmt;

/// Why a configuration or a call was rejected. Each variant carries the
/// name of the parameter at fault, as the user spelled it.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Error {
    /// The value is NaN or infinite.
    NonFinite(&'static str),
    /// The value must be strictly positive.
    NotPositive(&'static str),
    /// The value must not be negative.
    Negative(&'static str),
    /// The value lies outside the range the model is valid for.
    OutOfRange(&'static str),
    /// Two parameters contradict each other (the first one is named).
    Inconsistent(&'static str),
    /// A caller-provided buffer has the wrong length.
    BufferLength(&'static str),
    /// More entries than the fixed capacity holds.
    CapacityExceeded(&'static str),
}

impl Error {
    /// The parameter this error is about.
    pub fn parameter(&self) -> &'static str {
        match *self {
            Error::NonFinite(p)
            | Error::NotPositive(p)
            | Error::Negative(p)
            | Error::OutOfRange(p)
            | Error::Inconsistent(p)
            | Error::BufferLength(p)
            | Error::CapacityExceeded(p) => p,
        }
    }
}

impl Error {
    /// The same error about another parameter (a block's internal name
    /// mapped to the name its owner exposes).
    pub fn renamed(self, name: &'static str) -> Self {
        match self {
            Error::NonFinite(_) => Error::NonFinite(name),
            Error::NotPositive(_) => Error::NotPositive(name),
            Error::Negative(_) => Error::Negative(name),
            Error::OutOfRange(_) => Error::OutOfRange(name),
            Error::Inconsistent(_) => Error::Inconsistent(name),
            Error::BufferLength(_) => Error::BufferLength(name),
            Error::CapacityExceeded(_) => Error::CapacityExceeded(name),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite(p) => write!(f, "`{p}` must be finite (got NaN or infinity)"),
            Error::NotPositive(p) => write!(f, "`{p}` must be greater than zero"),
            Error::Negative(p) => write!(f, "`{p}` must not be negative"),
            Error::OutOfRange(p) => write!(f, "`{p}` is outside its valid range"),
            Error::Inconsistent(p) => write!(f, "`{p}` contradicts a related parameter"),
            Error::BufferLength(p) => write!(f, "buffer `{p}` has the wrong length"),
            Error::CapacityExceeded(p) => write!(f, "`{p}` holds more entries than its capacity"),
        }
    }
}

/// Checks that `x` is finite.
pub fn finite<T: Real>(name: &'static str, x: T) -> Result<T, Error> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::NonFinite(name))
    }
}

/// Checks that `x` is finite and strictly positive.
pub fn positive<T: Real>(name: &'static str, x: T) -> Result<T, Error> {
    if finite(name, x)? > T::zero() {
        Ok(x)
    } else {
        Err(Error::NotPositive(name))
    }
}

/// Checks that `x` is finite and not negative.
pub fn non_negative<T: Real>(name: &'static str, x: T) -> Result<T, Error> {
    if finite(name, x)? >= T::zero() {
        Ok(x)
    } else {
        Err(Error::Negative(name))
    }
}

/// Checks that `x` is finite and inside `[lo, hi]`.
pub fn in_range<T: Real>(name: &'static str, x: T, lo: T, hi: T) -> Result<T, Error> {
    let x = finite(name, x)?;
    if x >= lo && x <= hi {
        Ok(x)
    } else {
        Err(Error::OutOfRange(name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validators_name_the_parameter() {
        assert_eq!(finite("dt", f64::NAN), Err(Error::NonFinite("dt")));
        assert_eq!(positive("dt", 0.0f32), Err(Error::NotPositive("dt")));
        assert_eq!(
            non_negative("tip_mass", -1.0),
            Err(Error::Negative("tip_mass"))
        );
        assert_eq!(in_range("q", 2.0, 0.0, 1.0), Err(Error::OutOfRange("q")));
        assert_eq!(in_range("q", 0.5, 0.0, 1.0), Ok(0.5));
        assert_eq!(Error::Negative("tip_mass").parameter(), "tip_mass");
    }
}
