//! Seed 004's task-space PID (Yu, Rosen, Li, *PID admittance control for
//! an upper limb exoskeleton*, section IV) as the [`Stage`] of a
//! torque-driven arm's loop on [`ArmMeasurements`]: the task-space
//! reference in, the motor torques out,
//!
//! ```text
//! x   = [K(q) rows; x_a],  x_a' = h' q'                 (3)-(4), x_1 = K(q) of section II
//! u_x = K_p x~ - K_d x' + xi (+ g^_x),  xi' = K_i x~    (19), (25)
//! u   = J^T u_x                                         (18)
//! ```
//!
//! with `J` the task Jacobian, augmented for a redundant arm (`N > M`,
//! eq. 3-4, [`augmented_jacobian`]), and `g^_x = J^-T g^(q)` of the
//! stage's model chain ([`SerialChain::task_space_gravity`]) when gravity
//! compensation is on. Units: `x` in m on a position row and rad on an
//! orientation or augmented row (times the units of `b` on the latter),
//! `u_x` in N (N m), `u` in N m.
//!
//! Decisions (docs/task-space.md, "Task-space PID stage"):
//!
//! - **Velocity.** Each row's PID reads a coordinate `s` advanced every
//!   tick by `J dq` (`dq` the backward difference of the measured angles;
//!   zero at the first tick), with set-point `s + x~`: its error is the
//!   task error `x~` and its derivative on the measurement is `-K_d J q'`.
//!   The augmented rows' `s` is `x_a` itself.
//! - **Orientation.** The reference's orientation rows are components of
//!   a rotation vector (rad, base frame; the unflagged components zero)
//!   giving `R_d`; their error is the angle-axis error of `R_d R^T`,
//!   `e_o = r sin(theta) = (n x n_d + s x s_d + a x a_d) / 2` (Siciliano et
//!   al., *Robotics: Modelling, Planning and Control*, sec. 3.7.3): the
//!   rotation-vector difference for small errors.
//! - **Gravity.** For a square regular `J`, `J^T g^_x = g^(q)`: the stage
//!   adds the model's gravity torques ([`SerialChain::gravity_torques`])
//!   after `J^T` instead of forming `J^-T` and undoing it, the same torque
//!   without an inverse in the tick.
//! - **Hold.** A singular `J_1` (`J_1 J_1^T` not positive definite to
//!   rounding, [`augmented_jacobian`]'s refusal) or a non-finite torque
//!   leaves the PIDs untouched and returns the last finite command (zero
//!   torque before the first); the safety gate never sees it, so the loop
//!   does not fault and resumes once the pose is regular again.

use crate::control::joint::ToolPoint;
use crate::control::pid::PidConfig;
use crate::dynamics::SerialChain;
use crate::error::{positive, Error};
use crate::pipeline::{ArmCommand, ArmMeasurements, Stage};
use crate::real::{Finite, Real};
use crate::task::kinematics::{augmented_jacobian, tool_pose, TaskAxes};
use crate::task::pid::TaskPid;
use nalgebra::{Isometry3, Quaternion, SVector, UnitQuaternion, Vector3};

/// Seed 004's task-space PID on an `N`-joint arm with `M` task rows (six
/// by default: the tool's position and orientation; `N - M` augmented
/// rows for a redundant arm).
#[derive(Copy, Clone, Debug)]
pub struct TaskPidStage<T, const N: usize, const M: usize = 6> {
    chain: SerialChain<T, N>,
    tool: ToolPoint<T>,
    axes: TaskAxes<M>,
    /// The `N - M` null-space vectors `b` of eq. (4), then zeros.
    null: [SVector<T, N>; N],
    pid: TaskPid<T, N>,
    gravity: bool,
    limits: Option<SVector<T, N>>,
    /// The angles of the last tick (rad).
    angles: Option<SVector<T, N>>,
    /// The coordinate `s` the PIDs read (module docs).
    coordinate: SVector<T, N>,
    last: ArmCommand<T, N>,
    holding: bool,
}

