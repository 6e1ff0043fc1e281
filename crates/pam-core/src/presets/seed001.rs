//! Seed 001: Richardson, Brown, Bhakta & Levesley, *Impedance control for
//! a pneumatic robot-based around pole-placement joint space controllers*:
//! the identified eq. (1) model of joint 3, its ARX structure, and the
//! cylinder-driven joint whose linearised response identifies as eq. (1)
//! (plant/joint001.rs gives the reasons for each chosen number), and the
//! two-joint robot of sections 2, 5 and 6 with its joint-space control.

use crate::control::joint::{JointLoopConfig, JointSpaceConfig, LawConfig, ToolPoint};
use crate::dynamics::{JointKind, JointSpec, LinkInertia, SerialChain};
use crate::error::Error;
use crate::estimate::identify::{ArxModel, ArxStructure};
use crate::pipeline::MAX_FORCE_SENSORS;
use crate::plant::arm::{Arm, ArmJoint, ForceSite, JointActuator};
use crate::plant::arx::{ArxNoise, ArxPlant};
use crate::plant::cylinder::{CylinderDrive, CylinderGeometry, CylinderJoint, CylinderJointConfig};
use crate::plant::joint001::{Compensation, Joint001, Joint001Config, Joint001Sampled};
use crate::plant::stops::LimitStops;
use crate::real::Real;
use crate::task::feedforward::ForceFeedForward;
use nalgebra::{Isometry3, Matrix3, SVector, Vector3};

/// Seed 001 default measurement noise (rad): 2 mrad (0.11 deg) on the joint
/// potentiometer. Engineering estimate; the paper only says the
/// potentiometers are "susceptible to noise".
pub const SEED001_MEASUREMENT_NOISE: f64 = 0.002;

/// Seed 001 gives no sample time; a gap fill chooses one: 10 ms.
pub const SEED001_SAMPLE_TIME: f64 = 0.010;

/// Seed 001 eq. (1): `a1, a2` of `1 - 1.76 z^-1 + 0.76 z^-2`.
pub const SEED001_A: [f64; 2] = [-1.76, 0.76];

/// Seed 001 eq. (1): `b0` of `0.0845 z^-2` (rad per V).
pub const SEED001_B: [f64; 1] = [0.0845];

/// Seed 001's plant type: 3 parameters.
pub type Seed001Arx<T> = ArxPlant<T, 3>;

impl<T: Real> ArxPlant<T, 3> {
    /// Seed 001 eq. (1): `y = 0.0845 z^-2 / (1 - 1.76 z^-1 + 0.76 z^-2) u`,
    /// `y` joint 3's angle (rad), `u` the control signal `U_des` (V, before
    /// the linearising element), no offset, `Ts = 10 ms` (chosen: the paper
    /// gives none). `A` has a root at 1: a constant input makes the joint
    /// move at `0.0845 / 0.24 = 0.352` rad per sample per volt (35 rad/s/V
    /// at 10 ms). Starts at rest at 0 rad. No input limits.
    pub fn seed001(noise: ArxNoise<T>) -> Result<Self, Error> {
        let model = ArxModel::from_coefficients(
            ArxStructure::SEED001,
            &SEED001_A.map(T::lit),
            &SEED001_B.map(T::lit),
            T::zero(),
        )?;
        Self::new(model, T::lit(SEED001_SAMPLE_TIME), noise)
    }
}

impl<T: Real> CylinderGeometry<T> {
    /// `d = 0.30 m`, `r = 0.10 m`, 115 deg (engineering estimates, see the
    /// module documentation).
    pub fn seed001() -> Self {
        Self {
            base_distance: T::lit(0.30),
            rod_distance: T::lit(0.10),
            base_angle: T::lit(115f64.to_radians()),
        }
    }
}

