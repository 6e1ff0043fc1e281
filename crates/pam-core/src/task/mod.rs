//! Task-space control blocks: kinematics of the tool, admittance filters,
//! seed 004's PID admittance and its tuning rules, force-sensor fusion,
//! the task-space PID, the Theorem 1 gain checker, seed 001's force
//! feed-forward and seed 000's multi-DoF impedance law with hybrid
//! selection matrices, and seed 001's Fig. 10 front end as a pipeline
//! [`Stage`](crate::pipeline::Stage). `no_std`, allocation-free, generic
//! over the scalar and the chain size; `docs/task-space.md` states every
//! equation, unit, discretisation and decision.
//!
//! Papers: seed 000, Pujana-Arrese et al., *Position/force control of a
//! 1-DoF set-up powered by pneumatic muscles*; seed 001, Richardson et al.,
//! *Impedance control for a pneumatic robot-based around pole-placement
//! joint space controllers*; seed 004, Yu, Rosen, Li, *PID admittance
//! control for an upper limb exoskeleton*.

pub mod admittance;
pub mod feedforward;
pub mod fusion;
pub mod hybrid_stage;
pub mod impedance;
pub mod kinematics;
pub mod pid;
pub mod pid_admittance;
pub mod pid_admittance_stage;
pub mod pid_stage;
pub mod stage;
#[cfg(test)]
mod tests;
pub mod theorem;
