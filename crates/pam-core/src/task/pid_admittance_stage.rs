//! Seed 004's upper level (Yu, Rosen, Li, *PID admittance control for an
//! upper limb exoskeleton*, section III, Fig. 3-4) as the front [`Stage`]
//! of a torque-driven arm's loop: the force/torque sensors fused into one
//! base-frame wrench ([`ForceFusion`]), a PID admittance per task row
//! (eq. 14-15, [`PidAdmittance`]) turning it into the reference's offset,
//! and the reference `x^d = [x_d, 0]` the task-space PID stage
//! ([`TaskPidStage`]) tracks:
//! `Chain<PidAdmittanceStage, TaskPidStage>` behind a
//! [`ControlLoop`] ([`PidAdmittanceLoop`]).
//!
//! ```text
//! f_d = [sum_i w_i f_i; sum_i v_i tau_i]          (section III, sensors fused)
//! x_d' = B_a f_d + D_a int f_d + M_a f_d'          (15), per task row
//! x^d = [K(q_p) (+) x_d, 0]                        (section III)
//! ```
//!
//! Decisions (docs/task-space.md, "Seed 004"):
//!
//! - **What it adds to.** The input is a planned joint target `q_p`
//!   (held still, it is where the arm started); its tool pose `K(q_p)` is
//!   the reference the admittance offsets move: a position row `p_p + x_d`,
//!   the orientation `exp(x_d,o) R_p` (the offset's rotation vector
//!   composed in the base frame) written as the rotation vector the task
//!   PID stage reads. The augmented rows' reference is zero.
//! - **The sensors' frames.** An arm reports each site's wrench in base
//!   axes (`ArmMeasurements`); a real sensor reads it in its own frame,
//!   `[R_i^T F; R_i^T M]`, which is what the fusion is given, so that it
//!   rotates each back as seed 004 writes (`f_i = R_i F_i`).
//! - **A bad pose.** If the fusion or the planned pose cannot be computed
//!   (a link the chain lacks) the force is taken as zero and the last
//!   reference held.

use crate::control::joint::ToolPoint;
use crate::dynamics::SerialChain;
use crate::error::Error;
use crate::pipeline::{ArmMeasurements, Chain, ControlLoop, Stage, Wrench, MAX_FORCE_SENSORS};
use crate::real::Real;
use crate::sim::setpoint::JointTarget;
use crate::task::fusion::ForceFusion;
use crate::task::kinematics::{tool_pose, TaskAxes};
use crate::task::pid_admittance::{AdmittanceGains, PidAdmittance};
use crate::task::pid_stage::TaskPidStage;
use nalgebra::{SVector, UnitQuaternion, Vector3};

/// Seed 004's PID admittance loop: the front stage and the task-space PID
/// behind the safety gate.
pub type PidAdmittanceLoop<T, const N: usize, const M: usize = 6> = ControlLoop<
    T,
    Chain<PidAdmittanceStage<T, N, M>, TaskPidStage<T, N, M>>,
    ArmMeasurements<T, N>,
>;

/// The front of seed 004's loop (module docs) on an `N`-joint arm with
/// `M` task rows.
#[derive(Copy, Clone, Debug)]
pub struct PidAdmittanceStage<T, const N: usize, const M: usize = 6> {
    chain: SerialChain<T, N>,
    tool: ToolPoint<T>,
    axes: TaskAxes<M>,
    fusion: ForceFusion<T, MAX_FORCE_SENSORS>,
    admittance: PidAdmittance<T, M>,
    fused: Wrench<T>,
    last: Option<SVector<T, N>>,
}

impl<T: Real, const N: usize, const M: usize> PidAdmittanceStage<T, N, M> {
    /// The tool `tool` on `chain`, the task rows `axes`, the sensors
    /// `fusion` (sensor `i` reads force site `i` of the readings), per task
    /// row the admittance gains `(B_a, D_a, M_a)` (m/(N s), m/(N s^2), m/N;
    /// rad for N m on an orientation row), the derivative filter `Tf` (s)
    /// and the sample time `ts` (s). `Err(Inconsistent("axes"))` for more
    /// task rows than joints, `OutOfRange("tool_link")`, and
    /// [`PidAdmittance::new`]'s.
    pub fn new(
        chain: SerialChain<T, N>,
        tool: ToolPoint<T>,
        axes: TaskAxes<M>,
        fusion: ForceFusion<T, MAX_FORCE_SENSORS>,
        gains: [AdmittanceGains<T>; M],
        derivative_filter: T,
        ts: T,
    ) -> Result<Self, Error> {
        if M > N {
            return Err(Error::Inconsistent("axes"));
        }
        if tool.link >= N {
            return Err(Error::OutOfRange("tool_link"));
        }
        if fusion.sensors().iter().any(|s| s.link >= N) {
            return Err(Error::OutOfRange("link"));
        }
        Ok(Self {
            chain,
            tool,
            axes,
            fusion,
            admittance: PidAdmittance::new(gains, derivative_filter, ts)?,
            fused: Wrench::zeros(),
            last: None,
        })
    }

