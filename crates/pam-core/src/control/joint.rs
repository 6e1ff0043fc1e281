//! Decentralised joint-space control of an arm: one joint controller per
//! joint, side by side in one [`Stage`], with an optional model-based
//! feed-forward torque from the chain's inverse dynamics.
//!
//! Each joint runs a position law on its own angle (degrees in, as the seed
//! 000 gains are stated): a PID or an RST law ([`PositionLaw`]). On a
//! muscle joint the law's output is a pressure difference `dP` (bar) that
//! goes through seed 000's co-contraction (eq. 7, `P_up = P0 - dP`,
//! `P_down = P0 + dP`) and its two PI pressure loops to the valves: the seed
//! 000 cascade, per joint. On a motor joint the output is a torque command
//! (N m). On a pneumatic cylinder joint (seed 001, Richardson et al.,
//! *Impedance control for a pneumatic robot-based around pole-placement
//! joint space controllers*, Fig. 5) the law reads radians and its output
//! `U_des` (V) goes through the linearising element `u = U_des / sin(C3)`
//! to the two pressure regulators (`V_e +/- u`, [`CylinderJoint::command`]).
//!
//! # Added command: force feed-forward
//!
//! Seed 001 Fig. 10's "joint space open-loop force controllers": with a
//! [`ForceFeedForward`] the wrench measured at one force site is resolved
//! to the joints and `u_ff,j = -k_j (J^T w)_j` is added to each law's
//! output, in the law's unit (V of `U_des` on a cylinder joint, so that
//! `k_j = 1 / (K_F r)` gives the torque `-(J^T w)_j` through the
//! linearising element, [`CylinderDrive::output_per_torque`]; bar on a
//! muscle joint; N m on a motor joint).
//!
//! # Feed-forward
//!
//! Seed 003 (Kastner et al., section 2: "the controller behavior clearly
//! improved when model based feed forward ... parts were added"): a torque
//! `tau_ff` per joint from the controller's own chain model on the
//! reference trajectory, either gravity alone, `tau_ff = g(q_d)`, or the
//! full inverse dynamics `tau_ff = M(q_d) q_d'' + C(q_d, q_d') q_d' +
//! g(q_d)` (RNEA). A motor joint adds it to its command. A muscle joint
//! turns it into the pressure difference that gives that torque at the
//! measured angle under co-contraction, through seed 003's affine torque
//! model ([`MuscleJoint::pressure_difference_for`]), and adds that `dP` to
//! the law's. The law then only corrects what the model misses, so its
//! integrator stays small and one joint's step disturbs the others less.
//! The full feed-forward adds the modelled viscous friction `d q_d'`
//! (seed 003's single joint `J q'' - m g s cos(q - q0) + d q' = Q`).
//!
//! # Disturbance observer
//!
//! Seed 003 (section 2): with an observer ([`DisturbanceObserver`]) each
//! tick estimates `Q_dis = M q''^ + h(q, q'^) + d q'^ - Q`, what the
//! actuators give beyond their nominal torques `Q` (a muscle pair's affine
//! model at the measured angle and pressures, a motor's last command), and
//! subtracts it from the torque added to the laws: `tau_ff - Q_dis`, on the
//! joints flagged for feedback (all by default). The estimate of every
//! joint gives a sensorless tool force ([`ToolPoint`]).
//!
//! # Pressure control
//!
//! A muscle joint's pressure references go to seed 000's two PI loops, or,
//! with a [`FlatnessConfig`], to seed 003's flatness-based pressure control
//! ([`FlatnessPressure`]), which reads the joint velocity from a
//! state-variable filter of the encoder.
//!
//! [`MuscleJoint::pressure_difference_for`]: crate::plant::actuator::MuscleJoint::pressure_difference_for
//! [`CylinderJoint::command`]: crate::plant::cylinder::CylinderJoint::command
//! [`CylinderDrive::output_per_torque`]: crate::plant::cylinder::CylinderDrive::output_per_torque

use crate::control::cascade::{CascadeConfig, PressureTail};
use crate::control::pid::{AntiWindup, Pid, PidConfig};
use crate::control::pressure::{FlatnessConfig, FlatnessPressure};
use crate::control::rst::{RstConfig, RstController};
use crate::dynamics::SerialChain;
use crate::error::{positive, Error};
use crate::estimate::estimator::{Differentiator, DifferentiatorConfig};
use crate::estimate::observer::{DisturbanceObserver, ObserverConfig};
use crate::pipeline::{
    Actuation, ArmCommand, ArmMeasurements, ArmReport, Chain, ControlLoop, Measurements,
    MusclePair, Readings, Stage,
};
use crate::plant::arm::{Arm, ArmMuscle, JointActuator};
use crate::plant::cylinder::CylinderJoint;
use crate::plant::muscle::Dmsp20;
use crate::plant::rig::PulleyGeometry;
use crate::real::{Finite, Real, DEG_PER_RAD, PA_PER_BAR};
use crate::sim::setpoint::JointTarget;
use crate::task::feedforward::ForceFeedForward;
use crate::task::stage::AdmittanceStage;
use nalgebra::{SVector, Vector3};

/// Cut-off of the joint-velocity filters by default (Hz): well above the
/// arm's motion, well below the 0.5 ms sampling's limit (a `2 pi f Ts` of
/// 0.1).
pub const VELOCITY_FILTER_HZ: f64 = 30.0;

/// Flatness-based pressure control of an arm's muscle pair.
type ArmFlatness<T> = FlatnessPressure<T, Dmsp20<T>, PulleyGeometry<T>>;

/// Polynomial capacity of a joint's RST law.
pub const JOINT_RST_CAPACITY: usize = 8;

/// Which model-based torque the loop adds (module docs).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum FeedForward {
    /// None: the laws alone.
    None,
    /// Gravity on the reference, `g(q_d)`.
    Gravity,
    /// The full inverse dynamics on the reference with the modelled
    /// viscous friction, `M q_d'' + C q_d' + g + d q_d'` (seed 003).
    Full,
}

/// A joint's position law, degrees in; bar out on a muscle joint, N m on a
/// motor joint.
#[derive(Copy, Clone, Debug)]
pub enum PositionLaw<T> {
    /// A PID.
    Pid(Pid<T>),
    /// An RST pole-placement law (seeds 001, 002).
    Rst(RstController<T, JOINT_RST_CAPACITY>),
}

impl<T: Real> PositionLaw<T> {
    fn update(&mut self, reference_deg: T, angle_deg: T) -> T {
        match self {
            PositionLaw::Pid(p) => p.update(reference_deg, angle_deg),
            PositionLaw::Rst(r) => r.step(reference_deg, angle_deg),
        }
    }
    fn preset(&mut self, output: T) -> Result<(), Error> {
        match self {
            PositionLaw::Pid(p) => p.set_output(output),
            PositionLaw::Rst(r) => r.preset(output),
        }
    }
    fn reset(&mut self) {
        match self {
            PositionLaw::Pid(p) => p.reset(),
            PositionLaw::Rst(r) => r.reset(),
        }
    }
}

/// A joint's position law, as configured.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum LawConfig<T> {
    /// A PID.
    Pid(PidConfig<T>),
    /// An RST law.
    Rst(RstConfig<T, JOINT_RST_CAPACITY>),
}

impl<T: Real> LawConfig<T> {
    fn ts(&self) -> T {
        match self {
            LawConfig::Pid(c) => c.ts(),
            LawConfig::Rst(c) => c.ts(),
        }
    }
    fn build(&self) -> PositionLaw<T> {
        match self {
            LawConfig::Pid(c) => PositionLaw::Pid(Pid::new(*c)),
            LawConfig::Rst(c) => PositionLaw::Rst(RstController::new(*c)),
        }
    }
}

