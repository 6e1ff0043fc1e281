//! The scalar type every block is generic over.

use nalgebra::RealField;

/// A real scalar the kernel runs on: `f64` on the host, `f32` on a
/// single-precision FPU (Cortex-M4F).
pub trait Real: RealField + Copy {
    /// Converts a literal (a default parameter, a unit factor) to this type.
    fn lit(x: f64) -> Self;
    /// Widens to `f64` (for recording and reporting).
    fn as_f64(self) -> f64;
    /// True for NaN (infinities are not NaN).
    fn is_nan(self) -> bool;
}

impl Real for f64 {
    #[inline]
    fn lit(x: f64) -> Self {
        x
    }
    #[inline]
    fn as_f64(self) -> f64 {
        self
    }
    #[inline]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
}

impl Real for f32 {
    #[inline]
    fn lit(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn as_f64(self) -> f64 {
        self as f64
    }
    #[inline]
    fn is_nan(self) -> bool {
        f32::is_nan(self)
    }
}

/// Degrees per radian, for the blocks whose paper gains are in degrees.
pub const DEG_PER_RAD: f64 = 180.0 / core::f64::consts::PI;
/// Pascal per bar, for the blocks whose paper gains are in bar.
pub const PA_PER_BAR: f64 = 1.0e5;