impl<T: Real> Joint001Config<T> {
    /// The joint matched to eq. (1) at 10 ms (module documentation):
    /// `I = 0.05 kg m^2`, damping and force gain derived from eq. (1),
    /// +-1 V, `G_r = 0.5 N m`, stops at +-0.6 rad (200 N m/rad, 2 N m s/rad).
    pub fn seed001() -> Result<Self, Error> {
        let geometry = CylinderGeometry::seed001();
        let ts = T::lit(SEED001_SAMPLE_TIME);
        // 1 - 1.76 z^-1 + 0.76 z^-2 = (1 - z^-1)(1 - p z^-1) with p = a2.
        let [_, pole] = SEED001_A.map(T::lit);
        let [b0] = SEED001_B.map(T::lit);
        let tau = -ts / pole.ln();
        let velocity_gain = b0 / ((T::one() - pole) * ts);
        let inertia = T::lit(0.05);
        let damping = inertia / tau;
        Self {
            cylinder: CylinderDrive {
                force_gain: velocity_gain * damping / geometry.rod_distance,
                geometry,
                voltage_limit: T::one(),
            },
            inertia,
            damping,
            residual_gravity: T::lit(0.5),
            lower_stop: T::lit(-0.6),
            upper_stop: T::lit(0.6),
            stop_stiffness: T::lit(200.0),
            stop_damping: T::lit(2.0),
        }
        .validated()
    }
}

impl<T: Real> Joint001<T> {
    /// [`Joint001Config::seed001`].
    pub fn seed001() -> Result<Self, Error> {
        Self::new(Joint001Config::seed001()?)
    }
}

impl<T: Real> Joint001Sampled<T> {
    /// Seed 001's joint at `Ts = 10 ms`, 10 RK4 steps per sample.
    pub fn seed001(compensation: Compensation) -> Result<Self, Error> {
        Self::new(
            Joint001::seed001()?,
            T::lit(SEED001_SAMPLE_TIME),
            10,
            compensation,
        )
    }
}

impl ArxStructure {
    /// Seed 001 eq. (1): `na = 2`, `nb = 1`, `delay = 2`, no offset.
    pub const SEED001: Self = Self {
        na: 2,
        nb: 1,
        delay: 2,
        offset: false,
    };
}

/// Seed 001's robot (section 2, Fig. 3 and 8): joints 2 and 3 in a
/// vertical plane, each a double-acting cylinder on its own linkage. The
/// paper gives no dimensions; ours (docs/arm.md, "Seed 001's robot"):
///
/// * **Chain.** Base frame at joint 2, `z` up, both axes `-y` (a positive
///   angle raises the link), the links along `x` at `q = 0`. The paper's
///   x-y plane is this chain's x-z plane: its `y` (the extension, Fig. 8)
///   is our `x`, its `x` our `z`. Link 2 is 0.45 m, link 3 (to the hand)
///   0.40 m. Fig. 8's path from 0.62 m to 0.70 m out, 0.27 m below joint 2
///   (the paper's `x` of about 0.27 m), needs `q_3` from -1.30 to
///   -0.98 rad (the elbow above the hand) and `q_2` from 0.20 to 0.09 rad;
///   the travel ([`SEED001_ARM_TRAVEL`]) leaves room for the impedance
///   tests' 5 cm excursions either way.
/// * **Counterbalance.** Each link is a uniform rod (2.0 kg and 1.5 kg)
///   plus a counter-mass behind its joint (5.0 kg at 0.33 m, 1.5 kg at
///   0.165 m). The chain's own `g(q)` is the residual gravity: about
///   2.0 N m at joint 2 and 0.51 N m at joint 3 with the links level
///   (`Joint001`'s `G_r` is 0.5 N m).
/// * **Cylinders.** Joint 3 has `Joint001`'s geometry and `K_F`; joint 2
///   the same cylinder pinned at `d = 0.30 m`, `r = 0.10 m`, 60 deg, so
///   that `C3 = 90 deg` near the middle of its working range (`q_2` about
///   0.2 rad). Regulators: `P_e = 3 bar`, `k = 3 bar/V` (so +/-1 V spans
///   0 to 6 bar: the saturation is the supply), the null at 5 V, and
///   `T_v = 5 ms` (half the 10 ms sample: the paper's valves approximate a
///   zero-order response, so the lag stays below the sample and eq. (1)'s
///   order holds). `A = K_F / (2 k) = 8.05 cm^2`, a 32 mm bore.
/// * **Friction.** Joint 3 `Joint001`'s damping `c` (derived from eq. 1),
///   joint 2 3 N m s/rad (its larger seals and bearing; estimate).
/// * **Force sensor** at the hand (site 0, link 3, 0.40 m along it).
pub const SEED001_ARM_JOINTS: usize = 2;

