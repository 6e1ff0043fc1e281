//! Tests of the task-space blocks against independent references: closed
//! forms of the continuous filters and of the two-link arm's dynamics,
//! finite differences (virtual work), the chain's RNEA and forward
//! dynamics, hand-built wrenches.

use super::admittance::{AdmittanceFilter, AxisImpedance};
use super::feedforward::ForceFeedForward;
use super::fusion::{ForceFusion, SensorMount};
use super::impedance::{Selection, TaskImpedance, TaskState};
use super::kinematics::{
    augmented_jacobian, joint_torques, null_space_projector, tool_pose, Elbow, TaskAxes,
    TwoLinkPlanar,
};
use super::pid::TaskPid;
use super::pid_admittance::{
    AdmittanceGains, DeadTimeProcess, HumanArm, IdealPid, PidAdmittance, PidTuning,
};
use super::stage::AdmittanceStage;
use super::theorem::{check, DiagonalGains, Workspace};
use crate::control::impedance::Impedance;
use crate::control::joint::{JointLoopConfig, JointSpaceConfig, LawConfig, ToolPoint};
use crate::control::pid::PidConfig;
use crate::dynamics::{ExternalWrench, IkConfig, JointKind, JointSpec, LinkInertia, SerialChain};
use crate::error::Error;
use crate::pipeline::{
    ArmMeasurements, Chain, ControlLoop, Loop, Measurements, Stage, Wrench, MAX_FORCE_SENSORS,
};
use nalgebra::{
    Isometry3, Matrix2, Matrix3, SMatrix, SVector, Translation3, UnitQuaternion, Vector2, Vector3,
};
use proptest::prelude::*;

const G: f64 = 9.81;
/// Seed 001's arm (`python/pam/models/seed001_2link.urdf`, docs/dynamics.md).
const L1: f64 = 0.40;
const L2: f64 = 0.30;
const M1: f64 = 2.0;
const M2: f64 = 1.5;
const C1: f64 = 0.20;
const C2: f64 = 0.15;
const I1: f64 = 0.0271;
const I2: f64 = 0.01625;

fn link(mass: f64, com: f64, i_axial: f64, i_across: f64) -> LinkInertia<f64> {
    LinkInertia {
        mass,
        com: Vector3::new(com, 0.0, 0.0),
        inertia: Matrix3::from_diagonal(&Vector3::new(i_axial, i_across, i_across)),
    }
}

/// The seed 001 two-link arm: z up, links along x at q = 0, axes -y.
fn seed001(mass_scale: f64) -> SerialChain<f64, 2> {
    let joint = |x: f64, l: LinkInertia<f64>| JointSpec {
        kind: JointKind::Revolute,
        axis: -Vector3::y(),
        placement: Isometry3::translation(x, 0.0, 0.0),
        link: l,
    };
    SerialChain::new(
        [
            joint(0.0, link(M1 * mass_scale, C1, 0.0009, I1)),
            joint(L1, link(M2 * mass_scale, C2, 0.0007, I2)),
        ],
        Vector3::new(0.0, 0.0, -G),
    )
    .unwrap()
}

fn hand() -> ToolPoint<f64> {
    ToolPoint {
        link: 1,
        point: Vector3::new(L2, 0.0, 0.0),
    }
}

/// A 3-joint arm with oblique axes and offsets (no symmetry to hide behind).
fn oblique() -> SerialChain<f64, 3> {
    let joint = |axis: Vector3<f64>, t: Vector3<f64>, rpy: (f64, f64, f64)| JointSpec {
        kind: JointKind::Revolute,
        axis,
        placement: Isometry3::from_parts(
            Translation3::from(t),
            UnitQuaternion::from_euler_angles(rpy.0, rpy.1, rpy.2),
        ),
        link: link(1.2, 0.1, 0.002, 0.01),
    };
    SerialChain::new(
        [
            joint(Vector3::z(), Vector3::new(0.0, 0.0, 0.1), (0.0, 0.0, 0.0)),
            joint(
                Vector3::new(0.1, 1.0, 0.2),
                Vector3::new(0.05, 0.0, 0.2),
                (0.3, 0.0, 0.2),
            ),
            joint(
                Vector3::new(0.0, 1.0, -0.3),
                Vector3::new(0.25, 0.02, 0.0),
                (0.0, -0.4, 0.1),
            ),
        ],
        Vector3::new(0.0, 0.0, -G),
    )
    .unwrap()
}

// ---------------------------------------------------------------- admittance

/// The continuous unit-step response of `1 / (M s^2 + C s + K)`, closed
/// form for each damping case.
fn step_response(a: &AxisImpedance<f64>, t: f64) -> f64 {
    let (m, c, k) = (a.mass, a.damping, a.stiffness);
    if m == 0.0 {
        return if c == 0.0 {
            1.0 / k
        } else if k == 0.0 {
            t / c
        } else {
            (1.0 - (-k * t / c).exp()) / k
        };
    }
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    if (zeta - 1.0).abs() < 1e-12 {
        (1.0 - (1.0 + wn * t) * (-wn * t).exp()) / k
    } else if zeta < 1.0 {
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let s = zeta / (1.0 - zeta * zeta).sqrt();
        (1.0 - (-zeta * wn * t).exp() * ((wd * t).cos() + s * (wd * t).sin())) / k
    } else {
        let r = (zeta * zeta - 1.0).sqrt();
        let (p1, p2) = (-wn * (zeta - r), -wn * (zeta + r));
        (1.0 + (p2 * (p1 * t).exp() - p1 * (p2 * t).exp()) / (p1 - p2)) / k
    }
}

const AXES: [AxisImpedance<f64>; 6] = [
    // Underdamped, critically damped, overdamped, seed 001 test 1 without
    // mass (K = 50 N/m, C = 50 N s/m), a pure damper, a static spring.
    AxisImpedance {
        mass: 1.0,
        damping: 2.0,
        stiffness: 100.0,
    },
    AxisImpedance {
        mass: 1.0,
        damping: 20.0,
        stiffness: 100.0,
    },
    AxisImpedance {
        mass: 2.0,
        damping: 170.0,
        stiffness: 50.0,
    },
    AxisImpedance {
        mass: 0.0,
        damping: 50.0,
        stiffness: 50.0,
    },
    AxisImpedance {
        mass: 0.0,
        damping: 50.0,
        stiffness: 0.0,
    },
    AxisImpedance {
        mass: 0.0,
        damping: 0.0,
        stiffness: 250.0,
    },
];