/// One joint of a [`JointSpaceConfig`].
#[derive(Copy, Clone, Debug)]
pub enum JointLoopConfig<T> {
    /// A muscle joint: its law (deg -> bar) over the co-contraction and
    /// pressure PIs of `pressure` ([`CascadeConfig::pressure_stages`]; its
    /// position gains are not used), with `model` the controller's model
    /// of the muscle pair for the feed-forward.
    Muscle {
        /// Position law, deg in, bar out.
        law: LawConfig<T>,
        /// `P0`, the rating, the pressure PIs and the valve null.
        pressure: CascadeConfig<T>,
        /// The controller's model of the pair.
        model: ArmMuscle<T>,
        /// Flatness-based pressure control ([`FlatnessPressure`]) in place
        /// of the PI pressure loops; `None` keeps seed 000's PIs.
        flatness: Option<FlatnessConfig<T>>,
    },
    /// A motor joint: its law, deg in, N m out.
    Motor {
        /// Position law, deg in, N m out.
        law: LawConfig<T>,
    },
    /// A pneumatic cylinder joint: its law, rad in, `U_des` (V) out,
    /// through Fig. 5's linearising element to the regulators of `model`.
    Cylinder {
        /// Position law, rad in, V out.
        law: LawConfig<T>,
        /// The controller's model of the cylinder (geometry, `K_F`, `u_max`,
        /// regulators' null).
        model: CylinderJoint<T>,
    },
    /// A joint without an actuator: nothing to command.
    Passive,
}

/// One joint's controller.
#[derive(Copy, Clone, Debug)]
enum JointController<T> {
    Muscle {
        law: PositionLaw<T>,
        tail: PressureTail<T>,
        model: ArmMuscle<T>,
        /// The flatness controller and the joint-velocity filter it reads.
        flatness: Option<(ArmFlatness<T>, Differentiator<T>)>,
        /// The pressure references of the last tick whose whole command was
        /// finite, which [`crate::pipeline::SafeState::HoldPressure`] holds.
        last_refs: Option<MusclePair<T>>,
    },
    Motor {
        law: PositionLaw<T>,
    },
    Cylinder {
        law: PositionLaw<T>,
        model: CylinderJoint<T>,
    },
    Passive,
}

/// Decentralised control of an `N`-joint arm: joint targets and the arm's
/// readings in, the arm's command out (module docs).
#[derive(Copy, Clone, Debug)]
pub struct JointSpaceStage<T, const N: usize> {
    joints: [JointController<T>; N],
    model: SerialChain<T, N>,
    friction: SVector<T, N>,
    feedforward: FeedForward,
    observer: Option<DisturbanceObserver<T, N>>,
    observer_feedback: [bool; N],
    tool: Option<ToolPoint<T>>,
    force_feedforward: Option<(ForceFeedForward<T, N>, usize)>,
    /// The motor commands of the last tick: the motors' nominal torques.
    last_motor: SVector<T, N>,
    report: ArmReport<T, N>,
}

/// A point on a link (link frame, m): where the sensorless force is sought.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ToolPoint<T> {
    /// The link (0-based joint index).
    pub link: usize,
    /// The point in the link's frame (m).
    pub point: Vector3<T>,
}

/// Damping (m^2) of the sensorless force's least squares: small beside the
/// squared lever arms of an arm's tool (0.1 m and more).
const TOOL_FORCE_DAMPING: f64 = 1e-4;

/// The decentralised loop behind the safety gate.
pub type JointSpaceLoop<T, const N: usize> =
    ControlLoop<T, JointSpaceStage<T, N>, ArmMeasurements<T, N>>;

/// Configuration of a [`JointSpaceLoop`].
#[derive(Copy, Clone, Debug)]
pub struct JointSpaceConfig<T, const N: usize> {
    /// Sample time (s); every joint's law and pressure loops run at it.
    pub ts: T,
    /// One loop per joint.
    pub joints: [JointLoopConfig<T>; N],
    /// The controller's model of the chain, for the feed-forward and the
    /// observer.
    pub model: SerialChain<T, N>,
    /// The controller's model of each joint's viscous friction `d` (N m
    /// s/rad), in the full feed-forward (`d q_d'`) and the observer.
    pub friction: SVector<T, N>,
    /// Which feed-forward to add.
    pub feedforward: FeedForward,
    /// The disturbance torque observer, its estimate added to the
    /// feed-forward torque; `None` without.
    pub observer: Option<ObserverConfig<T, N>>,
    /// The joints whose command takes the observer's estimate back (all by
    /// default); the others only estimate (for the tool force).
    pub observer_feedback: [bool; N],
    /// The tool point whose force the observer's estimate is read as.
    pub tool: Option<ToolPoint<T>>,
    /// The joint-velocity filter of the flatness pressure controllers (a
    /// state-variable filter of each encoder; its sample time is `ts`).
    pub velocity_filter: DifferentiatorConfig<T>,
    /// Seed 001's force feed-forward on the wrench of force site `.1`, its
    /// commands added to the laws' outputs (module docs); `None` without.
    pub force_feedforward: Option<(ForceFeedForward<T, N>, usize)>,
}

impl<T: Real, const N: usize> JointSpaceConfig<T, N> {
    /// The same configuration with feed-forward `feedforward`.
    pub fn with_feedforward(mut self, feedforward: FeedForward) -> Self {
        self.feedforward = feedforward;
        self
    }

    /// The same configuration with flatness-based pressure control
    /// `flatness` on every muscle joint (or the PI loops for `None`).
    pub fn with_flatness(mut self, flatness: Option<FlatnessConfig<T>>) -> Self {
        for j in self.joints.iter_mut() {
            if let JointLoopConfig::Muscle { flatness: f, .. } = j {
                *f = flatness;
            }
        }
        self
    }

    /// The same configuration with co-contraction `mean_pressure_bar`
    /// (`P0`, gauge bar) on every muscle joint; a joint's position PID
    /// keeps its gains and takes the new limits `+/- P0` (an RST law is
    /// left as it is).
    pub fn with_co_contraction(mut self, mean_pressure_bar: T) -> Result<Self, Error> {
        for j in self.joints.iter_mut() {
            if let JointLoopConfig::Muscle { law, pressure, .. } = j {
                pressure.mean_pressure_bar = mean_pressure_bar;
                if let LawConfig::Pid(_) = law {
                    *law = LawConfig::Pid(pressure.position_pid()?);
                }
            }
        }
        Ok(self)
    }

    /// The same configuration with safe state `safe_state` on every muscle
    /// joint (motors go to zero torque in every state: docs/safety.md).
    pub fn with_safe_state(mut self, safe_state: crate::pipeline::SafeState) -> Self {
        for j in self.joints.iter_mut() {
            if let JointLoopConfig::Muscle { pressure, .. } = j {
                pressure.safe_state = safe_state;
            }
        }
        self
    }

    /// The same configuration with the disturbance observer `observer`.
    pub fn with_observer(mut self, observer: Option<ObserverConfig<T, N>>) -> Self {
        self.observer = observer;
        self
    }

    /// The same configuration feeding the observer's estimate back only on
    /// the joints flagged in `feedback`.
    pub fn with_observer_feedback(mut self, feedback: [bool; N]) -> Self {
        self.observer_feedback = feedback;
        self
    }

    /// The same configuration with the force feed-forward `feedforward`
    /// on the wrench of force site `site` (or none).
    pub fn with_force_feedforward(
        mut self,
        feedforward: Option<(ForceFeedForward<T, N>, usize)>,
    ) -> Self {
        self.force_feedforward = feedforward;
        self
    }

    /// The same configuration reading the observer's estimate as a force
    /// at `tool`.
    pub fn with_tool(mut self, tool: Option<ToolPoint<T>>) -> Self {
        self.tool = tool;
        self
    }

