//! The joint-space mass matrix by the composite-rigid-body algorithm
//! (Featherstone Table 6.2), forward dynamics through its Cholesky factor,
//! the chain's energies and seed 004's task-space inertia and gravity.

use super::chain::{ExternalWrench, SerialChain};
use super::spatial::{Force, Inertia, Motion, Transform};
use crate::error::Error;
use crate::real::Real;
use crate::sim::integrate::Plant;
use nalgebra::{SMatrix, SVector};

impl<T: Real, const N: usize> SerialChain<T, N> {
    /// CRBA on precomputed joint transforms (Featherstone Table 6.2).
    ///
    /// One sweep from the tip to the base. At joint `j` the composite
    /// inertia of links `j..N` is `I^c_j = I_j + X_{j+1}^T I^c_{j+1} X_{j+1}`
    /// (a 10-parameter inertia moved by [`Transform::inertia_to_parent`]);
    /// `F_j = I^c_j S_j` joins the forces `F_i` (`i > j`) already carried
    /// down to frame `j`, and `H_ij = S_j^T F_i` for all `i >= j`; then
    /// every `F_i` moves on to frame `j - 1` (for the last hop, to frame 0,
    /// only the one component `H_i0` is formed). This is Table 6.2's inner
    /// loop (`F = X^T F`, `H_ij = S_j^T F`) run column by column instead
    /// of row by row: the same `N (N - 1) / 2` force transforms (18
    /// multiplications each) and `N - 1` inertia transforms, O(N^2), with
    /// no composite-inertia array.
    pub(crate) fn crba_links(&self, links: &[Transform<T>; N]) -> SMatrix<T, N, N> {
        let mut h = SMatrix::<T, N, N>::zeros();
        let mut carried = [Force::zero(); N];
        let mut outer = Inertia::zero();
        for j in (1..N).rev() {
            let (Some(t), Some(b), Some(tail)) =
                (links.get(j), self.bodies.get(j), carried.get_mut(j..))
            else {
                continue;
            };
            let composite = b.inertia.add(&outer);
            if let Some(first) = tail.first_mut() {
                *first = if b.prismatic {
                    composite.mul_prismatic()
                } else {
                    composite.mul_revolute()
                };
            }
            for (k, f) in tail.iter_mut().enumerate() {
                let hij = if b.prismatic { f.lin.z } else { f.ang.z };
                if let Some(x) = h.get_mut((j + k, j)) {
                    *x = hij;
                }
                if let Some(x) = h.get_mut((j, j + k)) {
                    *x = hij;
                }
                if j > 1 {
                    *f = t.force_to_parent(f);
                } else {
                    // The last hop, to frame 0: only `S_0^T (X_1^T f)` is
                    // needed, one component instead of six.
                    let s0 = self.bodies.first().is_some_and(|b0| b0.prismatic);
                    let z = t.force_to_parent_z(f, s0);
                    if let Some(x) = h.get_mut((j + k, 0)) {
                        *x = z;
                    }
                    if let Some(x) = h.get_mut((0, j + k)) {
                        *x = z;
                    }
                }
            }
            outer = if j > 1 {
                t.inertia_to_parent(&composite)
            } else {
                // Frame 0 needs only the composite's `S_0^T I S_0` entry.
                t.inertia_to_parent_zz(&composite)
            };
        }
        if let (Some(b0), Some(x)) = (self.bodies.first(), h.get_mut((0, 0))) {
            *x = if b0.prismatic {
                b0.inertia.mass + outer.mass
            } else {
                b0.inertia.rot.m33 + outer.rot.m33
            };
        }
        h
    }

    /// The joint-space mass matrix `M(q)` (symmetric, positive definite for
    /// a chain whose every joint moves some inertia) by the CRBA
    /// (Featherstone Table 6.2), O(N^2) after the N joint transforms.
    pub fn mass_matrix(&self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        self.crba_links(&self.transforms(q))
    }