    /// The fused wrench of the last tick `[f_0; tau_0]` (N, N m, base frame).
    pub fn fused(&self) -> Wrench<T> {
        self.fused
    }

    /// The admittance offsets `x_d` of the last tick (m, rad).
    pub fn offsets(&self) -> SVector<T, M> {
        self.admittance.position()
    }

    /// The fused wrench at `q` of the readings (module docs); zero if the
    /// chain cannot say.
    fn fuse(&self, q: &SVector<T, N>, meas: &ArmMeasurements<T, N>) -> Wrench<T> {
        let frames = self.chain.forward_kinematics(q);
        let mut local = [Wrench::zeros(); MAX_FORCE_SENSORS];
        for ((l, s), w) in local
            .iter_mut()
            .zip(self.fusion.sensors())
            .zip(meas.wrenches.iter())
        {
            if let Some(frame) = frames.get(s.link) {
                let r = (frame * s.placement).rotation.inverse();
                let f = r * w.fixed_rows::<3>(0);
                let m = r * w.fixed_rows::<3>(3);
                *l = Wrench::from([f.x, f.y, f.z, m.x, m.y, m.z]);
            }
        }
        self.fusion
            .fuse_at(&frames, &local)
            .unwrap_or_else(|_| Wrench::zeros())
    }

    /// `x^d`: the planned pose at `q_p` moved by the offsets (module docs).
    fn reference(&self, planned: &SVector<T, N>, offsets: &SVector<T, M>) -> Option<SVector<T, N>> {
        let pose = tool_pose(&self.chain, planned, &self.tool).ok()?;
        let mut full = SVector::<T, 6>::zeros();
        let flagged = full
            .iter_mut()
            .zip(self.axes.mask())
            .filter(|(_, m)| *m)
            .map(|(x, _)| x);
        for (x, &o) in flagged.zip(offsets.iter()) {
            *x = o;
        }
        let turn = UnitQuaternion::from_scaled_axis(full.fixed_rows::<3>(3).into_owned());
        let p = pose.translation.vector + full.fixed_rows::<3>(0);
        let r: Vector3<T> = (turn * pose.rotation).scaled_axis();
        let task = self
            .axes
            .select(&SVector::<T, 6>::from([p.x, p.y, p.z, r.x, r.y, r.z]));
        let mut out = SVector::<T, N>::zeros();
        for (o, &t) in out.iter_mut().zip(task.iter()) {
            *o = t;
        }
        Some(out)
    }
}