impl<T: Real, const N: usize, const M: usize> TaskPidStage<T, N, M> {
    /// The task rows `axes` of the tool `tool` on the model `chain`, the
    /// null-space vectors `b` (`N - M` of them, eq. 4), one PID per row of
    /// `J` (the `M` task rows in `axes`' order, then the augmented rows;
    /// the derivative should act on the measurement, eq. 19), and eq. (25)'s
    /// gravity compensation from `chain` when `gravity`.
    /// `Err(Inconsistent("axes"))` for more task rows than joints,
    /// `OutOfRange("tool_link")`, `NonFinite("tool_point")`,
    /// `BufferLength("b")`, `NonFinite("b")`, and [`TaskPid::new`]'s.
    pub fn new(
        chain: SerialChain<T, N>,
        tool: ToolPoint<T>,
        axes: TaskAxes<M>,
        b: &[SVector<T, N>],
        pid: [PidConfig<T>; N],
        gravity: bool,
    ) -> Result<Self, Error> {
        if M > N {
            return Err(Error::Inconsistent("axes"));
        }
        if tool.link >= N {
            return Err(Error::OutOfRange("tool_link"));
        }
        if !tool.point.all_finite() {
            return Err(Error::NonFinite("tool_point"));
        }
        if b.len() != N - M {
            return Err(Error::BufferLength("b"));
        }
        if !b.iter().all(Finite::all_finite) {
            return Err(Error::NonFinite("b"));
        }
        let mut null = [SVector::zeros(); N];
        for (n, v) in null.iter_mut().zip(b) {
            *n = *v;
        }
        Ok(Self {
            chain,
            tool,
            axes,
            null,
            pid: TaskPid::new(pid)?,
            gravity,
            limits: None,
            angles: None,
            coordinate: SVector::zeros(),
            last: ArmCommand::uniform(T::zero()),
            holding: false,
        })
    }

    /// The same stage clamping each joint's torque to `+/- limits` (N m,
    /// the arm's motors' limits). `Err(NotPositive("torque_limit"))` or
    /// `NonFinite("torque_limit")`.
    pub fn with_torque_limits(mut self, limits: SVector<T, N>) -> Result<Self, Error> {
        for &l in limits.iter() {
            positive("torque_limit", l)?;
        }
        self.limits = Some(limits);
        Ok(self)
    }

    /// True when the last tick held its command (a singular `J_1` or a
    /// non-finite torque).
    pub fn holding(&self) -> bool {
        self.holding
    }

    /// The torques of one tick, `None` to hold (module docs).
    fn torques(&mut self, reference: &SVector<T, N>, q: &SVector<T, N>) -> Option<SVector<T, N>> {
        let pose = tool_pose(&self.chain, q, &self.tool).ok()?;
        // One set of joint frames for the Jacobian and the gravity torques.
        let frames = self.chain.joint_frames(q);
        let j1 = self.axes.select(
            &self
                .chain
                .jacobian_at(&frames, self.tool.link, &self.tool.point)
                .ok()?,
        );
        let b = self.null.get(..N.saturating_sub(M)).unwrap_or(&[]);
        let j = augmented_jacobian(&j1, b).ok()?;
        let dq = self.angles.map_or_else(SVector::zeros, |last| q - last);
        self.coordinate += j * dq;
        let mut error = reference - self.coordinate;
        for (e, &t) in error
            .iter_mut()
            .zip(self.task_error(reference, &pose).iter())
        {
            *e = t;
        }
        let mut u = self.pid.update(
            &(self.coordinate + error),
            &self.coordinate,
            &SVector::zeros(),
            &j,
        );
        if self.gravity {
            u += self.chain.gravity_torques_at(&frames);
        }
        let u = match self.limits {
            Some(l) => u.zip_map(&l, |t, m| t.clamped(-m, m)),
            None => u,
        };
        u.all_finite().then_some(u)
    }

