//! Seed 004: Yu, Rosen, Li, *PID admittance control for an upper limb
//! exoskeleton*. The paper fixes the structure of the EXO-UL7 (section II,
//! Fig. 1-2): seven revolute joints, a 3-DoF shoulder (J1-J3, a spherical
//! joint), the elbow (J4), a 3-DoF wrist (J5-J7), three 6-axis force/torque
//! sensors (upper arm at J3, forearm at J5, the handle), torque-controlled
//! motors. It gives no Denavit-Hartenberg table, dimensions or masses:
//! the table below is ours (`docs/task-space.md`, "Seed 004"), the human
//! segments come from Winter, *Biomechanics and Motor Control of Human
//! Movement* (4th ed.), Table 4.1 (mass, centre-of-mass and
//! radius-of-gyration fractions) and Fig. 4.1 (segment lengths as fractions
//! of the height, after Drillis & Contini), for a 75 kg, 1.75 m adult; the
//! exoskeleton's own link masses are our estimate.

use crate::dynamics::{DhConvention, DhRow, JointKind, LinkInertia, SerialChain};
use crate::error::Error;
use crate::pipeline::MAX_FORCE_SENSORS;
use crate::plant::arm::{Arm, ArmJoint, ForceSite, JointActuator};
use crate::plant::stops::LimitStops;
use crate::presets::seed003::seed003_motor;
use crate::real::Real;
use crate::task::fusion::{ForceFusion, SensorMount};
use crate::task::pid_admittance::HumanArm;
use nalgebra::{Isometry3, Matrix3, Point3, SVector, Translation3, UnitQuaternion, Vector3};

/// Joints of the EXO-UL7.
pub const SEED004_JOINTS: usize = 7;

/// The wearer's body mass (kg) and height (m): our choice, an average adult.
pub const BODY_MASS: f64 = 75.0;
/// The wearer's height (m).
pub const BODY_HEIGHT: f64 = 1.75;

/// Upper arm length, shoulder to elbow: 0.186 of the height (Winter Fig. 4.1), m.
pub const UPPER_ARM: f64 = 0.186 * BODY_HEIGHT;
/// Forearm length, elbow to wrist: 0.146 of the height (Winter Fig. 4.1), m.
pub const FOREARM: f64 = 0.146 * BODY_HEIGHT;
/// Hand length, wrist to the knuckle: 0.108 of the height (Winter Fig. 4.1), m.
pub const HAND: f64 = 0.108 * BODY_HEIGHT;
/// The handle's grip point beyond the wrist, along the hand (m): the
/// middle of the palm, where the hand's centre of mass is (Winter: 0.506
/// of the hand length).
pub const GRIP: f64 = 0.506 * HAND;

const HALF_PI: f64 = core::f64::consts::FRAC_PI_2;

/// Modified (Craig) Denavit-Hartenberg rows `(alpha_{i-1} (rad), a_{i-1}
/// (m), d_i (m), theta_i offset (rad))`. Base frame at the shoulder's
/// centre, `x` forward, `y` to the wearer's left, `z` up; a right arm. At
/// `q = 0` the arm hangs straight down, the palm facing the body, and the
/// axes are J1 `-y` (flexion), J2 `-x` (abduction), J3 `-z` (internal
/// rotation along the upper arm), J4 `-y` (elbow flexion), J5 `-z`
/// (pronation along the forearm), J6 `-y` (wrist flexion), J7 `-x`
/// (ulnar deviation): J1 and J3, J5 and J7 at right angles, so neither
/// spherical joint is at its gimbal singularity at rest.
pub const SEED004_DH: [(f64, f64, f64, f64); SEED004_JOINTS] = [
    (HALF_PI, 0.0, 0.0, -HALF_PI),
    (HALF_PI, 0.0, 0.0, HALF_PI),
    (HALF_PI, 0.0, UPPER_ARM, HALF_PI),
    (HALF_PI, 0.0, 0.0, 0.0),
    (-HALF_PI, 0.0, FOREARM, 0.0),
    (HALF_PI, 0.0, 0.0, HALF_PI),
    (HALF_PI, 0.0, 0.0, 0.0),
];

