//! Limit stops: stiff one-sided spring-dampers at the ends of a joint's
//! travel (docs/model.md: contact with a stop is a stiff spring-damper). The push
//! of a stop only ever pushes back, `max(k depth +/- c v, 0)`, so a stop
//! never pulls a joint that is leaving it.

use crate::error::{finite, non_negative, positive, Error};
use crate::real::Real;

/// A joint's stops at `min` and `max` (rad, or m for a prismatic joint).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct LimitStops<T> {
    /// The lower end of the travel.
    pub min: T,
    /// The upper end of the travel.
    pub max: T,
    /// Contact stiffness (N m/rad, or N/m).
    pub stiffness: T,
    /// Contact damping (N m s/rad, or N s/m).
    pub damping: T,
}

impl<T: Real> LimitStops<T> {
    /// Checks every field, `min < max`.
    pub fn validated(self) -> Result<Self, Error> {
        finite("limit_min", self.min)?;
        finite("limit_max", self.max)?;
        if self.min >= self.max {
            return Err(Error::Inconsistent("limit_min"));
        }
        positive("limit_stiffness", self.stiffness)?;
        non_negative("limit_damping", self.damping)?;
        Ok(self)
    }

    /// Push of the upper stop (>= 0, against the joint's positive direction).
    #[inline]
    pub fn max_push(&self, position: T, velocity: T) -> T {
        let depth = position - self.max;
        if depth > T::zero() {
            (self.stiffness * depth + self.damping * velocity).max(T::zero())
        } else {
            T::zero()
        }
    }

    /// Push of the lower stop (>= 0, along the joint's positive direction).
    #[inline]
    pub fn min_push(&self, position: T, velocity: T) -> T {
        let depth = self.min - position;
        if depth > T::zero() {
            (self.stiffness * depth - self.damping * velocity).max(T::zero())
        } else {
            T::zero()
        }
    }

    /// Net stop torque (or force) along the joint's positive direction.
    #[inline]
    pub fn torque(&self, position: T, velocity: T) -> T {
        self.min_push(position, velocity) - self.max_push(position, velocity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stops_push_back_and_never_pull() {
        let s = LimitStops::<f64> {
            min: -1.0,
            max: 1.0,
            stiffness: 100.0,
            damping: 10.0,
        };
        assert_eq!(s.torque(0.0, 5.0), 0.0);
        assert!((s.torque(1.01, 0.0) + 1.0).abs() < 1e-12);
        assert!((s.torque(-1.01, 0.0) - 1.0).abs() < 1e-12);
        // leaving the upper stop fast: the damper would pull, the stop does not
        assert_eq!(s.torque(1.01, -5.0), 0.0);
        assert_eq!(
            LimitStops { min: 1.0, ..s }.validated().err(),
            Some(Error::Inconsistent("limit_min"))
        );
    }
}