    /// Validates and builds the loop. Its safe command holds every muscle
    /// joint's valves at their null (closed: the muscles keep their air),
    /// every cylinder's regulators at the equilibrium pressure (no force),
    /// and puts every motor at zero torque (a drive's safe torque off; a
    /// real arm engages its brakes there). `OutOfRange("force_site")` for a
    /// feed-forward on a site the readings do not have.
    pub fn build(&self) -> Result<JointSpaceLoop<T, N>, Error> {
        let (stage, safe) = self.build_stage()?;
        ControlLoop::new(stage, self.ts, safe)
    }

    /// The stage [`build`](Self::build) puts behind the gate, and its safe
    /// command: for a loop with other stages in front of it.
    pub fn build_stage(&self) -> Result<(JointSpaceStage<T, N>, ArmCommand<T, N>), Error> {
        let mut safe = ArmCommand::uniform(T::zero());
        let mut joints = [JointController::Motor {
            law: PositionLaw::Pid(Pid::new(
                PidConfig::builder(self.ts)
                    .gains(T::zero(), T::zero(), T::zero())
                    .build()?,
            )),
        }; N];
        for ((c, out), hold) in self
            .joints
            .iter()
            .zip(joints.iter_mut())
            .zip(safe.joints.iter_mut())
        {
            let check = |ts: T| {
                if (ts - self.ts).abs() > T::lit(1e-6) * self.ts {
                    Err(Error::Inconsistent("joint_ts"))
                } else {
                    Ok(())
                }
            };
            *out = match c {
                JointLoopConfig::Muscle {
                    law,
                    pressure,
                    model,
                    flatness,
                } => {
                    check(law.ts())?;
                    check(pressure.ts)?;
                    pressure.check_valve(&model.config().valve)?;
                    let tail = pressure.pressure_stages()?;
                    *hold = tail.safe;
                    let flatness = match flatness {
                        Some(f) => {
                            check(f.ts)?;
                            check(self.velocity_filter.ts)?;
                            Some((
                                FlatnessPressure::new(*f, *model)?,
                                Differentiator::new(self.velocity_filter)?,
                            ))
                        }
                        None => None,
                    };
                    JointController::Muscle {
                        law: law.build(),
                        tail,
                        model: *model,
                        flatness,
                        last_refs: None,
                    }
                }
                JointLoopConfig::Motor { law } => {
                    check(law.ts())?;
                    JointController::Motor { law: law.build() }
                }
                JointLoopConfig::Cylinder { law, model } => {
                    check(law.ts())?;
                    *hold = model.command(T::zero());
                    JointController::Cylinder {
                        law: law.build(),
                        model: *model,
                    }
                }
                JointLoopConfig::Passive => JointController::Passive,
            };
        }
        let observer = match self.observer {
            Some(o) => {
                if (o.differentiator.ts - self.ts).abs() > T::lit(1e-6) * self.ts {
                    return Err(Error::Inconsistent("joint_ts"));
                }
                Some(DisturbanceObserver::new(o, self.model, self.friction)?)
            }
            None => None,
        };
        if let Some(t) = self.tool {
            if t.link >= N {
                return Err(Error::OutOfRange("tool_link"));
            }
        }
        for d in self.friction.iter() {
            crate::error::non_negative("friction", *d)?;
        }
        if let Some((_, site)) = self.force_feedforward {
            if site >= crate::pipeline::MAX_FORCE_SENSORS {
                return Err(Error::OutOfRange("force_site"));
            }
        }
        let stage = JointSpaceStage {
            joints,
            model: self.model,
            friction: self.friction,
            feedforward: self.feedforward,
            observer,
            observer_feedback: self.observer_feedback,
            tool: self.tool,
            force_feedforward: self.force_feedforward,
            last_motor: SVector::zeros(),
            report: <ArmMeasurements<T, N> as Readings<T>>::no_report(),
        };
        Ok((stage, safe))
    }
}

/// Seed 001 Fig. 10 behind the gate: the impedance filters and inverse
/// kinematics ([`AdmittanceStage`]) in front of the joint controllers; the
/// set-point is the planned tool position `x_p` (base frame, m).
pub type AdmittanceLoop<T> =
    ControlLoop<T, Chain<AdmittanceStage<T>, JointSpaceStage<T, 2>>, ArmMeasurements<T, 2>>;

impl<T: Real> JointSpaceConfig<T, 2> {
    /// This configuration's joint controllers behind `front` (its sample
    /// time must be `ts`: `Inconsistent("joint_ts")`).
    pub fn build_admittance(&self, front: AdmittanceStage<T>) -> Result<AdmittanceLoop<T>, Error> {
        if (front.ts() - self.ts).abs() > T::lit(1e-6) * self.ts {
            return Err(Error::Inconsistent("joint_ts"));
        }
        let (stage, safe) = self.build_stage()?;
        ControlLoop::new(Chain::new(front, stage), self.ts, safe)
    }
}

impl<T: Real> AdmittanceLoop<T> {
    /// Bumpless start at the planned position `planned` (m): the joint
    /// controllers preset (see [`JointSpaceStage::preset`]) at its inverse
    /// kinematics nearest the measured angles, standing still.
    pub fn preset(
        &mut self,
        planned: &Vector3<T>,
        meas: &ArmMeasurements<T, 2>,
        hold: &SVector<T, 2>,
    ) -> Result<(), Error> {
        let q = self
            .stages()
            .first()
            .kinematics()
            .inverse_nearest(planned, &meas.angles())?;
        let target = JointTarget {
            position: q,
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        };
        self.stages_mut().second_mut().preset(&target, meas, hold)
    }
}

/// What [`JointSpaceConfig::scaled`] scales from: a tuned single joint,
/// its cascade, its inertia (kg m^2) and its `dP`-to-torque gain (N m/bar).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ScalingReference<T> {
    /// The tuned cascade (position PID in deg -> bar, pressure PIs, `P0`).
    pub cascade: CascadeConfig<T>,
    /// The inertia it was tuned for (kg m^2).
    pub inertia: T,
    /// Its muscle pair's torque per bar of `dP` (N m/bar).
    pub gain: T,
}

impl<T: Real, const N: usize> JointSpaceConfig<T, N> {
    /// Decentralised control of `arm` at sample time `ts`, each joint's
    /// position PID the reference's scaled so that the joint's loop has the
    /// reference's natural frequency at `pose` (rad), then by `factor`:
    /// gains times `factor (I_j / I_ref) (G_ref / G_j)` with `I_j` the
    /// diagonal of the arm's `M(pose)` and `G_j = A + B` of the joint's
    /// affine torque model at `pose` (N m/bar), or `G_j = 1 N m per N m`
    /// on a motor joint, whose PID (deg -> N m) is limited to the drive's
    /// torque. The pressure PIs, `P0` and the rating are the reference's;
    /// the controller's chain model is the arm's; no feed-forward. A passive
    /// joint gets no controller. A cylinder joint has no seed 000 analogue:
    /// `Inconsistent("joints")` (give its law explicitly).
    pub fn scaled(
        arm: &Arm<T, N>,
        pose: &SVector<T, N>,
        ts: T,
        reference: &ScalingReference<T>,
        factor: T,
    ) -> Result<Self, Error> {
        positive("gain_factor", factor)?;
        let mut cascade = reference.cascade;
        cascade.ts = positive("ts", ts)?;
        let inertia = arm.chain().mass_matrix(pose).diagonal();
        let mut joints = [JointLoopConfig::Motor {
            law: LawConfig::Pid(PidConfig::builder(ts).build()?),
        }; N];
        let (kp, ki, kd) = cascade.position_gains;
        for ((out, j), (&i, &q)) in joints
            .iter_mut()
            .zip(arm.joints())
            .zip(inertia.iter().zip(pose.iter()))
        {
            let relative = factor * i / reference.inertia;
            *out = match &j.actuator {
                JointActuator::Muscle(m) => {
                    let (a, b) = {
                        let (a, b, _) = m.torque_coefficients(q);
                        (a, b)
                    };
                    let scale = relative * reference.gain / ((a + b) * T::lit(PA_PER_BAR));
                    let mut joint = cascade;
                    joint.position_gains = (kp * scale, ki * scale, kd * scale);
                    JointLoopConfig::Muscle {
                        law: LawConfig::Pid(joint.position_pid()?),
                        pressure: joint,
                        model: *m,
                        flatness: None,
                    }
                }
                JointActuator::Motor(m) => {
                    let scale = relative * reference.gain;
                    let limit = m.config().torque_limit;
                    JointLoopConfig::Motor {
                        law: LawConfig::Pid(
                            PidConfig::builder(ts)
                                .gains(kp * scale, ki * scale, kd * scale)
                                .derivative_filter(cascade.position_derivative_filter)
                                .derivative_on(cascade.position_derivative_on)
                                .limits(-limit, limit)
                                .anti_windup(AntiWindup::Clamping)
                                .build()?,
                        ),
                    }
                }
                JointActuator::Cylinder(_) => return Err(Error::Inconsistent("joints")),
                JointActuator::Passive => JointLoopConfig::Passive,
            };
        }
        let mut config = Self::new(ts, joints, *arm.chain());
        for (d, j) in config.friction.iter_mut().zip(arm.joints()) {
            *d = j.friction
                + match j.actuator {
                    JointActuator::Motor(m) => m.config().viscous_friction,
                    _ => T::zero(),
                };
        }
        Ok(config)
    }

