//! Tests of the dynamics module: identities that tie the algorithms to
//! each other and to finite differences, on random chains (proptest), the
//! DH constructors against hand-built tables, f32 against f64, energy
//! conservation under RK4, and the named errors.

use super::*;
use crate::error::Error;
use crate::presets::seed003::seed003_chain;
use crate::real::Real;
use crate::sim::integrate::rk4_step;
use nalgebra::{
    Isometry3, Matrix3, Quaternion, Rotation3, SMatrix, SVector, Translation3, UnitQuaternion,
    Vector3,
};
use proptest::prelude::*;

include!("../../../../benches/dynamics_models.rs");

/// Numbers drawn per joint by [`chain_from`].
const PER_JOINT: usize = 20;
/// Numbers drawn for the state and a wrench by [`State::from`].
const PER_STATE: usize = 10;

fn rotation(v: &[f64]) -> Rotation3<f64> {
    Rotation3::from_scaled_axis(Vector3::new(v[0], v[1], v[2]) * std::f64::consts::PI)
}

/// A random chain from numbers in [-1, 1]: per joint a kind (one in four
/// prismatic), an axis, a rotated and shifted placement, a mass of
/// 0.2..4.2 kg, an offset centre of mass and a full, physically consistent
/// inertia tensor (principal second moments of 0.001..0.051 kg m^2 per kg,
/// rotated).
fn chain_from<T: Real, const N: usize>(v: &[f64]) -> SerialChain<T, N> {
    let mut joints = [JointSpec {
        kind: JointKind::Revolute,
        axis: Vector3::z(),
        placement: Isometry3::identity(),
        link: LinkInertia::massless(),
    }; N];
    for (j, p) in joints.iter_mut().zip(v.chunks(PER_JOINT)) {
        let kind = if p[0] > 0.5 {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let mut axis = Vector3::new(p[1], p[2], p[3]);
        if axis.norm() < 0.1 {
            axis.z += 0.5;
        }
        let rot = UnitQuaternion::from_rotation_matrix(&rotation(&p[4..7]));
        let trans = Vector3::new(p[7], p[8], p[9]) * 0.3;
        let mass = 2.2 + 2.0 * p[10];
        let com = Vector3::new(p[11], p[12], p[13]) * 0.2;
        let s = Vector3::new(p[14], p[15], p[16]).map(|x| (0.026 + 0.025 * x) * mass);
        let principal = Matrix3::from_diagonal(&Vector3::new(s.y + s.z, s.x + s.z, s.x + s.y));
        let r = rotation(&p[17..20]).into_inner();
        let inertia = r * principal * r.transpose();
        *j = JointSpec {
            kind,
            axis: axis.map(T::lit),
            placement: Isometry3::from_parts(
                Translation3::from(trans.map(T::lit)),
                UnitQuaternion::new_normalize(Quaternion::from(
                    rot.into_inner().coords.map(T::lit),
                )),
            ),
            link: LinkInertia {
                mass: T::lit(mass),
                com: com.map(T::lit),
                inertia: inertia.map(T::lit),
            },
        };
    }
    SerialChain::new(joints, Vector3::new(0.3, -1.2, -9.81).map(T::lit)).unwrap()
}

/// A state and a wrench from numbers in [-1, 1].
struct State<const N: usize> {
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    qdd: SVector<f64, N>,
    wrench: ExternalWrench<f64>,
}

impl<const N: usize> State<N> {
    fn from(v: &[f64]) -> Self {
        let vec = |k: usize, scale: f64| SVector::<f64, N>::from_fn(|i, _| v[k * N + i] * scale);
        let w = &v[3 * N..];
        State {
            q: vec(0, std::f64::consts::PI),
            qd: vec(1, 2.0),
            qdd: vec(2, 5.0),
            wrench: ExternalWrench {
                link: (((w[0] + 1.0) * 0.5 * N as f64) as usize).min(N - 1),
                point: Vector3::new(w[1], w[2], w[3]) * 0.3,
                force: Vector3::new(w[4], w[5], w[6]) * 20.0,
                moment: Vector3::new(w[7], w[8], w[9]) * 5.0,
            },
        }
    }
}

fn inputs(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1.0f64..1.0, n * PER_JOINT + 3 * n + PER_STATE)
}

fn split<const N: usize>(v: &[f64]) -> (SerialChain<f64, N>, State<N>) {
    let (c, s) = v.split_at(N * PER_JOINT);
    (chain_from(c), State::from(s))
}

fn unit<const N: usize>(j: usize) -> SVector<f64, N> {
    SVector::from_fn(|i, _| if i == j { 1.0 } else { 0.0 })
}

/// The same chain composed naively from the user's table (4x4 products of
/// placement and Rodrigues rotation about the user's axis): independent of
/// the kernel's canonical frames.
fn naive_poses<const N: usize>(
    c: &SerialChain<f64, N>,
    q: &SVector<f64, N>,
) -> [Isometry3<f64>; N] {
    let mut pose = Isometry3::identity();
    let mut out = [Isometry3::identity(); N];
    for i in 0..N {
        let j = &c.joints()[i];
        let motion = match j.kind {
            JointKind::Revolute => Isometry3::rotation(j.axis * q[i]),
            JointKind::Prismatic => {
                Isometry3::translation(j.axis.x * q[i], j.axis.y * q[i], j.axis.z * q[i])
            }
        };
        pose = pose * j.placement * motion;
        out[i] = pose;
    }
    out
}

