//! The 1-DoF antagonistic muscle rig of seed 000 (section 2, eq. 8-12, 15).
//!
//! The arm turns about a horizontal pivot; `theta` is its angle from the
//! upward vertical (rad), increasing downward toward the lower stop. The
//! "up" muscle pulls `theta` down (lifts the arm), the "down" muscle pulls
//! it up. Torques are positive in the `theta` direction unless said
//! otherwise. Arm-frame coordinates: `x` along the arm from the pivot, `y`
//! perpendicular, positive "above" the arm when it is horizontal.
//!
//! State `[theta (rad), omega (rad/s), p_up, p_down (absolute Pa),
//! spool_up, spool_down (-1..1)]`; input: the two valve voltages.
//!
//! Optional muscle hysteresis (gap fill, docs/model.md; [`RigConfig::hysteresis`]): one
//! Maxwell-slip element per muscle (hysteresis.rs), driven by the muscle's
//! elongation `x = -L0 q` (m). Its slide positions are state too, but not
//! part of the ODE state: they live in the [`Rig`], stay frozen while
//! [`Plant::derivatives`] is evaluated during one integration step, and are
//! committed after the step by [`Rig::advance_hysteresis`] (the simulator
//! does this after every plant step). A new rig has both elements unloaded
//! at the middle of its stop range; [`Rig::relax_hysteresis`] unloads them
//! at a given state (the simulator does this at the start of its first run).

use crate::error::{finite, in_range, non_negative, positive, Error};
use crate::pipeline::{Measurements, MusclePair};
use crate::plant::actuator::{MuscleHysteresis, MuscleJoint, MuscleJointConfig};
use crate::plant::hysteresis::MaxwellSlip;
use crate::plant::muscle::MuscleModel;
use crate::plant::pneumatics::{Pneumatics, ValveConfig};
use crate::plant::stops::LimitStops;
use crate::presets::seed000::SEED000_ELEMENTS;
use crate::real::Real;
use crate::sim::integrate::{sign_change_within, Plant};
use crate::sim::simulator::{Simulated, EVENT_MARGIN};
use crate::sim::trace::{Row, Signal};
use nalgebra::SVector;

/// Rig state: angle, velocity, two absolute pressures, two spool positions.
pub type RigState<T> = SVector<T, 6>;

/// How muscle contraction and torque depend on the joint angle.
pub trait JointGeometry<T: Real> {
    /// Contractions `(q_up, q_down)` at `angle` (rad).
    fn contractions(&self, angle: T) -> MusclePair<T>;
    /// Contraction rates (1/s) at `angle` moving at `velocity` (rad/s).
    fn contraction_rates(&self, angle: T, velocity: T) -> MusclePair<T>;
    /// Moment arms `(h_up, h_down)` (m, both positive where each muscle
    /// does its job) at `angle`: the lifting torque is
    /// `h_up F_up - h_down F_down`.
    fn moment_arms(&self, angle: T) -> MusclePair<T>;
    /// Net muscle torque (N*m) that lifts the arm (acts toward smaller
    /// `theta`) for muscle forces `force` (N).
    fn lifting_torque(&self, angle: T, force: MusclePair<T>) -> T;
}

/// Pulley form of the lever (seed 003; gap fill, docs/model.md): each muscle pulls a
/// cable on a pulley of radius `r`, so `q_up = q0 - r (theta - theta_c)/L0`,
/// `q_down = q0 + r (theta - theta_c)/L0` and `tau = r (F_up - F_down)`: a
/// constant moment arm. The rig's default; [`LeverGeometry`] is seed 000's
/// own mechanism (docs/model.md §5 gives the reasons for both).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PulleyGeometry<T> {
    lever_radius: T,
    rest_length: T,
    neutral_angle: T,
    neutral_contraction: T,
}

impl<T: Real> PulleyGeometry<T> {
    /// Lever radius `r` (m), muscle rest length `L0` (m), the angle
    /// `theta_c` (rad) where both muscles have contraction `q0`.
    pub fn new(
        lever_radius: T,
        rest_length: T,
        neutral_angle: T,
        neutral_contraction: T,
    ) -> Result<Self, Error> {
        Ok(Self {
            lever_radius: positive("lever_radius", lever_radius)?,
            rest_length: positive("rest_length", rest_length)?,
            neutral_angle: finite("neutral_angle", neutral_angle)?,
            neutral_contraction: in_range(
                "neutral_contraction",
                neutral_contraction,
                T::zero(),
                T::lit(0.25),
            )?,
        })
    }

    /// Lever radius (m).
    pub fn lever_radius(&self) -> T {
        self.lever_radius
    }
    /// Muscle rest length `L0` (m).
    pub fn rest_length(&self) -> T {
        self.rest_length
    }
    /// Angle where both muscles have the neutral contraction (rad).
    pub fn neutral_angle(&self) -> T {
        self.neutral_angle
    }
    /// Contraction of both muscles at the neutral angle.
    pub fn neutral_contraction(&self) -> T {
        self.neutral_contraction
    }
}

impl<T: Real> JointGeometry<T> for PulleyGeometry<T> {
    fn contractions(&self, angle: T) -> MusclePair<T> {
        let dq = self.lever_radius * (angle - self.neutral_angle) / self.rest_length;
        MusclePair {
            up: self.neutral_contraction - dq,
            down: self.neutral_contraction + dq,
        }
    }
    fn contraction_rates(&self, _angle: T, velocity: T) -> MusclePair<T> {
        let rate = self.lever_radius * velocity / self.rest_length;
        MusclePair {
            up: -rate,
            down: rate,
        }
    }
    fn moment_arms(&self, _angle: T) -> MusclePair<T> {
        MusclePair {
            up: self.lever_radius,
            down: self.lever_radius,
        }
    }
    fn lifting_torque(&self, _angle: T, force: MusclePair<T>) -> T {
        self.lever_radius * (force.up - force.down)
    }
}

/// Where one muscle of a [`LeverGeometry`] is attached: its fixed end on the
/// frame and its moving end on the lever, a crank fixed to the arm.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MuscleAttachment<T> {
    /// The frame end `(x, y)` from the pivot (m): `x` horizontal, `y` up, the
    /// arm pointing along `(sin theta, cos theta)`.
    pub anchor: [T; 2],
    /// The lever end in the arm frame `(along, above)` (m).
    pub lever_point: [T; 2],
}

