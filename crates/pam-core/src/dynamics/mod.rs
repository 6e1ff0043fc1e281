//! Serial-chain rigid-body dynamics: forward kinematics, geometric
//! Jacobians, inverse dynamics (RNEA), the mass matrix (CRBA), forward
//! dynamics, energies and task-space inertia for chains of up to
//! [`MAX_JOINTS`] revolute or prismatic joints.
//!
//! `no_std`, allocation-free and generic over the scalar ([`Real`]) and the
//! number of joints `N` (a const generic, `1 <= N <= MAX_JOINTS`). SI units
//! throughout (m, kg, kg m^2, rad, N, N m, s).
//!
//! Sources, cited at each algorithm: R. Featherstone, *Rigid Body Dynamics
//! Algorithms* (Springer 2008): spatial algebra ch. 2, RNEA Table 5.1, CRBA
//! Table 6.2, forward dynamics through the mass matrix sec. 6.1-6.4;
//! B. Siciliano et al., *Robotics: Modelling, Planning and Control*
//! (Springer 2009): DH convention sec. 2.8, direct kinematics sec. 2.9,
//! geometric Jacobian sec. 3.1; J. J. Craig, *Introduction to Robotics*
//! (3rd ed. 2005), modified DH sec. 3.4. `docs/dynamics.md` states the
//! conventions, costs and measured figures.
//!
//! # Conventions
//!
//! * Link `i`'s frame is joint `i`'s frame after the joint's motion; joint
//!   `i`'s frame at `q = 0` is placed relative to link `i - 1`'s frame (the
//!   base frame for joint 0).
//! * Jacobians are 6 x N: rows 0..3 the linear velocity of a point, rows
//!   3..6 the angular velocity of its link, base-frame axes.
//! * An external wrench acts BY the environment ON a link: force and moment
//!   in base-frame axes, applied at a point given in the link's frame;
//!   `tau = M qdd + C qd + g - J^T (force, moment)`.
//! * Gravity is a base-frame vector (m/s^2), `(0, 0, -9.81)` for `z` up.
//!
//! [`Real`]: crate::Real

mod chain;
mod inverse;
mod kinematics;
pub use kinematics::{IkConfig, IkSolution, JointFrames};
mod mass;
mod spatial;
#[cfg(test)]
mod tests;

pub use chain::{
    dh_frame_offset, DhConvention, DhRow, ExternalWrench, JointKind, JointSpec, LinkInertia,
    SerialChain, MAX_JOINTS,
};