#[test]
fn admittance_step_is_the_sampled_continuous_step_and_settles_at_one_over_k() {
    let ts = 0.01;
    let mut filter = AdmittanceFilter::new(AXES, ts).unwrap();
    let force = SVector::<f64, 6>::repeat(1.0);
    for k in 0..3000 {
        let x = filter.step(&force);
        for (a, &xi) in AXES.iter().zip(x.iter()) {
            // The static spring answers at once; the others after the hold.
            let t = if a.mass == 0.0 && a.damping == 0.0 {
                0.0
            } else {
                k as f64 * ts
            };
            let want = step_response(a, t);
            assert!(
                (xi - want).abs() <= 1e-11 * (1.0 + want.abs()),
                "{a:?} k={k}: {xi} vs {want}"
            );
        }
    }
    // DC gain 1/K for every axis with a spring, after 200 s (the
    // overdamped axis' slow pole is 3.4 s).
    for _ in 0..17000 {
        filter.step(&force);
    }
    let x = filter.step(&force);
    for (a, &xi) in AXES.iter().zip(x.iter()) {
        if a.stiffness > 0.0 {
            assert!((xi * a.stiffness - 1.0).abs() < 1e-9, "{a:?}: {xi}");
        }
    }
}

#[test]
fn admittance_pulse_response_is_the_difference_of_steps() {
    let ts = 0.002;
    let mut filter = AdmittanceFilter::new(AXES, ts).unwrap();
    for k in 0..500 {
        let f = if k == 0 { 1.0 } else { 0.0 };
        let x = filter.step(&SVector::<f64, 6>::repeat(f));
        for (a, &xi) in AXES.iter().zip(x.iter()) {
            if a.mass == 0.0 && a.damping == 0.0 {
                assert_eq!(xi, f / a.stiffness);
                continue;
            }
            let t = k as f64 * ts;
            let want = step_response(a, t) - if k > 0 { step_response(a, t - ts) } else { 0.0 };
            assert!((xi - want).abs() <= 1e-12, "{a:?} k={k}: {xi} vs {want}");
        }
    }
}

#[test]
fn admittance_axes_are_independent_and_bad_input_is_named() {
    // Seed 001 section 6: one axis stiff (K = 250), the other compliant (50).
    let axes = [AXES[3], AXES[5]];
    let mut filter = AdmittanceFilter::new(axes, 0.01).unwrap();
    let mut x = SVector::zeros();
    for _ in 0..2000 {
        x = filter.reference(&Vector2::new(0.1, 0.2), &Vector2::new(10.0, 10.0));
    }
    assert!((x - Vector2::new(0.1 + 10.0 / 50.0, 0.2 + 10.0 / 250.0)).norm() < 1e-9);
    assert_eq!(
        filter.step(&Vector2::new(f64::NAN, 0.0)),
        filter.step(&Vector2::new(f64::INFINITY, 0.0))
    );
    let none = AxisImpedance {
        mass: 0.0,
        damping: 0.0,
        stiffness: 0.0,
    };
    assert_eq!(
        AdmittanceFilter::new([none], 0.01).unwrap_err(),
        Error::NotPositive("stiffness")
    );
    let negative = AxisImpedance {
        damping: -1.0,
        ..AXES[0]
    };
    assert_eq!(
        AdmittanceFilter::new([negative], 0.01).unwrap_err(),
        Error::Negative("damping")
    );
    assert_eq!(
        AdmittanceFilter::new([AXES[0]], 0.0).unwrap_err(),
        Error::NotPositive("ts")
    );
    // f32 follows f64.
    let a32 = AxisImpedance {
        mass: 1.0f32,
        damping: 2.0,
        stiffness: 100.0,
    };
    let mut f32_filter = AdmittanceFilter::new([a32], 0.01f32).unwrap();
    let mut f64_filter = AdmittanceFilter::new([AXES[0]], 0.01).unwrap();
    for _ in 0..300 {
        let a = f32_filter.step(&SVector::from([1.0f32]));
        let b = f64_filter.step(&SVector::from([1.0]));
        assert!((a.x as f64 - b.x).abs() < 1e-6);
    }
}

// ---------------------------------------------------------------- kinematics

proptest! {
    #[test]
    fn closed_form_ik_inverts_the_chain_and_agrees_with_dls(
        q1 in -3.0f64..3.0, q2 in -2.9f64..2.9, seed in 0usize..2,
    ) {
        let chain = if seed == 0 { seed001(1.0) } else { offset_arm() };
        let tool = if seed == 0 { hand() } else { offset_tool() };
        let arm = TwoLinkPlanar::new(&chain, &tool).unwrap();
        let q = SVector::<f64, 2>::new(q1, q2);
        let p = chain.point_position(&q, tool.link, &tool.point).unwrap();
        prop_assert!((arm.forward(&q) - p).norm() < 1e-12);
        let elbow = |s: &SVector<f64, 2>| arm.forward(s);
        let near = arm.inverse_nearest(&p, &q).unwrap();
        prop_assert!((near - q).norm() < 1e-6, "{near} vs {q}");
        for branch in [Elbow::Positive, Elbow::Negative] {
            let s = arm.inverse(&p, branch).unwrap();
            prop_assert!((elbow(&s) - p).norm() < 1e-9);
            prop_assert!((chain.point_position(&s, 1, &tool.point).unwrap() - p).norm() < 1e-9);
        }
        // The chain's damped least squares from a nearby start lands there
        // too, away from the stretched pose (where 1 nm of position is
        // microradians of joint).
        let start = q + SVector::<f64, 2>::new(0.02, -0.02);
        let jv = chain.jacobian(&q, 1, &tool.point).unwrap().fixed_rows::<3>(0).into_owned();
        let conditioned = jv.singular_values().min() > 0.02;
        if let (true, Ok(dls)) = (conditioned, chain.inverse_kinematics(&p, 1, &tool.point, &start, &[true; 2], &IkConfig::default())) {
            let closed = arm.inverse_nearest(&p, &dls.q).unwrap();
            let d = (closed - dls.q).map(|x| (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI);
            prop_assert!(d.norm() < 1e-6, "{} vs {}", closed, dls.q);
        }
    }
}

/// A two-link arm with opposite axes, a tilted plane and a tool off the
/// link's line, to exercise the sign, the offset angle and the axial offset.
fn offset_arm() -> SerialChain<f64, 2> {
    let tilt = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5);
    let joint = |axis: Vector3<f64>, placement: Isometry3<f64>| JointSpec {
        kind: JointKind::Revolute,
        axis,
        placement,
        link: link(1.0, 0.1, 0.001, 0.01),
    };
    SerialChain::new(
        [
            joint(
                Vector3::z(),
                Isometry3::from_parts(Translation3::new(0.1, 0.2, 0.3), tilt),
            ),
            joint(-Vector3::z(), Isometry3::translation(0.35, 0.05, 0.02)),
        ],
        Vector3::new(0.0, 0.0, -G),
    )
    .unwrap()
}

fn offset_tool() -> ToolPoint<f64> {
    ToolPoint {
        link: 1,
        point: Vector3::new(0.25, 0.08, -0.04),
    }
}

