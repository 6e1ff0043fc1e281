//! Kinematics in task space: the tool's pose, the task rows of its
//! Jacobian, the augmented Jacobian of a redundant arm (seed 004: Yu,
//! Rosen, Li, *PID admittance control for an upper limb exoskeleton*,
//! eq. 3-4), the closed-form inverse kinematics of a planar two-link arm
//! (seed 001: Richardson et al., *Impedance control for a pneumatic
//! robot-based around pole-placement joint space controllers*, section 5
//! and Fig. 10) and the resolution of a tool wrench into joint torques
//! (`J^T f`, seed 001 Fig. 10 "resolve external forces to joints").
//!
//! The general numerical inverse kinematics is the chain's own damped
//! least squares ([`SerialChain::inverse_kinematics`]); this module adds
//! only what that does not do. SI units: m, rad, N, N m.

use crate::control::joint::ToolPoint;
use crate::dynamics::{JointKind, SerialChain};
use crate::error::Error;
use crate::pipeline::Wrench;
use crate::real::Real;
use nalgebra::{Isometry3, SMatrix, SVector, Translation3, Vector2, Vector3};

/// Base-frame pose of the tool frame: link `tool.link`'s frame moved to
/// `tool.point` (same axes). Forward kinematics `x_1 = K(q)` of seed 004
/// section II. `Err(OutOfRange("link"))` for a link the chain lacks.
pub fn tool_pose<T: Real, const N: usize>(
    chain: &SerialChain<T, N>,
    q: &SVector<T, N>,
    tool: &ToolPoint<T>,
) -> Result<Isometry3<T>, Error> {
    let links = chain.forward_kinematics(q);
    let link = links.get(tool.link).ok_or(Error::OutOfRange("link"))?;
    Ok(link * Translation3::from(tool.point))
}

/// Which rows of the 6 x N geometric Jacobian (`[v; w]`, base-frame axes,
/// [`SerialChain::jacobian`]) a task of `M` axes uses, in that order: e.g.
/// `x` and `z` of the tool point for a two-link arm in the `x-z` plane.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct TaskAxes<const M: usize> {
    mask: [bool; 6],
}

impl<const M: usize> TaskAxes<M> {
    /// The rows flagged in `mask` (`v_x, v_y, v_z, w_x, w_y, w_z`).
    /// `Err(Inconsistent("axes"))` unless exactly `M` are flagged.
    pub fn new(mask: [bool; 6]) -> Result<Self, Error> {
        if mask.iter().filter(|&&m| m).count() == M && M > 0 {
            Ok(Self { mask })
        } else {
            Err(Error::Inconsistent("axes"))
        }
    }

    /// The flagged rows.
    pub fn mask(&self) -> [bool; 6] {
        self.mask
    }

    /// The `M` task rows of a 6-row matrix or vector's rows.
    pub fn select<T: Real, const C: usize>(&self, full: &SMatrix<T, 6, C>) -> SMatrix<T, M, C> {
        let mut out = SMatrix::<T, M, C>::zeros();
        let rows = full
            .row_iter()
            .zip(self.mask.iter())
            .filter(|(_, &m)| m)
            .map(|(r, _)| r);
        for (mut o, r) in out.row_iter_mut().zip(rows) {
            o.copy_from(&r);
        }
        out
    }

    /// The task Jacobian `J_1` (M x N) of the tool.
    pub fn jacobian<T: Real, const N: usize>(
        &self,
        chain: &SerialChain<T, N>,
        q: &SVector<T, N>,
        tool: &ToolPoint<T>,
    ) -> Result<SMatrix<T, M, N>, Error> {
        Ok(self.select(&chain.jacobian(q, tool.link, &tool.point)?))
    }
}

/// The null-space projector `P = 1 - J_1^T (J_1 J_1^T)^-1 J_1` (N x N) of a
/// full-row-rank task Jacobian (seed 004 eq. 4): `J_1 P = 0`, so `P b` moves
/// the joints without moving the task. `Err(OutOfRange("jacobian"))` when
/// `J_1 J_1^T` is not positive definite (a singular pose),
/// `NonFinite("jacobian")` for NaN or infinity.
pub fn null_space_projector<T: Real, const M: usize, const N: usize>(
    j1: &SMatrix<T, M, N>,
) -> Result<SMatrix<T, N, N>, Error> {
    if !j1.iter().all(|x| x.is_finite()) {
        return Err(Error::NonFinite("jacobian"));
    }
    let gram = nalgebra::Cholesky::new(j1 * j1.transpose()).ok_or(Error::OutOfRange("jacobian"))?;
    Ok(SMatrix::<T, N, N>::identity() - j1.transpose() * gram.solve(j1))
}

