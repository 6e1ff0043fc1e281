//! Seed 003: Kastner, Gattringer, Bremer & Naderer, *Modeling and control
//! of a seven axes hybrid electric/pneumatic robot arm* (PAMM 2011). The
//! paper fixes the structure: seven revolute joints, 1, 2, 4, 6 and 7
//! driven by antagonistic muscle pairs, 3 and 5 by brushless DC motors,
//! 17-bit absolute encoders, a 0.5 ms sample time. It gives no dimensions,
//! masses, muscles or gains; every number below is our choice, with its
//! reason in `docs/arm.md`. The chain's numbers are those of the shipped
//! `python/pam/models/seed003_7axis.urdf` (a test checks that they agree).

use crate::control::joint::{JointSpaceConfig, ScalingReference, VELOCITY_FILTER_HZ};
use crate::control::pressure::FlatnessConfig;
use crate::dynamics::{JointKind, JointSpec, LinkInertia, SerialChain};
use crate::error::Error;
use crate::estimate::estimator::DifferentiatorConfig;
use crate::estimate::observer::ObserverConfig;
use crate::pipeline::MAX_FORCE_SENSORS;
use crate::plant::actuator::{MotorJoint, MotorJointConfig, MuscleJoint, MuscleJointConfig};
use crate::plant::arm::{Arm, ArmJoint, ArmMuscle, ForceSite, JointActuator};
use crate::plant::hysteresis::MaxwellSlipConfig;
use crate::plant::muscle::Dmsp20;
use crate::plant::pneumatics::{Pneumatics, ValveConfig};
use crate::plant::rig::PulleyGeometry;
use crate::plant::stops::LimitStops;
use crate::real::Real;
use crate::sim::sensors::ArmSensorConfig;
use nalgebra::{Isometry3, Matrix3, SVector, Translation3, UnitQuaternion, Vector3};

/// Joints of the seed 003 arm.
pub const SEED003_JOINTS: usize = 7;

/// Seed 003's sample time on its PLC (s): 0.5 ms.
pub const SEED003_SAMPLE_TIME: f64 = 0.5e-3;

/// Seed 003's absolute encoders: 17 bit.
pub const SEED003_ENCODER_BITS: u32 = 17;

/// The chain, z up, stretched upwards at `q = 0` (an anthropomorphic arm:
/// shoulder 1-2-3, elbow 4, wrist 5-6-7). Per joint: placement translation
/// from the parent frame (m), axis, link mass (kg), centre of mass (m, link
/// frame), inertia about it `(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)` (kg m^2).
#[allow(clippy::type_complexity)]
pub const SEED003_CHAIN: [([f64; 3], [f64; 3], f64, [f64; 3], [f64; 6]); SEED003_JOINTS] = [
    (
        [0.0, 0.0, 0.12],
        [0.0, 0.0, 1.0],
        2.0,
        [0.004, -0.003, 0.045],
        [0.0042, 0.0042, 0.0036, 0.00010, -0.00015, 0.00008],
    ),
    (
        [0.0, 0.0, 0.08],
        [0.0, 1.0, 0.0],
        1.2,
        [0.003, 0.010, 0.060],
        [0.0033, 0.0033, 0.0015, 0.00005, 0.00008, -0.00012],
    ),
    (
        [0.0, 0.0, 0.16],
        [0.0, 0.0, 1.0],
        1.9,
        [0.006, -0.004, 0.100],
        [0.0073, 0.0073, 0.0019, 0.00012, -0.00020, 0.00009],
    ),
    (
        [0.0, 0.0, 0.20],
        [0.0, 1.0, 0.0],
        1.3,
        [0.004, 0.005, 0.110],
        [0.0033, 0.0033, 0.0010, 0.00006, 0.00010, -0.00007],
    ),
    (
        [0.0, 0.0, 0.16],
        [0.0, 0.0, 1.0],
        0.9,
        [-0.003, 0.004, 0.080],
        [0.0022, 0.0022, 0.00055, 0.00004, -0.00006, 0.00005],
    ),
    (
        [0.0, 0.0, 0.16],
        [0.0, 1.0, 0.0],
        0.6,
        [0.002, -0.006, 0.030],
        [0.00043, 0.00043, 0.00037, 0.00002, 0.00001, -0.00002],
    ),
    (
        [0.0, 0.0, 0.07],
        [0.0, 0.0, 1.0],
        0.4,
        [0.000, 0.005, 0.035],
        [0.00032, 0.00032, 0.00032, 0.00001, -0.00001, 0.00002],
    ),
];

/// The tool point on link 7 (m): the centre of the flange, 0.07 m out.
pub const SEED003_TOOL: [f64; 3] = [0.0, 0.0, 0.07];

