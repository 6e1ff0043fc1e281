//! Forward kinematics and the geometric Jacobian of a point (Siciliano et
//! al., *Robotics: Modelling, Planning and Control*, Springer 2009,
//! sec. 2.9 (direct kinematics as a product of homogeneous transforms) and
//! sec. 3.1.3 (geometric Jacobian, eq. 3.30)), and its bias term
//! `J'(q, qd) qd` by a velocity/acceleration recursion (Featherstone
//! sec. 5.3, the first pass of the RNEA with `qdd = 0` and no gravity),
//! and position inverse kinematics by damped least squares (Buss,
//! *Introduction to inverse kinematics with Jacobian transpose,
//! pseudoinverse and damped least squares methods*, 2004, eq. 11).

use super::chain::SerialChain;
use super::spatial::{cross_ez, Motion, Transform};
use crate::error::{non_negative, positive, Error};
use crate::real::Real;
use nalgebra::{Isometry3, Matrix3, SMatrix, SVector, Translation3, Vector3};

/// Settings of [`SerialChain::inverse_kinematics`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct IkConfig<T> {
    /// The damping `lambda` (m): a step shrinks where the active joints
    /// move the point by less than `lambda` per radian (near a
    /// singularity) instead of growing without bound; 0 for Gauss-Newton.
    pub damping: T,
    /// Stop when the point is within this distance of the target (m).
    pub tolerance: T,
    /// Iterations before giving up.
    pub max_iterations: usize,
}

impl<T: Real> Default for IkConfig<T> {
    /// 1 mm damping, 1 nm tolerance, 100 iterations: converges in a few
    /// iterations from the previous sample of a path.
    fn default() -> Self {
        Self {
            damping: T::lit(1e-3),
            tolerance: T::lit(1e-9),
            max_iterations: 100,
        }
    }
}

/// A solution of [`SerialChain::inverse_kinematics`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct IkSolution<T, const N: usize> {
    /// The joint positions (rad, m).
    pub q: SVector<T, N>,
    /// The distance left to the target (m).
    pub error: T,
    /// Iterations taken.
    pub iterations: usize,
}

/// The joint transforms `K_i` relative to `K_{i-1}` of a chain at one
/// joint vector ([`SerialChain::joint_frames`]): computed once, read by
/// every quantity at those angles.
#[derive(Copy, Clone, Debug)]
pub struct JointFrames<T, const N: usize> {
    links: [Transform<T>; N],
}

impl<T, const N: usize> JointFrames<T, N> {
    /// The transforms, for the recursions in this module's siblings.
    pub(crate) fn links(&self) -> &[Transform<T>; N] {
        &self.links
    }
}

impl<T: Real, const N: usize> SerialChain<T, N> {
    /// Base-frame pose of every link frame (Siciliano eq. 2.50: the product
    /// of the joints' placements and motions), composed on unit
    /// quaternions: one sincos of `q/2` per revolute joint.
    pub fn forward_kinematics(&self, q: &SVector<T, N>) -> [Isometry3<T>; N] {
        let mut out = [Isometry3::identity(); N];
        let mut pose = Isometry3::<T>::identity();
        for ((o, b), &qi) in out
            .iter_mut()
            .zip(self.bodies.iter())
            .zip(q.as_slice().iter())
        {
            pose *= b.joint_isometry(qi);
            // L_i = K_i Q_i^T.
            *o = Isometry3::from_parts(
                Translation3::from(pose.translation.vector),
                pose.rotation * b.to_link_quat.inverse(),
            );
        }
        out
    }

    /// A point given in `link`'s frame, in the coordinates of its canonical
    /// frame `K_link` (the point itself for an index out of range, which
    /// the callers have excluded).
    #[inline]
    pub(crate) fn point_in_canonical(&self, link: usize, point: &Vector3<T>) -> Vector3<T> {
        self.bodies
            .get(link)
            .map_or(*point, |b| b.to_link.tr_mul(point))
    }