#[test]
fn closed_form_ik_refuses_what_it_cannot_solve() {
    let arm = TwoLinkPlanar::new(&seed001(1.0), &hand()).unwrap();
    let (l1, l2) = arm.lengths();
    assert!((l1 - L1).abs() < 1e-15 && (l2 - L2).abs() < 1e-15);
    let far = Vector3::new(0.8, 0.0, 0.0);
    assert_eq!(
        arm.inverse(&far, Elbow::Positive).unwrap_err(),
        Error::OutOfRange("target")
    );
    let off_plane = Vector3::new(0.5, 0.1, 0.0);
    assert_eq!(
        arm.inverse(&off_plane, Elbow::Positive).unwrap_err(),
        Error::OutOfRange("target")
    );
    assert_eq!(
        arm.inverse(&Vector3::new(f64::NAN, 0.0, 0.0), Elbow::Negative)
            .unwrap_err(),
        Error::NonFinite("target")
    );
    // Seed 001's positive elbow raises the forearm from the upper arm.
    let q = arm
        .inverse(&Vector3::new(0.5, 0.0, 0.1), Elbow::Positive)
        .unwrap();
    assert!(q.y > 0.0);
    let mut skew = seed001(1.0);
    let mut joints = *skew.joints();
    joints[1].axis = Vector3::new(0.0, -1.0, 0.1);
    skew = SerialChain::new(joints, skew.gravity()).unwrap();
    assert_eq!(
        TwoLinkPlanar::new(&skew, &hand()).unwrap_err(),
        Error::Inconsistent("axis")
    );
    let base_tool = ToolPoint { link: 0, ..hand() };
    assert_eq!(
        TwoLinkPlanar::new(&seed001(1.0), &base_tool).unwrap_err(),
        Error::OutOfRange("link")
    );
}

proptest! {
    /// `J^T w` is the virtual work of the wrench: `tau_j = F . dp/dq_j +
    /// M . dphi/dq_j`, by central differences of the tool's pose.
    #[test]
    fn joint_torques_are_the_virtual_work_of_the_wrench(
        q in proptest::array::uniform3(-2.0f64..2.0),
        w in proptest::array::uniform6(-20.0f64..20.0),
    ) {
        let chain = oblique();
        let tool = ToolPoint { link: 2, point: Vector3::new(0.2, -0.05, 0.1) };
        let q = SVector::from(q);
        let wrench = Wrench::from(w);
        let tau = joint_torques(&chain, &q, &tool, &wrench).unwrap();
        let h = 1e-6;
        for j in 0..3 {
            let mut dq = SVector::<f64, 3>::zeros();
            dq[j] = h;
            let plus = tool_pose(&chain, &(q + dq), &tool).unwrap();
            let minus = tool_pose(&chain, &(q - dq), &tool).unwrap();
            let dp = (plus.translation.vector - minus.translation.vector) / (2.0 * h);
            let dphi = (plus.rotation * minus.rotation.inverse()).scaled_axis() / (2.0 * h);
            let work = wrench.fixed_rows::<3>(0).dot(&dp) + wrench.fixed_rows::<3>(3).dot(&dphi);
            prop_assert!((tau[j] - work).abs() < 1e-6 * (1.0 + work.abs()), "{} vs {}", tau[j], work);
        }
    }

    /// Seed 004 eq. (3)-(4): the null-space row does not move the task, the
    /// augmented Jacobian is square and keeps `J_1` on top; the projector is
    /// `1 - pinv(J_1) J_1`.
    #[test]
    fn the_augmented_row_lies_in_the_null_space(
        q in proptest::array::uniform3(-2.0f64..2.0),
        b in proptest::array::uniform3(-1.0f64..1.0),
    ) {
        let chain = oblique();
        let tool = ToolPoint { link: 2, point: Vector3::new(0.2, -0.05, 0.1) };
        let axes = TaskAxes::<2>::new([true, false, true, false, false, false]).unwrap();
        let q = SVector::from(q);
        let j1 = axes.jacobian(&chain, &q, &tool).unwrap();
        let full = chain.jacobian(&q, 2, &tool.point).unwrap();
        prop_assert_eq!(j1.row(0), full.row(0));
        prop_assert_eq!(j1.row(1), full.row(2));
        let b = SVector::from(b);
        let j = augmented_jacobian(&j1, &[b]).unwrap();
        prop_assert_eq!(j.fixed_rows::<2>(0), j1.fixed_rows::<2>(0));
        prop_assert!((j1 * j.row(2).transpose()).norm() < 1e-12 * (1.0 + b.norm()));
        let pinv = j1.pseudo_inverse(1e-12).unwrap();
        let p = SMatrix::<f64, 3, 3>::identity() - pinv * j1;
        prop_assert!((null_space_projector(&j1).unwrap() - p).norm() < 1e-9);
    }
}

#[test]
fn augmented_jacobian_checks_its_rows() {
    let j1 = SMatrix::<f64, 2, 3>::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    assert_eq!(
        augmented_jacobian(&j1, &[]).unwrap_err(),
        Error::BufferLength("b")
    );
    let singular = SMatrix::<f64, 2, 3>::new(1.0, 0.0, 0.0, 2.0, 0.0, 0.0);
    assert_eq!(
        augmented_jacobian(&singular, &[SVector::repeat(0.1)]).unwrap_err(),
        Error::OutOfRange("jacobian")
    );
    assert_eq!(
        TaskAxes::<2>::new([true; 6]).unwrap_err(),
        Error::Inconsistent("axes")
    );
}

// ---------------------------------------------------------------- fusion