/// What drives each joint: a muscle pair with `(rest length L0 (m), lever
/// radius r (m))`, or a motor with its torque limit (N m). Both muscles of
/// a pair have contraction 0.10 at `q = 0`, so a joint's travel is
/// `|q| <= 0.1 L0 / r` (the DMSP-20 force fit holds for 0..0.2).
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Seed003Drive {
    /// A muscle pair `(L0, r)`.
    Muscle(f64, f64),
    /// A motor's torque limit.
    Motor(f64),
}

/// Joints 1, 2, 4, 6, 7 muscles; 3 and 5 motors (seed 003 Fig. 1). The
/// shoulder pitch (2) carries up to 24 N m of gravity: 400 mm muscles on a
/// 50 mm lever (about 35 N m at 6 bar); the wrist joints need little:
/// 150 mm muscles on 20 mm.
pub const SEED003_DRIVES: [Seed003Drive; SEED003_JOINTS] = [
    Seed003Drive::Muscle(0.20, 0.030),
    Seed003Drive::Muscle(0.40, 0.050),
    Seed003Drive::Motor(20.0),
    Seed003Drive::Muscle(0.30, 0.035),
    Seed003Drive::Motor(10.0),
    Seed003Drive::Muscle(0.15, 0.020),
    Seed003Drive::Muscle(0.15, 0.020),
];

/// Bearing friction per joint (N m s/rad): seed 000's pivot value, 0.5,
/// at the shoulder and elbow, a tenth of it at the wrist.
pub const SEED003_FRICTION: [f64; SEED003_JOINTS] = [0.5, 0.5, 0.0, 0.5, 0.0, 0.05, 0.05];

/// The motors' travel (rad): +/- 170 deg.
const MOTOR_TRAVEL: f64 = 2.967_06;

/// Stops: 2000 N m/rad, 20 N m s/rad.
const STOP_STIFFNESS: f64 = 2000.0;
const STOP_DAMPING: f64 = 20.0;

/// The inertia tensor from `(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)`.
fn inertia_tensor<T: Real>(i: &[f64; 6]) -> Matrix3<T> {
    let [xx, yy, zz, xy, xz, yz] = *i;
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz).map(T::lit)
}

/// The seed 003 chain under gravity `(0, 0, -9.81)` m/s^2.
pub fn seed003_chain<T: Real>() -> Result<SerialChain<T, SEED003_JOINTS>, Error> {
    let joints = SEED003_CHAIN.map(|(xyz, axis, mass, com, inertia)| JointSpec {
        kind: JointKind::Revolute,
        axis: Vector3::from(axis).map(T::lit),
        placement: Isometry3::from_parts(
            Translation3::from(Vector3::from(xyz).map(T::lit)),
            UnitQuaternion::identity(),
        ),
        link: LinkInertia {
            mass: T::lit(mass),
            com: Vector3::from(com).map(T::lit),
            inertia: inertia_tensor(&inertia),
        },
    });
    SerialChain::new(joints, Vector3::new(T::zero(), T::zero(), T::lit(-9.81)))
}

/// A muscle pair of `L0` and `r`: DMSP-20 muscles (the force fit of seed
/// 000), both at contraction 0.10 at `q = 0`, the MPYE valves and air of
/// the seed 000 rig, seed 000's Maxwell-slip hysteresis (seed 003 Fig. 2
/// shows a hysteresis loop on every muscle model).
pub fn seed003_muscle<T: Real>(rest_length: f64, lever_radius: f64) -> Result<ArmMuscle<T>, Error> {
    MuscleJoint::new(
        MuscleJointConfig {
            muscle: Dmsp20::new(T::lit(rest_length))?,
            geometry: PulleyGeometry::new(
                T::lit(lever_radius),
                T::lit(rest_length),
                T::zero(),
                T::lit(0.10),
            )?,
            pneumatics: Pneumatics::standard(),
            valve: ValveConfig::mpye_5_1_8_hf()?,
            hysteresis: Some(MaxwellSlipConfig::seed000()),
        },
        T::zero(),
    )
}

/// A motor joint: 1 ms torque loop, its limit, 0.2 N m s/rad viscous and
/// 0.2 N m Coulomb gear friction reversing over 0.01 rad/s.
pub fn seed003_motor<T: Real>(torque_limit: f64) -> Result<MotorJoint<T>, Error> {
    MotorJoint::new(MotorJointConfig {
        time_constant: T::lit(1e-3),
        torque_limit: T::lit(torque_limit),
        viscous_friction: T::lit(0.2),
        coulomb_friction: T::lit(0.2),
        friction_velocity: T::lit(0.01),
    })
}