fn check_kinematics<const N: usize>(v: &[f64]) -> Result<(), TestCaseError> {
    let (c, s) = split::<N>(v);
    let fk = c.forward_kinematics(&s.q);
    let naive = naive_poses(&c, &s.q);
    for (a, b) in fk.iter().zip(naive.iter()) {
        prop_assert!(
            (a.to_homogeneous() - b.to_homogeneous()).norm() < 1e-12,
            "FK {a} vs {b}"
        );
    }
    let link = s.wrench.link;
    let p = s.wrench.point;
    let pos = c.point_position(&s.q, link, &p).unwrap();
    prop_assert!((pos - naive[link].transform_point(&p.into()).coords).norm() < 1e-12);
    let jac = c.jacobian(&s.q, link, &p).unwrap();
    let h = 1e-6;
    for k in 0..N {
        let dq = unit::<N>(k) * h;
        let fd = (c.point_position(&(s.q + dq), link, &p).unwrap()
            - c.point_position(&(s.q - dq), link, &p).unwrap())
            / (2.0 * h);
        let col = jac.column(k);
        prop_assert!(
            (col.fixed_rows::<3>(0) - fd).norm() < 1e-7,
            "linear column {k}: {} vs {fd}",
            col.fixed_rows::<3>(0)
        );
        // Angular velocity: [w]x = dR/dq R^T.
        let r = fk[link].rotation.to_rotation_matrix().into_inner();
        let rp = c.forward_kinematics(&(s.q + dq))[link]
            .rotation
            .to_rotation_matrix()
            .into_inner();
        let rm = c.forward_kinematics(&(s.q - dq))[link]
            .rotation
            .to_rotation_matrix()
            .into_inner();
        let w = (rp - rm) / (2.0 * h) * r.transpose();
        let w = Vector3::new(
            w[(2, 1)] - w[(1, 2)],
            w[(0, 2)] - w[(2, 0)],
            w[(1, 0)] - w[(0, 1)],
        ) * 0.5;
        prop_assert!(
            (col.fixed_rows::<3>(3) - w).norm() < 1e-7,
            "angular column {k}"
        );
        if k > link {
            prop_assert!(col.norm() == 0.0, "column {k} after link {link} not zero");
        }
    }
    // J'(q, qd) qd = d/dt (J(q + t qd) qd) at t = 0.
    let bias = c.jacobian_bias(&s.q, &s.qd, link, &p).unwrap();
    let fd = (c.jacobian(&(s.q + s.qd * h), link, &p).unwrap()
        - c.jacobian(&(s.q - s.qd * h), link, &p).unwrap())
        * s.qd
        / (2.0 * h);
    prop_assert!(
        (bias - fd).norm() < 1e-6 * (1.0 + fd.norm()),
        "bias {bias} vs {fd}"
    );
    Ok(())
}

fn check_dynamics<const N: usize>(v: &[f64]) -> Result<(), TestCaseError> {
    let (c, s) = split::<N>(v);
    let zero = SVector::<f64, N>::zeros();
    let m = c.mass_matrix(&s.q);
    let scale = m.norm();
    prop_assert!(
        (m - m.transpose()).norm() <= 1e-14 * scale,
        "M not symmetric"
    );
    let chol = m.cholesky();
    prop_assert!(chol.is_some(), "M not positive definite: {m}");
    let l = chol.unwrap().l();
    prop_assert!(
        l.diagonal().min() > 1e-9 * scale.sqrt(),
        "M nearly singular: {l}"
    );
    // M columns from the RNEA: M e_j = ID(q, 0, e_j) - g(q).
    let g = c.gravity_torques(&s.q);
    for k in 0..N {
        let col = c.inverse_dynamics(&s.q, &zero, &unit(k), None).unwrap() - g;
        prop_assert!(
            (col - m.column(k)).norm() <= 1e-12 * (scale + g.norm()),
            "M column {k}"
        );
    }
    // ID at rest is gravity; ID at qdd = 0 is gravity + Coriolis.
    prop_assert_eq!(c.inverse_dynamics(&s.q, &zero, &zero, None).unwrap(), g);
    let cqd = c.coriolis_torques(&s.q, &s.qd);
    let id0 = c.inverse_dynamics(&s.q, &s.qd, &zero, None).unwrap();
    prop_assert!((id0 - g - cqd).norm() <= 1e-12 * (1.0 + id0.norm()));
    // Full ID = M qdd + C qd + g.
    let id = c.inverse_dynamics(&s.q, &s.qd, &s.qdd, None).unwrap();
    let sum = m * s.qdd + cqd + g;
    prop_assert!((id - sum).norm() <= 1e-12 * (1.0 + sum.norm()));
    // The external wrench enters as -J^T (force, moment).
    let w = &s.wrench;
    let jac = c.jacobian(&s.q, w.link, &w.point).unwrap();
    let wrench6 = SVector::<f64, 6>::new(
        w.force.x, w.force.y, w.force.z, w.moment.x, w.moment.y, w.moment.z,
    );
    let id_w = c.inverse_dynamics(&s.q, &s.qd, &s.qdd, Some(w)).unwrap();
    let expect = id - jac.transpose() * wrench6;
    prop_assert!(
        (id_w - expect).norm() <= 1e-12 * (1.0 + expect.norm()),
        "wrench: {id_w} vs {expect}"
    );
    // Skew symmetry of Mdot - 2C: qd^T Mdot qd = 2 qd^T C(q, qd) qd.
    let h = 1e-6;
    let mdot = (c.mass_matrix(&(s.q + s.qd * h)) - c.mass_matrix(&(s.q - s.qd * h))) / (2.0 * h);
    let lhs = (s.qd.transpose() * mdot * s.qd)[0];
    let rhs = 2.0 * s.qd.dot(&cqd);
    prop_assert!(
        (lhs - rhs).abs() <= 1e-6 * (1.0 + scale * s.qd.norm_squared() * (1.0 + s.qd.norm())),
        "qd' Mdot qd = {lhs}, 2 qd' C qd = {rhs}"
    );
    // Forward dynamics inverts inverse dynamics, with and without a wrench.
    let tau = s.qdd * 4.0;
    for ext in [None, Some(w)] {
        let qdd = c.forward_dynamics(&s.q, &s.qd, &tau, ext).unwrap();
        let back = c.inverse_dynamics(&s.q, &s.qd, &qdd, ext).unwrap();
        let bias = c.inverse_dynamics(&s.q, &s.qd, &zero, ext).unwrap();
        let tol = 1e-11 * (scale * qdd.norm() + tau.norm() + bias.norm());
        prop_assert!((back - tau).norm() <= tol, "ID(FD(tau)) = {back} vs {tau}");
    }
    // Energies: T = qd' M qd / 2, and dU/dq = g(q).
    let t = c.kinetic_energy(&s.q, &s.qd);
    let t_m = 0.5 * (s.qd.transpose() * m * s.qd)[0];
    prop_assert!(
        (t - t_m).abs() <= 1e-12 * (1.0 + t_m.abs()),
        "T = {t} vs {t_m}"
    );
    for k in 0..N {
        let dq = unit::<N>(k) * h;
        let du = (c.potential_energy(&(s.q + dq)) - c.potential_energy(&(s.q - dq))) / (2.0 * h);
        prop_assert!(
            (du - g[k]).abs() <= 1e-6 * (1.0 + g.norm()),
            "dU/dq{k} = {du} vs g = {}",
            g[k]
        );
    }
    // Potential energy against the naive poses and the user's centres of mass.
    let naive = naive_poses(&c, &s.q);
    let u: f64 = c
        .joints()
        .iter()
        .zip(naive.iter())
        .map(|(j, pose)| {
            -j.link.mass
                * c.gravity()
                    .dot(&pose.transform_point(&j.link.com.into()).coords)
        })
        .sum();
    prop_assert!((u - c.potential_energy(&s.q)).abs() <= 1e-12 * (1.0 + u.abs()));
    Ok(())
}