    /// The joint loops `joints` at sample time `ts` (s) on the controller's
    /// chain model `model` without friction: no feed-forward, no observer,
    /// no tool point, the velocity filters at [`VELOCITY_FILTER_HZ`],
    /// critically damped.
    pub fn new(ts: T, joints: [JointLoopConfig<T>; N], model: SerialChain<T, N>) -> Self {
        Self {
            ts,
            joints,
            model,
            friction: SVector::zeros(),
            feedforward: FeedForward::None,
            observer: None,
            observer_feedback: [true; N],
            tool: None,
            force_feedforward: None,
            velocity_filter: DifferentiatorConfig {
                ts,
                cutoff_hz: T::lit(VELOCITY_FILTER_HZ),
                damping: T::one(),
            },
        }
    }
}

impl<T: Real, const N: usize> JointSpaceStage<T, N> {
    /// The feed-forward torque (N m) for `reference`, NaN without.
    fn feedforward_torque(&self, reference: &JointTarget<T, N>) -> SVector<T, N> {
        match self.feedforward {
            FeedForward::None => SVector::from_element(T::lit(f64::NAN)),
            FeedForward::Gravity => self.model.gravity_torques(&reference.position),
            FeedForward::Full => self
                .model
                .inverse_dynamics(
                    &reference.position,
                    &reference.velocity,
                    &reference.acceleration,
                    None,
                )
                .map(|t| t + self.friction.component_mul(&reference.velocity))
                .unwrap_or_else(|_| SVector::from_element(T::lit(f64::NAN))),
        }
    }

    /// The model-based torque added to the laws (N m): the feed-forward
    /// (zero without) less the observer's disturbance estimate on the
    /// joints it feeds back on (the disturbance is what the actuators give
    /// beyond their nominal torque, so the command takes it back); `None`
    /// when there is neither.
    fn added_torque(
        &self,
        feedforward: &SVector<T, N>,
        disturbance: &SVector<T, N>,
    ) -> Option<SVector<T, N>> {
        let mut compensation = SVector::<T, N>::zeros();
        for ((c, &d), &on) in compensation
            .iter_mut()
            .zip(disturbance.iter())
            .zip(&self.observer_feedback)
        {
            if on {
                *c = d;
            }
        }
        match (
            self.feedforward != FeedForward::None,
            self.observer.is_some(),
        ) {
            (false, false) => None,
            (true, false) => Some(*feedforward),
            (false, true) => Some(-compensation),
            (true, true) => Some(feedforward - compensation),
        }
    }

    /// The part of joint `joint`'s law output that gives torque `torque`
    /// (N m): `dP` (bar) on a muscle joint at the measured angle, N m on a
    /// motor joint, `U_des` (V) on a cylinder joint.
    fn feedforward_output(
        &self,
        joint: &JointController<T>,
        torque: T,
        meas: &Measurements<T>,
    ) -> T {
        match joint {
            JointController::Muscle { tail, model, .. } => {
                let p0 = tail.allocation.mean_pressure();
                model.pressure_difference_for(meas.angle, torque, p0) / T::lit(PA_PER_BAR)
            }
            JointController::Motor { .. } => torque,
            JointController::Cylinder { model, .. } => {
                torque * model.config().drive.output_per_torque()
            }
            JointController::Passive => T::zero(),
        }
    }

    /// The force feed-forward's commands for the readings `meas` (module
    /// docs), NaN where the wrench cannot be resolved; `None` without.
    fn force_commands(&self, meas: &ArmMeasurements<T, N>) -> Option<SVector<T, N>> {
        let (ff, site) = self.force_feedforward.as_ref()?;
        let nan = SVector::from_element(T::lit(f64::NAN));
        Some(match meas.wrenches.get(*site) {
            Some(w) => ff.commands(&self.model, &meas.angles(), w).unwrap_or(nan),
            None => nan,
        })
    }

    /// The joints' nominal torques (N m) in `meas`: a muscle pair's affine
    /// model at the measured angle and pressures, a motor's last command,
    /// zero on a passive joint (what the observer compares the dynamics
    /// with).
    fn nominal_torques(&self, meas: &ArmMeasurements<T, N>) -> SVector<T, N> {
        let mut q = SVector::<T, N>::zeros();
        for (((out, j), m), &motor) in q
            .iter_mut()
            .zip(&self.joints)
            .zip(&meas.joints)
            .zip(self.last_motor.iter())
        {
            *out = match j {
                JointController::Muscle { model, .. } => {
                    let (a, b, c) = model.torque_coefficients(m.angle);
                    a * m.pressure_down - b * m.pressure_up + c
                }
                JointController::Motor { .. } => motor,
                JointController::Cylinder { model, .. } => {
                    model.torque(m.angle, m.pressure_up, m.pressure_down)
                }
                JointController::Passive => T::zero(),
            };
        }
        q
    }

    /// Bumpless start: presets every joint's law so that, with the
    /// feed-forward for `reference` and the force feed-forward on `meas`,
    /// its first output for zero error is `hold` (per joint: `dP` in Pa on
    /// a muscle joint, e.g. the arm's equilibrium pressure differences, N m
    /// on a motor joint, the control voltage `u` in V on a cylinder joint).
    pub fn preset(
        &mut self,
        reference: &JointTarget<T, N>,
        meas: &ArmMeasurements<T, N>,
        hold: &SVector<T, N>,
    ) -> Result<(), Error> {
        for ((j, motor), &h) in self
            .joints
            .iter()
            .zip(self.last_motor.iter_mut())
            .zip(hold.iter())
        {
            if let JointController::Motor { .. } = j {
                // the observer's nominal torque of the coming tick
                *motor = h;
            }
        }
        let nominal = self.observer.is_some().then(|| self.nominal_torques(meas));
        let disturbance = match (self.observer.as_mut(), nominal) {
            (Some(o), Some(q)) => {
                o.preset(&meas.angles(), &q)?;
                o.estimate()
            }
            _ => SVector::zeros(),
        };
        let added = self.added_torque(&self.feedforward_torque(reference), &disturbance);
        let forces = self.force_commands(meas);
        let mut outputs = [T::zero(); N];
        for (((k, out), j), (m, &h)) in outputs
            .iter_mut()
            .enumerate()
            .zip(&self.joints)
            .zip(meas.joints.iter().zip(hold.iter()))
        {
            let ff = match added.as_ref().and_then(|a| a.get(k)) {
                Some(&t) => self.feedforward_output(j, t, m),
                None => T::zero(),
            } + forces
                .as_ref()
                .and_then(|f| f.get(k).copied())
                .unwrap_or_else(T::zero);
            *out = match j {
                JointController::Muscle { .. } => h / T::lit(PA_PER_BAR) - ff,
                JointController::Motor { .. } => h - ff,
                JointController::Cylinder { model, .. } => {
                    h / model.config().drive.linearising_gain(m.angle) - ff
                }
                JointController::Passive => T::zero(),
            };
        }
        for (j, out) in self.joints.iter_mut().zip(outputs) {
            match j {
                JointController::Muscle { law, .. } => law.preset(out)?,
                JointController::Motor { law } | JointController::Cylinder { law, .. } => {
                    law.preset(out)?
                }
                JointController::Passive => {}
            }
        }
        Ok(())
    }
}