/// Winter Table 4.1 per segment: `(mass fraction of the body, centre of
/// mass from the proximal end as a fraction of the length, radius of
/// gyration about the centre as a fraction of the length)`. Winter gives
/// no radius about the long axis; ours is a tenth of the length (a
/// cylinder of radius 0.14 of its length).
const UPPER_ARM_SEGMENT: (f64, f64, f64) = (0.028, 0.436, 0.322);
const FOREARM_SEGMENT: (f64, f64, f64) = (0.016, 0.430, 0.303);
const HAND_SEGMENT: (f64, f64, f64) = (0.006, 0.506, 0.297);
const LONG_AXIS_GYRATION: f64 = 0.1;

/// The exoskeleton's own links (our estimate, kg), as uniform rods along
/// the segment or point-like bodies at a joint: the shoulder's two gimbal
/// links 1.0 kg each at the shoulder, the upper-arm link 1.5 kg, the
/// forearm link 1.0 kg, the wrist's two links 0.4 and 0.2 kg at the wrist,
/// the handle with its sensor 0.3 kg at the grip.
const EXO_SHOULDER: f64 = 1.0;
const EXO_UPPER_ARM: f64 = 1.5;
const EXO_FOREARM: f64 = 1.0;
const EXO_WRIST: [f64; 2] = [0.4, 0.2];
const EXO_HANDLE: f64 = 0.3;
/// Radius of gyration of a point-like exoskeleton body (m).
const EXO_POINT_GYRATION: f64 = 0.04;

/// Joint travel `(min, max)` (deg) of a human arm (American Academy of
/// Orthopaedic Surgeons, *Joint Motion: Method of Measuring and Recording*,
/// 1965, average adult ranges), in this table's signs: shoulder flexion
/// -50..170, abduction -30..170, internal rotation -60..70, elbow flexion
/// 0..145, pronation -80..80, wrist flexion -70..80, ulnar deviation
/// -20..30.
pub const SEED004_RANGE_DEG: [(f64, f64); SEED004_JOINTS] = [
    (-50.0, 170.0),
    (-30.0, 170.0),
    (-60.0, 70.0),
    (0.0, 145.0),
    (-80.0, 80.0),
    (-70.0, 80.0),
    (-20.0, 30.0),
];

/// Motor torque limits (N m): shoulder 60, elbow 30, wrist 10 (our choice,
/// about three times the largest gravity torque of each joint).
pub const SEED004_TORQUE_LIMIT: [f64; SEED004_JOINTS] = [60.0, 60.0, 60.0, 30.0, 10.0, 10.0, 10.0];

/// Bearing friction per joint (N m s/rad): 0.1 everywhere (our choice).
pub const SEED004_FRICTION: f64 = 0.1;

/// Stops: 500 N m/rad, 10 N m s/rad (softer than seed 003's: a human's
/// end of range).
const STOP_STIFFNESS: f64 = 500.0;
const STOP_DAMPING: f64 = 10.0;

/// One body a link carries, at `q = 0` in the base frame: `(mass (kg),
/// centre (m), unit long axis, radius of gyration about the centre across
/// the axis (m), along it (m))`.
type Body = (f64, [f64; 3], [f64; 3], f64, f64);