fn check_task_space<const N: usize>(v: &[f64]) -> Result<(), TestCaseError> {
    let (c, s) = split::<N>(v);
    // A square Jacobian: N rows of the 6 x N one, padded with identity rows
    // where N > 6 (an augmented Jacobian, as seed 004's null-space rows).
    let full = c.jacobian(&s.q, N - 1, &s.wrench.point).unwrap();
    let j = SMatrix::<f64, N, N>::from_fn(|r, k| {
        if r < 6 {
            full[(r, k)]
        } else if r == k {
            1.0
        } else {
            0.0
        }
    });
    let m = c.mass_matrix(&s.q);
    let g = c.gravity_torques(&s.q);
    match (
        c.task_space_inertia(&s.q, &j),
        c.task_space_gravity(&s.q, &j),
    ) {
        (Ok(mx), Ok(gx)) => {
            // J^T M_x J = M and J^T g_x = g.
            // M_x = J^-T M J^-1 goes through J^-1 twice: the identity
            // holds to about cond(J)^2 eps (the kernel refuses cond(J)
            // above 1 / (64 eps)), as a fixed 1e-6 did not for a J with
            // cond 4e5.
            let inv = j.try_inverse().unwrap();
            let n1 = |a: &SMatrix<f64, N, N>| {
                a.column_iter()
                    .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
                    .fold(0.0, f64::max)
            };
            let cond = n1(&j) * n1(&inv);
            let err = (j.transpose() * mx * j - m).norm() / m.norm();
            prop_assert!(
                err <= 1e-9 + 4.0 * cond * cond * f64::EPSILON,
                "{err:e} at cond {cond:e}"
            );
            prop_assert!((j.transpose() * gx - g).norm() <= 1e-6 * (1.0 + g.norm()));
        }
        (Err(a), Err(b)) => {
            prop_assert_eq!(a, Error::OutOfRange("jacobian"));
            prop_assert_eq!(b, Error::OutOfRange("jacobian"));
        }
        other => prop_assert!(false, "inertia and gravity disagree: {other:?}"),
    }
    Ok(())
}

macro_rules! property_tests {
    ($($name:ident: $n:literal),*) => {$(
        mod $name {
            use super::*;
            proptest! {
                #![proptest_config(ProptestConfig::with_cases(96))]
                #[test]
                fn kinematics(v in inputs($n)) { check_kinematics::<$n>(&v)?; }
                #[test]
                fn dynamics(v in inputs($n)) { check_dynamics::<$n>(&v)?; }
                #[test]
                fn task_space(v in inputs($n)) { check_task_space::<$n>(&v)?; }
            }
        }
    )*};
}

property_tests!(n1: 1, n2: 2, n3: 3, n7: 7, n8: 8);

// ---------------------------------------------------------------------------
// Energy conservation under RK4.

fn energy_drift(
    chain: &SerialChain<f64, 7>,
    q0: SVector<f64, 7>,
    dt: f64,
    seconds: f64,
) -> (f64, f64) {
    let energy = |x: &SMatrix<f64, 2, 7>| {
        let (q, qd) = (x.row(0).transpose(), x.row(1).transpose());
        chain.kinetic_energy(&q, &qd) + chain.potential_energy(&q)
    };
    let mut x = SMatrix::<f64, 2, 7>::zeros();
    x.set_row(0, &q0.transpose());
    let e0 = energy(&x);
    let mut worst: f64 = 0.0;
    let mut swing: f64 = 0.0;
    for _ in 0..(seconds / dt).round() as usize {
        x = rk4_step(chain, &x, &SVector::zeros(), dt);
        worst = worst.max((energy(&x) - e0).abs());
        swing = swing.max(chain.kinetic_energy(&x.row(0).transpose(), &x.row(1).transpose()));
    }
    (worst, swing)
}