/// Link lengths (m): joint 2 to joint 3, joint 3 to the hand.
pub const SEED001_LINK_LENGTHS: [f64; 2] = [0.45, 0.40];

/// Mass of each link's rod (kg), uniform along its length.
pub const SEED001_LINK_MASSES: [f64; 2] = [2.0, 1.5];

/// Counter-masses (kg) and their distance behind each joint (m).
pub const SEED001_COUNTER_MASSES: [(f64, f64); 2] = [(5.0, 0.33), (1.5, 0.165)];

/// Joint travel (rad): joint 2 `-0.5..1.2`, joint 3 `-1.75..0.6` (where
/// `sin(C3)` stays above 0.37).
pub const SEED001_ARM_TRAVEL: [(f64, f64); 2] = [(-0.5, 1.2), (-1.75, 0.6)];

/// Joint 2's cylinder pins: `d = 0.30 m`, `r = 0.10 m`, 60 deg.
pub const SEED001_JOINT2_PINS: (f64, f64, f64) = (0.30, 0.10, 60.0);

/// Joint 2's viscous friction (N m s/rad).
pub const SEED001_JOINT2_FRICTION: f64 = 3.0;

/// The regulators: `P_e` (Pa gauge), `k` (Pa/V), the null (V), `T_v` (s).
pub const SEED001_REGULATORS: (f64, f64, f64, f64) = (3.0e5, 3.0e5, 5.0, 0.005);

/// One link: the rod and its counter-mass, as mass, centre and inertia
/// about the centre (the rod's `m l^2 / 12` across, thin along).
fn counterbalanced_link<T: Real>(length: f64, mass: f64, counter: (f64, f64)) -> LinkInertia<T> {
    let (mc, b) = counter;
    let total = mass + mc;
    let com = (mass * length / 2.0 - mc * b) / total;
    let (rod, counter) = (length / 2.0 - com, b + com);
    let across = mass * length * length / 12.0 + mass * rod * rod + mc * counter * counter;
    LinkInertia {
        mass: T::lit(total),
        com: Vector3::new(T::lit(com), T::zero(), T::zero()),
        inertia: Matrix3::from_diagonal(&Vector3::new(1e-4, across, across)).map(T::lit),
    }
}

/// The robot's chain (see [`SEED001_ARM_JOINTS`]), gravity `(0, 0, -9.81)`.
pub fn seed001_chain<T: Real>() -> Result<SerialChain<T, SEED001_ARM_JOINTS>, Error> {
    let [l2, l3] = SEED001_LINK_LENGTHS;
    let [m2, m3] = SEED001_LINK_MASSES;
    let [c2, c3] = SEED001_COUNTER_MASSES;
    let joint = |at: f64, link: LinkInertia<T>| JointSpec {
        kind: JointKind::Revolute,
        axis: -Vector3::y(),
        placement: Isometry3::translation(T::lit(at), T::zero(), T::zero()),
        link,
    };
    SerialChain::new(
        [
            joint(0.0, counterbalanced_link(l2, m2, c2)),
            joint(l2, counterbalanced_link(l3, m3, c3)),
        ],
        Vector3::new(T::zero(), T::zero(), T::lit(-9.81)),
    )
}

/// The hand, where the 3-axis force sensor sits (site 0).
pub fn seed001_hand<T: Real>() -> ToolPoint<T> {
    ToolPoint {
        link: 1,
        point: Vector3::new(T::lit(SEED001_LINK_LENGTHS[1]), T::zero(), T::zero()),
    }
}