impl<T: Real> MuscleAttachment<T> {
    /// Distance `L` (m) between the muscle's ends at the angle whose sine
    /// and cosine are `(s, c)`, and its slope `dL/dtheta` (m/rad). The
    /// lever end is `P = a e1 + b e2` with `e1 = (sin, cos)`, `e2 = (-cos,
    /// sin)`, so `dP/dtheta = b e1 - a e2` and `dL/dtheta = -(A - P) .
    /// dP/dtheta / L`.
    #[inline]
    fn span(&self, (s, c): (T, T)) -> (T, T) {
        let [a, b] = self.lever_point;
        let [ax, ay] = self.anchor;
        let (dx, dy) = (ax - (a * s - b * c), ay - (a * c + b * s));
        let length = dx.hypot(dy);
        let slope = -(dx * (a * c + b * s) + dy * (b * c - a * s)) / length;
        (length, slope)
    }

    fn validated(self) -> Result<Self, Error> {
        for v in self.anchor {
            finite("anchor", v)?;
        }
        for v in self.lever_point {
            finite("lever_point", v)?;
        }
        // |A| > |P| keeps the ends apart at every angle: L >= |A| - |P| > 0
        let [ax, ay] = self.anchor;
        let [a, b] = self.lever_point;
        if ax.hypot(ay) <= a.hypot(b) {
            return Err(Error::Inconsistent("anchor"));
        }
        Ok(self)
    }
}

/// Seed 000's lever mechanism (Pujana-Arrese et al., *Position/force
/// control of a 1-DoF set-up powered by pneumatic muscles*, section 2,
/// Fig. 2, eq. 4): each muscle runs straight from its anchor on the frame
/// to a point of the crank on the arm. Its contraction is
/// `q = (L_s - L(theta)) / L0` (`L` the distance between its ends, `L_s`
/// that distance with the muscle at its rest length `L0`), its rate
/// `q' = -(dL/dtheta) omega / L0`, and by virtual work its moment arm is
/// `dL/dtheta` = `r` times the sine of the angle between the crank radius
/// and the muscle, eq. (4)'s factor. The seed 000 numbers and their
/// reconstruction are in [`LeverGeometry::seed000`] and docs/model.md §5.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct LeverGeometry<T> {
    up: MuscleAttachment<T>,
    down: MuscleAttachment<T>,
    rest_span: T,
    rest_length: T,
}

impl<T: Real> LeverGeometry<T> {
    /// The two muscles' attachments, the end-to-end distance `L_s` (m) at
    /// which a muscle is at its rest length `L0` (m).
    pub fn new(
        up: MuscleAttachment<T>,
        down: MuscleAttachment<T>,
        rest_span: T,
        rest_length: T,
    ) -> Result<Self, Error> {
        Ok(Self {
            up: up.validated()?,
            down: down.validated()?,
            rest_span: positive("rest_span", rest_span)?,
            rest_length: positive("rest_length", rest_length)?,
        })
    }

    /// The up muscle's attachment.
    pub fn up(&self) -> &MuscleAttachment<T> {
        &self.up
    }
    /// The down muscle's attachment.
    pub fn down(&self) -> &MuscleAttachment<T> {
        &self.down
    }
    /// End-to-end distance at which a muscle is at its rest length (m).
    pub fn rest_span(&self) -> T {
        self.rest_span
    }
    /// Muscle rest length `L0` (m).
    pub fn rest_length(&self) -> T {
        self.rest_length
    }

    /// Both muscles' spans at `angle`, from one sine and cosine.
    fn spans(&self, angle: T) -> MusclePair<(T, T)> {
        let trig = angle.periodic_sin_cos();
        MusclePair {
            up: self.up.span(trig),
            down: self.down.span(trig),
        }
    }
}

impl<T: Real> JointGeometry<T> for LeverGeometry<T> {
    fn contractions(&self, angle: T) -> MusclePair<T> {
        let s = self.spans(angle);
        MusclePair {
            up: (self.rest_span - s.up.0) / self.rest_length,
            down: (self.rest_span - s.down.0) / self.rest_length,
        }
    }
    fn contraction_rates(&self, angle: T, velocity: T) -> MusclePair<T> {
        let s = self.spans(angle);
        MusclePair {
            up: -s.up.1 * velocity / self.rest_length,
            down: -s.down.1 * velocity / self.rest_length,
        }
    }
    /// `dL_up/dtheta` and `-dL_down/dtheta`: the up muscle lengthens as
    /// the arm goes down, the down muscle shortens.
    fn moment_arms(&self, angle: T) -> MusclePair<T> {
        let s = self.spans(angle);
        MusclePair {
            up: s.up.1,
            down: -s.down.1,
        }
    }
    fn lifting_torque(&self, angle: T, force: MusclePair<T>) -> T {
        let h = self.moment_arms(angle);
        h.up * force.up - h.down * force.down
    }
}

/// The rig's geometry, chosen by its configuration: the pulley (default)
/// or seed 000's lever.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum RigGeometry<T> {
    /// Constant moment arm ([`PulleyGeometry`]).
    Pulley(PulleyGeometry<T>),
    /// Seed 000's mechanism, angle-dependent moment arms ([`LeverGeometry`]).
    Lever(LeverGeometry<T>),
}

impl<T: Real> JointGeometry<T> for RigGeometry<T> {
    #[inline]
    fn contractions(&self, angle: T) -> MusclePair<T> {
        match self {
            Self::Pulley(g) => g.contractions(angle),
            Self::Lever(g) => g.contractions(angle),
        }
    }
    #[inline]
    fn contraction_rates(&self, angle: T, velocity: T) -> MusclePair<T> {
        match self {
            Self::Pulley(g) => g.contraction_rates(angle, velocity),
            Self::Lever(g) => g.contraction_rates(angle, velocity),
        }
    }
    #[inline]
    fn moment_arms(&self, angle: T) -> MusclePair<T> {
        match self {
            Self::Pulley(g) => g.moment_arms(angle),
            Self::Lever(g) => g.moment_arms(angle),
        }
    }
    #[inline]
    fn lifting_torque(&self, angle: T, force: MusclePair<T>) -> T {
        match self {
            Self::Pulley(g) => g.lifting_torque(angle, force),
            Self::Lever(g) => g.lifting_torque(angle, force),
        }
    }
}

/// Which way gravity acts on the arm.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Plane {
    /// The arm moves in a vertical plane: gravity loads it (seed 000 default).
    Vertical,
    /// The rig is turned so the arm moves in a horizontal plane (no gravity torque).
    Horizontal,
}

/// Arm and tip-mass parameters (seed 000 section 2; eq. 10-11, 15).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ArmConfig<T> {
    /// Arm mass (kg).
    pub arm_mass: T,
    /// Arm centre of mass `(x, y)` in the arm frame (m).
    pub arm_cog: [T; 2],
    /// Arm length `l` for eq. (10) (m).
    pub arm_length: T,
    /// Arm width `a` for eq. (10) (m).
    pub arm_width: T,
    /// Tip mass (kg), a point mass.
    pub tip_mass: T,
    /// Tip mass position `(x, y)` in the arm frame (m).
    pub tip_position: [T; 2],
    /// Plane of motion.
    pub plane: Plane,
    /// Gravitational acceleration (m/s^2).
    pub gravity: T,
    /// Viscous friction at the pivot (N*m*s/rad).
    pub friction: T,
}

