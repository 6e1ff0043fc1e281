//! Inverse dynamics by the recursive Newton-Euler algorithm (Featherstone,
//! *Rigid Body Dynamics Algorithms*, Table 5.1), and the gravity and
//! Coriolis/centrifugal terms it yields with parts of its input zeroed
//! (Featherstone sec. 5.3 and 6.1).

use super::chain::{ExternalWrench, SerialChain};
use super::kinematics::JointFrames;
use super::spatial::{cross_ez, Force, Motion, Transform};
use crate::error::Error;
use crate::real::Real;
use nalgebra::{Matrix3, SVector, Vector3};

/// An external wrench already expressed as a spatial force on link `link`
/// in the coordinates of its canonical frame.
#[derive(Copy, Clone, Debug)]
pub(crate) struct LocalWrench<T> {
    pub link: usize,
    pub force: Force<T>,
}

impl<T: Real, const N: usize> SerialChain<T, N> {
    /// The wrench as a spatial force about the origin of the link's
    /// canonical frame, in its axes: `f = R^T F`, `n = R^T M + p x f` with
    /// `R` the frame's base-frame orientation and `p` the point.
    pub(crate) fn local_wrench(
        &self,
        links: &[Transform<T>; N],
        w: &ExternalWrench<T>,
    ) -> Result<LocalWrench<T>, Error> {
        Self::check_link(w.link)?;
        let rot = links
            .iter()
            .take(w.link + 1)
            .fold(Matrix3::identity(), |r, t| r * t.rot);
        let p = self.point_in_canonical(w.link, &w.point);
        let lin = rot.tr_mul(&w.force);
        Ok(LocalWrench {
            link: w.link,
            force: Force {
                ang: rot.tr_mul(&w.moment) + p.cross(&lin),
                lin,
            },
        })
    }

    /// RNEA on precomputed joint transforms (Featherstone Table 5.1), in
    /// each link's canonical frame, with gravity entering as the base's
    /// spatial acceleration `(0, base_acc)` (`base_acc = -g`, sec. 5.3).
    ///
    /// Forward pass, per joint (`S = (e_z, 0)` revolute, `(0, e_z)`
    /// prismatic): `v_i = X_i v_{i-1} + S qd_i`,
    /// `a_i = X_i a_{i-1} + S qdd_i + v_i x S qd_i`,
    /// `f_i = I_i a_i + v_i x* I_i v_i - f_ext`. Backward pass:
    /// `tau_i = S^T f_i`, `f_{i-1} += X_i^T f_i`. About 60 multiplications
    /// forward and 25 backward per joint, after the joint transform.
    pub(crate) fn rnea_links(
        &self,
        links: &[Transform<T>; N],
        qd: &SVector<T, N>,
        qdd: &SVector<T, N>,
        base_acc: Vector3<T>,
        external: Option<&LocalWrench<T>>,
    ) -> SVector<T, N> {
        let mut forces = [Force::zero(); N];
        let mut v = Motion::zero();
        let mut a = Motion {
            ang: Vector3::zeros(),
            lin: base_acc,
        };
        for (i, ((((f, t), b), &qdi), &qddi)) in forces
            .iter_mut()
            .zip(links.iter())
            .zip(self.bodies.iter())
            .zip(qd.as_slice().iter())
            .zip(qdd.as_slice().iter())
            .enumerate()
        {
            v = t.motion_to_child(&v);
            a = t.motion_to_child(&a);
            if b.prismatic {
                v.lin.z += qdi;
                a.lin.z += qddi;
                a.lin += cross_ez(&v.ang) * qdi;
            } else {
                v.ang.z += qdi;
                a.ang.z += qddi;
                a.ang += cross_ez(&v.ang) * qdi;
                a.lin += cross_ez(&v.lin) * qdi;
            }
            let iv = b.inertia.mul_motion(&v);
            *f = b.inertia.mul_motion(&a) + v.cross_force(&iv);
            if let Some(w) = external {
                if w.link == i {
                    *f = *f - w.force;
                }
            }
        }
        self.backward_pass(links, &forces)
    }

    /// The RNEA's backward pass (Featherstone Table 5.1, second loop):
    /// each link's force plus its children's, carried to the parent; the
    /// joint's share is its axis' component.
    #[inline]
    fn backward_pass(&self, links: &[Transform<T>; N], forces: &[Force<T>; N]) -> SVector<T, N> {
        let mut tau = [T::zero(); N];
        let mut child = Force::zero();
        for (((out, f), t), b) in tau
            .iter_mut()
            .zip(forces.iter())
            .zip(links.iter())
            .zip(self.bodies.iter())
            .rev()
        {
            let total = *f + child;
            *out = if b.prismatic {
                total.lin.z
            } else {
                total.ang.z
            };
            child = t.force_to_parent(&total);
        }
        SVector::from(tau)
    }

    /// `external` in the frame of its link, checked.
    pub(crate) fn local_external(
        &self,
        links: &[Transform<T>; N],
        external: Option<&ExternalWrench<T>>,
    ) -> Result<Option<LocalWrench<T>>, Error> {
        match external {
            Some(w) => Ok(Some(self.local_wrench(links, w)?)),
            None => Ok(None),
        }
    }

    /// Inverse dynamics by the RNEA (Featherstone Table 5.1):
    /// `tau = M(q) qdd + C(q, qd) qd + g(q) - J^T w` for the optional
    /// external wrench `w = (force, moment)` (with `J` the
    /// [`jacobian`](Self::jacobian) of its point). `Err(OutOfRange("link"))`
    /// only for a wrench on a link that does not exist. One sincos per
    /// revolute joint; O(N).
    pub fn inverse_dynamics(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        qdd: &SVector<T, N>,
        external: Option<&ExternalWrench<T>>,
    ) -> Result<SVector<T, N>, Error> {
        let links = self.transforms(q);
        let ext = self.local_external(&links, external)?;
        Ok(self.rnea_links(&links, qd, qdd, -self.gravity, ext.as_ref()))
    }

    /// Gravity torques `g(q)`: the RNEA at `qd = qdd = 0` (Featherstone
    /// sec. 6.1), with the velocity terms, which vanish, left out: the
    /// forward pass only carries the base's acceleration `-g` outwards and
    /// `f_i = I_i a_i`.
    pub fn gravity_torques(&self, q: &SVector<T, N>) -> SVector<T, N> {
        self.gravity_torques_at(&self.joint_frames(q))
    }

    /// [`gravity_torques`](Self::gravity_torques) on joint frames already
    /// taken ([`joint_frames`](Self::joint_frames)), bit for bit the same.
    pub fn gravity_torques_at(&self, frames: &JointFrames<T, N>) -> SVector<T, N> {
        let links = frames.links();
        let mut forces = [Force::zero(); N];
        let mut a = Motion {
            ang: Vector3::zeros(),
            lin: -self.gravity,
        };
        for ((f, t), b) in forces.iter_mut().zip(links.iter()).zip(self.bodies.iter()) {
            // Only the linear part survives: a_i = (0, R^T a_lin).
            a.lin = super::spatial::tr_mul(&t.rot, &a.lin);
            *f = b.inertia.mul_motion(&a);
        }
        self.backward_pass(links, &forces)
    }

    /// Coriolis and centrifugal torques `C(q, qd) qd`: the RNEA at
    /// `qdd = 0` without gravity (Featherstone sec. 6.1).
    pub fn coriolis_torques(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        let zero = SVector::zeros();
        self.rnea_links(&self.transforms(q), qd, &zero, Vector3::zeros(), None)
    }
}