/// The robot as an [`Arm`] (see [`SEED001_ARM_JOINTS`]).
pub fn seed001_arm<T: Real>() -> Result<Arm<T, SEED001_ARM_JOINTS>, Error> {
    let joint3 = Joint001Config::<T>::seed001()?;
    let (d, r, angle) = SEED001_JOINT2_PINS;
    let geometries = [
        CylinderGeometry {
            base_distance: T::lit(d),
            rod_distance: T::lit(r),
            base_angle: T::lit(angle.to_radians()),
        },
        joint3.cylinder.geometry,
    ];
    let frictions = [T::lit(SEED001_JOINT2_FRICTION), joint3.damping];
    let (pe, k, null, lag) = SEED001_REGULATORS;
    let mut joints = [ArmJoint::blank(); SEED001_ARM_JOINTS];
    for (((j, geometry), friction), (lo, hi)) in joints
        .iter_mut()
        .zip(geometries)
        .zip(frictions)
        .zip(SEED001_ARM_TRAVEL)
    {
        let (lo, hi) = (T::lit(lo), T::lit(hi));
        let cylinder = CylinderJoint::new(
            CylinderJointConfig {
                drive: CylinderDrive {
                    geometry,
                    ..joint3.cylinder
                },
                equilibrium_pressure: T::lit(pe),
                pressure_gain: T::lit(k),
                null_voltage: T::lit(null),
                time_constant: T::lit(lag),
            },
            lo,
            hi,
        )?;
        *j = ArmJoint {
            actuator: JointActuator::Cylinder(cylinder),
            friction,
            limits: LimitStops {
                min: lo,
                max: hi,
                stiffness: joint3.stop_stiffness,
                damping: joint3.stop_damping,
            },
        };
    }
    let hand = seed001_hand::<T>();
    let mut sites = [None; MAX_FORCE_SENSORS];
    if let Some(s) = sites.first_mut() {
        *s = Some(ForceSite {
            link: hand.link,
            point: hand.point,
        });
    }
    Arm::new(seed001_chain()?, joints, sites)
}

/// Seed 001's joint-space control of a two-cylinder arm such as
/// [`seed001_arm`] at 10 ms: per joint the law `laws[j]` (rad in, `U_des`
/// V out) through Fig. 5's linearising element, and with
/// `force_feedforward` Fig. 10's open-loop force controllers on the
/// sensor of site 0, `k_j = 1 / (K_F r)`. `Inconsistent("joints")` for a
/// joint that is not a cylinder, `Inconsistent("sites")` for a
/// feed-forward without site 0.
pub fn seed001_control<T: Real>(
    arm: &Arm<T, SEED001_ARM_JOINTS>,
    laws: [LawConfig<T>; SEED001_ARM_JOINTS],
    force_feedforward: bool,
) -> Result<JointSpaceConfig<T, SEED001_ARM_JOINTS>, Error> {
    let mut joints = [JointLoopConfig::Passive; SEED001_ARM_JOINTS];
    let mut gains = SVector::<T, SEED001_ARM_JOINTS>::zeros();
    for (((out, g), law), j) in joints
        .iter_mut()
        .zip(gains.iter_mut())
        .zip(laws)
        .zip(arm.joints())
    {
        let JointActuator::Cylinder(model) = j.actuator else {
            return Err(Error::Inconsistent("joints"));
        };
        *g = model.config().drive.output_per_torque();
        *out = JointLoopConfig::Cylinder { law, model };
    }
    let config = JointSpaceConfig::new(T::lit(SEED001_SAMPLE_TIME), joints, *arm.chain());
    if !force_feedforward {
        return Ok(config);
    }
    let Some(Some(site)) = arm.sites().first() else {
        return Err(Error::Inconsistent("sites"));
    };
    let tool = ToolPoint {
        link: site.link,
        point: site.point,
    };
    Ok(config.with_force_feedforward(Some((ForceFeedForward::new(tool, gains)?, 0))))
}