impl<T: Real> ArmConfig<T> {
    /// Checks every field.
    pub fn validated(self) -> Result<Self, Error> {
        positive("arm_mass", self.arm_mass)?;
        finite("arm_cog", self.arm_cog[0])?;
        finite("arm_cog", self.arm_cog[1])?;
        positive("arm_length", self.arm_length)?;
        positive("arm_width", self.arm_width)?;
        non_negative("tip_mass", self.tip_mass)?;
        finite("tip_position", self.tip_position[0])?;
        finite("tip_position", self.tip_position[1])?;
        non_negative("gravity", self.gravity)?;
        non_negative("friction", self.friction)?;
        Ok(self)
    }

    /// Inertia about the pivot (kg m^2): eq. (10) for the arm about its
    /// centre of mass, `m (l^2 + a^2)/12`, moved to the pivot by Steiner's
    /// theorem, eq. (11) corrected to `I_o = I_z + m d^2`, plus the tip as a
    /// point mass.
    pub fn inertia(&self) -> T {
        let [xa, ya] = self.arm_cog;
        let [xt, yt] = self.tip_position;
        let l = self.arm_length;
        let a = self.arm_width;
        self.arm_mass * (l * l + a * a) / T::lit(12.0)
            + self.arm_mass * (xa * xa + ya * ya)
            + self.tip_mass * (xt * xt + yt * yt)
    }

    fn effective_gravity(&self) -> T {
        match self.plane {
            Plane::Vertical => self.gravity,
            Plane::Horizontal => T::zero(),
        }
    }

    /// Static gravity torque in the `theta` direction (N*m), seed 000
    /// eq. (15): `S = g [m L sin(theta - beta) + m_p L_p sin(theta - beta_p)]`
    /// with `L sin(theta - beta) = x sin(theta) - y cos(theta)`, summed as
    /// `G_s sin(theta) - G_c cos(theta)` ([`ArmConfig::gravity_gains`]). The
    /// muscles must supply this much lifting torque to hold the arm still.
    #[inline]
    pub fn gravity_torque(&self, angle: T) -> T {
        gravity_torque_of(self.gravity_gains(), angle.bounded_sin_cos())
    }

    /// `[G_s, G_c] = g [m x + m_p x_p, m y + m_p y_p]` (N*m): eq. (15)'s
    /// moments of the arm and tip masses in the arm frame, so that `S =
    /// G_s sin(theta) - G_c cos(theta)`. A [`Rig`] and the estimator's
    /// `RigModel` form them once.
    #[inline]
    pub fn gravity_gains(&self) -> [T; 2] {
        let g = self.effective_gravity();
        let [xa, ya] = self.arm_cog;
        let [xt, yt] = self.tip_position;
        [
            g * (self.arm_mass * xa + self.tip_mass * xt),
            g * (self.arm_mass * ya + self.tip_mass * yt),
        ]
    }

    /// Potential energy (J) relative to the pivot height: the negative
    /// integral of [`ArmConfig::gravity_torque`], `G_s cos(theta) + G_c
    /// sin(theta)`.
    pub fn potential_energy(&self, angle: T) -> T {
        let (s, c) = angle.bounded_sin_cos();
        let [gs, gc] = self.gravity_gains();
        gs * c + gc * s
    }
}

/// Eq. (15)'s gravity torque (N*m) from the gains `[G_s, G_c]` and the
/// angle's `(sin, cos)`.
#[inline]
pub(crate) fn gravity_torque_of<T: Real>([gs, gc]: [T; 2], (s, c): (T, T)) -> T {
    gs * s - gc * c
}

/// Upper and lower limit stops: stiff one-sided spring-dampers. The lower
/// stop carries the load cell.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct StopConfig<T> {
    /// Angle of the upper stop (rad).
    pub upper: T,
    /// Angle of the lower stop (rad).
    pub lower: T,
    /// Contact stiffness (N*m/rad).
    pub stiffness: T,
    /// Contact damping (N*m*s/rad).
    pub damping: T,
    /// Distance from the pivot to where the lower stop touches the arm (m);
    /// the load cell reads the stop torque divided by it.
    pub contact_radius: T,
}

impl<T: Real> StopConfig<T> {
    /// Checks every field.
    pub fn validated(self) -> Result<Self, Error> {
        let full_turn = T::two_pi();
        in_range("upper_stop", self.upper, -full_turn, full_turn)?;
        in_range("lower_stop", self.lower, -full_turn, full_turn)?;
        if self.upper >= self.lower {
            return Err(Error::Inconsistent("upper_stop"));
        }
        positive("stop_stiffness", self.stiffness)?;
        non_negative("stop_damping", self.damping)?;
        positive("contact_radius", self.contact_radius)?;
        Ok(self)
    }

    /// The stops as a joint's limits: the upper stop (smaller angle) is the
    /// lower end of the travel.
    pub fn limits(&self) -> LimitStops<T> {
        LimitStops {
            min: self.upper,
            max: self.lower,
            stiffness: self.stiffness,
            damping: self.damping,
        }
    }

    /// Net stop torque in the `theta` direction (N*m).
    pub fn torque(&self, angle: T, velocity: T) -> T {
        self.limits().torque(angle, velocity)
    }

    /// Load cell reading at the lower stop (N, >= 0).
    pub fn contact_force(&self, angle: T, velocity: T) -> T {
        self.limits().max_push(angle, velocity) / self.contact_radius
    }
}

/// Everything that defines a rig.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RigConfig<T, M, G> {
    /// Arm and tip mass.
    pub arm: ArmConfig<T>,
    /// Limit stops.
    pub stops: StopConfig<T>,
    /// Muscle model, the same for both muscles.
    pub muscle: M,
    /// Lever geometry.
    pub geometry: G,
    /// Air and pressure levels.
    pub pneumatics: Pneumatics<T>,
    /// One valve per muscle, both alike.
    pub valve: ValveConfig<T>,
    /// Rate-independent muscle hysteresis, the same for both muscles;
    /// `None` is the static force model alone (eq. 2-3).
    pub hysteresis: Option<MuscleHysteresis<T>>,
}

impl<T: Real, M, G> RigConfig<T, M, G> {
    /// The same rig with muscle hysteresis `hysteresis` (e.g.
    /// [`MaxwellSlipConfig::seed000`](crate::plant::hysteresis::MaxwellSlipConfig::seed000)).
    pub fn with_hysteresis(mut self, hysteresis: MuscleHysteresis<T>) -> Self {
        self.hysteresis = Some(hysteresis);
        self
    }
}

