//! The multi-DoF forms of what the 1-DoF rig does (seed 000: Pujana-Arrese
//! et al., *Position/force control of a 1-DoF set-up powered by pneumatic
//! muscles*): its general impedance law, eq. (1), and Raibert and Craig's
//! selection matrices for hybrid position/force control in task space.
//!
//! Eq. (1) (Hogan's law, as seed 000 section 3 prints it):
//!
//! ```text
//! tau_act = I J^-1 M^-1 K [X_0 - L(theta)] + S(theta)
//!         + I J^-1 M^-1 B [V_0 - J omega] + V(omega)
//!         + I J^-1 M^-1 F_int - J^T F_int
//!         + I J^-1 G(theta, omega) + C(theta, omega)
//! ```
//!
//! `I` the joint inertia matrix, `J` the (square) task Jacobian, `L` the
//! forward kinematics, `S` the gravity torques, `V` friction, `C` the
//! Coriolis and centrifugal torques, `G = -J' omega` (so that `J^-1 (a +
//! G)` is the joint acceleration giving task acceleration `a`), `M`, `B`,
//! `K` the target inertia, damping and stiffness. The paper prints `V_0 -
//! J^-1 omega`; the task velocity is `J omega`. With diagonal `M`, `B`, `K`
//! each axis' commanded acceleration `a_i = (K_i e_i + B_i e_i' + F_i) /
//! M_i` is the reference impedance of eq. (13) solved for the
//! acceleration, the 1-DoF law's own arithmetic
//! ([`Impedance::actuator_torque`] at unit inertia, no static term), and
//! `I qdd + C + S` for `qdd = J^-1 (a - J' omega)` is one RNEA pass.
//! Units: SI task units (m, N; rad, N m) here, whatever the 1-DoF block's
//! per-degree convention.

use crate::control::impedance::Impedance;
use crate::dynamics::SerialChain;
use crate::error::Error;
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// Eq. (1) with one target impedance per task axis (`N` axes on `N`
/// joints: `J` square, e.g. augmented, seed 004 eq. 3).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct TaskImpedance<T, const N: usize> {
    axes: [Impedance<T>; N],
}

/// The arm's state in the task, for one evaluation of eq. (1).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct TaskState<T, const N: usize> {
    /// `J` (N x N).
    pub jacobian: SMatrix<T, N, N>,
    /// `J' omega`, the task acceleration at `qdd = 0`
    /// ([`SerialChain::jacobian_bias`] rows).
    pub bias: SVector<T, N>,
    /// `X_0 - L(theta)` (m, rad).
    pub position_error: SVector<T, N>,
    /// `V_0` (m/s, rad/s).
    pub velocity_reference: SVector<T, N>,
    /// `F_int`, the interaction force the environment puts on the arm (N,
    /// N m, task axes).
    pub interaction: SVector<T, N>,
    /// `V(omega)`, the friction torques to compensate (N m).
    pub friction: SVector<T, N>,
}

impl<T: Real, const N: usize> TaskImpedance<T, N> {
    /// Each axis' `K`, `B` (not negative) and `M` (positive); the 1-DoF
    /// block's names (`stiffness`, `damping`, `impedance_inertia`).
    pub fn new(axes: [Impedance<T>; N]) -> Result<Self, Error> {
        for a in axes.iter() {
            a.validated()?;
        }
        Ok(Self { axes })
    }

    /// Eq. (1)'s actuator torques (N m) at joint positions `q` and
    /// velocities `qd` of `chain` (its model: `I`, `S`, `C`).
    /// `Err(OutOfRange("jacobian"))` for a singular `J`.
    pub fn torques(
        &self,
        chain: &SerialChain<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        state: &TaskState<T, N>,
    ) -> Result<SVector<T, N>, Error> {
        let inverse = state
            .jacobian
            .try_inverse()
            .ok_or(Error::OutOfRange("jacobian"))?;
        self.torques_with_force(chain, q, qd, state, &inverse, &SVector::zeros())
    }

    /// Eq. (1)'s torques with a commanded task force `u` (N, N m) added
    /// to each axis' impedance, `M_i a_i = K_i e_i + B_i e_i' + F_i + u_i`,
    /// but not to the `- J^T F_int` term that cancels the measured
    /// interaction: the arm then pushes the environment with `u` at rest
    /// (the force axes of [`crate::task::hybrid_stage`]). `inverse` is
    /// `J^-1`, which the caller has from its own singularity test.
    pub fn torques_with_force(
        &self,
        chain: &SerialChain<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        state: &TaskState<T, N>,
        inverse: &SMatrix<T, N, N>,
        commanded: &SVector<T, N>,
    ) -> Result<SVector<T, N>, Error> {
        let velocity = state.jacobian * qd;
        let mut accel = SVector::<T, N>::zeros();
        for (i, a) in accel.iter_mut().enumerate() {
            let (Some(imp), Some(&e), Some(&v0), Some(&v), Some(&f), Some(&u)) = (
                self.axes.get(i),
                state.position_error.get(i),
                state.velocity_reference.get(i),
                velocity.get(i),
                state.interaction.get(i),
                commanded.get(i),
            ) else {
                continue;
            };
            // Eq. (13) solved for the acceleration: -(1/M)(-(K e + B e' + F)).
            *a = -imp.actuator_torque(T::one(), T::zero(), e, v0 - v, f + u);
        }
        let qdd = inverse * (accel - state.bias);
        let rigid = chain.inverse_dynamics(q, qd, &qdd, None)?;
        Ok(rigid - state.jacobian.tr_mul(&state.interaction) + state.friction)
    }
}

/// Raibert and Craig's selection matrix (*Hybrid position/force control of
/// manipulators*, ASME J. Dyn. Sys. Meas. Control 1981): a diagonal `S`
/// with `s_j = 1` on the task axes under position control and `0` on
/// those under force control. The position loop sees `S (x_d - x)`, the
/// force loop `(1 - S)(f_d - f)`; each axis is controlled one way only.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Selection<const M: usize> {
    /// `true`: position-controlled axis.
    pub position: [bool; M],
}

impl<const M: usize> Selection<M> {
    /// `S v`: the position-controlled axes of `v`, zero elsewhere.
    pub fn position_part<T: Real>(&self, v: &SVector<T, M>) -> SVector<T, M> {
        self.masked(v, true)
    }

    /// `(1 - S) v`: the force-controlled axes of `v`, zero elsewhere.
    pub fn force_part<T: Real>(&self, v: &SVector<T, M>) -> SVector<T, M> {
        self.masked(v, false)
    }

    /// The task command `S u_p + (1 - S) u_f` from the position loop's
    /// `u_p` and the force loop's `u_f`.
    pub fn combine<T: Real>(
        &self,
        position: &SVector<T, M>,
        force: &SVector<T, M>,
    ) -> SVector<T, M> {
        self.position_part(position) + self.force_part(force)
    }

    fn masked<T: Real>(&self, v: &SVector<T, M>, keep: bool) -> SVector<T, M> {
        let mut out = *v;
        for (x, &p) in out.iter_mut().zip(self.position.iter()) {
            if p != keep {
                *x = T::zero();
            }
        }
        out
    }
}