#[test]
fn passive_chain_conserves_energy_under_rk4() {
    // The seed 003 arm released from rest below the horizontal (shoulder
    // pitch 2.4 rad from upright): a regular swing of some 5 J.
    let swing_q0 = SVector::<f64, 7>::from_column_slice(&[0.3, 2.4, -0.5, 1.1, 0.4, -0.8, 0.2]);
    let (drift, swing) = energy_drift(&seed003_arm(), swing_q0, 1e-3, 10.0);
    println!("seed 003 arm, swing: energy drift over 10 s at dt = 1 ms: {drift:.3e} J (peak kinetic energy {swing:.2} J)");
    assert!(swing > 3.0, "the arm did not swing ({swing} J)");
    assert!(
        drift < 1e-5 * swing,
        "seed 003 arm: energy drift over 10 s at dt = 1 ms is {drift:.3e} J against a peak kinetic energy of {swing:.2} J"
    );
    // Both arms released near the upright: they fall and whip through
    // 30-70 J, chaotically. What drift there is must be RK4's truncation
    // error: it shrinks by 2^3..2^5 or more when dt halves (the worst
    // deviation of a chaotic run is not cleanly asymptotic); a model
    // inconsistency, e.g. a wrong Coriolis term, would leave a drift that
    // does not shrink.
    let fall_q0 = SVector::<f64, 7>::from_column_slice(&[0.3, 0.9, -0.5, 1.1, 0.4, -0.8, 0.2]);
    // Over longer falls the worst deviation is set by a few near-singular
    // whips whose timing shifts with the last bit of the arithmetic.
    const FALL_SECONDS: f64 = 3.0;
    for (name, chain) in [
        ("seed 003 arm", seed003_arm::<f64>()),
        ("random-like arm", random_like_arm::<f64>()),
    ] {
        let (drift, swing) = energy_drift(&chain, fall_q0, 1e-3, FALL_SECONDS);
        let (fine, _) = energy_drift(&chain, fall_q0, 0.5e-3, FALL_SECONDS);
        println!(
            "{name}, fall: energy drift over {FALL_SECONDS} s: {drift:.3e} J at dt = 1 ms, {fine:.3e} J at 0.5 ms \
             (peak kinetic energy {swing:.2} J)"
        );
        assert!(swing > 20.0, "{name}: the arm did not fall ({swing} J)");
        assert!(
            drift < 1e-3 * swing,
            "{name}: drift {drift:.3e} J at 1 ms, peak kinetic energy {swing:.2} J"
        );
        assert!(
            fine < 1e-5 * swing,
            "{name}: drift {fine:.3e} J at 0.5 ms, peak kinetic energy {swing:.2} J"
        );
        assert!(
            drift / fine > 6.0,
            "{name}: drift {drift:.3e} J at 1 ms, {fine:.3e} J at 0.5 ms"
        );
    }
}

// ---------------------------------------------------------------------------
// Denavit-Hartenberg constructors.

fn rz(t: f64) -> Isometry3<f64> {
    Isometry3::rotation(Vector3::z() * t)
}
fn rx(t: f64) -> Isometry3<f64> {
    Isometry3::rotation(Vector3::x() * t)
}
fn tz(d: f64) -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, d)
}
fn tx(a: f64) -> Isometry3<f64> {
    Isometry3::translation(a, 0.0, 0.0)
}

fn links<const N: usize>() -> [LinkInertia<f64>; N] {
    core::array::from_fn(|i| LinkInertia {
        mass: 1.0 + 0.3 * i as f64,
        com: Vector3::new(0.05, -0.02 * i as f64, 0.03),
        inertia: Matrix3::new(0.02, 0.001, 0.0, 0.001, 0.03, -0.002, 0.0, -0.002, 0.025),
    })
}

#[test]
fn planar_2r_from_dh_matches_hand_built_placements() {
    let (l1, l2) = (0.4, 0.3);
    let row = |a| DhRow {
        kind: JointKind::Revolute,
        a,
        alpha: 0.0,
        d: 0.0,
        theta: 0.0,
    };
    let g = Vector3::new(0.0, -9.81, 0.0);
    let std = SerialChain::from_dh([row(l1), row(l2)], DhConvention::Standard, links(), g).unwrap();
    let modified =
        SerialChain::from_dh([row(0.0), row(l1)], DhConvention::Modified, links(), g).unwrap();
    let joint = |x: f64| JointSpec {
        kind: JointKind::Revolute,
        axis: Vector3::z(),
        placement: Isometry3::translation(x, 0.0, 0.0),
        link: LinkInertia::massless(),
    };
    let mut hand = [joint(0.0), joint(l1)];
    // The modified chain's links are in DH frame i = the hand-built link frame.
    hand[0].link = links::<2>()[0];
    hand[1].link = links::<2>()[1];
    let hand = SerialChain::new(hand, g).unwrap();
    for q in [[0.0, 0.0], [0.7, -1.2], [-2.0, 2.5]] {
        let q = SVector::<f64, 2>::from(q);
        let tip = Vector3::new(
            l1 * q[0].cos() + l2 * (q[0] + q[1]).cos(),
            l1 * q[0].sin() + l2 * (q[0] + q[1]).sin(),
            0.0,
        );
        for c in [&std, &modified, &hand] {
            let fk = c.forward_kinematics(&q);
            let hfk = hand.forward_kinematics(&q);
            for (a, b) in fk.iter().zip(hfk.iter()) {
                assert!((a.to_homogeneous() - b.to_homogeneous()).norm() < 1e-14);
            }
            assert!(
                (c.point_position(&q, 1, &Vector3::new(l2, 0.0, 0.0))
                    .unwrap()
                    - tip)
                    .norm()
                    < 1e-14
            );
        }
        assert!((modified.mass_matrix(&q) - hand.mass_matrix(&q)).norm() < 1e-14);
        assert!((modified.gravity_torques(&q) - hand.gravity_torques(&q)).norm() < 1e-13);
    }
    // Standard DH: link i's inertia is given in DH frame i, at the far end
    // of the link. A point mass at DH frame 1's origin is a point mass at
    // (l1, 0, 0) of the hand-built link 0.
    let point = |m| LinkInertia {
        mass: m,
        com: Vector3::zeros(),
        inertia: Matrix3::zeros(),
    };
    let std = SerialChain::from_dh(
        [row(l1), row(l2)],
        DhConvention::Standard,
        [point(2.0), point(1.5)],
        g,
    )
    .unwrap();
    let q = SVector::<f64, 2>::new(0.4, 0.9);
    let c1 = Vector3::new(l1 * q[0].cos(), l1 * q[0].sin(), 0.0);
    let c2 = c1 + Vector3::new(l2 * (q[0] + q[1]).cos(), l2 * (q[0] + q[1]).sin(), 0.0);
    let g_expect =
        SVector::<f64, 2>::new(9.81 * (2.0 * c1.x + 1.5 * c2.x), 9.81 * 1.5 * (c2.x - c1.x));
    assert!((std.gravity_torques(&q) - g_expect).norm() < 1e-12);
}