    /// Joint accelerations `qdd` for joint forces `tau` (N m revolute, N
    /// prismatic) and the optional external wrench:
    /// `M qdd = tau - (C qd + g - J^T w)`.
    ///
    /// Featherstone sec. 6.1 / 6.4: the bias `C qd + g - J^T w` is one RNEA
    /// pass with `qdd = 0`, `M` the CRBA, and the system is solved through
    /// the Cholesky factor `M = L L^T` (for an unbranched chain `M` is
    /// dense, so the sparse `L^T L` factorisation of sec. 6.4 has nothing
    /// to exploit). Both passes share one set of joint transforms (one
    /// sincos per revolute joint). Cost O(N^3): the CRBA is O(N^2), the
    /// factorisation `N^3/6` multiply-adds; the articulated-body algorithm
    /// (Featherstone Table 7.1) is O(N), but for N <= 8 its constant (a 6x6
    /// articulated inertia and a rank-one update per joint) costs more
    /// than the CRBA and a 7x7 Cholesky (Featherstone sec. 6.5 and 7.3:
    /// the crossover for a chain is near N = 9), and it yields no `M` to
    /// reuse.
    ///
    /// `Err(OutOfRange("link"))` for a wrench on a link that does not
    /// exist; `Err(Inconsistent("inertia"))` when the inputs are finite but
    /// `M` is not positive definite (a joint that moves no inertia).
    /// Non-finite inputs give NaN, never an error or a panic.
    pub fn forward_dynamics(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
        external: Option<&ExternalWrench<T>>,
    ) -> Result<SVector<T, N>, Error> {
        let links = self.transforms(q);
        let ext = self.local_external(&links, external)?;
        let bias = self.rnea_links(&links, qd, &SVector::zeros(), -self.gravity, ext.as_ref());
        let m = self.crba_links(&links);
        let rhs = tau - bias;
        match cholesky_solve(m, rhs) {
            Some(x) => Ok(x),
            None => {
                let finite = |v: &SVector<T, N>| v.iter().all(|x| x.is_finite());
                let wrench_finite = external.map_or(true, |w| {
                    w.force
                        .iter()
                        .chain(w.moment.iter())
                        .chain(w.point.iter())
                        .all(|x| x.is_finite())
                });
                if finite(q) && finite(qd) && finite(tau) && wrench_finite {
                    Err(Error::Inconsistent("inertia"))
                } else {
                    Ok(SVector::from_element(T::lit(f64::NAN)))
                }
            }
        }
    }

