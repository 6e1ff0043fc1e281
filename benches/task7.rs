// Seed 004's task-space blocks (Yu, Rosen, Li, *PID admittance control for
// an upper limb exoskeleton*) on its EXO-UL7 (`presets::seed004`: the
// chain with the wearer's arm, the tool its handle, force site 0), for the
// task benches (`benches/task.rs`) and the instruction counter
// (`crates/pam-core/examples/tick_calls.rs`): the task-space PID tick
// (section IV, eq. 17-19, 25; eq. 3-4: the handle's six rows and one
// augmented row, gravity compensation, behind the safety gate), the front
// end's tick (section III: `PidAdmittanceStage`, the three 6-axis sensors
// fused by `seed004_fusion`, six PID admittance rows, eq. 14-15, and the
// reference they move) and one tick of the whole `PidAdmittanceLoop`
// (front and task PID behind the gate). The chain, handle, null vector `b`
// and sample time are the preset's, as in the firmware's `task_chain()`.
// The recordings: each loop on a stand-in plant `q' = (tau - g(q)) / d`
// from rest at a pose, the three sensors reading slow sinusoids, recorded
// by the `Logging` adapter; the task PID toward a 2 cm step along x, the
// admittance loop from its planned pose held still (the sensors' forces
// move its reference). Spliced in with `include!` as a module: the
// including module includes `logging.rs` and `use task7::*`.

// Host-side set-up: an index out of range is a bug here, and a panic the right answer.
#[allow(clippy::indexing_slicing, clippy::expect_used)]
mod task7 {
    use super::{replay_limits, Logging};
    use nalgebra::SVector;
    use pam_core::control::joint::ToolPoint;
    use pam_core::control::pid::{DerivativeOn, PidConfig};
    use pam_core::pipeline::{
        ArmCommand, ArmLimits, ArmMeasurements, Chain, ControlLoop, Loop, Measurements, Readings,
        Stage, Wrench, MAX_FORCE_SENSORS,
    };
    use pam_core::plant::arm::Arm;
    use pam_core::presets::seed004::{
        seed004_arm, seed004_fusion, seed004_human, SEED004_NULL_VECTOR, SEED004_SAMPLE_TIME,
        SEED004_TORQUE_LIMIT,
    };
    use pam_core::sim::setpoint::JointTarget;
    use pam_core::task::kinematics::{tool_pose, TaskAxes};
    use pam_core::task::pid_admittance::PidTuning;
    use pam_core::task::pid_admittance_stage::{PidAdmittanceLoop, PidAdmittanceStage};
    use pam_core::task::pid_stage::TaskPidStage;
    use pam_core::Real;

    /// Sample time (s): the preset's, 1 ms.
    pub(super) const TASK7_TS: f64 = SEED004_SAMPLE_TIME;
    /// The start pose (deg): shoulder flexed 30, abducted 20, rotated 10,
    /// the elbow at 90, the wrist 20, -20, 10; inside a human arm's ranges,
    /// away from the straight elbow's singularity.
    const POSE_DEG: [f64; 7] = [30.0, 20.0, 10.0, 90.0, 20.0, -20.0, 10.0];
    /// The stand-in plant's damping (N m s/rad).
    const DAMPING: f64 = 1.0;

    pub(super) type Task7Loop<T> = ControlLoop<T, TaskPidStage<T, 7>, ArmMeasurements<T, 7>>;
    pub(super) type Task7Inputs<T> = Vec<(SVector<T, 7>, ArmMeasurements<T, 7>)>;
    pub(super) type Admittance7Inputs<T> = Vec<(JointTarget<T, 7>, ArmMeasurements<T, 7>)>;

    fn arm<T: Real>() -> Arm<T, 7> {
        seed004_arm().expect("the EXO-UL7")
    }

    /// The handle: the arm's force site 0 (link 7).
    fn handle<T: Real>(arm: &Arm<T, 7>) -> ToolPoint<T> {
        let site = arm.sites()[0].expect("site 0, the handle");
        ToolPoint {
            link: site.link,
            point: site.point,
        }
    }

    /// The task-space PID with gravity compensation: rows x, y, z (K_p 400
    /// N/m, K_i 200 N/(m s), K_d 0.5 N s/m), the rotations (50, 25, 0.05
    /// per rad), the augmented row (5, 0, 0; the preset's `b`, J3), torques
    /// within the EXO-UL7's motor limits.
    fn task7_stage<T: Real>() -> TaskPidStage<T, 7> {
        let pid = core::array::from_fn(|k| {
            let (kp, kd) = match k {
                0..=2 => (400.0, 0.5),
                3..=5 => (50.0, 0.05),
                _ => (5.0, 0.0),
            };
            let ki = if k < 6 { kp / 2.0 } else { 0.0 };
            PidConfig::builder(T::lit(TASK7_TS))
                .gains(T::lit(kp), T::lit(ki), T::lit(kd))
                .derivative_on(DerivativeOn::Measurement)
                .build()
                .expect("the gains are valid")
        });
        let arm = arm::<T>();
        let b = SVector::from(SEED004_NULL_VECTOR.map(T::lit));
        let axes = TaskAxes::new([true; 6]).expect("six rows");
        TaskPidStage::new(*arm.chain(), handle(&arm), axes, &[b], pid, true)
            .and_then(|s| s.with_torque_limits(SVector::from(SEED004_TORQUE_LIMIT.map(T::lit))))
            .expect("the stage is valid")
    }

