// Seed 004's task-space blocks (Yu, Rosen, Li, *PID admittance control for
// an upper limb exoskeleton*) on a 7-joint chain, for the task benches
// (`benches/task.rs`) and the instruction counter
// (`crates/pam-core/examples/tick_calls.rs`): the task-space PID tick
// (section IV, eq. 17-19, 25; eq. 3-4: the tool's six rows and one
// augmented row, gravity compensation, behind the safety gate) and the
// admittance tick (section III: three 6-axis sensors fused into one wrench,
// then six PID admittance axes, eq. 14-15). The chain is seed 003's 7-axis
// arm, as the firmware's `task_chain()` until seed 004's EXO-UL7 replaces
// it. The recording: the loop on a stand-in plant `q' = (tau - g(q)) / d`
// from rest at a pose, a 2 cm step along x, the three sensors reading slow
// sinusoids, recorded by the `Logging` adapter. Spliced in with `include!`
// as a module: the including module includes `logging.rs` and `use task7::*`.

// Host-side set-up: an index out of range is a bug here, and a panic the right answer.
#[allow(clippy::indexing_slicing, clippy::expect_used)]
mod task7 {
    use super::{replay_limits, Logging};
    use nalgebra::{Isometry3, SVector, Vector3};
    use pam_core::control::joint::ToolPoint;
    use pam_core::control::pid::{DerivativeOn, PidConfig};
    use pam_core::dynamics::SerialChain;
    use pam_core::pipeline::{
        ArmCommand, ArmLimits, ArmMeasurements, ControlLoop, Loop, Measurements, Readings, Wrench,
        MAX_FORCE_SENSORS,
    };
    use pam_core::presets::seed003::{seed003_chain, SEED003_TOOL};
    use pam_core::task::fusion::{ForceFusion, SensorMount};
    use pam_core::task::kinematics::{tool_pose, TaskAxes};
    use pam_core::task::pid_admittance::{IdealPid, PidAdmittance};
    use pam_core::task::pid_stage::TaskPidStage;
    use pam_core::Real;

    /// Sample time (s): 1 ms.
    pub(super) const TASK7_TS: f64 = 0.001;
    /// The start pose (deg), away from the stretched singular one.
    const POSE_DEG: [f64; 7] = [20.0, 40.0, -30.0, 60.0, 20.0, -40.0, 10.0];
    /// The stand-in plant's damping (N m s/rad).
    const DAMPING: f64 = 1.0;

    pub(super) type Task7Loop<T> = ControlLoop<T, TaskPidStage<T, 7>, ArmMeasurements<T, 7>>;
    pub(super) type Task7Inputs<T> = Vec<(SVector<T, 7>, ArmMeasurements<T, 7>)>;

    fn tool<T: Real>() -> ToolPoint<T> {
        ToolPoint {
            link: 6,
            point: Vector3::from(SEED003_TOOL).map(T::lit),
        }
    }

    /// The task-space PID with gravity compensation, the gate's replay
    /// limits: rows x, y, z (K_p 400 N/m, K_i 200 N/(m s), K_d 0.5 N s/m),
    /// the rotations (50, 25, 0.05 per rad), the augmented row (5, 0, 0;
    /// `b` on joint 3, 0.1), torques within 50 N m.
    pub(super) fn task7_loop<T: Real>() -> Task7Loop<T> {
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
        let mut b = SVector::<T, 7>::zeros();
        b[2] = T::lit(0.1);
        let axes = TaskAxes::new([true; 6]).expect("six rows");
        let stage = TaskPidStage::new(
            seed003_chain().expect("the chain"),
            tool(),
            axes,
            &[b],
            pid,
            true,
        )
        .and_then(|s| s.with_torque_limits(SVector::from_element(T::lit(50.0))))
        .expect("the stage is valid");
        ControlLoop::new(stage, T::lit(TASK7_TS), ArmCommand::uniform(T::zero()))
            .and_then(|l| {
                l.with_measurement_limits(ArmLimits {
                    joint: replay_limits(),
                    ..ArmMeasurements::<T, 7>::plausible_limits()
                })
            })
            .expect("the loop is valid")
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

    /// `ticks` ticks of the loop on the stand-in plant (module docs): the
    /// reference and readings of each.
    pub(super) fn task7_inputs<T: Real>(ticks: usize) -> Task7Inputs<T> {
        let chain = seed003_chain::<T>().expect("the chain");
        let mut q = SVector::<T, 7>::from_iterator(POSE_DEG.iter().map(|d| T::lit(d.to_radians())));
        let pose = tool_pose(&chain, &q, &tool()).expect("the tool");
        let (p, r) = (pose.translation.vector, pose.rotation.scaled_axis());
        let reference = SVector::from([p.x + T::lit(0.02), p.y, p.z, r.x, r.y, r.z, T::zero()]);
        let mut control = task7_loop::<T>();
        let mut logging = Logging::new(&mut control, ticks);
        for k in 0..ticks {
            let out = logging.tick(reference, &readings(&q, k));
            q += (out.motor_torque - chain.gravity_torques(&q)) * T::lit(TASK7_TS / DAMPING);
        }
        let log = logging.log;
        assert!(
            control.fault().is_none() && !control.stages().holding(),
            "the recording run held or faulted"
        );
        log
    }

    /// Seed 004's admittance front end: the three sensors (upper arm,
    /// forearm, hand: links 3, 5, 7) fused into one base-frame wrench at the
    /// measured angles (the arm sensors' moments carried to the base
    /// origin, the hand's kept; every weight 1), then one PID admittance
    /// per axis (eq. 14-15; `K_c` 0.002 m/(N s), `T_i` 0.5 s, `T_d` 0.05 s,
    /// a 10 ms derivative filter).
    #[derive(Copy, Clone)]
    pub(super) struct Admittance7<T: Real> {
        chain: SerialChain<T, 7>,
        fusion: ForceFusion<T, 3>,
        filter: PidAdmittance<T, 6>,
    }

    impl<T: Real> Admittance7<T> {
        pub(super) fn new() -> Self {
            let mount = |link: usize, z: f64, transfer: bool| SensorMount {
                link,
                placement: Isometry3::translation(T::zero(), T::zero(), T::lit(z)),
                force_weight: T::one(),
                moment_weight: T::one(),
                transfer,
            };
            let gains = IdealPid {
                kc: T::lit(0.002),
                ti: T::lit(0.5),
                td: T::lit(0.05),
            }
            .admittance()
            .expect("the gains are valid");
            Self {
                chain: seed003_chain().expect("the chain"),
                fusion: ForceFusion::new([
                    mount(2, 0.08, true),
                    mount(4, 0.08, true),
                    mount(6, 0.07, false),
                ])
                .expect("the mounts are valid"),
                filter: PidAdmittance::new([gains; 6], T::lit(0.01), T::lit(TASK7_TS))
                    .expect("the filter is valid"),
            }
        }

        /// One tick: the fused wrench, then the admittance's reference
        /// offsets (m, rad).
        pub(super) fn tick(&mut self, meas: &ArmMeasurements<T, 7>) -> SVector<T, 6> {
            let wrench = self
                .fusion
                .fuse(&self.chain, &meas.angles(), &meas.wrenches)
                .expect("every link exists");
            self.filter.step(&wrench)
        }
    }
}
use task7::*;
