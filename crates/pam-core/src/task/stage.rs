//! Seed 001's multi-DoF impedance controller (Richardson et al.,
//! *Impedance control for a pneumatic robot-based around pole-placement
//! joint space controllers*, Fig. 10) as the front [`Stage`] of an arm's
//! loop: the planned end-point position `x_p` in, the force sensor's
//! reading through one admittance filter per task axis (eq. 3) to the
//! desired position `x_d = x_p + x_i`, and the closed-form inverse
//! kinematics to the joint demands, which the joint-space stage
//! ([`crate::control::joint::JointSpaceStage`]) tracks:
//! `Chain<AdmittanceStage, JointSpaceStage>`.
//!
//! Decisions: the force is the wrench of one sensor site of
//! [`ArmMeasurements`] (base-frame axes, the environment's force on the
//! tool), its task rows picked by [`TaskAxes`] (position rows only); the
//! elbow branch is the one nearer the last demand (the measured angles at
//! the first tick); a desired position out of reach holds the last demand
//! (a push beyond the workspace stops the reference at its edge instead of
//! faulting the loop); the demand's velocity is its backward difference,
//! its acceleration zero.

use crate::control::joint::ToolPoint;
use crate::dynamics::SerialChain;
use crate::error::Error;
use crate::pipeline::{ArmMeasurements, Stage, MAX_FORCE_SENSORS};
use crate::real::Real;
use crate::sim::setpoint::JointTarget;
use crate::task::admittance::{AdmittanceFilter, AxisImpedance};
use crate::task::kinematics::{TaskAxes, TwoLinkPlanar};
use nalgebra::{SVector, Vector3};

/// Seed 001 Fig. 10 before the joint controllers, for a two-link arm.
#[derive(Copy, Clone, Debug)]
pub struct AdmittanceStage<T> {
    arm: TwoLinkPlanar<T>,
    axes: TaskAxes<2>,
    filter: AdmittanceFilter<T, 2>,
    site: usize,
    last: Option<SVector<T, 2>>,
}

impl<T: Real> AdmittanceStage<T> {
    /// The arm `chain` with its force sensor at `tool` (site `site` of the
    /// readings), the task rows `axes` and their impedances, at sample
    /// time `ts` (s). `Err(Inconsistent("axes"))` for an angular row,
    /// `OutOfRange("site")`, and the errors of [`TwoLinkPlanar::new`] and
    /// [`AdmittanceFilter::new`].
    pub fn new(
        chain: &SerialChain<T, 2>,
        tool: &ToolPoint<T>,
        axes: TaskAxes<2>,
        impedances: [AxisImpedance<T>; 2],
        site: usize,
        ts: T,
    ) -> Result<Self, Error> {
        if axes.mask().iter().skip(3).any(|&m| m) {
            return Err(Error::Inconsistent("axes"));
        }
        if site >= MAX_FORCE_SENSORS {
            return Err(Error::OutOfRange("site"));
        }
        Ok(Self {
            arm: TwoLinkPlanar::new(chain, tool)?,
            axes,
            filter: AdmittanceFilter::new(impedances, ts)?,
            site,
            last: None,
        })
    }

    /// The arm's closed-form kinematics (forward kinematics of the
    /// readings, a bumpless start's inverse).
    pub fn kinematics(&self) -> &TwoLinkPlanar<T> {
        &self.arm
    }

    /// The sample time (s).
    pub fn ts(&self) -> T {
        self.filter.ts()
    }

    /// The desired tool position `x_p + x_i` (m) for the offsets `x_i`.
    fn desired(&self, planned: &Vector3<T>, offsets: &SVector<T, 2>) -> Vector3<T> {
        let mut out = *planned;
        let mask = self.axes.mask();
        let flagged = out
            .iter_mut()
            .zip(mask.iter())
            .filter(|(_, &m)| m)
            .map(|(x, _)| x);
        for (x, &o) in flagged.zip(offsets.iter()) {
            *x += o;
        }
        out
    }
}

impl<T: Real> Stage<T, ArmMeasurements<T, 2>> for AdmittanceStage<T> {
    /// The planned tool position `x_p` (base frame, m).
    type In = Vector3<T>;
    type Out = JointTarget<T, 2>;

    fn step(&mut self, planned: Vector3<T>, meas: &ArmMeasurements<T, 2>) -> JointTarget<T, 2> {
        let wrench = meas
            .wrenches
            .get(self.site)
            .copied()
            .unwrap_or_else(SVector::zeros);
        let offsets = self.filter.step(&self.axes.select(&wrench));
        let previous = self.last.unwrap_or_else(|| meas.angles());
        let position = self
            .arm
            .inverse_nearest(&self.desired(&planned, &offsets), &previous)
            .unwrap_or(previous);
        let velocity = match self.last {
            Some(last) => (position - last) / self.filter.ts(),
            None => SVector::zeros(),
        };
        self.last = Some(position);
        JointTarget {
            position,
            velocity,
            acceleration: SVector::zeros(),
        }
    }

    fn reset(&mut self) {
        self.filter.reset();
        self.last = None;
    }
}
