//! Hybrid position/force control in task space as the [`Stage`] of a
//! torque-driven arm's loop: seed 000's eq. (1) impedance law (Pujana-Arrese
//! et al., *Position/force control of a 1-DoF set-up powered by pneumatic
//! muscles*, section 3) on the position-controlled task axes and an
//! explicit force loop on the others, split by Raibert and Craig's
//! selection matrix (*Hybrid position/force control of manipulators*,
//! 1981): the multi-DoF form of the rig's hybrid supervisor, which switches
//! its one axis between the two.
//!
//! Per task axis `i` (SI task units: m, N), with `F_int` the environment's
//! force on the tool along the axis, `v = (J q')_i`:
//!
//! ```text
//! position axis (s_i = 1):  M_i a_i = K_i (x_d - x) + B_i (v_d - v) + F_int        eq. (1)
//! force axis    (s_i = 0):  M_i a_i = -B_i v + F_int + u_f,
//!                           u_f = f_d + PID(f_d - f),   f = -F_int
//! ```
//!
//! and the torques are eq. (1)'s `I J^-1 (a - J' q') + C + S - J^T F_int`
//! ([`TaskImpedance::torques_with_force`]). On a force axis the arm then
//! behaves as the target mass and damper pushed by `u_f + F_int`: at rest
//! it exerts `f = u_f` on the environment, so with the PID's integral the
//! force it exerts settles at the set-point `f_d` even where the model is
//! wrong. `f_d` is the force the arm is to exert (pam's sign for the
//! environment's force is the other, docs/task-space.md).
//!
//! Decisions: position rows of the tool only (`Inconsistent("axes")` for
//! an angular one), as many task axes as joints (`J` square); the joint
//! velocity is the backward difference of the angle readings (zero on the
//! first tick); at a singular `J` ([`MAX_CONDITION`]: stricter than the
//! task PID's numerical test, since eq. (1) inverts `J` and a near-singular
//! pose asks for huge torques) or a non-finite result the stage holds its
//! last finite command (zero torque before the first), as the task PID
//! stage does, and resumes when the pose is regular again.

use crate::control::joint::ToolPoint;
use crate::control::pid::{Pid, PidConfig};
use crate::dynamics::SerialChain;
use crate::error::Error;
use crate::pipeline::{ArmCommand, ArmMeasurements, Stage, MAX_FORCE_SENSORS};
use crate::real::{Finite, Real};
use crate::sim::setpoint::{Sample, Sampled};
use crate::sim::trace::{Row, Signal};
use crate::task::impedance::{Selection, TaskImpedance, TaskState};
use crate::task::kinematics::{tool_pose, TaskAxes};
use nalgebra::SVector;

/// The pose counts as singular where `J`'s condition number (Frobenius
/// norms, `|J| |J^-1|`, an upper bound of the 2-norm's) exceeds this: on a
/// two-link arm with equal links an elbow angle of about 0.3 deg.
pub const MAX_CONDITION: f64 = 1e3;

/// One tick's demand of a [`HybridTaskStage`], per task axis: the
/// position (m) and its rate (m/s), read on the position axes, and the
/// force the arm is to exert on the environment (N), read on the force
/// axes.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct HybridTarget<T, const N: usize> {
    /// `x_d` (m).
    pub position: SVector<T, N>,
    /// `v_d` (m/s).
    pub velocity: SVector<T, N>,
    /// `f_d` (N).
    pub force: SVector<T, N>,
}

impl<T: Real, const N: usize> Finite for HybridTarget<T, N> {
    fn all_finite(&self) -> bool {
        self.position.all_finite() && self.velocity.all_finite() && self.force.all_finite()
    }
}

/// Everything a [`HybridTaskStage`] is made of.
#[derive(Copy, Clone, Debug)]
pub struct HybridTaskConfig<T, const N: usize> {
    /// The controller's model of the arm (`I`, `C`, `S` of eq. 1).
    pub model: SerialChain<T, N>,
    /// The tool point, where the force sensor sits.
    pub tool: ToolPoint<T>,
    /// The task rows (position rows only).
    pub axes: TaskAxes<N>,
    /// The target impedance per axis (eq. 1's `M`, `B`, `K`).
    pub impedance: TaskImpedance<T, N>,
    /// Which axes are position-controlled.
    pub selection: Selection<N>,
    /// The force PID of each axis (used on the force axes), force error (N)
    /// in, force (N) out.
    pub force: [PidConfig<T>; N],
    /// The sensor site of the readings that measures the tool's wrench.
    pub site: usize,
    /// Sample time (s).
    pub ts: T,
}

/// Seed 000 eq. (1) and Raibert-Craig selection in task space (module
/// docs): a [`HybridTarget`] in, the motor torques out.
#[derive(Copy, Clone, Debug)]
pub struct HybridTaskStage<T, const N: usize> {
    config: HybridTaskConfig<T, N>,
    force: [Pid<T>; N],
    last: Option<SVector<T, N>>,
    command: ArmCommand<T, N>,
}