/// The bodies each link carries (the wearer's segment, the exoskeleton's link).
fn bodies() -> [[Option<Body>; 2]; SEED004_JOINTS] {
    let down = [0.0, 0.0, -1.0];
    let human = |(fm, fc, fk): (f64, f64, f64), start: f64, length: f64| {
        Some((
            fm * BODY_MASS,
            [0.0, 0.0, -(start + fc * length)],
            down,
            fk * length,
            LONG_AXIS_GYRATION * length,
        ))
    };
    // a uniform rod: radius of gyration L / sqrt(12) across, thin along
    let rod = |m: f64, start: f64, length: f64| {
        Some((
            m,
            [0.0, 0.0, -(start + 0.5 * length)],
            down,
            length / nalgebra::ComplexField::sqrt(12f64),
            EXO_POINT_GYRATION,
        ))
    };
    let point = |m: f64, depth: f64| {
        Some((
            m,
            [0.0, 0.0, -depth],
            down,
            EXO_POINT_GYRATION,
            EXO_POINT_GYRATION,
        ))
    };
    let wrist = UPPER_ARM + FOREARM;
    [
        [point(EXO_SHOULDER, 0.0), None],
        [point(EXO_SHOULDER, 0.0), None],
        [
            human(UPPER_ARM_SEGMENT, 0.0, UPPER_ARM),
            rod(EXO_UPPER_ARM, 0.0, UPPER_ARM),
        ],
        [
            human(FOREARM_SEGMENT, UPPER_ARM, FOREARM),
            rod(EXO_FOREARM, UPPER_ARM, FOREARM),
        ],
        [point(EXO_WRIST[0], wrist), None],
        [point(EXO_WRIST[1], wrist), None],
        [
            human(HAND_SEGMENT, wrist, HAND),
            point(EXO_HANDLE, wrist + GRIP),
        ],
    ]
}

/// The DH rows of [`SEED004_DH`].
fn dh_rows<T: Real>() -> [DhRow<T>; SEED004_JOINTS] {
    SEED004_DH.map(|(alpha, a, d, theta)| DhRow {
        kind: JointKind::Revolute,
        a: T::lit(a),
        alpha: T::lit(alpha),
        d: T::lit(d),
        theta: T::lit(theta),
    })
}

/// The EXO-UL7 with its wearer's arm under gravity `(0, 0, -9.81)` m/s^2:
/// [`SEED004_DH`] (link `i`'s frame is DH frame `i`), each link's bodies
/// (the wearer's segment and the exoskeleton's link) combined about their
/// common centre (parallel axes) and expressed in the link's frame at
/// `q = 0`.
pub fn seed004_chain<T: Real>() -> Result<SerialChain<T, SEED004_JOINTS>, Error> {
    let gravity = Vector3::new(T::zero(), T::zero(), T::lit(-9.81));
    let bare = SerialChain::from_dh(
        dh_rows(),
        DhConvention::Modified,
        [LinkInertia::massless(); SEED004_JOINTS],
        gravity,
    )?;
    let frames = bare.forward_kinematics(&SVector::zeros());
    let mut links = [LinkInertia::massless(); SEED004_JOINTS];
    for ((link, frame), carried) in links.iter_mut().zip(frames.iter()).zip(bodies()) {
        let parts = carried.iter().flatten();
        let mass: f64 = parts.clone().map(|b| b.0).sum();
        let centre = parts
            .clone()
            .fold(Vector3::zeros(), |c, b| c + Vector3::from(b.1) * b.0)
            / mass;
        let inertia = parts.fold(Matrix3::zeros(), |sum, &(m, c, axis, across, along)| {
            let u = Vector3::from(axis);
            let own = (Matrix3::identity() - u * u.transpose()) * (m * across * across)
                + u * u.transpose() * (m * along * along);
            let d = Vector3::from(c) - centre;
            sum + own + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
        });
        let r = frame.rotation.to_rotation_matrix().into_inner();
        let centre_world = Point3::from(centre.map(T::lit));
        *link = LinkInertia {
            mass: T::lit(mass),
            com: frame.inverse_transform_point(&centre_world).coords,
            inertia: r.transpose() * inertia.map(T::lit) * r,
        };
    }
    SerialChain::from_dh(dh_rows(), DhConvention::Modified, links, gravity)
}