    /// The canonical frame `K_link` of `link` in the base frame, and the
    /// point (given in link-frame coordinates) in `K_link` coordinates.
    #[inline]
    fn pose_of(
        &self,
        q: &SVector<T, N>,
        link: usize,
        point: &Vector3<T>,
    ) -> (Transform<T>, Vector3<T>) {
        let mut pose = Transform::identity();
        for (b, &qi) in self.bodies.iter().zip(q.as_slice().iter()).take(link + 1) {
            pose = pose.then(&b.joint_transform(qi));
        }
        (pose, self.point_in_canonical(link, point))
    }

    /// Base-frame position of a point fixed on `link` (link-frame
    /// coordinates, m). `Err(OutOfRange("link"))` for `link >= N`.
    pub fn point_position(
        &self,
        q: &SVector<T, N>,
        link: usize,
        point: &Vector3<T>,
    ) -> Result<Vector3<T>, Error> {
        Self::check_link(link)?;
        let (pose, local) = self.pose_of(q, link, point);
        Ok(pose.point(&local))
    }

    /// Geometric Jacobian of a point fixed on `link` (link-frame
    /// coordinates): rows 0..3 linear velocity of the point, rows 3..6
    /// angular velocity of the link, both in base-frame axes; columns of
    /// joints after `link` are zero. [`jacobian_at`](Self::jacobian_at) on
    /// the joint frames at `q`.
    pub fn jacobian(
        &self,
        q: &SVector<T, N>,
        link: usize,
        point: &Vector3<T>,
    ) -> Result<SMatrix<T, 6, N>, Error> {
        self.jacobian_at(&self.joint_frames(q), link, point)
    }

    /// The joint transforms at `q` (one sincos per revolute joint), taken
    /// once per tick so that the Jacobian and the gravity torques at the
    /// same angles share them ([`jacobian_at`](Self::jacobian_at),
    /// [`gravity_torques_at`](Self::gravity_torques_at)).
    pub fn joint_frames(&self, q: &SVector<T, N>) -> JointFrames<T, N> {
        JointFrames {
            links: self.transforms(q),
        }
    }

    /// [`jacobian`](Self::jacobian) from joint frames already taken
    /// ([`joint_frames`](Self::joint_frames)), bit for bit the same.
    ///
    /// Siciliano eq. 3.30: column `j` is `(z_j x (p - o_j), z_j)` for a
    /// revolute joint and `(z_j, 0)` for a prismatic one, `z_j` the joint
    /// axis and `o_j` a point on it, in the base frame (m, dimensionless).
    /// One pass composes the joint frames (two 3x3 products per joint) and
    /// parks `z_j` and `o_j` in the column; a second pass over the columns
    /// forms the cross products once the point is known.
    pub fn jacobian_at(
        &self,
        frames: &JointFrames<T, N>,
        link: usize,
        point: &Vector3<T>,
    ) -> Result<SMatrix<T, 6, N>, Error> {
        Self::check_link(link)?;
        let mut jac = SMatrix::<T, 6, N>::zeros();
        let mut pose = Transform::identity();
        for (mut col, t) in jac
            .column_iter_mut()
            .zip(frames.links.iter())
            .take(link + 1)
        {
            pose = pose.then(t);
            col.fixed_rows_mut::<3>(0).copy_from(&pose.trans);
            col.fixed_rows_mut::<3>(3).copy_from(&pose.rot.column(2));
        }
        let p = pose.point(&self.point_in_canonical(link, point));
        for (mut col, b) in jac.column_iter_mut().zip(self.bodies.iter()).take(link + 1) {
            let origin = col.fixed_rows::<3>(0).into_owned();
            let axis = col.fixed_rows::<3>(3).into_owned();
            if b.prismatic {
                col.fixed_rows_mut::<3>(0).copy_from(&axis);
                col.fixed_rows_mut::<3>(3).fill(T::zero());
            } else {
                col.fixed_rows_mut::<3>(0)
                    .copy_from(&axis.cross(&(p - origin)));
            }
        }
        Ok(jac)
    }