impl<T: Real, const N: usize> Stage<T, ArmMeasurements<T, N>> for JointSpaceStage<T, N> {
    type In = JointTarget<T, N>;
    type Out = ArmCommand<T, N>;

    /// A reference or angle that overflows in degrees yields a NaN command,
    /// which the gate latches (the laws themselves would hold their output).
    fn step(
        &mut self,
        reference: JointTarget<T, N>,
        meas: &ArmMeasurements<T, N>,
    ) -> ArmCommand<T, N> {
        let tau = self.feedforward_torque(&reference);
        let deg = T::lit(DEG_PER_RAD);
        let nan = T::lit(f64::NAN);
        let angles = meas.angles();
        // the nominal torques only feed the observer
        let nominal = self.observer.is_some().then(|| self.nominal_torques(meas));
        let disturbance = match (self.observer.as_mut(), nominal) {
            (Some(o), Some(q)) => o.update(&angles, &q),
            _ => SVector::from_element(nan),
        };
        let added = self.added_torque(&tau, &disturbance);
        let mut ff = [T::zero(); N];
        if let Some(added) = added {
            for (((f, j), &t), m) in ff
                .iter_mut()
                .zip(&self.joints)
                .zip(added.iter())
                .zip(&meas.joints)
            {
                *f = self.feedforward_output(j, t, m);
            }
        }
        if let Some(forces) = self.force_commands(meas) {
            for (f, &c) in ff.iter_mut().zip(forces.iter()) {
                *f += c;
            }
        }
        let mut out = ArmCommand::<T, N>::uniform(nan);
        for ((((j, act), motor), (&r, m)), f) in self
            .joints
            .iter_mut()
            .zip(out.joints.iter_mut())
            .zip(out.motor_torque.iter_mut())
            .zip(reference.position.iter().zip(&meas.joints))
            .zip(ff)
        {
            let q_ref = r;
            let (r, y) = (r * deg, m.angle * deg);
            let finite = r.is_finite() && y.is_finite();
            match j {
                JointController::Muscle {
                    law,
                    tail,
                    flatness,
                    ..
                } => {
                    let dp = if finite { law.update(r, y) + f } else { nan };
                    let refs = tail.allocation.allocate(dp * T::lit(PA_PER_BAR));
                    *act = match flatness {
                        Some((flat, velocity)) => {
                            let v = velocity.update(m.angle).first;
                            flat.step(refs, m, v)
                        }
                        None => tail.pressure.step(refs, m),
                    };
                }
                JointController::Motor { law } => {
                    *motor = if finite { law.update(r, y) + f } else { nan };
                    act.valve = MusclePair::both(T::zero());
                }
                JointController::Cylinder { law, model } => {
                    // radians: the law was identified and designed in them
                    let u_des = if finite {
                        law.update(q_ref, m.angle) + f
                    } else {
                        nan
                    };
                    *act = if u_des.is_finite() {
                        model.command(model.config().drive.compensate(m.angle, u_des))
                    } else {
                        Actuation {
                            valve: MusclePair::both(nan),
                            pressure_ref: MusclePair::both(nan),
                        }
                    };
                }
                JointController::Passive => {
                    act.valve = MusclePair::both(T::zero());
                }
            }
        }
        self.last_motor = out.motor_torque;
        // a tick counts as good, and its references as the ones to hold,
        // only when its whole command is finite
        if out.all_finite() {
            for (j, act) in self.joints.iter_mut().zip(&out.joints) {
                if let JointController::Muscle { last_refs, .. } = j {
                    *last_refs = Some(act.pressure_ref);
                }
            }
        }
        let tool_force = match (&self.observer, self.tool) {
            (Some(o), Some(t)) => o
                .tool_force(&angles, t.link, &t.point, T::lit(TOOL_FORCE_DAMPING))
                .unwrap_or_else(|_| Vector3::from_element(nan)),
            _ => Vector3::from_element(nan),
        };
        self.report = ArmReport {
            feedforward_torque: tau,
            disturbance_torque: disturbance,
            tool_force,
        };
        out
    }

    fn reset(&mut self) {
        for j in self.joints.iter_mut() {
            match j {
                JointController::Muscle {
                    law,
                    tail,
                    flatness,
                    last_refs,
                    ..
                } => {
                    law.reset();
                    tail.pressure.reset();
                    *last_refs = None;
                    if let Some((flat, velocity)) = flatness {
                        flat.reset();
                        velocity.reset();
                    }
                }
                JointController::Motor { law } | JointController::Cylinder { law, .. } => {
                    law.reset()
                }
                JointController::Passive => {}
            }
        }
        if let Some(o) = self.observer.as_mut() {
            o.reset();
        }
        self.last_motor = SVector::zeros();
        self.report = <ArmMeasurements<T, N> as Readings<T>>::no_report();
    }

    fn report(&self) -> Option<ArmReport<T, N>> {
        Some(self.report)
    }

    /// [`crate::pipeline::SafeState::HoldPressure`], joint by joint: a muscle joint whose
    /// pressure configuration asks for it tracks the pressure references of
    /// the last good tick (a finite command) with its PI pressure loops (also under flatness control,
    /// whose model needs the joint velocity a faulted sensor may not give);
    /// every other joint holds its fixed safe command (a muscle joint's
    /// closed or venting valves, a motor's zero torque). `None`, the fixed
    /// safe command for all, when no joint holds pressure.
    fn hold(&mut self, meas: &ArmMeasurements<T, N>) -> Option<ArmCommand<T, N>> {
        let mut out = ArmCommand::<T, N>::uniform(T::zero());
        let mut holding = false;
        for ((j, act), m) in self
            .joints
            .iter_mut()
            .zip(out.joints.iter_mut())
            .zip(&meas.joints)
        {
            if let JointController::Muscle {
                tail, last_refs, ..
            } = j
            {
                *act = match (*last_refs, tail.pressure.holds_pressure()) {
                    (Some(refs), true) => {
                        holding = true;
                        tail.pressure.step(refs, m)
                    }
                    _ => tail.safe,
                };
            }
        }
        holding.then_some(out)
    }
}