/// A validated rig: a continuous [`Plant`] with six states; its muscle pair
/// is a [`MuscleJoint`] (with the committed state of the muscles'
/// hysteresis elements, if any).
#[derive(Copy, Clone, Debug)]
pub struct Rig<T, M, G> {
    config: RigConfig<T, M, G>,
    inertia: T,
    gravity: [T; 2],
    joint: MuscleJoint<T, M, G>,
}

impl<T: Real, M: MuscleModel<T> + Copy, G: JointGeometry<T> + Copy> Rig<T, M, G> {
    /// Validates `config`. The hysteresis elements (if any) start unloaded
    /// at the middle of the stop range.
    pub fn new(config: RigConfig<T, M, G>) -> Result<Self, Error> {
        let arm = config.arm.validated()?;
        config.stops.validated()?;
        let middle = (config.stops.upper + config.stops.lower) * T::lit(0.5);
        let joint = MuscleJoint::new(
            MuscleJointConfig {
                muscle: config.muscle,
                geometry: config.geometry,
                pneumatics: config.pneumatics,
                valve: config.valve,
                hysteresis: config.hysteresis,
            },
            middle,
        )?;
        Ok(Self {
            inertia: arm.inertia(),
            gravity: arm.gravity_gains(),
            config,
            joint,
        })
    }
}

impl<T: Real, M: MuscleModel<T>, G: JointGeometry<T>> Rig<T, M, G> {
    /// The configuration.
    pub fn config(&self) -> &RigConfig<T, M, G> {
        &self.config
    }

    /// The muscle pair.
    pub fn joint(&self) -> &MuscleJoint<T, M, G> {
        &self.joint
    }

    /// Inertia about the pivot (kg m^2).
    pub fn inertia(&self) -> T {
        self.inertia
    }

    fn contractions(&self, state: &RigState<T>) -> MusclePair<T> {
        self.config.geometry.contractions(state[0])
    }

    fn gauge_pressures(&self, state: &RigState<T>) -> MusclePair<T> {
        self.joint.gauge(MusclePair {
            up: state[2],
            down: state[3],
        })
    }

    /// True muscle forces (N) in `state`: the static force of eq. (2)-(3)
    /// plus the hysteresis force with the committed slide positions,
    /// `max(F_static + F_h, 0)` (a muscle cannot push). Equal to
    /// [`Rig::static_muscle_forces`] without hysteresis.
    pub fn muscle_forces(&self, state: &RigState<T>) -> MusclePair<T> {
        self.joint
            .forces_at(self.contractions(state), self.gauge_pressures(state))
    }

    /// Static muscle forces (N) in `state`, eq. (2)-(3) only: what a
    /// pressure-based estimate that ignores hysteresis computes.
    pub fn static_muscle_forces(&self, state: &RigState<T>) -> MusclePair<T> {
        self.joint
            .static_forces_at(self.contractions(state), self.gauge_pressures(state))
    }

    /// Hysteresis forces `F_h` (N) in `state` with the committed slide
    /// positions; zero without hysteresis. Positive adds to the pull.
    pub fn hysteresis_forces(&self, state: &RigState<T>) -> MusclePair<T> {
        self.joint.hysteresis_forces(state[0])
    }

    /// The hysteresis elements' committed state, `None` without hysteresis.
    pub fn hysteresis(&self) -> Option<&MusclePair<MaxwellSlip<T, SEED000_ELEMENTS>>> {
        self.joint.hysteresis()
    }

    /// Unloads both hysteresis elements at `state` (no hysteresis force
    /// there). A no-op without hysteresis.
    pub fn relax_hysteresis(&mut self, state: &RigState<T>) {
        self.joint.relax(state[0]);
    }

    /// Commits `state` to the hysteresis elements: call after every
    /// integration step ([`Plant::derivatives`] reads the committed state
    /// and never changes it). A no-op without hysteresis.
    pub fn advance_hysteresis(&mut self, state: &RigState<T>) {
        self.joint.advance(state[0]);
    }

    /// Noise-free sensor values in `state` (gauge pressures).
    pub fn true_measurements(&self, state: &RigState<T>) -> Measurements<T> {
        let atm = self.config.pneumatics.atmosphere;
        Measurements {
            angle: state[0],
            pressure_up: state[2] - atm,
            pressure_down: state[3] - atm,
            contact_force: self.config.stops.contact_force(state[0], state[1]),
        }
    }

    /// Kinetic plus potential energy of the arm (J).
    pub fn mechanical_energy(&self, state: &RigState<T>) -> T {
        T::lit(0.5) * self.inertia * state[1] * state[1]
            + self.config.arm.potential_energy(state[0])
    }

    /// The state at rest at `angle` (rad) with the muscles at `mean_pressure
    /// -/+ dP` gauge (eq. 7) and `dP` chosen so that the static muscle
    /// torque balances gravity (found by bisection on `[-mean, mean]`).
    /// Also returns `dP` (Pa). Errors if no such `dP` exists. With
    /// hysteresis it is a rest state once the elements are unloaded there
    /// ([`Rig::relax_hysteresis`]; the simulator's first run does that).
    pub fn equilibrium(&self, angle: T, mean_pressure: T) -> Result<(RigState<T>, T), Error> {
        let c = &self.config;
        in_range("initial_angle", angle, c.stops.upper, c.stops.lower)?;
        positive("mean_pressure", mean_pressure)?;
        // The muscles must lift against gravity: a torque -S(theta) along theta.
        let dp = self.joint.balancing_pressure_difference(
            angle,
            mean_pressure,
            -c.arm.gravity_torque(angle),
            "initial_angle",
        )?;
        let atm = c.pneumatics.atmosphere;
        let state = RigState::from([
            angle,
            T::zero(),
            mean_pressure - dp + atm,
            mean_pressure + dp + atm,
            T::zero(),
            T::zero(),
        ]);
        Ok((state, dp))
    }
}

impl<T: Real, M: MuscleModel<T>, G: JointGeometry<T>> Plant<T> for Rig<T, M, G> {
    type State = SVector<T, 6>;
    type Input = MusclePair<T>;