impl<T: Real, const N: usize> HybridTaskConfig<T, N> {
    /// Checks the configuration and builds the stage: `Inconsistent("axes")`
    /// for an angular task row, `OutOfRange("site")`, `OutOfRange("link")`
    /// for a tool beyond the chain, `Inconsistent("ts")` when a force PID
    /// runs at another sample time.
    pub fn build(&self) -> Result<HybridTaskStage<T, N>, Error> {
        if self.axes.mask().iter().skip(3).any(|&m| m) {
            return Err(Error::Inconsistent("axes"));
        }
        if self.site >= MAX_FORCE_SENSORS {
            return Err(Error::OutOfRange("site"));
        }
        if self.tool.link >= N {
            return Err(Error::OutOfRange("link"));
        }
        if !self.tool.point.iter().all(|x| x.is_finite()) {
            return Err(Error::NonFinite("tool"));
        }
        crate::error::positive("ts", self.ts)?;
        if self.force.iter().any(|f| f.ts() != self.ts) {
            return Err(Error::Inconsistent("ts"));
        }
        Ok(HybridTaskStage {
            config: *self,
            force: self.force.map(Pid::new),
            last: None,
            command: ArmCommand::uniform(T::zero()),
        })
    }
}

impl<T: Real, const N: usize> HybridTaskStage<T, N> {
    /// The configuration it was built from.
    pub fn config(&self) -> &HybridTaskConfig<T, N> {
        &self.config
    }

    /// The tool's task coordinates `x` (m) at joint angles `q`.
    pub fn task_position(&self, q: &SVector<T, N>) -> Result<SVector<T, N>, Error> {
        let p = tool_pose(&self.config.model, q, &self.config.tool)?
            .translation
            .vector;
        let mut full = SVector::<T, 6>::zeros();
        full.fixed_rows_mut::<3>(0).copy_from(&p);
        Ok(self.config.axes.select(&full))
    }

    fn torques(
        &mut self,
        target: &HybridTarget<T, N>,
        meas: &ArmMeasurements<T, N>,
    ) -> Result<SVector<T, N>, Error> {
        let c = &self.config;
        let q = meas.angles();
        let qd = match self.last {
            Some(last) => (q - last) / c.ts,
            None => SVector::zeros(),
        };
        self.last = Some(q);
        let tool = &c.tool;
        let jacobian = c.axes.jacobian(&c.model, &q, tool)?;
        // Near a singular pose J^-1 has no useful value, only huge torques.
        let inverse = jacobian
            .try_inverse()
            .ok_or(Error::OutOfRange("jacobian"))?;
        let condition = jacobian.norm() * inverse.norm();
        if !condition.is_finite() || condition > T::lit(MAX_CONDITION) {
            return Err(Error::OutOfRange("jacobian"));
        }
        let bias = c
            .axes
            .select(&c.model.jacobian_bias(&q, &qd, tool.link, &tool.point)?);
        let wrench = meas
            .wrenches
            .get(c.site)
            .copied()
            .unwrap_or_else(SVector::zeros);
        let interaction = c.axes.select(&wrench);
        let x = self.task_position(&q)?;
        let s = &c.selection;
        // The force loop on the force axes: the force exerted is -F_int.
        let mut commanded = SVector::<T, N>::zeros();
        for (((u, pid), (&fd, &f)), &position) in commanded
            .iter_mut()
            .zip(self.force.iter_mut())
            .zip(target.force.iter().zip(interaction.iter()))
            .zip(s.position.iter())
        {
            if !position {
                *u = fd + pid.update(fd, -f);
            }
        }
        let state = TaskState {
            jacobian,
            bias,
            position_error: s.position_part(&(target.position - x)),
            velocity_reference: s.position_part(&target.velocity),
            interaction,
            friction: SVector::zeros(),
        };
        c.impedance
            .torques_with_force(&c.model, &q, &qd, &state, &inverse, &commanded)
    }
}

impl<T: Real, const N: usize> Stage<T, ArmMeasurements<T, N>> for HybridTaskStage<T, N> {
    type In = HybridTarget<T, N>;
    type Out = ArmCommand<T, N>;

    fn step(
        &mut self,
        target: HybridTarget<T, N>,
        meas: &ArmMeasurements<T, N>,
    ) -> ArmCommand<T, N> {
        match self.torques(&target, meas) {
            Ok(tau) if tau.all_finite() => self.command.motor_torque = tau,
            _ => {}
        }
        self.command
    }

    fn reset(&mut self) {
        for pid in self.force.iter_mut() {
            pid.reset();
        }
        self.last = None;
        self.command = ArmCommand::uniform(T::zero());
    }
}

/// A sampled [`HybridTarget`] path, one target a tick (the last position
/// held at rest after the end), for the simulator.
pub type HybridPath<'a, T, const N: usize> = Sampled<'a, T, HybridTarget<T, N>>;

impl<T: Real, const N: usize> Sample<T> for HybridTarget<T, N> {
    const SIGNALS: &'static [Signal] = &[
        Signal::per_joint("task_position_demand", N),
        Signal::per_joint("task_velocity_demand", N),
        Signal::per_joint("task_force_demand", N),
    ];
    fn at_rest(&self) -> Self {
        Self {
            velocity: SVector::zeros(),
            ..*self
        }
    }
    fn record(&self, row: &mut Row<'_, T>) {
        row.extend(self.position.iter().copied());
        row.extend(self.velocity.iter().copied());
        row.extend(self.force.iter().copied());
    }
}