/// A wrench `F` applied at base point `p`, seen by three sensors on three
/// links at known poses: each reads `R_i^T F` and `R_i^T ((p - r_i) x F)`.
/// With their moments carried to the base origin every sensor gives
/// `(F, p x F)`; the hand sensor, at `p`, keeps its own (zero) moment.
#[test]
fn fusion_recovers_a_known_wrench_seen_by_three_sensors() {
    let chain = oblique();
    let q = SVector::<f64, 3>::new(0.4, -0.7, 1.1);
    let force = Vector3::new(3.0, -5.0, 8.0);
    let links = chain.forward_kinematics(&q);
    let mounts = [
        Isometry3::from_parts(
            Translation3::new(0.05, 0.02, 0.0),
            UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
        ),
        Isometry3::from_parts(
            Translation3::new(0.1, -0.03, 0.04),
            UnitQuaternion::from_euler_angles(-0.5, 0.4, 1.3),
        ),
        Isometry3::from_parts(
            Translation3::new(0.2, 0.0, 0.05),
            UnitQuaternion::from_euler_angles(2.0, -0.1, 0.7),
        ),
    ];
    let p = (links[2] * mounts[2]).translation.vector;
    let weights = [(0.2, 0.5), (0.3, 0.5), (0.5, 0.25)];
    let mut sensors = [SensorMount {
        link: 0,
        placement: Isometry3::identity(),
        force_weight: 0.0,
        moment_weight: 0.0,
        transfer: true,
    }; 3];
    let mut readings = [SVector::<f64, 6>::zeros(); 3];
    for i in 0..3 {
        let pose = links[i] * mounts[i];
        let r = pose.translation.vector;
        let f = pose.rotation.inverse() * force;
        let m = pose.rotation.inverse() * (p - r).cross(&force);
        readings[i] = SVector::<f64, 6>::new(f.x, f.y, f.z, m.x, m.y, m.z);
        sensors[i] = SensorMount {
            link: i,
            placement: mounts[i],
            force_weight: weights[i].0,
            moment_weight: weights[i].1,
            transfer: i < 2,
        };
    }
    assert!(readings[2].fixed_rows::<3>(3).norm() < 1e-12);
    let fused = ForceFusion::new(sensors)
        .unwrap()
        .fuse(&chain, &q, &readings)
        .unwrap();
    assert!((fused.fixed_rows::<3>(0) - force).norm() < 1e-12);
    let want = p.cross(&force) * (weights[0].1 + weights[1].1);
    assert!((fused.fixed_rows::<3>(3) - want).norm() < 1e-12);
    sensors[0].link = 3;
    assert_eq!(
        ForceFusion::new(sensors)
            .unwrap()
            .fuse(&chain, &q, &readings)
            .unwrap_err(),
        Error::OutOfRange("link")
    );
    sensors[0].force_weight = f64::NAN;
    assert_eq!(
        ForceFusion::new(sensors).unwrap_err(),
        Error::NonFinite("force_weight")
    );
}

// ---------------------------------------------------------------- task PID

fn xz() -> TaskAxes<2> {
    TaskAxes::new([true, false, true, false, false, false]).unwrap()
}

fn pid(kp: f64, ki: f64, kd: f64, ts: f64) -> PidConfig<f64> {
    PidConfig::builder(ts).gains(kp, ki, kd).build().unwrap()
}

#[test]
fn task_pid_is_j_transpose_of_the_axis_pids_and_compensates_gravity() {
    let chain = seed001(1.0);
    let ts = 0.002;
    let mut control = TaskPid::new([pid(400.0, 0.0, 0.0, ts), pid(900.0, 0.0, 0.0, ts)]).unwrap();
    let q = SVector::<f64, 2>::new(0.3, 0.7);
    let j = xz().jacobian(&chain, &q, &hand()).unwrap();
    let p = tool_pose(&chain, &q, &hand()).unwrap().translation.vector;
    let x = Vector2::new(p.x, p.z);
    let gx = chain.task_space_gravity(&q, &j).unwrap();
    // At the reference: eq. (25) leaves g^_x, and J^T J^-T g = g (RNEA).
    let u = control.update(&x, &x, &gx, &j);
    let rnea = chain
        .inverse_dynamics(&q, &SVector::zeros(), &SVector::zeros(), None)
        .unwrap();
    assert!((u - rnea).norm() < 1e-12 * rnea.norm());
    // Off it: u = J^T (K_p x~ + g^_x).
    let xd = x + Vector2::new(0.01, -0.02);
    let u = control.update(&xd, &x, &gx, &j);
    let want = j.transpose() * (Vector2::new(400.0 * 0.01, -900.0 * 0.02) + gx);
    assert!((u - want).norm() < 1e-12 * want.norm());
    assert!((control.task_command() - (Vector2::new(4.0, -18.0) + gx)).norm() < 1e-12);
    assert_eq!(
        TaskPid::new([pid(1.0, 0.0, 0.0, ts), pid(1.0, 0.0, 0.0, 0.001)]).unwrap_err(),
        Error::Inconsistent("ts")
    );
}

// ---------------------------------------------------------------- Theorem 1

/// Seed 001's arm in closed form (Siciliano et al. sec. 7.3.2): the mass
/// matrix, gravity torques (z up, angles from the horizontal), tool
/// position and Jacobian in the x-z plane.
fn two_link_mass(q: &Vector2<f64>) -> Matrix2<f64> {
    let c2 = q.y.cos();
    let m11 = M1 * C1 * C1 + I1 + M2 * (L1 * L1 + C2 * C2 + 2.0 * L1 * C2 * c2) + I2;
    let m12 = M2 * (C2 * C2 + L1 * C2 * c2) + I2;
    Matrix2::new(m11, m12, m12, M2 * C2 * C2 + I2)
}

fn two_link_gravity(q: &Vector2<f64>, scale: f64) -> Vector2<f64> {
    let (c1, c12) = (q.x.cos(), (q.x + q.y).cos());
    Vector2::new(
        scale * G * (M1 * C1 * c1 + M2 * (L1 * c1 + C2 * c12)),
        scale * G * M2 * C2 * c12,
    )
}

fn two_link_position(q: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(
        L1 * q.x.cos() + L2 * (q.x + q.y).cos(),
        L1 * q.x.sin() + L2 * (q.x + q.y).sin(),
    )
}

fn two_link_jacobian(q: &Vector2<f64>) -> Matrix2<f64> {
    let (s1, c1, s12, c12) = (q.x.sin(), q.x.cos(), (q.x + q.y).sin(), (q.x + q.y).cos());
    Matrix2::new(-L1 * s1 - L2 * s12, -L2 * s12, L1 * c1 + L2 * c12, L2 * c12)
}

/// The eigenvalues of a symmetric 2 x 2, in closed form.
fn eig2(m: &Matrix2<f64>) -> (f64, f64) {
    let mean = 0.5 * (m.m11 + m.m22);
    let r = (0.25 * (m.m11 - m.m22).powi(2) + m.m12 * m.m12).sqrt();
    (mean - r, mean + r)
}