/// Where the three sensors sit at `q = 0` (base frame, m), with their
/// links: site 0 the handle's grip (link 7), site 1 the upper-arm cuff at
/// the middle of the upper arm (link 3, sensor 1 of seed 004 at J3), site
/// 2 the forearm cuff at the middle of the forearm (link 5, sensor 2 at
/// J5).
pub const SEED004_SITES: [(usize, f64); MAX_FORCE_SENSORS] = [
    (6, UPPER_ARM + FOREARM + GRIP),
    (2, 0.5 * UPPER_ARM),
    (4, UPPER_ARM + 0.5 * FOREARM),
];

/// The EXO-UL7 arm: [`seed004_chain`], one motor per joint (seed 003's
/// motor model: 1 ms torque lag, gear friction) with
/// [`SEED004_TORQUE_LIMIT`], stops at [`SEED004_RANGE_DEG`], and the three
/// force/torque sensor sites of [`SEED004_SITES`].
pub fn seed004_arm<T: Real>() -> Result<Arm<T, SEED004_JOINTS>, Error> {
    let chain = seed004_chain::<T>()?;
    let mut joints = [ArmJoint::blank(); SEED004_JOINTS];
    for ((j, &(lo, hi)), &limit) in joints
        .iter_mut()
        .zip(SEED004_RANGE_DEG.iter())
        .zip(SEED004_TORQUE_LIMIT.iter())
    {
        *j = ArmJoint {
            actuator: JointActuator::Motor(seed003_motor(limit)?),
            friction: T::lit(SEED004_FRICTION),
            limits: LimitStops {
                min: T::lit(lo.to_radians()),
                max: T::lit(hi.to_radians()),
                stiffness: T::lit(STOP_STIFFNESS),
                damping: T::lit(STOP_DAMPING),
            },
        };
    }
    let frames = chain.forward_kinematics(&SVector::zeros());
    let mut sites = [None; MAX_FORCE_SENSORS];
    for (site, &(link, depth)) in sites.iter_mut().zip(SEED004_SITES.iter()) {
        let frame = frames.get(link).ok_or(Error::OutOfRange("site_link"))?;
        let world = Point3::new(T::zero(), T::zero(), T::lit(-depth));
        *site = Some(ForceSite {
            link,
            point: frame.inverse_transform_point(&world).coords,
        });
    }
    Arm::new(chain, joints, sites)
}

/// The simulated wearer's hand impedance, `K_m / (T_m^2 s^2 + 2 xi_m T_m
/// s + 1)` of seed 004 section III (our choice; the paper gives none):
/// `K_m = 300 N/m`, the lower end of the hand stiffness measured by
/// Mussa-Ivaldi, Hogan & Bizzi, *Neural, mechanical, and geometric factors
/// subserving arm posture in humans* (1985, 300-800 N/m); `T_m = 0.1 s`
/// (a 1.6 Hz natural frequency: the slow, voluntary motions of the
/// exoskeleton's use) and `xi_m = 0.7`.
pub fn seed004_human<T: Real>() -> HumanArm<T> {
    HumanArm {
        gain: T::lit(300.0),
        time_constant: T::lit(0.1),
        damping_ratio: T::lit(0.7),
    }
}

/// The loop's sample time (s): 1 ms (our choice; the paper gives none).
pub const SEED004_SAMPLE_TIME: f64 = 1e-3;

/// The null-space vector `b` of eq. (4) (rad): J3, the upper arm's
/// rotation, so the augmented row `h' = P b` is the elbow's swivel about
/// the shoulder-wrist line, the redundant motion of a human arm.
pub const SEED004_NULL_VECTOR: [f64; SEED004_JOINTS] = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0];