/// Seed 004 eq. (3)-(4): the augmented task-space Jacobian `J = [J_1; h']`
/// (N x N), the `N - M` rows below the task's `J_1` being
/// `h'^T = (1 - J_1^T (J_1 J_1^T)^-1 J_1) b` for the given small vectors
/// `b` (one per redundant degree of freedom; the paper's EXO-UL7 has one).
/// The augmented coordinate `x_a` has velocity `h' q'` (1/s times the units
/// of `b`); its reference is zero (seed 004 section III, `x^d = [x_d, 0]`).
/// `Err(BufferLength("b"))` unless `b.len() = N - M`, `NonFinite("b")`,
/// and the projector's errors.
pub fn augmented_jacobian<T: Real, const M: usize, const N: usize>(
    j1: &SMatrix<T, M, N>,
    b: &[SVector<T, N>],
) -> Result<SMatrix<T, N, N>, Error> {
    if M + b.len() != N {
        return Err(Error::BufferLength("b"));
    }
    if !b.iter().all(|v| v.iter().all(|x| x.is_finite())) {
        return Err(Error::NonFinite("b"));
    }
    let p = null_space_projector(j1)?;
    let mut j = SMatrix::<T, N, N>::zeros();
    let extra = b.iter().map(|bi| (p * bi).transpose());
    for (mut row, r) in j.row_iter_mut().skip(M).zip(extra) {
        row.copy_from(&r);
    }
    for (mut row, r) in j.row_iter_mut().zip(j1.row_iter()) {
        row.copy_from(&r);
    }
    Ok(j)
}

/// Joint torques of a wrench on the tool: `tau = J^T w` (N m, or N on a
/// prismatic joint), `w = [force (N); moment (N m)]` in base-frame axes
/// applied BY the environment ON the tool at `tool.point`, `J` the tool
/// point's geometric Jacobian. By virtual work, `tau . dq = w . [dx; dphi]`:
/// the torques the wrench exerts on the joints (seed 001 Fig. 10, "resolve
/// external forces to joints"; seed 004 eq. 2 and 18).
pub fn joint_torques<T: Real, const N: usize>(
    chain: &SerialChain<T, N>,
    q: &SVector<T, N>,
    tool: &ToolPoint<T>,
    wrench: &Wrench<T>,
) -> Result<SVector<T, N>, Error> {
    Ok(chain.jacobian(q, tool.link, &tool.point)?.tr_mul(wrench))
}

/// Which of the two elbow solutions [`TwoLinkPlanar::inverse`] returns,
/// by the sign of the elbow's relative angle `theta` (the angle from link
/// 1's direction to link 2's, measured about the first joint's axis): for
/// seed 001's arm (both axes `-y`, links along `x` at `q = 0`) `Positive`
/// has the forearm turned up from the upper arm.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Elbow {
    /// `theta >= 0`.
    Positive,
    /// `theta <= 0`.
    Negative,
}

/// Closed-form inverse kinematics of a planar two-link arm (two parallel
/// revolute axes) for a tool point on its second link: the law of cosines
/// (Siciliano et al., *Robotics: Modelling, Planning and Control*,
/// sec. 2.12.1, eq. 2.83-2.86). Seed 001 converts its desired end-point
/// positions into joint demands this way (section 5, Fig. 10).
///
/// In the plane normal to the first axis `z` through its origin, with `e_1`
/// along the first link at `q = 0` and `e_2 = z x e_1`, the tool is at
/// `l_1 (cos q_1, sin q_1) + l_2 (cos(q_1 + theta), sin(q_1 + theta))`,
/// `theta = s q_2 + phi` (`s = +1` when the axes point the same way, `-1`
/// when opposite; `phi` the second link's angle at `q = 0`). Then
/// `cos theta = (r^2 - l_1^2 - l_2^2) / (2 l_1 l_2)` and
/// `q_1 = atan2(r_2, r_1) - atan2(l_2 sin theta, l_1 + l_2 cos theta)`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct TwoLinkPlanar<T> {
    origin: Vector3<T>,
    axis: Vector3<T>,
    e1: Vector3<T>,
    e2: Vector3<T>,
    l1: T,
    l2: T,
    phi: T,
    sign: T,
    axial: T,
}