#[test]
fn theorem1_bounds_match_a_brute_force_grid() {
    let chain = seed001(1.0);
    let model = seed001(0.9);
    let workspace = Workspace {
        lower: Vector2::new(-0.5, 0.4),
        upper: Vector2::new(0.8, 1.4),
        samples: 41,
    };
    let gains = DiagonalGains {
        kp: Vector2::new(60.0, 80.0),
        ki: Vector2::new(2.0, 3.0),
        kd: Vector2::new(5.0, 6.0),
    };
    let jac = |q: &SVector<f64, 2>| xz().jacobian(&chain, q, &hand());
    let report = check(&chain, jac, &workspace, &gains, Some(&model)).unwrap();

    // Brute force on the same nodes and on a grid four times finer.
    let fine = 161;
    let (mut lo, mut hi, mut lo_same, mut hi_same) = (f64::MAX, 0.0f64, f64::MAX, 0.0f64);
    let mut k_g = 0.0f64;
    let gx = |q: &Vector2<f64>| {
        two_link_jacobian(q).transpose().try_inverse().unwrap() * two_link_gravity(q, 1.0)
    };
    let node = |a: usize, b: usize| {
        Vector2::new(
            -0.5 + 1.3 * a as f64 / (fine - 1) as f64,
            0.4 + 1.0 * b as f64 / (fine - 1) as f64,
        )
    };
    for a in 0..fine {
        for b in 0..fine {
            let q = node(a, b);
            let jinv = two_link_jacobian(&q).try_inverse().unwrap();
            let (l, h) = eig2(&(jinv.transpose() * two_link_mass(&q) * jinv));
            lo = lo.min(l);
            hi = hi.max(h);
            if a % 4 == 0 && b % 4 == 0 {
                lo_same = lo_same.min(l);
                hi_same = hi_same.max(h);
            }
            // Lipschitz quotients in every direction (one degree apart)
            // from the checker's nodes, in task space.
            if a % 4 == 0 && b % 4 == 0 {
                let eps = 1e-6;
                for k in 0..180 {
                    let angle = k as f64 * std::f64::consts::PI / 180.0;
                    let r = q + Vector2::new(angle.cos(), angle.sin()) * eps;
                    let dx = (two_link_position(&q) - two_link_position(&r)).norm();
                    k_g = k_g.max((gx(&q) - gx(&r)).norm() / dx);
                }
            }
        }
    }
    assert!((report.inertia_min - lo_same).abs() < 1e-10 * lo_same);
    assert!((report.inertia_max - hi_same).abs() < 1e-10 * hi_same);
    assert!(report.inertia_min >= lo * (1.0 - 1e-12) && report.inertia_max <= hi * (1.0 + 1e-12));
    assert!(report.inertia_max > 0.95 * hi && report.inertia_min < 1.05 * lo);
    let plain = report.plain;
    assert!(
        (plain.k_g - k_g).abs() < 1e-3 * k_g,
        "{} vs {k_g}",
        plain.k_g
    );
    // beta and the margins from their formulas.
    let beta = (report.inertia_min * 60.0 / 3.0).sqrt();
    assert!((plain.beta - beta).abs() < 1e-12 * beta);
    assert!((plain.kp.margin - (60.0 - 1.5 * plain.k_g)).abs() < 1e-9);
    assert!((plain.ki.margin - (beta * 60.0 / report.inertia_max - 3.0)).abs() < 1e-9);
    assert!((plain.kd.margin - (5.0 - beta - report.inertia_max)).abs() < 1e-9);
    assert_eq!(
        plain.hold(),
        plain.kp.holds() && plain.ki.holds() && plain.kd.holds()
    );
    // The smallest gains satisfy eq. (21) with zero margin.
    let s = report.smallest;
    let at_min = DiagonalGains {
        kp: Vector2::repeat(s.kp * (1.0 + 1e-9)),
        ki: Vector2::repeat(s.ki_max * (1.0 - 1e-6)),
        kd: Vector2::repeat(s.kd * (1.0 + 1e-6)),
    };
    let again = check(&chain, jac, &workspace, &at_min, Some(&model)).unwrap();
    assert!(again.plain.hold(), "{:?}", again.plain);
    // Remark 2: g_x is linear in the masses, so a model 10 % light leaves
    // k~_g = 0.1 k_g, and the K_i bound is eq. (21)'s at K_p = 3/2 k~_g.
    let (comp, small) = report.compensated.unwrap();
    assert!((comp.k_g - 0.1 * plain.k_g).abs() < 1e-6 * plain.k_g);
    assert!((comp.ki.bound - 1.5 * comp.beta * comp.k_g / report.inertia_max).abs() < 1e-12);
    assert!((small.kp - 0.15 * plain.k_g).abs() < 1e-6 * plain.k_g);
}

#[test]
fn theorem1_refuses_bad_input() {
    let chain = seed001(1.0);
    let jac = |q: &SVector<f64, 2>| xz().jacobian(&chain, q, &hand());
    let gains = DiagonalGains {
        kp: Vector2::repeat(10.0),
        ki: Vector2::repeat(1.0),
        kd: Vector2::repeat(1.0),
    };
    let mut w = Workspace {
        lower: Vector2::new(0.0, 0.5),
        upper: Vector2::new(0.5, 1.0),
        samples: 3,
    };
    let bad = DiagonalGains {
        ki: Vector2::new(1.0, 0.0),
        ..gains
    };
    assert_eq!(
        check(&chain, jac, &w, &bad, None).unwrap_err(),
        Error::NotPositive("ki")
    );
    w.samples = 0;
    assert_eq!(
        check(&chain, jac, &w, &gains, None).unwrap_err(),
        Error::OutOfRange("samples")
    );
    w.samples = 3;
    w.lower.x = 1.0;
    assert_eq!(
        check(&chain, jac, &w, &gains, None).unwrap_err(),
        Error::Inconsistent("lower")
    );
    // Through the stretched (singular) pose.
    let through = Workspace {
        lower: Vector2::new(0.0, -0.5),
        upper: Vector2::new(0.5, 0.5),
        samples: 3,
    };
    assert_eq!(
        check(&chain, jac, &through, &gains, None).unwrap_err(),
        Error::OutOfRange("jacobian")
    );
}

// ---------------------------------------------------------------- PID admittance

#[test]
fn pid_admittance_integrates_eq15() {
    let (b, d, m) = (0.02, 0.5, 0.003);
    let ts = 0.01;
    let gains = AdmittanceGains {
        proportional: b,
        integral: d,
        derivative: m,
    };
    let mut adm = PidAdmittance::new([gains], 0.0, ts).unwrap();
    // A force ramp f_k = k Ts (N): x_d'_k = B f_k + D Ts sum_{j<k} f_j + M
    // (f_k - f_{k-1}) / Ts (no kick on the first sample), x_k = x_{k-1} + Ts x_d'_k.
    let mut x = 0.0;
    let mut integral = 0.0;
    for k in 0..400 {
        let f = k as f64 * ts;
        let derivative = if k == 0 { 0.0 } else { m };
        x += ts * (b * f + integral + derivative);
        integral += d * ts * f;
        let got = adm.step(&SVector::from([f])).x;
        assert!(
            (got - x).abs() < 1e-12 * (1.0 + x.abs()),
            "k={k}: {got} vs {x}"
        );
    }
    // Against the continuous x_d = B t^2/2 + D t^3/6 + M t for f = t: O(Ts).
    let t = 399.0 * ts;
    let exact = b * t * t / 2.0 + d * t * t * t / 6.0 + m * t;
    assert!((adm.position().x - exact).abs() < 0.01 * exact);
    assert_eq!(
        PidAdmittance::new(
            [AdmittanceGains {
                integral: -1.0,
                ..gains
            }],
            0.0,
            ts
        )
        .unwrap_err(),
        Error::Negative("integral")
    );
}