    /// Seed 000 eq. (8)-(9) with the muscle torque of the geometry, pivot
    /// friction and the stops,
    /// `I theta'' = S(theta) - tau_muscles - b omega + tau_stops`;
    /// chamber pressures by the polytropic balance with the muscle volume
    /// moving with contraction; spools by their lag.
    fn derivatives(&self, x: &RigState<T>, valve_volts: &MusclePair<T>) -> RigState<T> {
        let c = &self.config;
        let (angle, velocity) = (x[0], x[1]);
        let muscles = self
            .joint
            .rates(angle, velocity, [x[2], x[3], x[4], x[5]], *valve_volts);
        // An error-controlled step's trial stages can reach any angle:
        // finite there, so that the simulator rejects the trial instead of
        // reading NaN as divergence.
        let accel = (gravity_torque_of(self.gravity, angle.periodic_sin_cos()) + muscles.torque
            - c.arm.friction * velocity
            + c.stops.torque(angle, velocity))
            / self.inertia;
        let [p_up, p_down, s_up, s_down] = muscles.rates;
        RigState::from([velocity, accel, p_up, p_down, s_up, s_down])
    }

    /// The valve spools: their lag toward the held command has a closed
    /// form ([`ValveConfig::spool_after`]), and they depend on nothing else.
    fn closed_form(
        &self,
        from: &RigState<T>,
        valve_volts: &MusclePair<T>,
        t: T,
        state: &mut RigState<T>,
    ) -> bool {
        let valve = &self.config.valve;
        let decay = valve.spool_decay(t);
        state[4] = valve.spool_after(from[4], valve_volts.up, decay);
        state[5] = valve.spool_after(from[5], valve_volts.down, decay);
        true
    }
}

