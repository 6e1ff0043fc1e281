//! Force sensor fusion, seed 004 (Yu, Rosen, Li, *PID admittance control
//! for an upper limb exoskeleton*) section III: several 6-axis
//! force/torque sensors on different links, each reading `[F_i; Gamma_i]`
//! in its own frame, rotated into the base frame,
//!
//! ```text
//! f_i = R_i F_i,   tau_i = R_i Gamma_i + r_i x f_i   (sensors off the rotation axis)
//! f_0 = sum_i w_i f_i,   tau_0 = sum_i v_i tau_i
//! ```
//!
//! with `R_i` the sensor frame's base-frame orientation and `r_i` the
//! vector from the base origin to the sensor (m). The paper writes
//! `r_i x F_i`; the lever arm needs the force in the base axes of `r_i`,
//! so this is `r_i x (R_i F_i)`. Its hand sensor (3) keeps its own moment
//! (`tau_3 = R_3 Gamma_3`): [`SensorMount::transfer`] says which.

use crate::dynamics::SerialChain;
use crate::error::{finite, Error};
use crate::pipeline::Wrench;
use crate::real::Real;
use nalgebra::{Isometry3, SVector, Vector3};

/// Where one sensor sits and how much it counts.
#[derive(Copy, Clone, Debug)]
pub struct SensorMount<T> {
    /// The link it is fixed to (0-based joint index).
    pub link: usize,
    /// The sensor frame in that link's frame.
    pub placement: Isometry3<T>,
    /// Force weight `w_i` (dimensionless).
    pub force_weight: T,
    /// Moment weight `v_i` (dimensionless).
    pub moment_weight: T,
    /// Add the lever-arm moment `r_i x f_i` (moment about the base origin);
    /// `false` keeps the sensor's own moment, rotated.
    pub transfer: bool,
}

/// `K` sensors fused into one base-frame wrench `[f_0; tau_0]` (N, N m).
#[derive(Copy, Clone, Debug)]
pub struct ForceFusion<T, const K: usize> {
    sensors: [SensorMount<T>; K],
}

impl<T: Real, const K: usize> ForceFusion<T, K> {
    /// `Err(NonFinite("force_weight" | "moment_weight" | "placement"))`.
    /// The link index is checked against the chain in [`fuse`](Self::fuse).
    pub fn new(sensors: [SensorMount<T>; K]) -> Result<Self, Error> {
        for s in sensors.iter() {
            finite("force_weight", s.force_weight)?;
            finite("moment_weight", s.moment_weight)?;
            let p = &s.placement;
            if !(p.translation.vector.iter().all(|x| x.is_finite())
                && p.rotation.coords.iter().all(|x| x.is_finite()))
            {
                return Err(Error::NonFinite("placement"));
            }
        }
        Ok(Self { sensors })
    }

    /// The sensors.
    pub fn sensors(&self) -> &[SensorMount<T>; K] {
        &self.sensors
    }

    /// The fused wrench at `q` from the sensors' readings `[F_i; Gamma_i]`
    /// (N, N m, each in its sensor's frame). `Err(OutOfRange("link"))` for a
    /// sensor on a link the chain lacks.
    pub fn fuse<const N: usize>(
        &self,
        chain: &SerialChain<T, N>,
        q: &SVector<T, N>,
        readings: &[SVector<T, 6>; K],
    ) -> Result<Wrench<T>, Error> {
        self.fuse_at(&chain.forward_kinematics(q), readings)
    }

    /// [`fuse`](Self::fuse) on the link frames already taken
    /// ([`SerialChain::forward_kinematics`] at `q`), so that a caller that
    /// also needs them sweeps the chain once.
    pub fn fuse_at<const N: usize>(
        &self,
        links: &[Isometry3<T>; N],
        readings: &[SVector<T, 6>; K],
    ) -> Result<Wrench<T>, Error> {
        let mut force = Vector3::zeros();
        let mut moment = Vector3::zeros();
        for (s, w) in self.sensors.iter().zip(readings.iter()) {
            let pose = links.get(s.link).ok_or(Error::OutOfRange("link"))? * s.placement;
            let f = pose.rotation * w.fixed_rows::<3>(0);
            let mut tau = pose.rotation * w.fixed_rows::<3>(3);
            if s.transfer {
                tau += pose.translation.vector.cross(&f);
            }
            force += f * s.force_weight;
            moment += tau * s.moment_weight;
        }
        Ok(Wrench::new(
            force.x, force.y, force.z, moment.x, moment.y, moment.z,
        ))
    }
}