#[test]
fn tuning_rules_give_their_sources_gains() {
    let arm = HumanArm {
        gain: 2.0f64,
        time_constant: 0.3,
        damping_ratio: 0.7,
    };
    // Eq. (16) and its conversion to eq. (15)'s gains.
    let g = PidTuning::Seed004(arm).gains().unwrap();
    let a = g.admittance().unwrap();
    assert!((a.proportional - g.kc).abs() < 1e-15);
    assert!((a.proportional / a.integral - g.ti).abs() < 1e-12);
    assert!((a.derivative / a.proportional - g.td).abs() < 1e-12);
    assert!((g.ti / g.td - 150.0 * 0.7 / 0.3).abs() < 1e-9);
    assert!((g.kc * arm.gain / g.ti - 20.0 / 15.0).abs() < 1e-12);
    // Ziegler-Nichols and Cohen-Coon in their reaction-curve table's form,
    // with R = L / T and the "process rate" A = 1/K, B = T/L: ZN
    // Kc = 1.2 B A, Ti = 2 L, Td = L/2; CC Kc = A B (4/3 + R/4),
    // Ti = L (32 + 6 R) / (13 + 8 R), Td = 4 L / (11 + 2 R).
    for (k, t, l) in [(1.0f64, 1.0, 1.0), (2.5, 40.0, 7.0), (0.3, 2.0, 0.9)] {
        let p = DeadTimeProcess {
            gain: k,
            time_constant: t,
            dead_time: l,
        };
        let (a, b, r) = (1.0 / k, t / l, l / t);
        let zn = PidTuning::ZieglerNichols(p).gains().unwrap();
        assert!((zn.kc - 1.2 * a * b).abs() < 1e-12 * zn.kc);
        assert_eq!((zn.ti, zn.td), (2.0 * l, 0.5 * l));
        let cc = PidTuning::CohenCoon(p).gains().unwrap();
        assert!((cc.kc - a * b * (4.0 / 3.0 + r / 4.0)).abs() < 1e-12 * cc.kc);
        assert!((cc.ti - l * (32.0 + 6.0 * r) / (13.0 + 8.0 * r)).abs() < 1e-12 * cc.ti);
        assert!((cc.td - 4.0 * l / (11.0 + 2.0 * r)).abs() < 1e-12 * cc.td);
    }
    let r16 = PidTuning::Reference16(arm).gains().unwrap();
    assert!((r16.ti - 2.0 * 0.3 * 0.7).abs() < 1e-15);
    assert_eq!(
        PidTuning::Seed004(HumanArm {
            damping_ratio: 0.0,
            ..arm
        })
        .gains()
        .unwrap_err(),
        Error::NotPositive("damping_ratio")
    );
    let none = IdealPid {
        kc: 1.0,
        ti: f64::INFINITY,
        td: 0.0,
    };
    assert_eq!(none.admittance().unwrap().integral, 0.0);
}

// ---------------------------------------------------------------- impedance, hybrid, feed-forward

/// One link's eq. (1) is the rig's eq. (14): with `J = 1` and no
/// interaction, `tau = I a + S = -(eq. 14 with S negated)` (the rig's
/// torques lift, against the angle).
#[test]
fn eq1_on_one_joint_is_the_rigs_eq14() {
    let chain = SerialChain::new(
        [JointSpec {
            kind: JointKind::Revolute,
            axis: Vector3::y(),
            placement: Isometry3::identity(),
            link: link(3.0, 0.25, 0.001, 0.02),
        }],
        Vector3::new(0.0, 0.0, -G),
    )
    .unwrap();
    let imp = Impedance {
        stiffness: 3.1,
        damping: 0.4,
        inertia: 0.5,
    };
    let law = TaskImpedance::new([imp]).unwrap();
    let q = SVector::from([0.7]);
    let qd = SVector::from([0.3]);
    let state = TaskState {
        jacobian: SMatrix::identity(),
        bias: SVector::zeros(),
        position_error: SVector::from([0.05]),
        velocity_reference: SVector::from([0.1]),
        interaction: SVector::zeros(),
        friction: SVector::zeros(),
    };
    let tau = law.torques(&chain, &q, &qd, &state).unwrap();
    let inertia = chain.mass_matrix(&q)[(0, 0)];
    let s = chain.gravity_torques(&q)[0];
    let eq14 = imp.actuator_torque(inertia, -s, 0.05, 0.1 - 0.3, 0.0);
    assert!((tau[0] + eq14).abs() < 1e-12 * eq14.abs());
}

proptest! {
    /// Eq. (1) on seed 001's arm imposes the reference impedance: under the
    /// law's torques and the interaction force on the hand, forward
    /// dynamics gives the task acceleration `M^-1 (K e + B e' + F_int)`.
    #[test]
    fn eq1_imposes_the_target_impedance(
        q1 in -0.5f64..0.8, q2 in 0.4f64..1.4,
        qd in proptest::array::uniform2(-1.0f64..1.0),
        e in proptest::array::uniform2(-0.05f64..0.05),
        f in proptest::array::uniform2(-20.0f64..20.0),
    ) {
        let chain = seed001(1.0);
        let axes = [
            Impedance { stiffness: 50.0, damping: 50.0, inertia: 2.0 },
            Impedance { stiffness: 250.0, damping: 170.0, inertia: 3.0 },
        ];
        let law = TaskImpedance::new(axes).unwrap();
        let q = SVector::<f64, 2>::new(q1, q2);
        let qd = SVector::from(qd);
        let j = xz().jacobian(&chain, &q, &hand()).unwrap();
        let bias = xz().select(&chain.jacobian_bias(&q, &qd, 1, &hand().point).unwrap());
        let state = TaskState {
            jacobian: j,
            bias,
            position_error: SVector::from(e),
            velocity_reference: SVector::zeros(),
            interaction: SVector::from(f),
            friction: SVector::zeros(),
        };
        let tau = law.torques(&chain, &q, &qd, &state).unwrap();
        let wrench = ExternalWrench {
            link: 1,
            point: hand().point,
            force: Vector3::new(f[0], 0.0, f[1]),
            moment: Vector3::zeros(),
        };
        let qdd = chain.forward_dynamics(&q, &qd, &tau, Some(&wrench)).unwrap();
        let xdd = j * qdd + bias;
        let v = j * qd;
        for i in 0..2 {
            let want = (axes[i].stiffness * e[i] - axes[i].damping * v[i] + f[i]) / axes[i].inertia;
            prop_assert!((xdd[i] - want).abs() < 1e-8 * (1.0 + want.abs()), "{} vs {}", xdd[i], want);
        }
    }
}