    /// `x~` on the `M` task rows: `p_d - p` on a position row, `e_o`
    /// (module docs) on an orientation row.
    fn task_error(&self, reference: &SVector<T, N>, pose: &Isometry3<T>) -> SVector<T, M> {
        let mut full = SVector::<T, 6>::zeros();
        let flagged = full
            .iter_mut()
            .zip(self.axes.mask())
            .filter(|(_, m)| *m)
            .map(|(x, _)| x);
        for (x, &r) in flagged.zip(reference.iter()) {
            *x = r;
        }
        let desired = rotation(&full.fixed_rows::<3>(3).into_owned());
        let e = desired * pose.rotation.inverse();
        let position = full.fixed_rows::<3>(0) - pose.translation.vector;
        full.fixed_rows_mut::<3>(0).copy_from(&position);
        full.fixed_rows_mut::<3>(3)
            .copy_from(&(e.vector() * (T::lit(2.0) * e.w)));
        self.axes.select(&full)
    }
}

/// The rotation of rotation vector `v` (rad): angle `|v|` about `v`, sine
/// and cosine through [`Real::bounded_sin_cos`] (NaN for an absurd angle,
/// which the stage holds on).
fn rotation<T: Real>(v: &Vector3<T>) -> UnitQuaternion<T> {
    let angle = v.norm();
    let (s, c) = (angle * T::lit(0.5)).bounded_sin_cos();
    // sin(angle / 2) / angle -> 1/2 as the angle -> 0
    let k = if angle > T::default_epsilon() {
        s / angle
    } else {
        T::lit(0.5)
    };
    UnitQuaternion::new_unchecked(Quaternion::from_parts(c, v * k))
}