/// The product of the textbooks' DH matrices up to row `upto` (the DH
/// frame of that row).
fn dh_product(
    rows: &[DhRow<f64>],
    q: &[f64],
    convention: DhConvention,
    upto: usize,
) -> Isometry3<f64> {
    let mut t = Isometry3::identity();
    for (row, &qi) in rows.iter().zip(q).take(upto + 1) {
        let (theta, d) = match row.kind {
            JointKind::Revolute => (row.theta + qi, row.d),
            JointKind::Prismatic => (row.theta, row.d + qi),
        };
        t *= match convention {
            DhConvention::Standard => rz(theta) * tz(d) * tx(row.a) * rx(row.alpha),
            DhConvention::Modified => rx(row.alpha) * tx(row.a) * rz(theta) * tz(d),
        };
    }
    t
}

fn puma(convention: DhConvention) -> [DhRow<f64>; 6] {
    use core::f64::consts::FRAC_PI_2 as H;
    let r = |a, alpha, d| DhRow {
        kind: JointKind::Revolute,
        a,
        alpha,
        d,
        theta: 0.0,
    };
    match convention {
        // PUMA 560 (Corke's standard table).
        DhConvention::Standard => [
            r(0.0, H, 0.0),
            r(0.4318, 0.0, 0.0),
            r(0.0203, -H, 0.15005),
            r(0.0, H, 0.4318),
            r(0.0, -H, 0.0),
            r(0.0, 0.0, 0.0),
        ],
        // PUMA 560 (Craig's modified table, Example 3.3).
        DhConvention::Modified => [
            r(0.0, 0.0, 0.0),
            r(0.0, -H, 0.0),
            r(0.4318, 0.0, 0.15005),
            r(0.0203, -H, 0.4318),
            r(0.0, H, 0.0),
            r(0.0, -H, 0.0),
        ],
    }
}

#[test]
fn puma_like_6r_from_dh_matches_the_dh_matrix_products() {
    let g = Vector3::new(0.0, 0.0, -9.81);
    for convention in [DhConvention::Standard, DhConvention::Modified] {
        let mut rows = puma(convention);
        // One prismatic joint and offsets, so every parameter is exercised.
        rows[2].theta = 0.3;
        rows[4].kind = JointKind::Prismatic;
        rows[4].d = 0.05;
        let chain = SerialChain::from_dh(rows, convention, links(), g).unwrap();
        // The same chain from hand-built placements: link i's frame is the
        // DH frame (modified) or the DH frame times the inverse offset (standard).
        for q in [
            [0.0; 6],
            [0.3, -0.7, 1.1, 0.4, 0.08, 2.0],
            [-1.5, 0.2, -0.4, 2.2, -0.03, -1.0],
        ] {
            let qv = SVector::<f64, 6>::from(q);
            let fk = chain.forward_kinematics(&qv);
            for i in 0..6 {
                let dh = dh_product(&rows, &q, convention, i);
                let ours = fk[i] * dh_frame_offset(&rows[i], convention);
                assert!(
                    (ours.to_homogeneous() - dh.to_homogeneous()).norm() < 1e-13,
                    "{convention:?} frame {i} at {q:?}"
                );
                // links[i] is given in DH frame i: its centre of mass lands there.
                let com = dh.transform_point(&links::<6>()[i].com.into()).coords;
                let ours = fk[i]
                    .transform_point(&chain.joints()[i].link.com.into())
                    .coords;
                assert!((com - ours).norm() < 1e-13);
            }
        }
    }
    // Craig's and Corke's PUMA tables describe the same arm: the wrist
    // centre (frame 4's origin) sits at the same distance from the shoulder.
    let std = SerialChain::from_dh(
        puma(DhConvention::Standard),
        DhConvention::Standard,
        links(),
        g,
    )
    .unwrap();
    let craig = SerialChain::from_dh(
        puma(DhConvention::Modified),
        DhConvention::Modified,
        links(),
        g,
    )
    .unwrap();
    for q in [[0.0; 6], [0.3, -0.7, 1.1, 0.4, 0.8, 2.0]] {
        let q = SVector::<f64, 6>::from(q);
        let a = std.forward_kinematics(&q)[3].translation.vector;
        let b = craig.forward_kinematics(&q)[3].translation.vector;
        assert!(
            (a.norm() - b.norm()).abs() < 1e-12,
            "{} vs {}",
            a.norm(),
            b.norm()
        );
    }
}

// ---------------------------------------------------------------------------
// f32 against f64.

fn rel<const R: usize, const C: usize>(a: &SMatrix<f32, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a.map(|x| x as f64) - b).norm() / (1.0 + b.norm())
}

#[test]
fn f32_agrees_with_f64() {
    let q = SVector::<f64, 7>::from_column_slice(&[0.3, 0.9, -0.5, 1.1, 0.4, -0.8, 0.2]);
    let qd = SVector::<f64, 7>::from_column_slice(&[1.0, -0.5, 0.7, 1.5, -1.2, 0.3, 2.0]);
    let qdd = SVector::<f64, 7>::from_column_slice(&[2.0, 1.0, -3.0, 0.5, 4.0, -2.0, 1.0]);
    let (qf, qdf, qddf) = (
        q.map(|x| x as f32),
        qd.map(|x| x as f32),
        qdd.map(|x| x as f32),
    );
    let p = Vector3::new(0.0, 0.0, 0.05);
    for (c64, c32) in [
        (seed003_arm::<f64>(), seed003_arm::<f32>()),
        (random_like_arm::<f64>(), random_like_arm::<f32>()),
    ] {
        let tol = 2e-5;
        let tau = c64.inverse_dynamics(&q, &qd, &qdd, None).unwrap();
        assert!(rel(&c32.inverse_dynamics(&qf, &qdf, &qddf, None).unwrap(), &tau) < tol);
        assert!(rel(&c32.mass_matrix(&qf), &c64.mass_matrix(&q)) < tol);
        assert!(rel(&c32.gravity_torques(&qf), &c64.gravity_torques(&q)) < tol);
        assert!(
            rel(
                &c32.jacobian(&qf, 6, &p.map(|x| x as f32)).unwrap(),
                &c64.jacobian(&q, 6, &p).unwrap()
            ) < tol
        );
        let fd64 = c64.forward_dynamics(&q, &qd, &tau, None).unwrap();
        let fd32 = c32
            .forward_dynamics(&qf, &qdf, &tau.map(|x| x as f32), None)
            .unwrap();
        // qdd = M^-1 (...): the error grows with M's condition number.
        let cond = {
            let e = c64.mass_matrix(&q).symmetric_eigenvalues();
            e.max() / e.min()
        };
        assert!(
            rel(&fd32, &fd64) < tol * cond,
            "{} (cond {cond:.0})",
            rel(&fd32, &fd64)
        );
        assert!((fd64 - qdd).norm() < 1e-9 * qdd.norm());
        let e64 = c64.kinetic_energy(&q, &qd) + c64.potential_energy(&q);
        let e32 = c32.kinetic_energy(&qf, &qdf) + c32.potential_energy(&qf);
        assert!((e32 as f64 - e64).abs() < tol * (1.0 + e64.abs()));
    }
}