#[test]
fn selection_splits_the_axes() {
    let s = Selection {
        position: [true, false, true],
    };
    let p = Vector3::new(1.0, 2.0, 3.0);
    let f = Vector3::new(10.0, 20.0, 30.0);
    assert_eq!(s.position_part(&p), Vector3::new(1.0, 0.0, 3.0));
    assert_eq!(s.force_part(&f), Vector3::new(0.0, 20.0, 0.0));
    assert_eq!(s.combine(&p, &f), Vector3::new(1.0, 20.0, 3.0));
    assert_eq!(s.position_part(&p) + s.force_part(&p), p);
}

proptest! {
    /// Seed 001 Fig. 10: the feed-forward torques are what the RNEA needs
    /// beyond gravity to hold the arm against the wrench, `RNEA(w) - g`.
    #[test]
    fn force_feed_forward_cancels_the_wrench_at_the_joints(
        q in proptest::array::uniform3(-2.0f64..2.0),
        w in proptest::array::uniform6(-20.0f64..20.0),
    ) {
        let chain = oblique();
        let tool = ToolPoint { link: 2, point: Vector3::new(0.2, -0.05, 0.1) };
        let gains = SVector::<f64, 3>::new(0.5, -0.2, 0.0);
        let ff = ForceFeedForward::new(tool, gains).unwrap();
        let q = SVector::from(q);
        let wrench = Wrench::from(w);
        let external = ExternalWrench {
            link: 2,
            point: tool.point,
            force: wrench.fixed_rows::<3>(0).into_owned(),
            moment: wrench.fixed_rows::<3>(3).into_owned(),
        };
        let zero = SVector::zeros();
        let with = chain.inverse_dynamics(&q, &zero, &zero, Some(&external)).unwrap();
        let without = chain.gravity_torques(&q);
        let tau = ff.torques(&chain, &q, &wrench).unwrap();
        prop_assert!((tau - (with - without)).norm() < 1e-9 * (1.0 + tau.norm()));
        let u = ff.commands(&chain, &q, &wrench).unwrap();
        prop_assert!((u - tau.component_mul(&gains)).norm() < 1e-12 * (1.0 + u.norm()));
    }
}

#[test]
fn force_feed_forward_checks_its_parameters() {
    let tool = ToolPoint {
        link: 3,
        point: Vector3::zeros(),
    };
    assert_eq!(
        ForceFeedForward::<f64, 3>::new(tool, SVector::zeros()).unwrap_err(),
        Error::OutOfRange("link")
    );
    assert_eq!(
        ForceFeedForward::new(
            ToolPoint { link: 0, ..tool },
            SVector::<f64, 3>::repeat(f64::NAN)
        )
        .unwrap_err(),
        Error::NonFinite("gains")
    );
}

// ---------------------------------------------------------------- the Fig. 10 stage

fn arm_readings(q: &SVector<f64, 2>, wrench: Wrench<f64>) -> ArmMeasurements<f64, 2> {
    let mut joints = [Measurements::zero(); 2];
    for (m, &a) in joints.iter_mut().zip(q.iter()) {
        m.angle = a;
    }
    let mut wrenches = [Wrench::zeros(); MAX_FORCE_SENSORS];
    wrenches[1] = wrench;
    ArmMeasurements { joints, wrenches }
}

fn fig10_stage() -> AdmittanceStage<f64> {
    // Seed 001 section 6: x compliant (test 1, K = C = 50), z stiff (test 4,
    // K = C = 250), no mass.
    let impedances = [
        AxisImpedance {
            mass: 0.0,
            damping: 50.0,
            stiffness: 50.0,
        },
        AxisImpedance {
            mass: 0.0,
            damping: 250.0,
            stiffness: 250.0,
        },
    ];
    AdmittanceStage::new(&seed001(1.0), &hand(), xz(), impedances, 1, 0.01).unwrap()
}

#[test]
fn the_fig10_stage_moves_the_demand_by_the_filtered_force() {
    let chain = seed001(1.0);
    let mut stage = fig10_stage();
    let q0 = SVector::<f64, 2>::new(0.2, 1.2);
    let planned = chain.point_position(&q0, 1, &hand().point).unwrap();
    // No force: the demand is the planned position's inverse kinematics.
    let t = stage.step(planned, &arm_readings(&q0, Wrench::zeros()));
    assert!((t.position - q0).norm() < 1e-9);
    // A push (4 N along x, 10 N along z, a moment the task ignores): the
    // demand's tool position settles at x_p + (F_x / K_x, F_z / K_z) (both
    // time constants C / K are 1 s; 30 s here).
    let push = Wrench::new(4.0, 0.0, 10.0, 1.0, 2.0, 3.0);
    let mut last = t;
    for _ in 0..3000 {
        last = stage.step(planned, &arm_readings(&last.position, push));
    }
    let reached = chain
        .point_position(&last.position, 1, &hand().point)
        .unwrap();
    let want = planned + Vector3::new(4.0 / 50.0, 0.0, 10.0 / 250.0);
    assert!((reached - want).norm() < 1e-9, "{reached} vs {want}");
    assert!(last.velocity.norm() < 1e-6);
    // A planned point out of reach holds the last demand.
    let held = stage.step(
        Vector3::new(2.0, 0.0, 0.0),
        &arm_readings(&last.position, push),
    );
    assert_eq!(held.position, last.position);
    assert_eq!(held.velocity, Vector2::zeros());
    stage.reset();
    let again = stage.step(planned, &arm_readings(&q0, Wrench::zeros()));
    assert!((again.position - q0).norm() < 1e-9);
}

#[test]
fn the_fig10_stage_chains_with_the_joint_space_stage() {
    let chain = seed001(1.0);
    let ts = 0.01;
    // Motor joints under P laws (deg in, N m out): what the loop commands
    // is K_p times the demand's error in degrees.
    let law = LawConfig::Pid(pid(0.5, 0.0, 0.0, ts));
    let joint = JointSpaceConfig::new(
        ts,
        [
            JointLoopConfig::Motor { law },
            JointLoopConfig::Motor { law },
        ],
        chain,
    )
    .build()
    .unwrap();
    let stages = Chain::new(fig10_stage(), *joint.stages());
    let mut control = ControlLoop::new(stages, ts, joint.safe_command()).unwrap();
    let q0 = SVector::<f64, 2>::new(0.2, 0.6);
    let planned = chain.point_position(&q0, 1, &hand().point).unwrap();
    let mut mirror = fig10_stage();
    let still = arm_readings(&q0, Wrench::zeros());
    mirror.step(planned, &still);
    let u = control.tick(planned, &still);
    assert!(u.motor_torque.norm() < 1e-6, "{}", u.motor_torque);
    // A push along x: the demand moves and the joint laws push toward it.
    let pushed = arm_readings(&q0, Wrench::new(10.0, 0.0, 0.0, 0.0, 0.0, 0.0));
    for _ in 0..5 {
        let demand = mirror.step(planned, &pushed);
        let u = control.tick(planned, &pushed);
        let want = (demand.position - q0) * (0.5 * 180.0 / std::f64::consts::PI);
        assert!(
            (u.motor_torque - want).norm() < 1e-9 * (1.0 + want.norm()),
            "{} vs {want}",
            u.motor_torque
        );
    }
    assert!(control.fault().is_none());
}