impl<T: Real, const N: usize, const M: usize> Stage<T, ArmMeasurements<T, N>>
    for TaskPidStage<T, N, M>
{
    /// The reference `x_d`: the `M` task rows (m, or the rotation vector's
    /// components in rad) in `axes`' order, then the augmented rows' (zero
    /// in seed 004).
    type In = SVector<T, N>;
    type Out = ArmCommand<T, N>;

    fn step(&mut self, reference: SVector<T, N>, meas: &ArmMeasurements<T, N>) -> ArmCommand<T, N> {
        let q = meas.angles();
        let torques = self.torques(&reference, &q);
        self.angles = Some(q);
        self.holding = torques.is_none();
        if let Some(u) = torques {
            self.last.motor_torque = u;
        }
        self.last
    }

    fn reset(&mut self) {
        self.pid.reset();
        self.angles = None;
        self.coordinate = SVector::zeros();
        self.last = ArmCommand::uniform(T::zero());
        self.holding = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::{ControlLoop, Loop, Measurements, Wrench, MAX_FORCE_SENSORS};
    use crate::presets::seed003::{seed003_chain, SEED003_TOOL};
    use nalgebra::{Matrix3, Rotation3, SMatrix};
    use proptest::prelude::*;

    const TS: f64 = 0.001;
    const KP: [f64; 7] = [400.0, 500.0, 600.0, 20.0, 30.0, 40.0, 5.0];
    const KD: [f64; 7] = [30.0, 35.0, 40.0, 1.0, 1.5, 2.0, 0.5];

    fn tool() -> ToolPoint<f64> {
        ToolPoint {
            link: 6,
            point: Vector3::from(SEED003_TOOL),
        }
    }

    fn b() -> SVector<f64, 7> {
        SVector::from([0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0])
    }

    fn stage(kd: [f64; 7], gravity: bool) -> TaskPidStage<f64, 7> {
        let pid = core::array::from_fn(|k| {
            PidConfig::builder(TS)
                .gains(KP[k], 0.0, kd[k])
                .derivative_on(crate::control::pid::DerivativeOn::Measurement)
                .build()
                .unwrap()
        });
        let axes = TaskAxes::new([true; 6]).unwrap();
        TaskPidStage::new(seed003_chain().unwrap(), tool(), axes, &[b()], pid, gravity).unwrap()
    }

    fn readings(q: &SVector<f64, 7>) -> ArmMeasurements<f64, 7> {
        let mut joints = [Measurements::zero(); 7];
        for (m, &a) in joints.iter_mut().zip(q.iter()) {
            m.angle = a;
        }
        ArmMeasurements {
            joints,
            wrenches: [Wrench::zeros(); MAX_FORCE_SENSORS],
        }
    }

    /// The tool's position and the rotation vector of its orientation:
    /// the reference that puts the stage at its target.
    fn at(q: &SVector<f64, 7>, rotation: &Rotation3<f64>) -> SVector<f64, 7> {
        let pose = tool_pose(&seed003_chain().unwrap(), q, &tool()).unwrap();
        let r = (rotation * pose.rotation.to_rotation_matrix()).scaled_axis();
        let p = pose.translation.vector;
        SVector::from([p.x, p.y, p.z, r.x, r.y, r.z, 0.0])
    }

    /// An independent `J`: the chain's six rows over `h = (1 - pinv(J_1)
    /// J_1) b` from the SVD pseudo-inverse.
    fn jacobian(q: &SVector<f64, 7>) -> SMatrix<f64, 7, 7> {
        let j1 = seed003_chain()
            .unwrap()
            .jacobian(q, 6, &Vector3::from(SEED003_TOOL))
            .unwrap();
        let p = SMatrix::<f64, 7, 7>::identity() - j1.pseudo_inverse(1e-12).unwrap() * j1;
        let mut j = SMatrix::<f64, 7, 7>::zeros();
        j.fixed_rows_mut::<6>(0).copy_from(&j1);
        j.row_mut(6).copy_from(&(p * b()).transpose());
        j
    }

    /// `(n x n_d + s x s_d + a x a_d) / 2` from the rotation matrices.
    fn orientation_error(desired: &Matrix3<f64>, actual: &Matrix3<f64>) -> Vector3<f64> {
        (0..3)
            .map(|i| actual.column(i).cross(&desired.column(i)))
            .sum::<Vector3<f64>>()
            / 2.0
    }

    fn rnea_gravity(q: &SVector<f64, 7>) -> SVector<f64, 7> {
        seed003_chain()
            .unwrap()
            .inverse_dynamics(q, &SVector::zeros(), &SVector::zeros(), None)
            .unwrap()
    }

    fn pose_q() -> SVector<f64, 7> {
        SVector::from([0.3, 0.6, -0.4, 1.1, 0.5, -0.7, 0.2])
    }

    #[test]
    fn at_the_reference_with_the_true_model_the_torque_is_the_rnea_gravity() {
        let q = pose_q();
        let mut s = stage(KD, true);
        let u = s
            .step(at(&q, &Rotation3::identity()), &readings(&q))
            .motor_torque;
        let g = rnea_gravity(&q);
        assert!(!s.holding());
        assert!((u - g).norm() < 1e-9 * g.norm(), "{u} vs {g}");
        // without the compensation, no error: no torque
        let mut s = stage(KD, false);
        let u = s
            .step(at(&q, &Rotation3::identity()), &readings(&q))
            .motor_torque;
        assert!(u.norm() < 1e-9);
    }

    #[test]
    fn a_singular_pose_holds_the_last_finite_command() {
        let mut s = stage(KD, true);
        let stretched = SVector::zeros();
        let reference = at(&pose_q(), &Rotation3::identity());
        // the arm stretched up: every z axis on one line
        let first = s.step(reference, &readings(&stretched));
        assert!(s.holding());
        assert_eq!(first, ArmCommand::uniform(0.0));
        let q = pose_q();
        let good = s.step(reference, &readings(&q));
        assert!(!s.holding() && good.motor_torque.norm() > 0.0);
        assert_eq!(s.step(reference, &readings(&stretched)), good);
        // behind the gate: no fault, the held command is finite
        let mut control = ControlLoop::new(stage(KD, true), TS, ArmCommand::uniform(0.0)).unwrap();
        let out = control.tick(reference, &readings(&stretched));
        assert!(control.fault().is_none() && out.all_finite());
        s.reset();
        assert_eq!(s.step(reference, &readings(&q)), {
            let mut fresh = stage(KD, true);
            fresh.step(reference, &readings(&q))
        });
    }

    #[test]
    fn torque_limits_clamp_and_bad_parameters_are_named() {
        let q = pose_q();
        let limits = SVector::from_element(0.5);
        let mut s = stage(KD, true).with_torque_limits(limits).unwrap();
        let far = at(&q, &Rotation3::identity()) + SVector::from_element(0.3);
        let u = s.step(far, &readings(&q)).motor_torque;
        assert!(u.iter().all(|t| t.abs() <= 0.5) && u.iter().any(|t| t.abs() == 0.5));
        let e = stage(KD, true).with_torque_limits(SVector::from_element(-1.0));
        assert_eq!(e.unwrap_err(), Error::NotPositive("torque_limit"));
        let pid = [PidConfig::builder(TS).build().unwrap(); 7];
        let axes = TaskAxes::<6>::new([true; 6]).unwrap();
        let chain = seed003_chain().unwrap();
        let new = |tool, b: &[SVector<f64, 7>]| {
            TaskPidStage::new(chain, tool, axes, b, pid, false).map(|_| ())
        };
        assert_eq!(new(tool(), &[]).unwrap_err(), Error::BufferLength("b"));
        let nan = SVector::from_element(f64::NAN);
        assert_eq!(new(tool(), &[nan]).unwrap_err(), Error::NonFinite("b"));
        let off = ToolPoint { link: 7, ..tool() };
        assert_eq!(
            new(off, &[b()]).unwrap_err(),
            Error::OutOfRange("tool_link")
        );
    }

    proptest! {
        /// Off the reference, two ticks: the first `J^T (K_p x~ + g^_x)`,
        /// the second adds `-K_d J q'` with `q'` the angles' backward
        /// difference; `J`, the orientation error and `g` from independent
        /// formulas (SVD pseudo-inverse, rotation matrices, RNEA).
        #[test]
        fn the_torque_is_j_transpose_of_the_pd_law_plus_gravity(
            q in proptest::array::uniform7(-1.2f64..1.2),
            dp in proptest::array::uniform3(-0.05f64..0.05),
            dr in proptest::array::uniform3(-0.5f64..0.5),
            xa in -0.05f64..0.05,
            dq in proptest::array::uniform7(-0.002f64..0.002),
        ) {
            let q = SVector::from(q);
            let j = jacobian(&q);
            prop_assume!(j.singular_values().min() > 0.01);
            let offset = Rotation3::new(Vector3::from(dr));
            let mut reference = at(&q, &offset);
            for (r, d) in reference.iter_mut().zip(dp) {
                *r += d;
            }
            reference[6] = xa;
            let kp = SVector::from(KP);
            let kd = SVector::from(KD);
            let mut s = stage(KD, true);
            let pose = tool_pose(&seed003_chain().unwrap(), &q, &tool()).unwrap();
            let actual = pose.rotation.to_rotation_matrix();
            let desired = offset * actual;
            let mut e = SVector::<f64, 7>::zeros();
            e.fixed_rows_mut::<3>(0).copy_from(&Vector3::from(dp));
            e.fixed_rows_mut::<3>(3).copy_from(&orientation_error(desired.matrix(), actual.matrix()));
            e[6] = xa;
            let u = s.step(reference, &readings(&q)).motor_torque;
            let want = j.transpose() * kp.component_mul(&e) + rnea_gravity(&q);
            prop_assert!((u - want).norm() < 1e-8 * (1.0 + want.norm()), "{} vs {}", u, want);

            let q1 = q + SVector::from(dq);
            let j1 = jacobian(&q1);
            prop_assume!(j1.singular_values().min() > 0.01);
            let pose = tool_pose(&seed003_chain().unwrap(), &q1, &tool()).unwrap();
            let actual = pose.rotation.to_rotation_matrix();
            let mut e = SVector::<f64, 7>::zeros();
            e.fixed_rows_mut::<3>(0)
                .copy_from(&(reference.fixed_rows::<3>(0) - pose.translation.vector));
            e.fixed_rows_mut::<3>(3).copy_from(&orientation_error(desired.matrix(), actual.matrix()));
            let velocity = j1 * SVector::from(dq) / TS;
            e[6] = xa - j1.row(6).dot(&SVector::from(dq).transpose());
            let u = s.step(reference, &readings(&q1)).motor_torque;
            let want = j1.transpose() * (kp.component_mul(&e) - kd.component_mul(&velocity))
                + rnea_gravity(&q1);
            prop_assert!((u - want).norm() < 1e-7 * (1.0 + want.norm()), "{} vs {}", u, want);
        }
    }
}