/// The rig in the simulator: the encoder, pressure and load-cell readings;
/// the trace keeps the true angle and velocity, the gauge pressures, the
/// load cell and the pair's true lifting torque (hysteresis included, the
/// geometry's eq. 4 on the plant's forces). Hysteresis is unloaded at the
/// first run's start and committed after every step.
impl<T: Real, M: MuscleModel<T>, G: JointGeometry<T>> Simulated<T> for Rig<T, M, G> {
    type Readings = Measurements<T>;
    const SIGNALS: &'static [Signal] = &[
        Signal::scalar("angle"),
        Signal::scalar("velocity"),
        Signal::scalar("pressure_up"),
        Signal::scalar("pressure_down"),
        Signal::scalar("contact_force"),
        Signal::scalar("muscle_torque"),
    ];
    fn true_readings(&self, state: &RigState<T>) -> Measurements<T> {
        self.true_measurements(state)
    }
    fn record(&self, state: &RigState<T>, truth: &Measurements<T>, row: &mut Row<'_, T>) {
        let torque = self
            .config
            .geometry
            .lifting_torque(state[0], self.muscle_forces(state));
        row.extend([
            state[0],
            state[1],
            truth.pressure_up,
            truth.pressure_down,
            truth.contact_force,
            torque,
        ]);
    }
    fn start(&mut self, state: &RigState<T>) {
        self.relax_hysteresis(state);
    }
    fn after_step(&mut self, state: &RigState<T>) {
        self.advance_hysteresis(state);
    }
    /// The first of: a valve spool crossing its closed position (the flow
    /// law's kink, [`ValveConfig::closing_time`]); with hysteresis, the
    /// angular velocity changing sign (the muscles' elongation turns
    /// round) and a hysteresis element breaking away.
    fn event_within(
        &self,
        from: &RigState<T>,
        from_rate: &RigState<T>,
        to: &RigState<T>,
        to_rate: &RigState<T>,
        dt: T,
    ) -> Option<T> {
        let after = T::lit(EVENT_MARGIN);
        let within = |theta: T| theta > after && theta < T::one();
        let valve = &self.config.valve;
        let closing = [(from[4], from_rate[4]), (from[5], from_rate[5])]
            .into_iter()
            .filter_map(|(spool, rate)| valve.closing_time(spool, rate))
            .map(|t| t / dt)
            .filter(|&theta| within(theta));
        let memory = self.hysteresis().and_then(|_| {
            let turn = sign_change_within(from[1], from_rate[1] * dt, to[1], to_rate[1] * dt)
                .filter(|&theta| within(theta));
            let slip = self
                .joint
                .break_away_within((from[0], from[1]), (to[0], to[1]), dt, after);
            turn.into_iter().chain(slip).reduce(|a, b| a.min(b))
        });
        closing.chain(memory).reduce(|a, b| a.min(b))
    }
    /// The valves' spool lag (seed 000's MPYE: 2.5 ms).
    fn fastest_time_constant(&self) -> Option<T> {
        Some(self.config().valve.spool_time_constant)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::hysteresis::MaxwellSlipConfig;
    use crate::presets::seed000::Seed000Rig;
    use crate::sim::integrate::rk4_step;
    use proptest::prelude::*;

    /// The arm alone, for energy checks.
    struct FreeArm(ArmConfig<f64>);
    impl Plant<f64> for FreeArm {
        type State = SVector<f64, 2>;
        type Input = ();
        fn derivatives(&self, x: &SVector<f64, 2>, _: &()) -> SVector<f64, 2> {
            SVector::<f64, 2>::new(x[1], self.0.gravity_torque(x[0]) / self.0.inertia())
        }
    }

    proptest! {
        #[test]
        fn passive_frictionless_arm_conserves_energy(theta0 in -3.0f64..3.0, omega0 in -3.0f64..3.0, tip in 0.0f64..8.0) {
            let mut arm = ArmConfig::seed000(tip);
            arm.friction = 0.0;
            let plant = FreeArm(arm);
            let energy = |x: &SVector<f64, 2>| 0.5 * arm.inertia() * x[1] * x[1] + arm.potential_energy(x[0]);
            let mut x = SVector::<f64, 2>::new(theta0, omega0);
            let e0 = energy(&x);
            for _ in 0..20_000 {
                x = rk4_step(&plant, &x, &(), 1e-4);
            }
            prop_assert!((energy(&x) - e0).abs() < 1e-7 * (1.0 + e0.abs()));
        }

        #[test]
        fn equilibrium_balances_gravity(angle_deg in 10.0f64..60.0, tip in 0.0f64..6.0) {
            let rig = Seed000Rig::new(RigConfig::seed000(tip).unwrap()).unwrap();
            let (x, _) = rig.equilibrium(angle_deg.to_radians(), 3e5).unwrap();
            let mut closed = rig.config;
            closed.valve.leak_fraction = 0.0;
            let rig = Seed000Rig::new(closed).unwrap();
            let dx = rig.derivatives(&x, &MusclePair { up: 5.0, down: 5.0 });
            prop_assert!(dx[1].abs() < 1e-6, "accel {}", dx[1]);
            prop_assert!(dx[2].abs() < 1e-6 && dx[3].abs() < 1e-6);
        }
    }

    /// Beyond [`crate::real::BOUNDED_TRIG_RANGE`], where the loops' sin/cos
    /// is NaN, a trial stage still gets a finite derivative: the rig's
    /// gravity torque reduces the angle by whole turns first
    /// ([`Real::periodic_sin_cos`]).
    #[test]
    fn derivatives_are_finite_beyond_the_bounded_trig_range() {
        let rig = Seed000Rig::new(RigConfig::seed000(3.0).unwrap()).unwrap();
        for angle in [1024.5, -2000.0, 1e5] {
            let x = RigState::<f64>::from([angle, 0.0, 3e5, 3e5, 0.0, 0.0]);
            let d = rig.derivatives(&x, &MusclePair { up: 5.0, down: 5.0 });
            assert!(d.iter().all(|v: &f64| v.is_finite()), "{angle}: {d}");
            assert!(rig.config.arm.gravity_torque(angle).is_nan());
        }
    }

    proptest! {
        /// The folded sum of eq. (15) against the equation as printed,
        /// `g [m (x sin - y cos) + m_p (x_p sin - y_p cos)]` with `std`'s
        /// sin/cos. They round differently: on terms below `M = g (m (|x| +
        /// |y|) + m_p (|x_p| + |y_p|))` the printed form rounds at most 4
        /// times along any path (4 eps M), the folded one 3 (3 eps M), and
        /// the bounded sin/cos is within eps/2 of `std`'s (eps M): 8 eps M.
        #[test]
        fn folded_gravity_torque_is_eq_15(angle in -7.0f64..7.0, tip in 0.0f64..8.0) {
            let arm = ArmConfig::seed000(tip);
            let (s, c) = angle.sin_cos();
            let ([xa, ya], [xt, yt]) = (arm.arm_cog, arm.tip_position);
            let printed = arm.gravity * (arm.arm_mass * (xa * s - ya * c) + arm.tip_mass * (xt * s - yt * c));
            let m = arm.gravity * (arm.arm_mass * (xa.abs() + ya.abs()) + arm.tip_mass * (xt.abs() + yt.abs()));
            let e = (arm.gravity_torque(angle) - printed).abs();
            prop_assert!(e <= 8.0 * f64::EPSILON * m, "{e:e} against M = {m}");
        }

        #[test]
        fn f32_derivatives_track_f64(angle_deg in 5.0f64..65.0, omega in -2.0f64..2.0,
            p_up in 1.0e5f64..7.0e5, p_down in 1.0e5f64..7.0e5, u_up in 0.0f64..10.0, u_down in 0.0f64..10.0) {
            let x64 = RigState::<f64>::from([angle_deg.to_radians(), omega, p_up, p_down, 0.1, -0.2]);
            let x32 = RigState::<f32>::from_iterator(x64.iter().map(|v| *v as f32));
            let r64 = Seed000Rig::new(RigConfig::seed000(3.0).unwrap()).unwrap();
            let r32 = Seed000Rig::new(RigConfig::seed000(3.0f32).unwrap()).unwrap();
            let d64 = r64.derivatives(&x64, &MusclePair { up: u_up, down: u_down });
            let d32 = r32.derivatives(&x32, &MusclePair { up: u_up as f32, down: u_down as f32 });
            for (a, b) in d64.iter().zip(d32.iter()) {
                prop_assert!((a - *b as f64).abs() < 2e-3 * a.abs().max(1.0), "{a} vs {b}");
            }
        }
    }

    proptest! {
        /// The simulator's contract for `after_step` (its error-controlled
        /// steps reuse the derivatives at a step's end): committing a
        /// displacement leaves the derivatives there the same to rounding,
        /// however far the angle moved from the last commit.
        #[test]
        fn a_hysteresis_commit_leaves_the_derivatives_to_rounding(start_deg in 10.0f64..60.0,
            moved_deg in -5.0f64..5.0, omega in -2.0f64..2.0) {
            let mut rig = hysteretic(3.0);
            rig.relax_hysteresis(&at(start_deg));
            let mut x = at(start_deg + moved_deg);
            x[1] = omega;
            let u = MusclePair { up: 6.0, down: 4.0 };
            let before = rig.derivatives(&x, &u);
            rig.advance_hysteresis(&x);
            let after = rig.derivatives(&x, &u);
            for (a, b) in before.iter().zip(after.iter()) {
                prop_assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{before} vs {after}");
            }
        }
    }

    fn hysteretic(tip: f64) -> Seed000Rig<f64> {
        let c = RigConfig::seed000(tip)
            .unwrap()
            .with_hysteresis(MaxwellSlipConfig::seed000());
        Seed000Rig::new(c).unwrap()
    }

    fn at(angle_deg: f64) -> RigState<f64> {
        RigState::from([angle_deg.to_radians(), 0.0, 3.5e5, 4.5e5, 0.0, 0.0])
    }

    proptest! {
        /// Unloaded elements carry no force: the derivatives equal the
        /// static rig's, and the equilibrium stays a rest state.
        #[test]
        fn relaxed_hysteresis_changes_nothing(angle_deg in 5.0f64..65.0, omega in -2.0f64..2.0,
            p_up in 1.0e5f64..7.0e5, p_down in 1.0e5f64..7.0e5, tip in 0.0f64..6.0) {
            let plain = Seed000Rig::new(RigConfig::seed000(tip).unwrap()).unwrap();
            let mut rig = hysteretic(tip);
            let x = RigState::from([angle_deg.to_radians(), omega, p_up, p_down, 0.3, -0.1]);
            rig.relax_hysteresis(&x);
            let u = MusclePair { up: 6.0, down: 4.0 };
            prop_assert_eq!(rig.derivatives(&x, &u), plain.derivatives(&x, &u));
            prop_assert_eq!(rig.muscle_forces(&x), plain.muscle_forces(&x));
            if let Ok((x, _)) = rig.equilibrium(angle_deg.to_radians(), 3e5) {
                rig.relax_hysteresis(&x);
                let dx = rig.derivatives(&x, &MusclePair { up: 5.0, down: 5.0 });
                prop_assert!(dx[1].abs() < 1e-6, "accel {}", dx[1]);
            }
        }
    }

    #[test]
    fn hysteresis_opposes_the_motion_and_is_off_by_default() {
        let mut rig = hysteretic(3.0);
        // a new rig is unloaded at mid-range (35 deg)
        let h = rig.hysteresis_forces(&at(35.0));
        assert!(h.up.abs() < 1e-9 && h.down.abs() < 1e-9, "{h:?}");
        rig.relax_hysteresis(&at(30.0));
        // the arm moves down 3 deg (more than the 2 deg of the widest
        // element): the up muscle lengthens and pulls 40 N more, the down
        // muscle shortens and pulls 40 N less; the extra lifting torque
        // opposes the motion
        rig.advance_hysteresis(&at(33.0));
        let h = rig.hysteresis_forces(&at(33.0));
        assert!(
            (h.up - 40.0).abs() < 1e-9 && (h.down + 40.0).abs() < 1e-9,
            "{h:?}"
        );
        let s = rig.static_muscle_forces(&at(33.0));
        let f = rig.muscle_forces(&at(33.0));
        assert!((f.up - s.up - 40.0).abs() < 1e-9 && (f.down - s.down + 40.0).abs() < 1e-9);
        // evaluation inside a step does not commit
        let _ = rig.derivatives(&at(20.0), &MusclePair { up: 5.0, down: 5.0 });
        assert_eq!(rig.hysteresis_forces(&at(33.0)), h);
        // the static rig has none
        let plain = Seed000Rig::new(RigConfig::seed000(3.0).unwrap()).unwrap();
        assert!(plain.hysteresis().is_none());
        assert_eq!(
            plain.hysteresis_forces(&at(50.0)),
            MusclePair { up: 0.0, down: 0.0 }
        );
    }

    #[test]
    fn a_muscle_never_pushes() {
        // slack down muscle (atmospheric pressure): its static force is 0,
        // and the hysteresis cannot make it negative
        let mut rig = hysteretic(3.0);
        let slack = RigState::from([0.6, 0.0, 4e5, 1.013e5, 0.0, 0.0]);
        rig.relax_hysteresis(&slack);
        let mut moved = slack;
        moved[0] += 3f64.to_radians();
        rig.advance_hysteresis(&moved);
        assert_eq!(rig.static_muscle_forces(&moved).down, 0.0);
        assert!(rig.hysteresis_forces(&moved).down < -39.0);
        assert_eq!(rig.muscle_forces(&moved).down, 0.0);
    }

    #[test]
    fn quasi_static_cycle_dissipates_the_loop_area() {
        // drive the angle through +/- 5 deg around 35 deg; the work the
        // hysteresis torque takes out per cycle is the two muscles' loop
        // areas, 2 * sum 4 W_i (A - d_i) with A the muscle amplitude
        let mut rig = hysteretic(3.0);
        let amp_deg = 5.0;
        let n = 20_000;
        let mut work = 0.0;
        let mut last = 35f64.to_radians();
        let torque = |rig: &Seed000Rig<f64>, a: f64| {
            let x = RigState::from([a, 0.0, 3e5, 3e5, 0.0, 0.0]);
            let h = rig.hysteresis_forces(&x);
            rig.config().geometry.lifting_torque(a, h)
        };
        for cycle in 0..2 {
            for i in 1..=n {
                let a = (35.0 + amp_deg * (core::f64::consts::TAU * i as f64 / n as f64).sin())
                    .to_radians();
                let before = torque(&rig, last);
                rig.advance_hysteresis(&RigState::from([a, 0.0, 3e5, 3e5, 0.0, 0.0]));
                let after = torque(&rig, a);
                if cycle == 1 {
                    // lifting torque acts against theta: its work on the arm is -tau dtheta
                    work += 0.5 * (before + after) * (a - last);
                }
                last = a;
            }
        }
        let c = MaxwellSlipConfig::<f64, 4>::seed000();
        let amp = 0.032 * amp_deg.to_radians();
        let area: f64 = c
            .break_away()
            .iter()
            .zip(c.slip_displacements())
            .map(|(w, d)| 4.0 * w * (amp - d))
            .sum();
        assert!(
            (work - 2.0 * area).abs() < 1e-3 * area,
            "{work} vs {}",
            2.0 * area
        );
    }

    /// A spool closing within the step is an event with or without
    /// hysteresis; with it, so is the arm turning round.
    #[test]
    fn events_are_the_spools_closing_and_the_arm_turning() {
        let rig = Seed000Rig::new(RigConfig::seed000(3.0).unwrap()).unwrap();
        let (mut x, _) = rig.equilibrium(40f64.to_radians(), 3e5).unwrap();
        x[4] = -0.3;
        let volts = MusclePair { up: 8.0, down: 5.0 };
        let rate = rig.derivatives(&x, &volts);
        let valve = &rig.config().valve;
        let closing = valve.closing_time(-0.3, rate[4]).unwrap_or(f64::NAN);
        let dt = 4.0 * closing;
        let theta = rig.event_within(&x, &rate, &x, &rate, dt);
        assert_eq!(theta, Some(closing / dt));
        assert_eq!(rig.event_within(&x, &rate, &x, &rate, 0.5 * closing), None);
        let mut with = RigConfig::seed000(3.0).unwrap();
        with = with.with_hysteresis(crate::plant::hysteresis::MaxwellSlipConfig::seed000());
        let rig = Seed000Rig::new(with).unwrap();
        let (x, _) = rig.equilibrium(40f64.to_radians(), 3e5).unwrap();
        let (mut from, mut to) = (x, x);
        (from[1], to[1]) = (0.2, -0.2);
        let (mut from_rate, mut to_rate) =
            (rig.derivatives(&from, &volts), rig.derivatives(&to, &volts));
        (from_rate[1], to_rate[1]) = (-40.0, -40.0);
        let turn = rig
            .event_within(&from, &from_rate, &to, &to_rate, 0.01)
            .unwrap_or(f64::NAN);
        assert!((turn - 0.5).abs() < 1e-6, "{turn}");
    }

    #[test]
    fn gravity_torque_is_minus_potential_gradient() {
        let arm = ArmConfig::seed000(3.0);
        for k in 0..20 {
            let a = -1.0 + 0.2 * k as f64;
            let h = 1e-6;
            let grad = (arm.potential_energy(a + h) - arm.potential_energy(a - h)) / (2.0 * h);
            assert!((arm.gravity_torque(a) + grad).abs() < 1e-6);
        }
    }

    fn geometries() -> [RigGeometry<f64>; 2] {
        [
            RigGeometry::Pulley(PulleyGeometry::seed000().unwrap()),
            RigGeometry::Lever(LeverGeometry::seed000().unwrap()),
        ]
    }

    fn lever_rig(tip: f64) -> Seed000Rig<f64> {
        let mut c = RigConfig::seed000(tip).unwrap();
        c.geometry = RigGeometry::Lever(LeverGeometry::seed000().unwrap());
        Seed000Rig::new(c).unwrap()
    }

    #[test]
    fn contractions_stay_in_the_fitted_range() {
        for g in geometries() {
            for tenth in 50..=650 {
                let q = g.contractions((tenth as f64 / 10.0).to_radians());
                assert!((0.0..=0.2).contains(&q.up) && (0.0..=0.2).contains(&q.down));
            }
        }
    }

    proptest! {
        /// Both geometries: the contraction rate is the time derivative of
        /// the contraction, and the lifting torque is the virtual work of
        /// the pulls, `-L0 (F_up dq_up/dtheta + F_down dq_down/dtheta)`.
        #[test]
        fn rates_and_torque_are_derivatives_of_the_contractions(angle_deg in 0.0f64..70.0,
            omega in -3.0f64..3.0, f_up in 0.0f64..1500.0, f_down in 0.0f64..1500.0) {
            let (a, h) = (angle_deg.to_radians(), 1e-6);
            for g in geometries() {
                let (lo, hi) = (g.contractions(a - h), g.contractions(a + h));
                let slope = MusclePair { up: (hi.up - lo.up) / (2.0 * h), down: (hi.down - lo.down) / (2.0 * h) };
                let rate = g.contraction_rates(a, omega);
                prop_assert!((rate.up - slope.up * omega).abs() < 1e-8, "{rate:?} vs {slope:?}");
                prop_assert!((rate.down - slope.down * omega).abs() < 1e-8, "{rate:?} vs {slope:?}");
                let force = MusclePair { up: f_up, down: f_down };
                let work = -0.2 * (f_up * slope.up + f_down * slope.down);
                prop_assert!((g.lifting_torque(a, force) - work).abs() < 1e-6, "{g:?}");
                let arms = g.moment_arms(a);
                prop_assert!((arms.up * f_up - arms.down * f_down - work).abs() < 1e-6);
            }
        }

        #[test]
        fn lever_equilibrium_balances_gravity_and_f32_tracks_f64(angle_deg in 5.0f64..65.0,
            tip in 0.0f64..6.0, omega in -2.0f64..2.0) {
            let rig = lever_rig(tip);
            let (x, _) = rig.equilibrium(angle_deg.to_radians(), 3e5).unwrap();
            let mut closed = rig.config;
            closed.valve.leak_fraction = 0.0;
            let dx = Seed000Rig::new(closed).unwrap().derivatives(&x, &MusclePair { up: 5.0, down: 5.0 });
            prop_assert!(dx[1].abs() < 1e-6 && dx[2].abs() < 1e-6 && dx[3].abs() < 1e-6, "{dx:?}");
            let mut c32 = RigConfig::seed000(tip as f32).unwrap();
            c32.geometry = RigGeometry::Lever(LeverGeometry::seed000().unwrap());
            let r32 = Seed000Rig::new(c32).unwrap();
            let mut x64 = x;
            x64[1] = omega;
            let x32 = RigState::<f32>::from_iterator(x64.iter().map(|v| *v as f32));
            let u = MusclePair { up: 7.0, down: 3.0 };
            let d64 = rig.derivatives(&x64, &u);
            let d32 = r32.derivatives(&x32, &MusclePair { up: 7.0f32, down: 3.0 });
            // A chamber's rate is a difference of flow and volume terms as
            // large as the faster chamber's rate: f32 rounds them by about
            // 1e-7 of that (1e-6 allows eight roundings), which a rate near
            // zero keeps as its absolute error.
            let chambers = d64[2].abs().max(d64[3].abs());
            for (i, (a, b)) in d64.iter().zip(d32.iter()).enumerate() {
                let terms = if i == 2 || i == 3 { 1e-6 * chambers } else { 0.0 };
                prop_assert!((a - *b as f64).abs() < 2e-3 * a.abs().max(1.0) + terms, "{a} vs {b}");
            }
        }
    }

    /// Seed 000 section 2: the muscle ends are 423 mm apart unpressurised
    /// (alpha = 0) and `L^2 = r^2 + |A|^2 + 2841.6 cos(alpha) - 26624
    /// sin(180 deg - alpha)` (mm^2), printed without the `r^2 + |A|^2 =
    /// 176051` constant's first 992 mm^2 (docs/model.md §5); the moment arm
    /// at mid range is within 6 % of the pulley's 32 mm.
    #[test]
    fn seed000_lever_reproduces_section_2() {
        let g = LeverGeometry::<f64>::seed000().unwrap();
        let span = |q: f64| 1e3 * (g.rest_span() - g.rest_length() * q);
        for deg in 0..=60 {
            let alpha = (deg as f64).to_radians();
            let printed = 2841.6 * alpha.cos() - 26624.0 * (core::f64::consts::PI - alpha).sin();
            let want = (32.0f64.powi(2) + 44.4f64.powi(2) + 416.0f64.powi(2) + printed).sqrt();
            let up = g.contractions((65.0 - deg as f64).to_radians()).up;
            let down = g.contractions((5.0 + deg as f64).to_radians()).down;
            assert!((span(up) - want).abs() < 1e-9 && (span(down) - want).abs() < 1e-9);
        }
        assert!((span(g.contractions(65f64.to_radians()).up) - 423.0).abs() < 0.05);
        let mid = g.moment_arms(35f64.to_radians());
        assert!(
            (mid.up - mid.down).abs() < 1e-12 && (mid.up / 0.032 - 0.94).abs() < 0.01,
            "{mid:?}"
        );
    }

    #[test]
    fn a_lever_anchor_inside_the_crank_is_refused() {
        let g = LeverGeometry::<f64>::seed000().unwrap();
        let mut up = *g.up();
        up.anchor = [0.01, 0.0];
        assert_eq!(
            LeverGeometry::new(up, *g.down(), 0.423, 0.2).err(),
            Some(Error::Inconsistent("anchor"))
        );
        up.lever_point[0] = f64::NAN;
        assert_eq!(
            LeverGeometry::new(up, *g.down(), 0.423, 0.2).err(),
            Some(Error::NonFinite("lever_point"))
        );
    }

    #[test]
    fn lower_stop_reports_contact_force() {
        let s = StopConfig::<f64>::seed000();
        assert_eq!(s.contact_force(s.lower - 0.01, 0.0), 0.0);
        let f = s.contact_force(s.lower + 1e-4, 0.0);
        assert!((f - 5e4 * 1e-4 / 0.367).abs() < 1e-9);
        assert!(s.torque(s.lower + 1e-4, 0.0) < 0.0);
        assert!(s.torque(s.upper - 1e-4, 0.0) > 0.0);
    }

    #[test]
    fn bad_rig_parameters_are_named() {
        let mut c = RigConfig::<f64, _, _>::seed000(3.0).unwrap();
        c.arm.tip_mass = -1.0;
        assert_eq!(Seed000Rig::new(c).err(), Some(Error::Negative("tip_mass")));
        let mut c = RigConfig::<f64, _, _>::seed000(3.0).unwrap();
        c.arm.arm_mass = f64::NAN;
        assert_eq!(Seed000Rig::new(c).err(), Some(Error::NonFinite("arm_mass")));
        let mut c = RigConfig::<f32, _, _>::seed000(3.0).unwrap();
        c.stops.lower = 0.0;
        assert_eq!(
            Seed000Rig::new(c).err(),
            Some(Error::Inconsistent("upper_stop"))
        );
    }
}