// ---------------------------------------------------------------- the hybrid task stage

use super::hybrid_stage::{HybridPath, HybridTarget, HybridTaskConfig};
use crate::sim::setpoint::Reference;

/// Seed 001's arm: x force-controlled (a wall normal to x), z on position.
fn hybrid_config(force_kp: f64, force_ki: f64) -> HybridTaskConfig<f64, 2> {
    let ts = 0.001;
    HybridTaskConfig {
        model: seed001(1.0),
        tool: hand(),
        axes: xz(),
        impedance: TaskImpedance::new([
            Impedance {
                stiffness: 0.0,
                damping: 40.0,
                inertia: 2.0,
            },
            Impedance {
                stiffness: 400.0,
                damping: 60.0,
                inertia: 2.0,
            },
        ])
        .unwrap(),
        selection: Selection {
            position: [false, true],
        },
        force: [pid(force_kp, force_ki, 0.0, ts); 2],
        site: 1,
        ts,
    }
}

#[test]
fn hybrid_stage_holds_gravity_and_pushes_with_the_set_force() {
    let q = SVector::<f64, 2>::new(0.3, 0.9);
    let mut stage = hybrid_config(0.0, 0.0).build().unwrap();
    let x = stage.task_position(&q).unwrap();
    let j = xz().jacobian(&seed001(1.0), &q, &hand()).unwrap();
    let g = seed001(1.0).gravity_torques(&q);
    // At the position demand, at rest, the wall pushing back with exactly
    // the demanded 15 N: the target impedance has nothing to accelerate,
    // so the torques are gravity plus J^T of the 15 N the arm exerts.
    let target = HybridTarget {
        position: x,
        velocity: SVector::zeros(),
        force: SVector::<f64, 2>::new(15.0, 0.0),
    };
    let on_arm = Wrench::from([-15.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let tau = stage.step(target, &arm_readings(&q, on_arm)).motor_torque;
    let want = g + j.transpose() * SVector::<f64, 2>::new(15.0, 0.0);
    assert!((tau - want).norm() < 1e-10, "{tau} vs {want}");
    // Out of contact the force axis accelerates at f_d / M (from rest):
    // forward dynamics under the torques gives it, the position axis 0.
    let mut stage = hybrid_config(0.0, 0.0).build().unwrap();
    let tau = stage
        .step(target, &arm_readings(&q, Wrench::zeros()))
        .motor_torque;
    let qdd = seed001(1.0)
        .forward_dynamics(&q, &SVector::zeros(), &tau, None)
        .unwrap();
    let xdd = j * qdd;
    assert!(
        (xdd[0] - 15.0 / 2.0).abs() < 1e-9 && xdd[1].abs() < 1e-9,
        "{xdd}"
    );
}

#[test]
fn hybrid_stage_force_pid_adds_to_the_set_force_and_holds_at_a_singular_pose() {
    // A PI on the force error: the wall pushes back 10 N for a 15 N demand,
    // so the commanded force is 15 + kp (15 - 10) on the first tick.
    let q = SVector::<f64, 2>::new(0.3, 0.9);
    let kp = 0.5;
    let mut stage = hybrid_config(kp, 0.0).build().unwrap();
    let x = stage.task_position(&q).unwrap();
    let target = HybridTarget {
        position: x,
        velocity: SVector::zeros(),
        force: SVector::<f64, 2>::new(15.0, 0.0),
    };
    let on_arm = Wrench::from([-10.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let tau = stage.step(target, &arm_readings(&q, on_arm)).motor_torque;
    let chain = seed001(1.0);
    let j = xz().jacobian(&chain, &q, &hand()).unwrap();
    // a_x = (F_int + u) / M with u = 15 + 0.5 * 5, F_int = -10
    let ax = (-10.0 + 15.0 + kp * 5.0) / 2.0;
    let qdd = j.try_inverse().unwrap() * SVector::<f64, 2>::new(ax, 0.0);
    let want = chain
        .inverse_dynamics(&q, &SVector::zeros(), &qdd, None)
        .unwrap()
        - j.transpose() * SVector::<f64, 2>::new(-10.0, 0.0);
    assert!((tau - want).norm() < 1e-9, "{tau} vs {want}");
    // Stretched straight, J is singular: the last command holds.
    let straight = SVector::<f64, 2>::new(0.3, 0.0);
    let out = stage.step(target, &arm_readings(&straight, on_arm));
    assert_eq!(out.motor_torque, tau);
    // a degree from straight eq. (1) still acts: new, finite torques
    let bent = SVector::<f64, 2>::new(0.3, 0.02);
    let out = stage.step(target, &arm_readings(&bent, on_arm));
    assert!(out.motor_torque != tau && out.motor_torque.iter().all(|t| t.is_finite()));
}

#[test]
fn hybrid_stage_checks_its_configuration_and_its_path() {
    let mut c = hybrid_config(0.0, 0.0);
    c.axes = TaskAxes::new([true, false, false, false, true, false]).unwrap();
    assert_eq!(c.build().unwrap_err(), Error::Inconsistent("axes"));
    let mut c = hybrid_config(0.0, 0.0);
    c.site = MAX_FORCE_SENSORS;
    assert_eq!(c.build().unwrap_err(), Error::OutOfRange("site"));
    let mut c = hybrid_config(0.0, 0.0);
    c.tool.link = 2;
    assert_eq!(c.build().unwrap_err(), Error::OutOfRange("link"));
    let mut c = hybrid_config(0.0, 0.0);
    c.force[1] = pid(1.0, 0.0, 0.0, 0.002);
    assert_eq!(c.build().unwrap_err(), Error::Inconsistent("ts"));
    let t = |x: f64| HybridTarget {
        position: SVector::<f64, 2>::new(x, 0.0),
        velocity: SVector::<f64, 2>::new(1.0, 0.0),
        force: SVector::zeros(),
    };
    assert_eq!(
        HybridPath::<f64, 2>::new(&[], 0.01).unwrap_err(),
        Error::BufferLength("samples")
    );
    assert_eq!(
        HybridPath::new(&[t(f64::NAN)], 0.01).unwrap_err(),
        Error::NonFinite("samples")
    );
    let samples = [t(1.0), t(2.0)];
    let mut path = HybridPath::new(&samples, 0.01).unwrap();
    assert_eq!(path.next_value(), t(1.0));
    assert_eq!(path.next_value(), t(2.0));
    // after the end: the last position, at rest
    let held = path.next_value();
    assert_eq!(
        (held.position, held.velocity),
        (t(2.0).position, SVector::zeros())
    );
}