// ---------------------------------------------------------------------------
// Bad input.

fn good_joint() -> JointSpec<f64> {
    JointSpec {
        kind: JointKind::Revolute,
        axis: Vector3::new(0.0, 0.0, 2.0),
        placement: Isometry3::translation(0.1, 0.0, 0.2),
        link: LinkInertia {
            mass: 1.0,
            com: Vector3::new(0.1, 0.0, 0.0),
            inertia: Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.025)),
        },
    }
}

fn build(j: JointSpec<f64>) -> Result<SerialChain<f64, 2>, Error> {
    SerialChain::new([good_joint(), j], Vector3::new(0.0, 0.0, -9.81))
}

#[test]
fn bad_tables_name_the_parameter() {
    let g = Vector3::new(0.0, 0.0, -9.81);
    assert_eq!(
        SerialChain::<f64, 0>::new([], g),
        Err(Error::OutOfRange("joints"))
    );
    assert_eq!(
        SerialChain::new([good_joint(); 9], g),
        Err(Error::OutOfRange("joints"))
    );
    assert!(SerialChain::new([good_joint(); 8], g).is_ok());
    let row = DhRow {
        kind: JointKind::Revolute,
        a: 0.1,
        alpha: 0.0,
        d: 0.0,
        theta: 0.0,
    };
    assert_eq!(
        SerialChain::from_dh(
            [row; 9],
            DhConvention::Standard,
            [LinkInertia::massless(); 9],
            g
        ),
        Err(Error::OutOfRange("joints"))
    );
    let bad_row = DhRow { a: f64::NAN, ..row };
    assert_eq!(
        SerialChain::from_dh(
            [bad_row],
            DhConvention::Modified,
            [LinkInertia::massless()],
            g
        ),
        Err(Error::NonFinite("placement"))
    );
    assert_eq!(
        SerialChain::new([good_joint()], Vector3::new(0.0, f64::INFINITY, 0.0)),
        Err(Error::NonFinite("gravity"))
    );
    let mut j = good_joint();
    j.axis = Vector3::zeros();
    assert_eq!(build(j), Err(Error::OutOfRange("axis")));
    j.axis = Vector3::new(f64::NAN, 0.0, 1.0);
    assert_eq!(build(j), Err(Error::NonFinite("axis")));
    let mut j = good_joint();
    j.placement.translation.vector.y = f64::NAN;
    assert_eq!(build(j), Err(Error::NonFinite("placement")));
    let mut j = good_joint();
    j.placement.rotation = UnitQuaternion::new_unchecked(Quaternion::new(1.0, 0.5, 0.0, 0.0));
    assert_eq!(build(j), Err(Error::OutOfRange("placement")));
    j.placement.rotation = UnitQuaternion::new_unchecked(Quaternion::new(f64::NAN, 0.0, 0.0, 0.0));
    assert_eq!(build(j), Err(Error::NonFinite("placement")));
    let mut j = good_joint();
    j.link.mass = -0.1;
    assert_eq!(build(j), Err(Error::Negative("mass")));
    j.link.mass = f64::NAN;
    assert_eq!(build(j), Err(Error::NonFinite("mass")));
    let mut j = good_joint();
    j.link.com.z = f64::INFINITY;
    assert_eq!(build(j), Err(Error::NonFinite("com")));
    let mut j = good_joint();
    j.link.inertia[(0, 1)] = 1e-3;
    assert_eq!(build(j), Err(Error::Inconsistent("inertia")));
    // Asymmetry within the tolerance is accepted and symmetrised.
    j.link.inertia[(0, 1)] = 1e-13;
    let c = build(j).unwrap();
    assert_eq!(c.joints()[1].link.inertia[(0, 1)], 0.5e-13);
    assert_eq!(c.joints()[1].link.inertia[(1, 0)], 0.5e-13);
    let mut j = good_joint();
    j.link.inertia = Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.03));
    assert_eq!(
        build(j),
        Err(Error::OutOfRange("inertia")),
        "triangle inequality"
    );
    j.link.inertia = Matrix3::from_diagonal(&Vector3::new(-0.01, 0.02, 0.02));
    assert_eq!(
        build(j),
        Err(Error::OutOfRange("inertia")),
        "negative moment"
    );
    j.link.inertia = Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.02));
    assert!(
        build(j).is_ok(),
        "a flat disc sits on the triangle inequality"
    );
    j.link.inertia[(2, 2)] = f64::NAN;
    assert_eq!(build(j), Err(Error::NonFinite("inertia")));
    // The axis is normalised.
    assert_eq!(build(good_joint()).unwrap().joints()[1].axis, Vector3::z());
}