impl<T: Real> TwoLinkPlanar<T> {
    /// The geometry of `chain` for a tool point on its second link
    /// (`tool.link = 1`). `Err(OutOfRange("link"))` for another link,
    /// `Inconsistent("kind")` for a prismatic joint, `Inconsistent("axis")`
    /// for axes not parallel (to `sqrt(eps)`), `Inconsistent("placement")`
    /// for a link of zero length in the plane.
    pub fn new(chain: &SerialChain<T, 2>, tool: &ToolPoint<T>) -> Result<Self, Error> {
        if tool.link != 1 {
            return Err(Error::OutOfRange("link"));
        }
        if chain.joints().iter().any(|j| j.kind != JointKind::Revolute) {
            return Err(Error::Inconsistent("kind"));
        }
        let [f0, f1] = chain.forward_kinematics(&SVector::zeros());
        let [j0, j1] = chain.joints();
        let axis = f0.rotation * j0.axis;
        let axis1 = f1.rotation * j1.axis;
        let tol = T::default_epsilon().sqrt();
        if axis.cross(&axis1).norm() > tol {
            return Err(Error::Inconsistent("axis"));
        }
        let origin = f0.translation.vector;
        let elbow = f1.translation.vector;
        let tip = f1 * nalgebra::Point3::from(tool.point);
        let planar = |v: Vector3<T>| v - axis * axis.dot(&v);
        let d1 = planar(elbow - origin);
        let d2 = planar(tip.coords - elbow);
        let (l1, l2) = (d1.norm(), d2.norm());
        let scale = l1 + l2;
        if !(l1 > tol * scale && l2 > tol * scale) {
            return Err(Error::Inconsistent("placement"));
        }
        let e1 = d1 / l1;
        let e2 = axis.cross(&e1);
        Ok(Self {
            origin,
            axis,
            e1,
            e2,
            l1,
            l2,
            phi: d2.dot(&e2).atan2(d2.dot(&e1)),
            sign: if axis.dot(&axis1) > T::zero() {
                T::one()
            } else {
                -T::one()
            },
            axial: axis.dot(&(tip.coords - origin)),
        })
    }

    /// The link lengths `(l_1, l_2)` in the plane (m).
    pub fn lengths(&self) -> (T, T) {
        (self.l1, self.l2)
    }

    /// Base-frame tool position at `q` (the closed form above).
    pub fn forward(&self, q: &SVector<T, 2>) -> Vector3<T> {
        let theta = self.sign * q.y + self.phi;
        let (s1, c1) = q.x.sin_cos();
        let (s12, c12) = (q.x + theta).sin_cos();
        let r = Vector2::new(self.l1 * c1 + self.l2 * c12, self.l1 * s1 + self.l2 * s12);
        self.origin + self.e1 * r.x + self.e2 * r.y + self.axis * self.axial
    }

    /// Joint angles (rad, each in `(-pi, pi]`) that put the tool at
    /// `target` (base frame, m) on the `elbow` branch.
    /// `Err(NonFinite("target"))`; `Err(OutOfRange("target"))` when the
    /// target is off the arm's plane by more than `sqrt(eps) (l_1 + l_2)` or
    /// out of reach (`|cos theta| > 1` beyond rounding).
    pub fn inverse(&self, target: &Vector3<T>, elbow: Elbow) -> Result<SVector<T, 2>, Error> {
        if !target.iter().all(|x| x.is_finite()) {
            return Err(Error::NonFinite("target"));
        }
        let t = target - self.origin;
        let tol = T::default_epsilon().sqrt();
        let scale = self.l1 + self.l2;
        if (self.axis.dot(&t) - self.axial).abs() > tol * scale {
            return Err(Error::OutOfRange("target"));
        }
        let (r1, r2) = (t.dot(&self.e1), t.dot(&self.e2));
        let two = T::lit(2.0);
        let c =
            (r1 * r1 + r2 * r2 - self.l1 * self.l1 - self.l2 * self.l2) / (two * self.l1 * self.l2);
        if c.abs() > T::one() + tol {
            return Err(Error::OutOfRange("target"));
        }
        let magnitude = c.clamped(-T::one(), T::one()).acos();
        let theta = match elbow {
            Elbow::Positive => magnitude,
            Elbow::Negative => -magnitude,
        };
        let q1 = r2.atan2(r1) - (self.l2 * theta.sin()).atan2(self.l1 + self.l2 * theta.cos());
        let q2 = self.sign * (theta - self.phi);
        Ok(SVector::<T, 2>::new(wrap(q1), wrap(q2)))
    }

    /// The branch nearer to `current` (the sum of the wrapped joint
    /// differences' squares), so that a path never jumps between elbows;
    /// errors as [`inverse`](Self::inverse).
    pub fn inverse_nearest(
        &self,
        target: &Vector3<T>,
        current: &SVector<T, 2>,
    ) -> Result<SVector<T, 2>, Error> {
        let up = self.inverse(target, Elbow::Positive)?;
        let down = self.inverse(target, Elbow::Negative)?;
        let distance = |q: &SVector<T, 2>| {
            (q - current)
                .iter()
                .fold(T::zero(), |s, &d| s + wrap(d) * wrap(d))
        };
        Ok(if distance(&down) < distance(&up) {
            down
        } else {
            up
        })
    }
}

/// `x` wrapped into `(-pi, pi]`.
fn wrap<T: Real>(x: T) -> T {
    let pi = T::pi();
    let two_pi = T::two_pi();
    let y = x - two_pi * ((x + pi) / two_pi).floor();
    if y <= -pi {
        y + two_pi
    } else {
        y
    }
}