    /// `stages` behind the gate with the replay limits; safe command zero torque.
    fn gated<T: Real, S>(stages: S) -> ControlLoop<T, S, ArmMeasurements<T, 7>>
    where
        S: Stage<T, ArmMeasurements<T, 7>, Out = ArmCommand<T, 7>>,
    {
        ControlLoop::new(stages, T::lit(TASK7_TS), ArmCommand::uniform(T::zero()))
            .and_then(|l| {
                l.with_measurement_limits(ArmLimits {
                    joint: replay_limits(),
                    ..ArmMeasurements::<T, 7>::plausible_limits()
                })
            })
            .expect("the loop is valid")
    }

    /// The task-space PID loop (`task7_stage` behind the gate).
    pub(super) fn task7_loop<T: Real>() -> Task7Loop<T> {
        gated(task7_stage())
    }

    /// Seed 004's front end: the three sensors of `seed004_fusion` (handle,
    /// upper-arm and forearm cuffs; force weights 1, 1, 1, moment weights 1,
    /// 0, 0, the preset's choice), one PID admittance per task row tuned by
    /// eq. (16) on the preset's human (`seed004_human`), a 10 ms derivative
    /// filter.
    pub(super) fn admittance7_stage<T: Real>() -> PidAdmittanceStage<T, 7> {
        let arm = arm::<T>();
        let one = T::one;
        let fusion = seed004_fusion(arm.sites(), [one(); 3], [one(), T::zero(), T::zero()])
            .expect("the fusion is valid");
        let gains = PidTuning::Seed004(seed004_human())
            .gains()
            .and_then(|g| g.admittance())
            .expect("eq. (16) gives valid gains");
        let axes = TaskAxes::new([true; 6]).expect("six rows");
        PidAdmittanceStage::new(
            *arm.chain(),
            handle(&arm),
            axes,
            fusion,
            [gains; 6],
            T::lit(0.01),
            T::lit(TASK7_TS),
        )
        .expect("the front is valid")
    }

    /// Seed 004's whole loop: the front end and the task-space PID behind the gate.
    pub(super) fn admittance7_loop<T: Real>() -> PidAdmittanceLoop<T, 7> {
        gated(Chain::new(admittance7_stage(), task7_stage()))
    }

    /// The readings at `q` at tick `k`: the three sensors' sinusoids
    /// (about 5 N and 0.5 N m, 0.5..2 Hz, a phase per component).
    fn readings<T: Real>(q: &SVector<T, 7>, k: usize) -> ArmMeasurements<T, 7> {
        let mut joints = [Measurements::zero(); 7];
        for (m, &a) in joints.iter_mut().zip(q.iter()) {
            m.angle = a;
        }
        let t = k as f64 * TASK7_TS;
        let mut wrenches = [Wrench::zeros(); MAX_FORCE_SENSORS];
        for (s, w) in wrenches.iter_mut().enumerate() {
            for (c, x) in w.iter_mut().enumerate() {
                let amplitude = if c < 3 { 5.0 } else { 0.5 };
                let hz = 0.5 + 0.25 * (s + c) as f64;
                *x = T::lit(amplitude * (std::f64::consts::TAU * hz * t + c as f64).sin());
            }
        }
        ArmMeasurements { joints, wrenches }
    }

    fn start<T: Real>() -> SVector<T, 7> {
        SVector::from(POSE_DEG.map(|d| T::lit(d.to_radians())))
    }

    /// `ticks` ticks of `control` toward `setpoint` on the stand-in plant
    /// from rest at the start pose (module docs): the set-point and
    /// readings of each.
    fn record<T: Real, L>(
        control: &mut L,
        setpoint: L::Setpoint,
        ticks: usize,
    ) -> Vec<(L::Setpoint, ArmMeasurements<T, 7>)>
    where
        L: Loop<T, Measurements = ArmMeasurements<T, 7>, Command = ArmCommand<T, 7>>,
        L::Setpoint: Copy,
    {
        let chain = *arm::<T>().chain();
        let mut q = start::<T>();
        let mut logging = Logging::new(control, ticks);
        for k in 0..ticks {
            let out = logging.tick(setpoint, &readings(&q, k));
            q += (out.motor_torque - chain.gravity_torques(&q)) * T::lit(TASK7_TS / DAMPING);
        }
        logging.log
    }

    /// The task-space PID's recording: a 2 cm step along x from the
    /// handle's start pose.
    pub(super) fn task7_inputs<T: Real>(ticks: usize) -> Task7Inputs<T> {
        let arm = arm::<T>();
        let pose = tool_pose(arm.chain(), &start(), &handle(&arm)).expect("the handle");
        let (p, r) = (pose.translation.vector, pose.rotation.scaled_axis());
        let reference = SVector::from([p.x + T::lit(0.02), p.y, p.z, r.x, r.y, r.z, T::zero()]);
        let mut control = task7_loop::<T>();
        let log = record(&mut control, reference, ticks);
        assert!(
            control.fault().is_none() && !control.stages().holding(),
            "the task PID's recording run held or faulted"
        );
        log
    }

    /// The admittance loop's recording: the planned pose held at the start,
    /// the sensors' forces moving the reference.
    pub(super) fn admittance7_inputs<T: Real>(ticks: usize) -> Admittance7Inputs<T> {
        let planned = JointTarget {
            position: start(),
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        };
        let mut control = admittance7_loop::<T>();
        let log = record(&mut control, planned, ticks);
        assert!(
            control.fault().is_none() && !control.stages().second().holding(),
            "the admittance loop's recording run held or faulted"
        );
        log
    }
}
use task7::*;