#[test]
fn bad_link_indices_and_non_finite_states_never_panic() {
    let c = seed003_arm::<f64>();
    let q = SVector::<f64, 7>::repeat(0.1);
    let p = Vector3::zeros();
    let oor = Err(Error::OutOfRange("link"));
    assert_eq!(c.point_position(&q, 7, &p), oor);
    assert_eq!(
        c.jacobian(&q, 7, &p).map(|_| ()),
        Err(Error::OutOfRange("link"))
    );
    assert_eq!(
        c.jacobian_bias(&q, &q, 99, &p).map(|_| ()),
        Err(Error::OutOfRange("link"))
    );
    let w = ExternalWrench {
        link: 7,
        point: p,
        force: p,
        moment: p,
    };
    assert_eq!(
        c.inverse_dynamics(&q, &q, &q, Some(&w)).map(|_| ()),
        Err(Error::OutOfRange("link"))
    );
    assert_eq!(
        c.forward_dynamics(&q, &q, &q, Some(&w)).map(|_| ()),
        Err(Error::OutOfRange("link"))
    );
    assert!(c.point_position(&q, 6, &p).is_ok());
    for bad in [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300] {
        let mut x = q;
        x[3] = bad;
        let _ = c.forward_kinematics(&x);
        let _ = c.point_position(&x, 6, &p);
        let _ = c.jacobian(&x, 6, &p);
        let _ = c.jacobian_bias(&x, &x, 6, &p);
        let _ = c.inverse_dynamics(&x, &x, &x, None);
        let _ = c.gravity_torques(&x);
        let _ = c.coriolis_torques(&x, &x);
        let _ = c.mass_matrix(&x);
        let _ = c.kinetic_energy(&x, &x);
        let _ = c.potential_energy(&x);
        let fd = c.forward_dynamics(&x, &x, &x, None);
        if !bad.is_finite() {
            assert!(fd.unwrap().iter().any(|v| v.is_nan()), "NaN in, NaN out");
        }
        let jac = SMatrix::<f64, 7, 7>::repeat(bad);
        assert!(c.task_space_inertia(&q, &jac).is_err());
    }
    assert_eq!(
        c.task_space_gravity(&q, &SMatrix::<f64, 7, 7>::zeros()),
        Err(Error::OutOfRange("jacobian"))
    );
    let mut nearly = SMatrix::<f64, 7, 7>::identity();
    nearly[(6, 6)] = 1e-17;
    assert_eq!(
        c.task_space_inertia(&q, &nearly),
        Err(Error::OutOfRange("jacobian"))
    );
}

#[test]
fn a_joint_that_moves_no_inertia_is_reported() {
    let mut j = good_joint();
    j.link = LinkInertia::massless();
    let c = SerialChain::new([good_joint(), j], Vector3::new(0.0, 0.0, -9.81)).unwrap();
    let z = SVector::<f64, 2>::zeros();
    assert_eq!(
        c.forward_dynamics(&z, &z, &z, None),
        Err(Error::Inconsistent("inertia"))
    );
}

#[test]
fn seed003_arm_gravity_torque_on_joint_2_stays_below_25_nm() {
    let c = seed003_arm::<f64>();
    let mut worst: f64 = 0.0;
    for i in 0..=36 {
        for k in 0..=12 {
            let q = SVector::<f64, 7>::from_column_slice(&[
                0.0,
                -core::f64::consts::PI + i as f64 * core::f64::consts::PI / 18.0,
                0.3 * k as f64,
                0.0,
                0.5 * k as f64,
                0.0,
                0.0,
            ]);
            worst = worst.max(c.gravity_torques(&q)[1].abs());
        }
    }
    assert!(
        worst > 20.0 && worst < 25.0,
        "worst-case gravity torque on joint 2: {worst} N m"
    );
    let mass: f64 = c.joints().iter().map(|j| j.link.mass).sum();
    assert!((8.0..=10.0).contains(&mass), "{mass}");
}

proptest! {
    /// The closed-form definiteness test of link validation agrees with an
    /// eigen-decomposition away from the tolerance's edge.
    #[test]
    fn inertia_validation_agrees_with_eigenvalues(d in proptest::collection::vec(-0.2f64..1.0, 3),
        axis in proptest::collection::vec(-1.0f64..1.0, 3), angle in 0.0f64..3.0) {
        let r = Rotation3::new(Vector3::new(axis[0], axis[1], axis[2]) * angle).into_inner();
        let inertia = r * Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2])) * r.transpose();
        let link = LinkInertia { mass: 1.0, com: Vector3::zeros(), inertia };
        let half_trace = inertia.trace() * 0.5;
        let second = Matrix3::identity() * half_trace - inertia;
        let smallest = nalgebra::SymmetricEigen::new(second).eigenvalues.min();
        let scale = inertia.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let margin = 1e-6 * scale;
        // principal moments >= 0 and the triangle inequality are the
        // eigenvalues of the second moment of mass being >= 0
        let physical = d.iter().all(|&x| x >= 0.0) && smallest >= 0.0;
        if smallest > margin && physical {
            prop_assert!(link.validated().is_ok(), "{inertia}");
        } else if smallest < -margin || d.iter().any(|&x| x < -margin) {
            prop_assert_eq!(link.validated().err(), Some(Error::OutOfRange("inertia")));
        }
    }
}

proptest! {
    /// Damped least squares on the seed 003 arm's main joints (1, 2, 4)
    /// finds joint angles that put the tool on a reachable target, leaves
    /// the other joints where they were (the elbow bent: a stretched arm's
    /// targets lie on the workspace's boundary, where the iteration slows).
    #[test]
    fn inverse_kinematics_reaches_a_reachable_target(
        q in proptest::collection::vec(-0.6f64..0.6, 7),
        elbow in 0.3f64..1.2,
        offset in proptest::collection::vec(-0.1f64..0.1, 3),
    ) {
        let chain = seed003_chain::<f64>().unwrap();
        let mut q = SVector::<f64, 7>::from_column_slice(&q);
        q[3] = elbow;
        let tool = Vector3::new(0.0, 0.0, 0.07);
        let target = chain.point_position(&q, 6, &tool).unwrap();
        let active = [true, true, false, true, false, false, false];
        let mut start = q;
        for (k, d) in [0usize, 1, 3].iter().zip(&offset) {
            start[*k] += d;
        }
        // away from singular poses (the tool near joint 1's axis, or the
        // elbow stretched), where a 3-joint subset cannot move the tool in
        // every direction: at the solution and where the iteration starts
        // (a nearly singular start sends the first undamped step far off)
        let smallest_singular_value = |at: &SVector<f64, 7>| {
            let jac = chain.jacobian(at, 6, &tool).unwrap();
            let columns = [jac.fixed_view::<3, 1>(0, 0), jac.fixed_view::<3, 1>(0, 1), jac.fixed_view::<3, 1>(0, 3)];
            nalgebra::Matrix3::from_columns(&columns.map(|c| c.into_owned())).singular_values().min()
        };
        prop_assume!(smallest_singular_value(&q) > 0.05 && smallest_singular_value(&start) > 0.05);
        let config = IkConfig::default();
        let sol = chain.inverse_kinematics(&target, 6, &tool, &start, &active, &config).unwrap();
        let reached = chain.point_position(&sol.q, 6, &tool).unwrap();
        prop_assert!((reached - target).norm() <= config.tolerance, "{}", sol.error);
        prop_assert!(sol.iterations < 30, "{} iterations", sol.iterations);
        for k in [2usize, 4, 5, 6] {
            prop_assert_eq!(sol.q[k], q[k]);
        }
    }
}