/// Seed 004's three sensors on the arm's `sites` (site `i` is sensor
/// `i`: the handle, the upper-arm cuff, the forearm cuff), each frame at
/// its site with its link's axes, with force weights `w` and moment
/// weights `v`. The cuffs' moments are carried to the base origin
/// (`r_i x f_i`, seed 004), the handle's kept. `Err(OutOfRange("site"))`
/// where the arm has no site, and [`ForceFusion::new`]'s.
pub fn seed004_fusion<T: Real>(
    sites: &[Option<ForceSite<T>>; MAX_FORCE_SENSORS],
    w: [T; MAX_FORCE_SENSORS],
    v: [T; MAX_FORCE_SENSORS],
) -> Result<ForceFusion<T, MAX_FORCE_SENSORS>, Error> {
    let mut mounts = [SensorMount {
        link: 0,
        placement: Isometry3::identity(),
        force_weight: T::zero(),
        moment_weight: T::zero(),
        transfer: false,
    }; MAX_FORCE_SENSORS];
    for (k, (((m, site), &wk), &vk)) in mounts.iter_mut().zip(sites).zip(&w).zip(&v).enumerate() {
        let s = site.ok_or(Error::OutOfRange("site"))?;
        *m = SensorMount {
            link: s.link,
            placement: Isometry3::from_parts(
                Translation3::from(s.point),
                UnitQuaternion::identity(),
            ),
            force_weight: wk,
            moment_weight: vk,
            transfer: k > 0,
        };
    }
    ForceFusion::new(mounts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_rest_the_arm_hangs_with_the_sites_on_it() {
        let arm = seed004_arm::<f64>().unwrap();
        let chain = arm.chain();
        let frames = chain.forward_kinematics(&SVector::zeros());
        // the elbow and the wrist below the shoulder
        let elbow = frames[2].translation.vector;
        let wrist = frames[4].translation.vector;
        assert!((elbow - Vector3::new(0.0, 0.0, -UPPER_ARM)).norm() < 1e-12);
        assert!((wrist - Vector3::new(0.0, 0.0, -UPPER_ARM - FOREARM)).norm() < 1e-12);
        // the axes of the module docs
        let axes = [
            -Vector3::y(),
            -Vector3::x(),
            -Vector3::z(),
            -Vector3::y(),
            -Vector3::z(),
            -Vector3::y(),
            -Vector3::x(),
        ];
        for (f, a) in frames.iter().zip(axes.iter()) {
            assert!((f.rotation * Vector3::z() - a).norm() < 1e-12, "{f} {a}");
        }
        // the sites where SEED004_SITES puts them
        for (s, &(link, depth)) in arm.sites().iter().zip(SEED004_SITES.iter()) {
            let s = s.unwrap();
            assert_eq!(s.link, link);
            let p = frames[link] * Point3::from(s.point);
            assert!((p.coords - Vector3::new(0.0, 0.0, -depth)).norm() < 1e-12);
        }
        // the total mass: the wearer's arm and the exoskeleton
        let total: f64 = chain.joints().iter().map(|j| j.link.mass).sum();
        let human = (0.028 + 0.016 + 0.006) * BODY_MASS;
        let exo = 2.0 * EXO_SHOULDER
            + EXO_UPPER_ARM
            + EXO_FOREARM
            + EXO_WRIST[0]
            + EXO_WRIST[1]
            + EXO_HANDLE;
        assert!((total - human - exo).abs() < 1e-12);
    }

    #[test]
    fn gravity_fits_the_motors_over_the_workspace() {
        let arm = seed004_arm::<f64>().unwrap();
        // arm raised forward, elbow at 90 deg: the shoulder's worst case
        let q = SVector::<f64, 7>::from([
            90f64.to_radians(),
            0.0,
            0.0,
            90f64.to_radians(),
            0.0,
            0.0,
            0.0,
        ]);
        let g = arm.chain().gravity_torques(&q);
        for (gi, &lim) in g.iter().zip(SEED004_TORQUE_LIMIT.iter()) {
            assert!(gi.abs() < lim / 2.0, "{g}");
        }
        assert!(g[0].abs() > 5.0, "the shoulder carries the arm: {g}");
    }
}