    /// Kinetic energy `1/2 qd^T M qd` (J), summed over the links as
    /// `1/2 v_i . I_i v_i` from the velocity recursion (O(N)).
    pub fn kinetic_energy(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> T {
        let mut v = Motion::zero();
        let mut energy = T::zero();
        for ((b, &qi), &qdi) in self
            .bodies
            .iter()
            .zip(q.as_slice().iter())
            .zip(qd.as_slice().iter())
        {
            v = b.joint_transform(qi).motion_to_child(&v);
            if b.prismatic {
                v.lin.z += qdi;
            } else {
                v.ang.z += qdi;
            }
            let iv = b.inertia.mul_motion(&v);
            energy += v.ang.dot(&iv.ang) + v.lin.dot(&iv.lin);
        }
        energy * T::lit(0.5)
    }

    /// Potential energy in gravity (J): `-sum_i m_i g . c_i` with `c_i` the
    /// base-frame centre of mass of link `i`; zero with every centre of
    /// mass at the base origin.
    pub fn potential_energy(&self, q: &SVector<T, N>) -> T {
        let mut pose = Transform::identity();
        let mut energy = T::zero();
        for (b, &qi) in self.bodies.iter().zip(q.as_slice().iter()) {
            pose = pose.then(&b.joint_transform(qi));
            energy -= self.gravity.dot(&pose.point(&b.com)) * b.inertia.mass;
        }
        energy
    }

    /// Seed 004 (Yu, Rosen, Li, *PID admittance control for an upper limb
    /// exoskeleton*): the task-space inertia `M_x = J^-T M J^-1` for a
    /// square (augmented) Jacobian `jacobian` (N x N), e.g. the rows of
    /// [`jacobian`](Self::jacobian) that the task uses.
    /// `Err(OutOfRange("jacobian"))` when it is singular (1-norm condition
    /// number above `1 / (64 eps)`), `Err(NonFinite("jacobian"))` when it
    /// holds NaN or infinity.
    pub fn task_space_inertia(
        &self,
        q: &SVector<T, N>,
        jacobian: &SMatrix<T, N, N>,
    ) -> Result<SMatrix<T, N, N>, Error> {
        let inv = inverse_checked(jacobian)?;
        Ok(inv.transpose() * self.mass_matrix(q) * inv)
    }

    /// Seed 004: the task-space gravity `g_x = J^-T g(q)` for the same
    /// square Jacobian; errors as [`task_space_inertia`](Self::task_space_inertia).
    pub fn task_space_gravity(
        &self,
        q: &SVector<T, N>,
        jacobian: &SMatrix<T, N, N>,
    ) -> Result<SVector<T, N>, Error> {
        let inv = inverse_checked(jacobian)?;
        Ok(inv.tr_mul(&self.gravity_torques(q)))
    }
}

/// `J^-1`, refused for a non-finite or numerically singular `J`.
pub(crate) fn inverse_checked<T: Real, const N: usize>(
    j: &SMatrix<T, N, N>,
) -> Result<SMatrix<T, N, N>, Error> {
    if !j.iter().all(|x| x.is_finite()) {
        return Err(Error::NonFinite("jacobian"));
    }
    let inv = j.try_inverse().ok_or(Error::OutOfRange("jacobian"))?;
    let norm1 = |m: &SMatrix<T, N, N>| {
        m.column_iter()
            .map(|c| c.iter().fold(T::zero(), |s, x| s + x.abs()))
            .fold(T::zero(), |a, b| a.max(b))
    };
    let cond = norm1(j) * norm1(&inv);
    if !cond.is_finite() || cond * T::default_epsilon() * T::lit(64.0) > T::one() {
        return Err(Error::OutOfRange("jacobian"));
    }
    Ok(inv)
}

/// Solves `M x = b` for a symmetric positive definite `M` through its
/// Cholesky factor `M = L L^T`, then forward and back substitution. `None`
/// when a pivot is not positive (or NaN).
#[inline]
fn cholesky_solve<T: Real, const N: usize>(
    m: SMatrix<T, N, N>,
    b: SVector<T, N>,
) -> Option<SVector<T, N>> {
    nalgebra::Cholesky::new(m).map(|c| c.solve(&b))
}

/// The bare chain as a continuous plant driven by its joint forces: state
/// rows `[q; q']` (2 x N), input `tau` (N m or N, held over a step),
/// `q'' = forward_dynamics(q, q', tau)` (NaN where that fails: a chain
/// whose joint moves no inertia, or non-finite input). What the energy
/// tests and the benches integrate with [`rk4_step`](crate::sim::integrate::rk4_step).
impl<T: Real, const N: usize> Plant<T> for SerialChain<T, N> {
    type State = SMatrix<T, 2, N>;
    type Input = SVector<T, N>;
    fn derivatives(&self, x: &SMatrix<T, 2, N>, tau: &SVector<T, N>) -> SMatrix<T, 2, N> {
        let (q, qd) = (x.row(0).transpose(), x.row(1).transpose());
        let qdd = self
            .forward_dynamics(&q, &qd, tau, None)
            .unwrap_or_else(|_| SVector::from_element(T::lit(f64::NAN)));
        let mut dx = SMatrix::<T, 2, N>::zeros();
        dx.set_row(0, &qd.transpose());
        dx.set_row(1, &qdd.transpose());
        dx
    }
}