impl<T: Real, const N: usize, const M: usize> Stage<T, ArmMeasurements<T, N>>
    for PidAdmittanceStage<T, N, M>
{
    /// The planned joint target; its position `q_p` is used (module docs).
    type In = JointTarget<T, N>;
    /// The task-space reference `x^d` of [`TaskPidStage`].
    type Out = SVector<T, N>;

    fn step(&mut self, planned: JointTarget<T, N>, meas: &ArmMeasurements<T, N>) -> SVector<T, N> {
        self.fused = self.fuse(&meas.angles(), meas);
        let offsets = self.admittance.step(&self.axes.select(&self.fused));
        let x = self
            .reference(&planned.position, &offsets)
            .or(self.last)
            .unwrap_or_else(SVector::zeros);
        self.last = Some(x);
        x
    }

    fn reset(&mut self) {
        self.admittance.reset();
        self.fused = Wrench::zeros();
        self.last = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::Measurements;
    use crate::presets::seed004::{seed004_arm, seed004_fusion};
    use crate::task::fusion::SensorMount;
    use nalgebra::{Isometry3, Point3};

    fn readings(q: &SVector<f64, 7>, wrenches: [Wrench<f64>; 3]) -> ArmMeasurements<f64, 7> {
        let mut joints = [Measurements::zero(); 7];
        for (m, &a) in joints.iter_mut().zip(q.iter()) {
            m.angle = a;
        }
        ArmMeasurements { joints, wrenches }
    }

    fn gains(b: f64, d: f64) -> [AdmittanceGains<f64>; 6] {
        [AdmittanceGains {
            proportional: b,
            integral: d,
            derivative: 0.0,
        }; 6]
    }

    /// A constant push at the handle moves the position reference by eq.
    /// (15) integrated: `x_d,k = sum_j Ts (B_a f + D_a Ts j f)` (forward-
    /// Euler integral, backward-Euler position), the orientation not at
    /// all; the cuffs' forces add with their weights; the augmented row is 0.
    #[test]
    fn a_push_moves_the_reference_by_the_integrated_admittance() {
        let arm = seed004_arm::<f64>().unwrap();
        let ts = 1e-3;
        let (b, d) = (0.004, 0.01);
        let tool = ToolPoint {
            link: 6,
            point: arm.sites()[0].unwrap().point,
        };
        let axes = TaskAxes::new([true; 6]).unwrap();
        let fusion = seed004_fusion(arm.sites(), [1.0, 0.5, 0.5], [1.0, 0.0, 0.0]).unwrap();
        let mut stage =
            PidAdmittanceStage::new(*arm.chain(), tool, axes, fusion, gains(b, d), 0.0, ts)
                .unwrap();
        let q = SVector::<f64, 7>::from([0.4, 0.3, 0.1, 1.2, 0.2, 0.1, 0.05]);
        let planned = JointTarget {
            position: q,
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        };
        let push = Vector3::new(3.0, -2.0, 1.0);
        let cuff = Vector3::new(0.0, 4.0, 0.0);
        let w = |f: Vector3<f64>| Wrench::from([f.x, f.y, f.z, 0.0, 0.0, 0.0]);
        let meas = readings(&q, [w(push), w(cuff), w(-cuff)]);
        let start = tool_pose(arm.chain(), &q, &tool).unwrap();
        let fused = push + cuff * 0.5 - cuff * 0.5;
        let mut x = SVector::<f64, 7>::zeros();
        let mut expected = 0.0;
        for k in 0..200 {
            x = stage.step(planned, &meas);
            // eq. (15): PID output B f + D I, I = sum of Ts f before now
            expected += ts * (b + d * ts * k as f64);
        }
        let p = start.translation.vector + fused * expected;
        for i in 0..3 {
            assert!((x[i] - p[i]).abs() < 1e-12, "{x} vs {p}");
        }
        let r = start.rotation.scaled_axis();
        for i in 0..3 {
            assert!((x[3 + i] - r[i]).abs() < 1e-12, "{x} vs {r}");
        }
        assert_eq!(x[6], 0.0);
        assert!((stage.fused().fixed_rows::<3>(0) - fused).norm() < 1e-12);
        stage.reset();
        assert_eq!(stage.offsets(), SVector::<f64, 6>::zeros());
    }

    /// The sensors' readings are rotated into their frames and back: a
    /// moment at a sensor off the base and transferred gives `p x F`.
    #[test]
    fn a_transferred_sensor_adds_its_lever_arm() {
        let arm = seed004_arm::<f64>().unwrap();
        let sites = arm.sites();
        let mount = |i: usize, transfer: bool, v: f64| {
            let s = sites[i].unwrap();
            SensorMount {
                link: s.link,
                placement: Isometry3::translation(s.point.x, s.point.y, s.point.z),
                force_weight: 1.0,
                moment_weight: v,
                transfer,
            }
        };
        let fusion = ForceFusion::new([
            mount(0, false, 0.0),
            mount(1, true, 1.0),
            mount(2, false, 0.0),
        ])
        .unwrap();
        let tool = ToolPoint {
            link: 6,
            point: sites[0].unwrap().point,
        };
        let mut stage = PidAdmittanceStage::new(
            *arm.chain(),
            tool,
            TaskAxes::new([true; 6]).unwrap(),
            fusion,
            gains(0.0, 0.0),
            0.0,
            1e-3,
        )
        .unwrap();
        let q = SVector::<f64, 7>::from([0.7, 0.4, -0.3, 1.0, 0.3, -0.2, 0.1]);
        let f = Vector3::new(1.0, 2.0, -3.0);
        let zero = Wrench::zeros();
        let meas = readings(
            &q,
            [zero, Wrench::from([f.x, f.y, f.z, 0.5, 0.0, 0.0]), zero],
        );
        let s = sites[1].unwrap();
        let p = (arm.chain().forward_kinematics(&q)[s.link] * Point3::from(s.point)).coords;
        let planned = JointTarget {
            position: q,
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        };
        stage.step(planned, &meas);
        let tau = stage.fused().fixed_rows::<3>(3).into_owned();
        let expected = p.cross(&f) + Vector3::new(0.5, 0.0, 0.0);
        assert!((tau - expected).norm() < 1e-12, "{tau} vs {expected}");
    }
}