    /// The bias term `J'(q, qd) qd` of the same point (same row layout as
    /// [`jacobian`](Self::jacobian)): the point's acceleration and the
    /// link's angular acceleration at `qdd = 0`, base-frame axes.
    ///
    /// Featherstone sec. 5.3 / Table 5.1's forward pass with `qdd = 0` and
    /// no gravity gives the link's spatial acceleration `(dw, dv)` at its
    /// frame's origin; the point's classical acceleration is
    /// `dv + dw x p + w x (v + w x p)` (Featherstone sec. 2.11, eq. 2.43).
    pub fn jacobian_bias(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        link: usize,
        point: &Vector3<T>,
    ) -> Result<SVector<T, 6>, Error> {
        Self::check_link(link)?;
        let mut pose = Transform::identity();
        let mut v = Motion::zero();
        let mut a = Motion::zero();
        for ((b, &qi), &qdi) in self
            .bodies
            .iter()
            .zip(q.as_slice().iter())
            .zip(qd.as_slice().iter())
            .take(link + 1)
        {
            let t = b.joint_transform(qi);
            pose = pose.then(&t);
            v = t.motion_to_child(&v);
            a = t.motion_to_child(&a);
            if b.prismatic {
                v.lin.z += qdi;
                a.lin += cross_ez(&v.ang) * qdi;
            } else {
                v.ang.z += qdi;
                a.ang += cross_ez(&v.ang) * qdi;
                a.lin += cross_ez(&v.lin) * qdi;
            }
        }
        let local = self.point_in_canonical(link, point);
        let acc = a.lin + a.ang.cross(&local) + v.ang.cross(&(v.lin + v.ang.cross(&local)));
        let lin = pose.rot * acc;
        let ang = pose.rot * a.ang;
        Ok(SVector::<T, 6>::new(
            lin.x, lin.y, lin.z, ang.x, ang.y, ang.z,
        ))
    }

    /// Joint positions that put `point` on `link` (link frame, m) at
    /// `target` (base frame, m), moving only the joints marked in `active`
    /// from `start`: damped least squares (Buss 2004, eq. 11),
    /// `dq = J_a^T (J_a J_a^T + lambda^2 1)^-1 (x_d - x(q))` over the
    /// translational Jacobian `J_a` of the active joints, iterated to
    /// `tolerance`. Redundant active joints give the least-norm step.
    /// `Err(OutOfRange("target"))` when the point is not within tolerance
    /// after `max_iterations` (out of reach, or a singular start);
    /// `NonFinite("target")` / `NonFinite("start")` for NaN input.
    pub fn inverse_kinematics(
        &self,
        target: &Vector3<T>,
        link: usize,
        point: &Vector3<T>,
        start: &SVector<T, N>,
        active: &[bool; N],
        config: &IkConfig<T>,
    ) -> Result<IkSolution<T, N>, Error> {
        Self::check_link(link)?;
        if !target.iter().all(|x| x.is_finite()) {
            return Err(Error::NonFinite("target"));
        }
        if !start.iter().all(|x| x.is_finite()) {
            return Err(Error::NonFinite("start"));
        }
        let lambda = non_negative("damping", config.damping)?;
        positive("tolerance", config.tolerance)?;
        let mut q = *start;
        for iterations in 0..=config.max_iterations {
            let e = target - self.point_position(&q, link, point)?;
            let error = e.norm();
            if error <= config.tolerance {
                return Ok(IkSolution {
                    q,
                    error,
                    iterations,
                });
            }
            if iterations == config.max_iterations {
                break;
            }
            let mut jv = self
                .jacobian(&q, link, point)?
                .fixed_rows::<3>(0)
                .into_owned();
            for (mut col, &on) in jv.column_iter_mut().zip(active) {
                if !on {
                    col.fill(T::zero());
                }
            }
            let normal: Matrix3<T> = jv * jv.transpose() + Matrix3::identity() * (lambda * lambda);
            let step = normal
                .cholesky()
                .map(|c| jv.transpose() * c.solve(&e))
                .ok_or(Error::OutOfRange("target"))?;
            q += step;
        }
        Err(Error::OutOfRange("target"))
    }
}