/// The seed 003 arm: [`seed003_chain`] with [`SEED003_DRIVES`], stops at
/// the ends of each joint's travel, and a force/torque sensor at the tool
/// (site 0).
pub fn seed003_arm<T: Real>() -> Result<Arm<T, SEED003_JOINTS>, Error> {
    let mut joints = [ArmJoint::blank(); SEED003_JOINTS];
    for ((j, drive), friction) in joints.iter_mut().zip(SEED003_DRIVES).zip(SEED003_FRICTION) {
        let (actuator, travel) = match drive {
            Seed003Drive::Muscle(l0, r) => {
                (JointActuator::Muscle(seed003_muscle(l0, r)?), 0.1 * l0 / r)
            }
            Seed003Drive::Motor(limit) => {
                (JointActuator::Motor(seed003_motor(limit)?), MOTOR_TRAVEL)
            }
        };
        *j = ArmJoint {
            actuator,
            friction: T::lit(friction),
            limits: LimitStops {
                min: T::lit(-travel),
                max: T::lit(travel),
                stiffness: T::lit(STOP_STIFFNESS),
                damping: T::lit(STOP_DAMPING),
            },
        };
    }
    let mut sites = [None; MAX_FORCE_SENSORS];
    if let Some(tool) = sites.first_mut() {
        *tool = Some(ForceSite {
            link: SEED003_JOINTS - 1,
            point: Vector3::from(SEED003_TOOL).map(T::lit),
        });
    }
    Arm::new(seed003_chain()?, joints, sites)
}

/// Seed 003's single-joint test rig (section 2), `J q'' - m g s cos(q -
/// q0) + d q' = Q`: an arm on a horizontal axis (`y`), horizontal at `q =
/// q0 = 0`, driven by the shoulder's muscle pair (400 mm on 50 mm, so
/// +/- 45.8 deg of travel). The paper gives no numbers ("basically the same
/// parameter set" as the arm's rotating subsystem); ours: `m = 3 kg` at
/// `s = 0.25 m`, `J = 0.2 kg m^2` about the axis, `d = 0.5 N m s/rad` (the
/// shoulder's), and a force sensor site at the arm's end (0.5 m).
pub struct Seed003Rig;

impl Seed003Rig {
    /// Mass `m` (kg).
    pub const MASS: f64 = 3.0;
    /// Centre of gravity `s` (m from the axis).
    pub const CENTRE: f64 = 0.25;
    /// Moment of inertia `J` about the axis (kg m^2).
    pub const INERTIA: f64 = 0.2;
    /// Viscous friction `d` (N m s/rad).
    pub const FRICTION: f64 = 0.5;
    /// The arm's end, where the force site sits (m along the arm).
    pub const LENGTH: f64 = 0.5;
    /// The muscle pair: rest length (m) and lever radius (m).
    pub const DRIVE: (f64, f64) = (0.4, 0.05);
}

/// The rig's chain: one revolute joint about `y`, gravity `(0, 0, -9.81)`,
/// so the gravity torque is `+m g s cos(q)`.
pub fn seed003_rig_chain<T: Real>() -> Result<SerialChain<T, 1>, Error> {
    let (m, s) = (Seed003Rig::MASS, Seed003Rig::CENTRE);
    // the inertia about the centre of gravity that gives J about the axis
    let about_com = Seed003Rig::INERTIA - m * s * s;
    SerialChain::new(
        [JointSpec {
            kind: JointKind::Revolute,
            axis: Vector3::y(),
            placement: Isometry3::identity(),
            link: LinkInertia {
                mass: T::lit(m),
                com: Vector3::new(T::lit(s), T::zero(), T::zero()),
                inertia: inertia_tensor(&[0.002, about_com, about_com, 0.0, 0.0, 0.0]),
            },
        }],
        Vector3::new(T::zero(), T::zero(), T::lit(-9.81)),
    )
}

/// The rig as an [`Arm`]: [`seed003_rig_chain`], the muscle pair
/// ([`seed003_muscle`], with hysteresis), stops at the ends of its travel,
/// the force site at the arm's end (site 0).
pub fn seed003_rig<T: Real>() -> Result<Arm<T, 1>, Error> {
    let (l0, r) = Seed003Rig::DRIVE;
    let travel = 0.1 * l0 / r;
    let joint = ArmJoint {
        actuator: JointActuator::Muscle(seed003_muscle(l0, r)?),
        friction: T::lit(Seed003Rig::FRICTION),
        limits: LimitStops {
            min: T::lit(-travel),
            max: T::lit(travel),
            stiffness: T::lit(STOP_STIFFNESS),
            damping: T::lit(STOP_DAMPING),
        },
    };
    let mut sites = [None; MAX_FORCE_SENSORS];
    if let Some(end) = sites.first_mut() {
        *end = Some(ForceSite {
            link: 0,
            point: Vector3::new(T::lit(Seed003Rig::LENGTH), T::zero(), T::zero()),
        });
    }
    Arm::new(seed003_rig_chain()?, [joint], sites)
}