#[test]
fn inverse_kinematics_names_what_it_cannot_do() {
    let chain = seed003_chain::<f64>().unwrap();
    let tool = Vector3::new(0.0, 0.0, 0.07);
    let q = SVector::<f64, 7>::from_element(0.2);
    let all = [true; 7];
    let config = IkConfig::default();
    let far = Vector3::new(5.0, 0.0, 0.0);
    assert_eq!(
        chain
            .inverse_kinematics(&far, 6, &tool, &q, &all, &config)
            .err(),
        Some(Error::OutOfRange("target"))
    );
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    assert_eq!(
        chain
            .inverse_kinematics(&nan, 6, &tool, &q, &all, &config)
            .err(),
        Some(Error::NonFinite("target"))
    );
    let mut bad = config;
    bad.tolerance = 0.0;
    let here = chain.point_position(&q, 6, &tool).unwrap();
    assert_eq!(
        chain
            .inverse_kinematics(&here, 6, &tool, &q, &all, &bad)
            .err(),
        Some(Error::NotPositive("tolerance"))
    );
    assert_eq!(
        chain
            .inverse_kinematics(&here, 7, &tool, &q, &all, &config)
            .err(),
        Some(Error::OutOfRange("link"))
    );
    // f32: the same target within f32's resolution
    let c32 = seed003_chain::<f32>().unwrap();
    let q32 = q.map(|x| x as f32);
    let goal = c32
        .point_position(&(q32 * 1.1), 6, &tool.map(|x| x as f32))
        .unwrap();
    let cfg32 = IkConfig {
        tolerance: 1e-5f32,
        ..IkConfig::default()
    };
    let sol = c32
        .inverse_kinematics(&goal, 6, &tool.map(|x| x as f32), &q32, &[true; 7], &cfg32)
        .unwrap();
    assert!(sol.error <= 1e-5);
}

/// A joint axis within 1e-154 of `-e_z` (a subnormal squared cross
/// product, found by a random Python test) still gives a unit quaternion
/// taking `e_z` onto the axis; so do the exact and near `+/- e_z`.
#[test]
fn rotation_to_a_nearly_vertical_axis_is_unit() {
    for a in [
        Vector3::<f64>::new(0.0, 1.3e-159, -1.0),
        Vector3::new(2e-170, -1e-160, 1.0),
        Vector3::new(1e-9, 0.0, -1.0),
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(0.0, 0.0, -1.0),
    ] {
        let a = a.normalize();
        let q: UnitQuaternion<f64> = super::chain::rotation_to_axis(&a);
        assert!(
            (q.as_ref().norm() - 1.0).abs() < 4.0 * f64::EPSILON,
            "{a:?}: {q:?}"
        );
        assert!((q * Vector3::z() - a).norm() < 4.0 * f64::EPSILON, "{a:?}");
    }
}

/// The Jacobian as composed before the joint frames were shared: each
/// joint's transform taken inside the sweep (Siciliano eq. 3.30). Kept as
/// the reference the shared-frame Jacobian must match bit for bit.
fn jacobian_swept<const N: usize>(
    chain: &SerialChain<f64, N>,
    q: &SVector<f64, N>,
    link: usize,
    point: &Vector3<f64>,
) -> SMatrix<f64, 6, N> {
    let mut jac = SMatrix::<f64, 6, N>::zeros();
    let mut pose = spatial::Transform::identity();
    for ((mut col, b), &qi) in jac
        .column_iter_mut()
        .zip(chain.bodies.iter())
        .zip(q.iter())
        .take(link + 1)
    {
        pose = pose.then(&b.joint_transform(qi));
        col.fixed_rows_mut::<3>(0).copy_from(&pose.trans);
        col.fixed_rows_mut::<3>(3).copy_from(&pose.rot.column(2));
    }
    let p = pose.point(&chain.point_in_canonical(link, point));
    for (mut col, b) in jac
        .column_iter_mut()
        .zip(chain.bodies.iter())
        .take(link + 1)
    {
        let origin = col.fixed_rows::<3>(0).into_owned();
        let axis = col.fixed_rows::<3>(3).into_owned();
        if b.prismatic {
            col.fixed_rows_mut::<3>(0).copy_from(&axis);
            col.fixed_rows_mut::<3>(3).fill(0.0);
        } else {
            col.fixed_rows_mut::<3>(0)
                .copy_from(&axis.cross(&(p - origin)));
        }
    }
    jac
}

proptest! {
    /// One set of joint frames gives, bit for bit (`==`), the Jacobian of
    /// the per-call sweep on every link of the seed 004 and seed 003 arms
    /// at random poses, and `jacobian` itself does too.
    #[test]
    fn jacobian_at_shared_frames_is_bit_identical(
        q in proptest::collection::vec(-3.2f64..3.2, 7),
        point in proptest::collection::vec(-0.5f64..0.5, 3),
    ) {
        let q = SVector::<f64, 7>::from_column_slice(&q);
        let point = Vector3::from_column_slice(&point);
        let chains = [
            crate::presets::seed004::seed004_chain::<f64>().unwrap(),
            seed003_chain::<f64>().unwrap(),
        ];
        for chain in chains.iter() {
            let frames = chain.joint_frames(&q);
            for link in 0..7 {
                let want = jacobian_swept(chain, &q, link, &point);
                prop_assert!(chain.jacobian_at(&frames, link, &point).unwrap() == want, "link {}", link);
                prop_assert!(chain.jacobian(&q, link, &point).unwrap() == want, "link {}", link);
            }
            prop_assert_eq!(chain.jacobian_at(&frames, 7, &point).err(), Some(Error::OutOfRange("link")));
        }
    }
}