impl<T: Real, const N: usize> JointSpaceLoop<T, N> {
    /// Bumpless start (see [`JointSpaceStage::preset`]).
    pub fn preset(
        &mut self,
        reference: &JointTarget<T, N>,
        meas: &ArmMeasurements<T, N>,
        hold: &SVector<T, N>,
    ) -> Result<(), Error> {
        self.stages_mut().preset(reference, meas, hold)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{JointKind, JointSpec, LinkInertia};
    use crate::pipeline::{Fault, Loop, Saturation, Wrench, MAX_FORCE_SENSORS};
    use crate::presets::seed003::{
        seed003_arm, seed003_control, SEED003_JOINTS, SEED003_OBSERVER_GAIN,
    };
    use nalgebra::{Isometry3, Matrix3, Vector3};
    use proptest::prelude::*;

    fn target<const N: usize>(q: SVector<f64, N>) -> JointTarget<f64, N> {
        JointTarget {
            position: q,
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        }
    }

    fn readings<const N: usize>(
        angles: [f64; N],
        pressures: [(f64, f64); N],
    ) -> ArmMeasurements<f64, N> {
        let mut joints = [Measurements::zero(); N];
        for ((m, a), (pu, pd)) in joints.iter_mut().zip(angles).zip(pressures) {
            *m = Measurements {
                angle: a,
                pressure_up: pu,
                pressure_down: pd,
                contact_force: 0.0,
            };
        }
        ArmMeasurements {
            joints,
            wrenches: [Wrench::zeros(); MAX_FORCE_SENSORS],
        }
    }

    /// Seed 001 Fig. 10: the open-loop force controllers' added command
    /// makes the cylinders push back the measured hand force, `-J^T w`,
    /// through the linearising element; without it the laws alone act.
    #[test]
    fn the_force_feedforward_balances_the_hand_force_through_the_cylinders() {
        use crate::presets::seed001::{seed001_arm, seed001_control, seed001_hand};
        let arm = seed001_arm::<f64>().unwrap();
        let zero = LawConfig::Pid(
            PidConfig::builder(0.01)
                .gains(0.0, 0.0, 0.0)
                .build()
                .unwrap(),
        );
        let q = SVector::<f64, 2>::new(0.15, -1.1);
        let mut meas = readings([q.x, q.y], [(3e5, 3e5); 2]);
        meas.wrenches[0] = Wrench::new(8.0, 0.0, 5.0, 0.0, 0.0, 0.0);
        let tick = |ff: bool| {
            let mut l = seed001_control(&arm, [zero; 2], ff)
                .unwrap()
                .build()
                .unwrap();
            let out = l.tick(target(q), &meas);
            assert_eq!(l.fault(), None);
            out
        };
        let (with, without) = (tick(true), tick(false));
        let hand = seed001_hand::<f64>();
        let jac = arm.chain().jacobian(&q, hand.link, &hand.point).unwrap();
        let need = -(jac.transpose() * meas.wrenches[0]);
        for (k, j) in arm.joints().iter().enumerate() {
            let JointActuator::Cylinder(c) = j.actuator else {
                unreachable!()
            };
            let p = with.joints[k].pressure_ref;
            let t = c.torque(q[k], p.up, p.down);
            assert!((t - need[k]).abs() < 1e-9, "joint {k}: {t} vs {}", need[k]);
            assert!(need[k].abs() > 0.5);
            assert_eq!(without.joints[k].valve, MusclePair::both(5.0));
        }
        // a site the readings do not have is refused
        let mut bad = seed001_control(&arm, [zero; 2], true).unwrap();
        bad.force_feedforward = bad.force_feedforward.map(|(f, _)| (f, MAX_FORCE_SENSORS));
        assert_eq!(bad.build().err(), Some(Error::OutOfRange("force_site")));
    }

    /// Seed 001 Fig. 10 behind the gate: preset at the planned point, the
    /// first tick with no force commands the holding voltages (bumpless);
    /// a front stage at another sample time is refused.
    #[test]
    fn the_admittance_loop_starts_bumplessly_at_the_planned_point() {
        use crate::presets::seed001::{seed001_arm, seed001_control, seed001_hand};
        use crate::task::admittance::AxisImpedance;
        use crate::task::kinematics::TaskAxes;
        let arm = seed001_arm::<f64>().unwrap();
        let law = LawConfig::Pid(
            PidConfig::builder(0.01)
                .gains(2.0, 1.0, 0.0)
                .build()
                .unwrap(),
        );
        let config = seed001_control(&arm, [law; 2], true).unwrap();
        let axes = TaskAxes::new([true, false, true, false, false, false]).unwrap();
        let z = AxisImpedance {
            mass: 0.0,
            damping: 50.0,
            stiffness: 50.0,
        };
        let front =
            |ts: f64| AdmittanceStage::new(arm.chain(), &seed001_hand(), axes, [z; 2], 0, ts);
        let mut l = config.build_admittance(front(0.01).unwrap()).unwrap();
        let q = SVector::<f64, 2>::new(0.15, -1.1);
        let (x, hold) = arm.equilibrium(&q, 3e5).unwrap();
        let meas = arm.true_readings(&x);
        let planned = l.stages().first().kinematics().forward(&q);
        l.preset(&planned, &meas, &hold).unwrap();
        let out = l.tick(planned, &meas);
        assert_eq!(l.fault(), None);
        for (k, j) in arm.joints().iter().enumerate() {
            let JointActuator::Cylinder(c) = j.actuator else {
                unreachable!()
            };
            let u = out.joints[k].valve.up - c.config().null_voltage;
            assert!((u - hold[k]).abs() < 1e-9, "joint {k}: {u} vs {}", hold[k]);
        }
        assert_eq!(
            config.build_admittance(front(0.02).unwrap()).err(),
            Some(Error::Inconsistent("joint_ts"))
        );
    }

    /// A one-joint chain (its inertia does not matter without feed-forward).
    fn one_link() -> SerialChain<f64, 1> {
        SerialChain::new(
            [JointSpec {
                kind: JointKind::Revolute,
                axis: Vector3::y(),
                placement: Isometry3::identity(),
                link: LinkInertia {
                    mass: 1.0,
                    com: Vector3::new(0.0, 0.0, 0.2),
                    inertia: Matrix3::identity() * 0.01,
                },
            }],
            Vector3::new(0.0, 0.0, -9.81),
        )
        .unwrap()
    }

    proptest! {
        /// Without feed-forward a muscle joint runs exactly the seed 000
        /// cascade: the same commands, bit for bit, tick after tick.
        #[test]
        fn a_muscle_joint_runs_the_seed_000_cascade(steps in proptest::collection::vec(
            (0.1f64..1.1, 0.1f64..1.1, 1.0e5f64..5e5, 1.0e5f64..5e5), 1..40)) {
            let arm = seed003_arm::<f64>().unwrap();
            let crate::plant::arm::JointActuator::Muscle(model) = arm.joints()[1].actuator else { unreachable!() };
            // random readings jump: both latch AngleJump, and the arm's
            // gate holds closed
            let cascade = CascadeConfig::<f64> {
                safe_state: crate::pipeline::SafeState::HoldClosed,
                ..CascadeConfig::seed000()
            };
            let mut reference = cascade.build().unwrap();
            let config = JointSpaceConfig::new(
                cascade.ts,
                [JointLoopConfig::Muscle {
                    law: LawConfig::Pid(cascade.position_pid().unwrap()),
                    pressure: cascade,
                    model,
                    flatness: None,
                }],
                one_link(),
            );
            let mut joint = config.build().unwrap();
            for (r, y, pu, pd) in steps {
                let m = readings([y], [(pu, pd)]);
                let a = reference.tick(r, &m.joints[0]);
                let b = joint.tick(target(SVector::from([r])), &m);
                prop_assert_eq!(a, b.joints[0]);
                prop_assert_eq!(b.motor_torque[0], 0.0);
            }
        }
    }

    #[test]
    fn gravity_feed_forward_holds_the_arm_from_a_cold_start() {
        // integrators at zero, readings at the arm's equilibrium: the first
        // tick's references are the equilibrium pressures (the affine model
        // is the one the equilibrium balances, without hysteresis), the
        // motors' commands are their holding torques
        let arm = seed003_arm::<f64>().unwrap();
        let q = SVector::<f64, SEED003_JOINTS>::from([0.1, 0.5, 0.2, 0.7, -0.1, 0.3, 0.0]);
        let (x, dp) = arm.equilibrium(&q, 3e5).unwrap();
        let meas = arm.true_readings(&x);
        let mut control = seed003_control(&q)
            .unwrap()
            .with_feedforward(FeedForward::Gravity)
            .build()
            .unwrap();
        let out = control.tick(target(q), &meas);
        for (k, j) in arm.joints().iter().enumerate() {
            match j.actuator {
                crate::plant::arm::JointActuator::Muscle(_) => {
                    let refs = out.joints[k].pressure_ref;
                    assert!(
                        (refs.up - (3e5 - dp[k])).abs() < 1.0,
                        "joint {k}: {refs:?} vs dP {}",
                        dp[k]
                    );
                    assert!((refs.down - (3e5 + dp[k])).abs() < 1.0);
                }
                _ => assert!((out.motor_torque[k] - x[(2, k)]).abs() < 1e-9),
            }
        }
        let report = control.report().feedforward_torque;
        let g = arm.chain().gravity_torques(&q);
        assert!((report - g).norm() < 1e-12);
        // the full inverse dynamics at rest is gravity
        let mut full = seed003_control(&q)
            .unwrap()
            .with_feedforward(FeedForward::Full)
            .build()
            .unwrap();
        let out_full = full.tick(target(q), &meas);
        assert_eq!(out_full, out);
    }

    #[test]
    fn the_observer_estimates_what_the_nominal_torques_miss() {
        // the arm held at rest against gravity and a force at the tool:
        // the nominal torques fall short of g(q) by J^T f, which the
        // observer estimates
        let mut arm = seed003_arm::<f64>().unwrap();
        let q = SVector::<f64, SEED003_JOINTS>::from([0.1, 0.5, 0.2, 0.7, -0.1, 0.3, 0.0]);
        let f = Vector3::new(4.0, -3.0, 6.0);
        arm.set_external_wrench(0, Wrench::new(f.x, f.y, f.z, 0.0, 0.0, 0.0))
            .unwrap();
        let (x, hold) = arm.equilibrium(&q, 3e5).unwrap();
        let mut meas = arm.true_readings(&x);
        meas.wrenches = [Wrench::zeros(); MAX_FORCE_SENSORS];
        let tool = ToolPoint {
            link: SEED003_JOINTS - 1,
            point: Vector3::from(crate::presets::seed003::SEED003_TOOL),
        };
        let mut control = seed003_control(&q)
            .unwrap()
            .with_feedforward(FeedForward::Gravity)
            .with_observer(Some(crate::presets::seed003::seed003_observer()))
            .with_tool(Some(tool))
            .build()
            .unwrap();
        let mut hold_torques = hold;
        for (k, j) in arm.joints().iter().enumerate() {
            if let crate::plant::arm::JointActuator::Motor(_) = j.actuator {
                hold_torques[k] = x[(2, k)];
            }
        }
        let jac = arm.chain().jacobian(&q, tool.link, &tool.point).unwrap();
        let expected = jac.fixed_rows::<3>(0).transpose() * f;
        // the muscle joints' nominal torques come from the (frozen)
        // pressures; a motor's is its last command, which the frozen
        // readings cannot answer, so only the muscles are compared here
        // (the closed-loop force estimate is tests/seed003_rig.rs's)
        let check = |report: ArmReport<f64, SEED003_JOINTS>, reached: f64| {
            for (k, j) in arm.joints().iter().enumerate() {
                if let crate::plant::arm::JointActuator::Muscle(_) = j.actuator {
                    let (got, want) = (report.disturbance_torque[k], expected[k] * reached);
                    assert!(
                        (got - want).abs() < 1e-9 + 1e-6 * want.abs(),
                        "joint {k}: {got} vs {want} ({reached} reached)"
                    );
                }
            }
        };
        // from zero, the first-order approach at K_O over 400 ticks
        let mut fresh = control;
        for _ in 0..400 {
            fresh.tick(target(q), &meas);
        }
        check(
            fresh.report(),
            1.0 - (-SEED003_OBSERVER_GAIN * 0.2f64).exp(),
        );
        // preset, the estimate starts at the disturbance and stays there
        control.preset(&target(q), &meas, &hold_torques).unwrap();
        control.tick(target(q), &meas);
        check(control.report(), 1.0);
        for _ in 0..400 {
            control.tick(target(q), &meas);
        }
        check(control.report(), 1.0);
        assert!(control.report().tool_force.iter().all(|x| x.is_finite()));
        control.reset();
        assert!(control.report().disturbance_torque[0].is_nan());
        // without an observer the estimate is NaN
        let mut plain = seed003_control(&q).unwrap().build().unwrap();
        plain.tick(target(q), &meas);
        assert!(plain.report().disturbance_torque.iter().all(|d| d.is_nan()));
        assert!(plain.report().tool_force.iter().all(|d| d.is_nan()));
    }

    #[test]
    fn a_preset_loop_starts_at_the_hold_with_and_without_feedforward() {
        // the first tick's references are the equilibrium's pressures and
        // holding torques whatever is added to the laws
        let arm = seed003_arm::<f64>().unwrap();
        let q = SVector::<f64, SEED003_JOINTS>::from([0.1, 0.5, 0.2, 0.7, -0.1, 0.3, 0.0]);
        let (x, dp) = arm.equilibrium(&q, 3e5).unwrap();
        let meas = arm.true_readings(&x);
        let mut hold = dp;
        for (k, j) in arm.joints().iter().enumerate() {
            if let crate::plant::arm::JointActuator::Motor(_) = j.actuator {
                hold[k] = x[(2, k)];
            }
        }
        let observer = Some(crate::presets::seed003::seed003_observer());
        for (ff, obs) in [
            (FeedForward::None, None),
            (FeedForward::Gravity, None),
            (FeedForward::None, observer),
            (FeedForward::Full, observer),
        ] {
            let mut control = seed003_control(&q)
                .unwrap()
                .with_feedforward(ff)
                .with_observer(obs)
                .build()
                .unwrap();
            control.preset(&target(q), &meas, &hold).unwrap();
            let out = control.tick(target(q), &meas);
            for (k, j) in arm.joints().iter().enumerate() {
                match j.actuator {
                    crate::plant::arm::JointActuator::Muscle(_) => {
                        let refs = out.joints[k].pressure_ref;
                        assert!((refs.up - (3e5 - dp[k])).abs() < 1.0, "{ff:?} joint {k}");
                        assert!((refs.down - (3e5 + dp[k])).abs() < 1.0, "{ff:?} joint {k}");
                    }
                    _ => assert!(
                        (out.motor_torque[k] - hold[k]).abs() < 1e-2,
                        "{ff:?} joint {k}"
                    ),
                }
            }
        }
    }

    #[test]
    fn co_contraction_moves_the_mean_pressure_of_every_muscle_joint() {
        let arm = seed003_arm::<f64>().unwrap();
        let q = SVector::<f64, SEED003_JOINTS>::from([0.1, 0.5, 0.2, 0.7, -0.1, 0.3, 0.0]);
        let (x, _) = arm.equilibrium(&q, 4e5).unwrap();
        let config = seed003_control(&q)
            .unwrap()
            .with_co_contraction(4.0)
            .unwrap();
        let mut control = config.build().unwrap();
        let out = control.tick(target(q), &arm.true_readings(&x));
        for (k, j) in arm.joints().iter().enumerate() {
            if let crate::plant::arm::JointActuator::Muscle(_) = j.actuator {
                let refs = out.joints[k].pressure_ref;
                assert!(
                    ((refs.up + refs.down) / 2.0 - 4e5).abs() < 1.0,
                    "joint {k}: {refs:?}"
                );
            }
        }
        let max = CascadeConfig::<f64>::seed000().max_pressure_bar;
        assert_eq!(
            seed003_control(&q).unwrap().with_co_contraction(max).err(),
            Some(Error::Inconsistent("mean_pressure_bar"))
        );
    }

    /// The seed 003 arm at rest in a pose that loads joints 1 and 3, its
    /// pose and state.
    fn seed003_at_rest() -> (
        Arm<f64, SEED003_JOINTS>,
        SVector<f64, SEED003_JOINTS>,
        crate::plant::arm::ArmState<f64, SEED003_JOINTS>,
    ) {
        let arm = seed003_arm::<f64>().unwrap();
        let q = SVector::<f64, SEED003_JOINTS>::from([0.0, 0.4, 0.0, 0.6, 0.0, 0.2, 0.0]);
        let (x, _) = arm.equilibrium(&q, 3e5).unwrap();
        (arm, q, x)
    }

    #[test]
    fn a_bad_reading_of_one_joint_holds_every_joint() {
        let (arm, q, x) = seed003_at_rest();
        let mut meas = arm.true_readings(&x);
        let mut control = seed003_control(&q)
            .unwrap()
            .with_feedforward(FeedForward::Gravity)
            .build()
            .unwrap();
        assert!(control.tick(target(q), &meas).motor_torque.norm() > 0.0);
        meas.joints[5].pressure_up = f64::NAN;
        let out = control.tick(target(q), &meas);
        assert_eq!(control.fault(), Some(Fault::NonFiniteMeasurement));
        assert_eq!(out, control.safe_command());
        for (k, j) in arm.joints().iter().enumerate() {
            match j.actuator {
                crate::plant::arm::JointActuator::Muscle(_) => {
                    assert_eq!(out.joints[k].valve, MusclePair::both(5.0));
                    assert_eq!(out.joints[k].pressure_ref, MusclePair::both(3e5));
                }
                _ => assert_eq!(out.motor_torque[k], 0.0),
            }
        }
        // a reference beyond any f64 in degrees is a non-finite command
        let mut fresh = seed003_control(&q).unwrap().build().unwrap();
        let mut wild = target(q);
        wild.position[3] = 1e307;
        fresh.tick(wild, &arm.true_readings(&x));
        assert_eq!(fresh.fault(), Some(Fault::NonFiniteCommand));
        // every joint's sample time must be the loop's
        let mut config = seed003_control(&q).unwrap();
        config.ts = 1e-3;
        assert_eq!(config.build().err(), Some(Error::Inconsistent("joint_ts")));
    }

    /// Reliability issue: the arm's frozen-sensor watchdog. Joint 1's
    /// encoder freezes while it is asked to move 29 deg and joint 3 swings:
    /// the fault latches once joint 1's valves have sat at a rail for
    /// `FROZEN_TIME`, whatever the other joints do; the same command with
    /// joint 1 moving latches nothing.
    #[test]
    fn a_frozen_muscle_encoder_is_caught_while_other_joints_move() {
        let (arm, q, x) = seed003_at_rest();
        let base = arm.true_readings(&x);
        let mut far = target(q);
        far.position[1] += 0.5;
        let ts = crate::presets::seed003::SEED003_SAMPLE_TIME;
        let frozen_ticks = (crate::pipeline::FROZEN_TIME / ts).ceil() as usize;
        let run = |joint_1_moves: bool| {
            let mut control = seed003_control(&q).unwrap().build().unwrap();
            let mut first_railed = None;
            for k in 0..4 * frozen_ticks {
                let t = k as f64 * ts;
                let mut meas = base;
                meas.joints[3].angle += 0.02 * (core::f64::consts::TAU * t).sin();
                if joint_1_moves {
                    meas.joints[1].angle += 0.1 * t;
                }
                let out = control.tick(far, &meas);
                if out.railed(1) && first_railed.is_none() {
                    first_railed = Some(k);
                }
                if let Some(fault) = control.fault() {
                    return (Some(fault), first_railed, k);
                }
            }
            (None, first_railed, 4 * frozen_ticks)
        };
        let (fault, railed, at) = run(false);
        assert_eq!(fault, Some(Fault::FrozenSensor));
        let railed = railed.unwrap();
        assert_eq!(
            at - railed,
            frozen_ticks,
            "railed at {railed}, latched at {at}"
        );
        let (fault, railed, _) = run(true);
        assert!(railed.is_some());
        assert_eq!(fault, None);
    }

    /// Reliability issue: the arm holds its pressures on a fault. A dead
    /// encoder latches the fault; every muscle joint's pressure loops then
    /// track the references of the last good tick (not the co-contraction
    /// `P0` of the closed hold) and act on a pressure error, the motors go
    /// to zero torque; with `HoldClosed` on every joint the loop holds its
    /// fixed safe command.
    #[test]
    fn the_arm_holds_its_last_pressures_on_a_fault() {
        let (arm, q, x) = seed003_at_rest();
        let meas = arm.true_readings(&x);
        let config = seed003_control(&q)
            .unwrap()
            .with_feedforward(FeedForward::Gravity);
        let mut control = config.build().unwrap();
        let mut good = control.tick(target(q), &meas);
        for _ in 0..20 {
            good = control.tick(target(q), &meas);
        }
        let mut dead = meas;
        dead.joints[0].angle = f64::NAN;
        let mut low = dead;
        for m in low.joints.iter_mut() {
            m.pressure_up -= 0.5e5;
        }
        let held = control.tick(target(q), &low);
        assert_eq!(control.fault(), Some(Fault::NonFiniteMeasurement));
        let mut loaded = 0;
        for (k, j) in arm.joints().iter().enumerate() {
            match j.actuator {
                crate::plant::arm::JointActuator::Muscle(_) => {
                    let refs = held.joints[k].pressure_ref;
                    assert_eq!(refs, good.joints[k].pressure_ref, "joint {k}");
                    loaded += usize::from(refs != MusclePair::both(3e5));
                    // the upper muscle reads 0.5 bar low: its valve fills
                    assert!(held.joints[k].valve.up > 5.0, "joint {k}: {held:?}");
                }
                _ => assert_eq!(held.motor_torque[k], 0.0),
            }
        }
        // gravity loads joints 1 and 3: their references are not P0's
        assert!(loaded >= 2, "{held:?}");
        // hold closed on every muscle joint: the fixed safe command
        let closed = config.with_safe_state(crate::pipeline::SafeState::HoldClosed);
        let mut control = closed.build().unwrap();
        control.tick(target(q), &meas);
        assert_eq!(control.tick(target(q), &low), control.safe_command());
    }

    proptest! {
        /// An RST law can stand in a joint's position law: `F = 1`,
        /// `G = H = kp` is the proportional law `u = kp (r - y)`, and the
        /// joint then commands what a P-only PID of the same gain does.
        #[test]
        fn an_rst_law_drives_a_joint_like_the_equal_pid(kp in 0.01f64..0.5, steps in proptest::collection::vec(
            (0.1f64..1.1, 0.1f64..1.1, 1.0e5f64..5e5, 1.0e5f64..5e5), 1..30)) {
            use crate::control::rst::{RstConfig, RstLaw};
            use crate::linear::poly::Poly;
            let arm = seed003_arm::<f64>().unwrap();
            let crate::plant::arm::JointActuator::Muscle(model) = arm.joints()[1].actuator else { unreachable!() };
            let cascade = CascadeConfig::<f64>::seed000();
            let p = |c: f64| Poly::<f64, JOINT_RST_CAPACITY>::from_slice(&[c]).unwrap();
            let law = RstLaw::new(p(1.0), p(kp), p(kp), false).unwrap();
            let rst = RstConfig::builder(cascade.ts, law).limits(-3.0, 3.0).build().unwrap();
            let pid = PidConfig::builder(cascade.ts).gains(kp, 0.0, 0.0).limits(-3.0, 3.0).build().unwrap();
            let build = |law: LawConfig<f64>| JointSpaceConfig::new(
                cascade.ts,
                [JointLoopConfig::Muscle { law, pressure: cascade, model, flatness: None }],
                one_link(),
            )
            .build()
            .unwrap();
            let (mut a, mut b) = (build(LawConfig::Rst(rst)), build(LawConfig::Pid(pid)));
            for (r, y, pu, pd) in steps {
                let m = readings([y], [(pu, pd)]);
                let (ca, cb) = (a.tick(target(SVector::from([r])), &m), b.tick(target(SVector::from([r])), &m));
                let refs = (ca.joints[0].pressure_ref, cb.joints[0].pressure_ref);
                prop_assert!((refs.0.up - refs.1.up).abs() < 1e-6 && (refs.0.down - refs.1.down).abs() < 1e-6, "{refs:?}");
            }
        }
    }
}