/// Seed 003's sensors: 17-bit encoders, 2 mbar pressure noise (as seed
/// 000's), 0.1 N (N m) force/torque noise, seed 1.
pub fn seed003_sensors<T: Real>() -> ArmSensorConfig<T, SEED003_JOINTS> {
    ArmSensorConfig::encoders(SEED003_ENCODER_BITS, T::lit(200.0), T::lit(0.1), 1)
}

/// The seed 000 gains scaled to each joint are halved ([`seed003_control`]):
/// at the full scaled gains joints 2, 4 and 6 limit-cycle at about 5 Hz
/// while holding a pose (the rig itself limit-cycles below 1.5 kg with
/// them, README status).
pub const SEED003_GAIN_FACTOR: f64 = 0.5;

/// Decentralised cascade control of the seed 003 arm at 0.5 ms, with the
/// seed 000 gains scaled to each joint at the pose `pose` (rad) by
/// [`JointSpaceConfig::scaled`], times [`SEED003_GAIN_FACTOR`]; the
/// reference is the seed 000 rig with its 3 kg tip (its inertia and its
/// muscle pair's `dP`-to-torque gain at the neutral angle). No
/// feed-forward ([`JointSpaceConfig::with_feedforward`] adds it).
pub fn seed003_control<T: Real>(
    pose: &SVector<T, SEED003_JOINTS>,
) -> Result<JointSpaceConfig<T, SEED003_JOINTS>, Error> {
    JointSpaceConfig::scaled(
        &seed003_arm::<T>()?,
        pose,
        T::lit(SEED003_SAMPLE_TIME),
        &ScalingReference::seed000()?,
        T::lit(SEED003_GAIN_FACTOR),
    )
}

/// The P feedback of seed 003's flatness-based pressure control (1/s):
/// the pressure error decays at this rate where the model holds. The
/// paper gives no value; 60/s keeps it well below the MPYE spool's
/// bandwidth (`1 / 2.5 ms`), whose lag the flat model leaves out.
pub const SEED003_FLATNESS_GAIN: f64 = 60.0;

/// Flatness-based pressure control at seed 003's 0.5 ms with
/// [`SEED003_FLATNESS_GAIN`], the reference derivative through a 2 ms
/// low-pass (the position law's output steps by a quantum of the encoder).
pub fn seed003_flatness<T: Real>() -> FlatnessConfig<T> {
    FlatnessConfig {
        ts: T::lit(SEED003_SAMPLE_TIME),
        gain: T::lit(SEED003_FLATNESS_GAIN),
        reference_filter: T::lit(2e-3),
    }
}

/// The disturbance observer's bandwidth `K_O` on every joint (1/s). The
/// paper gives no value; 20/s settles a constant disturbance in 0.15 s
/// (95 %) and stays below the joints' closed-loop bandwidth, so the
/// observer corrects the model without fighting the position laws.
pub const SEED003_OBSERVER_GAIN: f64 = 20.0;

/// The joints of the seed 003 arm whose command takes the observer's
/// estimate back: the main muscle joints 1, 2 and 4. On the wrist's muscle
/// joints (150 mm on 20 mm, a few g m^2) the feedback drives a 15 Hz limit
/// cycle through the pressure loops even without hysteresis; on the motor
/// joints the estimate holds the gear's Coulomb friction, whose sign flips
/// with the creep velocity, and the feedback makes the hold worse. All
/// joints still estimate (the tool force reads all of them).
pub const SEED003_OBSERVER_FEEDBACK: [bool; SEED003_JOINTS] =
    [true, true, false, true, false, false, false];

/// The disturbance observer at seed 003's 0.5 ms with
/// [`SEED003_OBSERVER_GAIN`] on every joint, velocities and accelerations
/// from a critically damped state-variable filter of each encoder at
/// [`VELOCITY_FILTER_HZ`].
pub fn seed003_observer<T: Real, const N: usize>() -> ObserverConfig<T, N> {
    ObserverConfig {
        gains: SVector::from_element(T::lit(SEED003_OBSERVER_GAIN)),
        differentiator: DifferentiatorConfig {
            ts: T::lit(SEED003_SAMPLE_TIME),
            cutoff_hz: T::lit(VELOCITY_FILTER_HZ),
            damping: T::one(),
        },
    }
}
