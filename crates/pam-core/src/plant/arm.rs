//! An arm of `N` joints: a serial chain ([`SerialChain`]) driven by one
//! actuator per joint, antagonistic muscle pairs and torque-controlled
//! motors and pneumatic cylinders mixed (seed 003's 7-axis arm: joints 1,
//! 2, 4, 6, 7 muscles, 3 and 5 motors; seed 001's two cylinder joints,
//! [`CylinderJoint`]), with stiff joint limits,
//! force/torque sensor sites and an external wrench at each site.
//!
//! # Model
//!
//! The chain's forward dynamics (Featherstone's mass matrix with Cholesky,
//! [`SerialChain::forward_dynamics`]) under the joint torques
//!
//! ```text
//! M(q) q'' + C(q, q') q' + g(q) = tau_act - d q' + tau_limits + sum_k J_k(q)^T w_k
//! ```
//!
//! with `tau_act` each joint's actuator torque ([`MuscleJoint::rates`]:
//! hysteresis included; [`MotorJoint::joint_torque`]: after gear friction;
//! [`CylinderJoint::torque`]: `A (p_1 - p_2) r sin(C3)`)
//! minus its bearing's viscous friction `d q'`, `tau_limits` the stops
//! ([`LimitStops`]) and `w_k` the wrench the
//! environment applies at force-sensor site `k` (a point on a link), `J_k`
//! that point's geometric Jacobian: the held wrench
//! ([`Arm::set_external_wrench`]) plus what touches the site
//! ([`Arm::set_environment`]: a simulated human, a wall), evaluated from the
//! site's position and velocity.
//!
//! # State
//!
//! An [`ArmState`] is a 6 x N matrix, one column per joint:
//! `[q (rad or m), q' (rad/s or m/s), a0, a1, a2, a3]`, the actuator states
//! `[p_up, p_down (absolute Pa), spool_up, spool_down]` of a muscle joint,
//! `[tau_m (N m), 0, 0, 0]` of a motor joint, `[p_1, p_2 (gauge Pa), 0, 0]`
//! of a cylinder joint. For `N = 1` and a muscle
//! joint it is the seed 000 rig's state layout.

use crate::dynamics::SerialChain;
use crate::error::{in_range, positive, Error};
use crate::pipeline::{
    ArmCommand, ArmMeasurements, Measurements, MusclePair, Wrench, MAX_FORCE_SENSORS,
};
use crate::plant::actuator::{MotorJoint, MuscleJoint};
use crate::plant::cylinder::CylinderJoint;
use crate::plant::environment::Environment;
use crate::plant::muscle::Dmsp20;
use crate::plant::rig::PulleyGeometry;
use crate::plant::stops::LimitStops;
use crate::real::Real;
use crate::sim::integrate::{sign_change_within, Plant};
use crate::sim::simulator::Simulated;
use crate::sim::simulator::EVENT_MARGIN;
use crate::sim::trace::{Row, Signal};
use nalgebra::{SMatrix, SVector, Vector3};

/// The muscle pair of an arm joint: DMSP-20 muscles on a pulley.
pub type ArmMuscle<T> = MuscleJoint<T, Dmsp20<T>, PulleyGeometry<T>>;

/// An arm's state: one column `[q, q', a0..a3]` per joint (module docs).
pub type ArmState<T, const N: usize> = SMatrix<T, 6, N>;

/// What drives one joint.
#[derive(Copy, Clone, Debug)]
pub enum JointActuator<T> {
    /// An antagonistic muscle pair with its two valves.
    Muscle(ArmMuscle<T>),
    /// A torque-controlled electric motor behind a gear.
    Motor(MotorJoint<T>),
    /// A double-acting pneumatic cylinder on a linkage, one pressure
    /// regulator per chamber (seed 001).
    Cylinder(CylinderJoint<T>),
    /// No actuator: the joint swings freely (a passive chain, a test rig).
    Passive,
}

/// One joint of an arm: its actuator, its bearing friction and its limit
/// stops.
#[derive(Copy, Clone, Debug)]
pub struct ArmJoint<T> {
    /// What drives the joint.
    pub actuator: JointActuator<T>,
    /// Viscous friction of the joint's bearing `d` (N m s/rad; seed 003's
    /// single joint `J q'' - m g s cos(q - q0) + d q' = Q`). A motor's gear
    /// friction is the motor's own.
    pub friction: T,
    /// The stops at the ends of its travel.
    pub limits: LimitStops<T>,
}

impl<T: Real> ArmJoint<T> {
    /// No actuator, no friction, stops at +/-1 rad: what an array of joints
    /// holds before a preset fills in each joint.
    pub fn blank() -> Self {
        Self {
            actuator: JointActuator::Passive,
            friction: T::zero(),
            limits: LimitStops {
                min: -T::one(),
                max: T::one(),
                stiffness: T::one(),
                damping: T::zero(),
            },
        }
    }
}

/// Where a 6-axis force/torque sensor sits: a point on a link (link frame,
/// m). The sensor reads the wrench the environment applies there.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ForceSite<T> {
    /// The link (0-based joint index).
    pub link: usize,
    /// The point, in the link's frame (m).
    pub point: Vector3<T>,
}

/// A validated arm: a continuous [`Plant`] on [`ArmState`], plus the
/// committed hysteresis of its muscles and the external wrenches applied
/// at its sensor sites (held until changed).
#[derive(Copy, Clone, Debug)]
pub struct Arm<T, const N: usize> {
    chain: SerialChain<T, N>,
    joints: [ArmJoint<T>; N],
    sites: [Option<ForceSite<T>>; MAX_FORCE_SENSORS],
    external: [Wrench<T>; MAX_FORCE_SENSORS],
    environment: [Environment<T>; MAX_FORCE_SENSORS],
}

impl<T: Real, const N: usize> Arm<T, N> {
    /// An arm from its chain, one joint per chain joint, and up to
    /// [`MAX_FORCE_SENSORS`] force/torque sensor sites (site 0 is the tool
    /// by convention). The muscles' hysteresis starts unloaded at `q = 0`;
    /// the simulator unloads it at the initial state of its first run.
    pub fn new(
        chain: SerialChain<T, N>,
        joints: [ArmJoint<T>; N],
        sites: [Option<ForceSite<T>>; MAX_FORCE_SENSORS],
    ) -> Result<Self, Error> {
        for j in &joints {
            j.limits.validated()?;
            crate::error::non_negative("friction", j.friction)?;
        }
        for s in sites.iter().flatten() {
            if s.link >= N {
                return Err(Error::OutOfRange("site_link"));
            }
            if !s.point.iter().all(|x| x.is_finite()) {
                return Err(Error::NonFinite("site_point"));
            }
        }
        let mut arm = Self {
            chain,
            joints,
            sites,
            external: [Wrench::zeros(); MAX_FORCE_SENSORS],
            environment: [Environment::Free; MAX_FORCE_SENSORS],
        };
        arm.relax_hysteresis(&SVector::zeros());
        Ok(arm)
    }

    /// The chain.
    pub fn chain(&self) -> &SerialChain<T, N> {
        &self.chain
    }

    /// The joints.
    pub fn joints(&self) -> &[ArmJoint<T>; N] {
        &self.joints
    }

    /// The force/torque sensor sites.
    pub fn sites(&self) -> &[Option<ForceSite<T>>; MAX_FORCE_SENSORS] {
        &self.sites
    }

    /// Applies `wrench` (force N, moment N m, base frame) at sensor site
    /// `site` from now on; `OutOfRange("site")` if there is no such site,
    /// `NonFinite("wrench")` for a NaN.
    pub fn set_external_wrench(&mut self, site: usize, wrench: Wrench<T>) -> Result<(), Error> {
        if !self.sites.get(site).is_some_and(Option::is_some) {
            return Err(Error::OutOfRange("site"));
        }
        if !wrench.iter().all(|x| x.is_finite()) {
            return Err(Error::NonFinite("wrench"));
        }
        if let Some(w) = self.external.get_mut(site) {
            *w = wrench;
        }
        Ok(())
    }

    /// The wrenches applied at the sites.
    pub fn external_wrenches(&self) -> &[Wrench<T>; MAX_FORCE_SENSORS] {
        &self.external
    }

    /// Puts `environment` at sensor site `site` from now on (a human starts
    /// its path at the simulator's next first run); `OutOfRange("site")`
    /// if there is no such site.
    pub fn set_environment(
        &mut self,
        site: usize,
        environment: Environment<T>,
    ) -> Result<(), Error> {
        if !self.sites.get(site).is_some_and(Option::is_some) {
            return Err(Error::OutOfRange("site"));
        }
        if let Some(e) = self.environment.get_mut(site) {
            *e = environment;
        }
        Ok(())
    }

    /// What touches each site.
    pub fn environments(&self) -> &[Environment<T>; MAX_FORCE_SENSORS] {
        &self.environment
    }

    /// Each site's base-frame position (m) and velocity (m/s) at `(q, q')`
    /// for the sites an environment touches (`None` elsewhere, and where the
    /// chain cannot say).
    fn touched_sites(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> [Option<(Vector3<T>, Vector3<T>)>; MAX_FORCE_SENSORS] {
        let mut out = [None; MAX_FORCE_SENSORS];
        if !self.environment.iter().any(Environment::touches) {
            return out;
        }
        let frames = self.chain.forward_kinematics(q);
        for ((o, site), env) in out.iter_mut().zip(&self.sites).zip(&self.environment) {
            if let (Some(s), true) = (site, env.touches()) {
                let frame = frames.get(s.link);
                let jac = self.chain.jacobian(q, s.link, &s.point);
                if let (Some(f), Ok(j)) = (frame, jac) {
                    let v = (j * qd).fixed_rows::<3>(0).into_owned();
                    *o = Some((f * nalgebra::Point3::from(s.point)).coords).map(|p| (p, v));
                }
            }
        }
        out
    }

    /// The wrench at each site: the held one plus its environment's.
    fn site_wrenches(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> [Wrench<T>; MAX_FORCE_SENSORS] {
        let mut out = self.external;
        for ((w, env), motion) in out
            .iter_mut()
            .zip(&self.environment)
            .zip(self.touched_sites(q, qd))
        {
            if let Some((p, v)) = motion {
                *w += env.wrench(&p, &v);
            }
        }
        out
    }

    /// The wrench each site's environment applies in `state` (zero where
    /// nothing touches).
    pub fn contact_wrenches(&self, state: &ArmState<T, N>) -> [Wrench<T>; MAX_FORCE_SENSORS] {
        let (q, qd) = (Self::positions(state), Self::velocities(state));
        let mut out = [Wrench::zeros(); MAX_FORCE_SENSORS];
        for ((w, env), motion) in out
            .iter_mut()
            .zip(&self.environment)
            .zip(self.touched_sites(&q, &qd))
        {
            if let Some((p, v)) = motion {
                *w = env.wrench(&p, &v);
            }
        }
        out
    }

    /// Joint positions of `state`.
    pub fn positions(state: &ArmState<T, N>) -> SVector<T, N> {
        state.row(0).transpose()
    }

    /// Joint velocities of `state`.
    pub fn velocities(state: &ArmState<T, N>) -> SVector<T, N> {
        state.row(1).transpose()
    }

    /// Unloads every muscle's hysteresis at the joint positions `q`.
    pub fn relax_hysteresis(&mut self, q: &SVector<T, N>) {
        for (j, &qi) in self.joints.iter_mut().zip(q.iter()) {
            if let JointActuator::Muscle(m) = &mut j.actuator {
                m.relax(qi);
            }
        }
    }

    /// Commits the joint positions of `state` to the muscles' hysteresis.
    pub fn advance_hysteresis(&mut self, state: &ArmState<T, N>) {
        for (j, &q) in self.joints.iter_mut().zip(state.row(0).iter()) {
            if let JointActuator::Muscle(m) = &mut j.actuator {
                m.advance(q);
            }
        }
    }

    /// Each joint's actuator torque (N m, `+q`) in `state`, hysteresis and
    /// gear friction included, and the actuator states' rates for `command`.
    fn actuators(
        &self,
        state: &ArmState<T, N>,
        command: &ArmCommand<T, N>,
    ) -> (SVector<T, N>, SMatrix<T, 4, N>) {
        let mut torque = SVector::<T, N>::zeros();
        let mut rates = SMatrix::<T, 4, N>::zeros();
        for ((((joint, col), tau), mut rate), (act, &motor)) in self
            .joints
            .iter()
            .zip(state.column_iter())
            .zip(torque.iter_mut())
            .zip(rates.column_iter_mut())
            .zip(command.joints.iter().zip(command.motor_torque.iter()))
        {
            let [q, qd, a0, a1, a2, a3]: [T; 6] = col.into_owned().into();
            let z = T::zero();
            let (t, r) = match &joint.actuator {
                JointActuator::Muscle(m) => {
                    let r = m.rates(q, qd, [a0, a1, a2, a3], act.valve);
                    (r.torque, r.rates)
                }
                JointActuator::Motor(m) => {
                    (m.joint_torque(a0, qd), [m.torque_rate(a0, motor), z, z, z])
                }
                JointActuator::Cylinder(c) => {
                    let (t, [r0, r1]) = c.rates(q, MusclePair { up: a0, down: a1 }, act.valve);
                    (t, [r0, r1, z, z])
                }
                JointActuator::Passive => (z, [z; 4]),
            };
            *tau = t;
            rate.copy_from(&SVector::<T, 4>::from(r));
        }
        (torque, rates)
    }

    /// Each joint's actuator torque (N m, `+q`) in `state`.
    pub fn actuator_torques(&self, state: &ArmState<T, N>) -> SVector<T, N> {
        let idle = self.idle_command();
        self.actuators(state, &idle).0
    }

    /// The command that holds every valve at its null (a cylinder's
    /// chambers at the equilibrium pressure: no force) and every motor at
    /// zero torque.
    pub fn idle_command(&self) -> ArmCommand<T, N> {
        let mut idle = ArmCommand::uniform(T::zero());
        for (a, j) in idle.joints.iter_mut().zip(self.joints.iter()) {
            match &j.actuator {
                JointActuator::Muscle(m) => {
                    a.valve = MusclePair::both(m.config().valve.null_voltage);
                }
                JointActuator::Cylinder(c) => *a = c.command(T::zero()),
                _ => {}
            }
        }
        idle
    }

    /// Joint torques of the external wrenches: `sum_k J_k^T w_k`.
    fn external_torques(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        let mut tau = SVector::<T, N>::zeros();
        for (site, w) in self.sites.iter().zip(self.site_wrenches(q, qd).iter()) {
            if let Some(s) = site {
                if w.iter().any(|x| *x != T::zero()) {
                    match self.chain.jacobian(q, s.link, &s.point) {
                        Ok(jac) => tau += jac.transpose() * w,
                        Err(_) => tau.fill(T::lit(f64::NAN)),
                    }
                }
            }
        }
        tau
    }

    /// Noise-free readings of `state`: angles, gauge pressures (a
    /// cylinder's chambers 1 and 2 as up and down; zero on a motor joint)
    /// and the wrench at each sensor site.
    pub fn true_readings(&self, state: &ArmState<T, N>) -> ArmMeasurements<T, N> {
        let mut joints = [Measurements::zero(); N];
        for ((m, col), j) in joints.iter_mut().zip(state.column_iter()).zip(&self.joints) {
            let [q, _, p_up, p_down, _, _]: [T; 6] = col.into_owned().into();
            m.angle = q;
            match &j.actuator {
                JointActuator::Muscle(muscle) => {
                    let g = muscle.gauge(MusclePair {
                        up: p_up,
                        down: p_down,
                    });
                    m.pressure_up = g.up;
                    m.pressure_down = g.down;
                }
                JointActuator::Cylinder(_) => {
                    m.pressure_up = p_up;
                    m.pressure_down = p_down;
                }
                _ => {}
            }
        }
        let mut wrenches = [Wrench::zeros(); MAX_FORCE_SENSORS];
        let applied = self.site_wrenches(&Self::positions(state), &Self::velocities(state));
        for ((out, site), w) in wrenches.iter_mut().zip(&self.sites).zip(&applied) {
            if site.is_some() {
                *out = *w;
            }
        }
        ArmMeasurements { joints, wrenches }
    }

    /// The state at rest at joint positions `q` with every muscle joint's
    /// pressures at `mean_pressure -/+ dP` gauge (seed 000 eq. 7) and `dP`,
    /// and every motor's torque, chosen so that the actuators hold the arm
    /// against gravity and the applied wrenches (`g(q) - sum J^T w`, the
    /// static torques inside the limits), every cylinder's chambers at the
    /// set-points of the voltage that holds it. Also returns the per-joint
    /// `dP` (Pa; zero on a motor joint), on a cylinder joint its control
    /// voltage (V). `OutOfRange("initial_angle")` where a
    /// muscle pair or a cylinder cannot hold its joint, `OutOfRange("initial_angle")` too
    /// when `q` lies outside a joint's limits.
    pub fn equilibrium(
        &self,
        q: &SVector<T, N>,
        mean_pressure: T,
    ) -> Result<(ArmState<T, N>, SVector<T, N>), Error> {
        positive("mean_pressure", mean_pressure)?;
        for (j, &qi) in self.joints.iter().zip(q.iter()) {
            in_range("initial_angle", qi, j.limits.min, j.limits.max)?;
        }
        let hold = self.chain.gravity_torques(q) - self.external_torques(q, &SVector::zeros());
        let mut state = ArmState::<T, N>::zeros();
        let mut dp = SVector::<T, N>::zeros();
        for ((((mut col, j), &qi), &need), d) in state
            .column_iter_mut()
            .zip(&self.joints)
            .zip(q.iter())
            .zip(hold.iter())
            .zip(dp.iter_mut())
        {
            let z = T::zero();
            let x = match &j.actuator {
                JointActuator::Muscle(m) => {
                    *d =
                        m.balancing_pressure_difference(qi, mean_pressure, need, "initial_angle")?;
                    let atm = m.config().pneumatics.atmosphere;
                    [
                        qi,
                        z,
                        mean_pressure - *d + atm,
                        mean_pressure + *d + atm,
                        z,
                        z,
                    ]
                }
                JointActuator::Motor(m) => {
                    if need.abs() > m.config().torque_limit {
                        return Err(Error::OutOfRange("initial_angle"));
                    }
                    [qi, z, need, z, z, z]
                }
                JointActuator::Cylinder(c) => {
                    let (u, p) = c.holding(qi, need, "initial_angle")?;
                    *d = u;
                    [qi, z, p.up, p.down, z, z]
                }
                JointActuator::Passive => [qi, z, z, z, z, z],
            };
            col.copy_from(&SVector::<T, 6>::from(x));
        }
        Ok((state, dp))
    }

    /// Kinetic plus potential energy of the chain (J).
    pub fn mechanical_energy(&self, state: &ArmState<T, N>) -> T {
        let (q, qd) = (Self::positions(state), Self::velocities(state));
        self.chain.kinetic_energy(&q, &qd) + self.chain.potential_energy(&q)
    }
}

impl<T: Real, const N: usize> Plant<T> for Arm<T, N> {
    type State = ArmState<T, N>;
    type Input = ArmCommand<T, N>;

    /// The model of the module docs: joint accelerations from the chain's
    /// forward dynamics, actuator states from each actuator's rates. A
    /// singular mass matrix (an invalid chain) gives NaN accelerations,
    /// which the simulation's readings then carry to the loop's gate.
    fn derivatives(&self, x: &ArmState<T, N>, command: &ArmCommand<T, N>) -> ArmState<T, N> {
        let (q, qd) = (Self::positions(x), Self::velocities(x));
        let (actuator, rates) = self.actuators(x, command);
        let mut tau = actuator + self.external_torques(&q, &qd);
        for ((t, j), (&qi, &qdi)) in tau
            .iter_mut()
            .zip(&self.joints)
            .zip(q.iter().zip(qd.iter()))
        {
            *t += j.limits.torque(qi, qdi) - j.friction * qdi;
        }
        let qdd = self
            .chain
            .forward_dynamics(&q, &qd, &tau, None)
            .unwrap_or_else(|_| SVector::from_element(T::lit(f64::NAN)));
        let mut dx = ArmState::<T, N>::zeros();
        for (((mut col, &v), &a), rate) in dx
            .column_iter_mut()
            .zip(qd.iter())
            .zip(qdd.iter())
            .zip(rates.column_iter())
        {
            let [r0, r1, r2, r3]: [T; 4] = rate.into_owned().into();
            col.copy_from(&SVector::<T, 6>::from([v, a, r0, r1, r2, r3]));
        }
        dx
    }
}

impl<T: Real, const N: usize> Arm<T, N> {
    /// Each touched site's environment told where its site is in `state`.
    fn move_environments(
        &mut self,
        state: &ArmState<T, N>,
        act: fn(&mut Environment<T>, &Vector3<T>),
    ) {
        let motion = self.touched_sites(&Self::positions(state), &Self::velocities(state));
        for (env, m) in self.environment.iter_mut().zip(motion) {
            if let Some((p, _)) = m {
                act(env, &p);
            }
        }
    }
}

/// The arm in the simulator: the trace keeps per joint the true position
/// and velocity, the gauge pressures (a cylinder's chambers 1 and 2; NaN
/// on a motor joint), the actuator's torque (N m, hysteresis and gear
/// friction included), and the wrench each site's environment applies
/// (`contact_wrench`, site-major `[F; M]`, zero where nothing touches).
/// Muscle hysteresis is unloaded at the first run's start and committed
/// after every step; so are the environments (a human restarts its path,
/// then advances a step).
impl<T: Real, const N: usize> Simulated<T> for Arm<T, N> {
    type Readings = ArmMeasurements<T, N>;
    const SIGNALS: &'static [Signal] = &[
        Signal::per_joint("angle", N),
        Signal::per_joint("velocity", N),
        Signal::per_joint("pressure_up", N),
        Signal::per_joint("pressure_down", N),
        Signal::per_joint("actuator_torque", N),
        Signal::vector("contact_wrench", 6 * MAX_FORCE_SENSORS),
    ];
    fn true_readings(&self, state: &ArmState<T, N>) -> ArmMeasurements<T, N> {
        Arm::true_readings(self, state)
    }
    fn record(&self, state: &ArmState<T, N>, truth: &ArmMeasurements<T, N>, row: &mut Row<'_, T>) {
        row.extend(state.row(0).iter().copied());
        row.extend(state.row(1).iter().copied());
        let nan = T::lit(f64::NAN);
        let is_muscle = |j: &ArmJoint<T>| {
            matches!(
                j.actuator,
                JointActuator::Muscle(_) | JointActuator::Cylinder(_)
            )
        };
        for side in 0..2 {
            row.extend(truth.joints.iter().zip(&self.joints).map(|(m, j)| {
                match (is_muscle(j), side) {
                    (false, _) => nan,
                    (true, 0) => m.pressure_up,
                    (true, _) => m.pressure_down,
                }
            }));
        }
        row.extend(self.actuator_torques(state).iter().copied());
        row.extend(
            self.contact_wrenches(state)
                .iter()
                .flat_map(|w| w.iter().copied()),
        );
    }
    fn start(&mut self, state: &ArmState<T, N>) {
        self.relax_hysteresis(&Self::positions(state));
        self.move_environments(state, Environment::restart);
    }
    fn after_step(&mut self, state: &ArmState<T, N>) {
        self.advance_hysteresis(state);
        self.move_environments(state, Environment::advance);
    }
    /// The earliest turn of a muscle joint with hysteresis (its velocity
    /// changes sign) within the step. Not the rig's other events (spools
    /// closing, elements breaking away): the arm integrates its spools
    /// numerically, so they keep its error-controlled steps short anyway.
    fn event_within(
        &self,
        from: &ArmState<T, N>,
        from_rate: &ArmState<T, N>,
        to: &ArmState<T, N>,
        to_rate: &ArmState<T, N>,
        dt: T,
    ) -> Option<T> {
        let with_memory = self.joints.iter().map(|j| match &j.actuator {
            JointActuator::Muscle(m) => m.hysteresis().is_some(),
            _ => false,
        });
        // row 1: the joint velocities, row 1 of the rates their accelerations
        let (v0, a0, v1, a1) = (from.row(1), from_rate.row(1), to.row(1), to_rate.row(1));
        with_memory
            .zip(v0.iter().zip(a0.iter()))
            .zip(v1.iter().zip(a1.iter()))
            .filter(|((memory, _), _)| *memory)
            .filter_map(|((_, (&v0, &a0)), (&v1, &a1))| {
                sign_change_within(v0, a0 * dt, v1, a1 * dt)
            })
            .filter(|&theta| theta > T::lit(EVENT_MARGIN))
            .reduce(|a, b| a.min(b))
    }
    /// The fastest of the muscle valves' spool lags, the motors' torque
    /// lags and the cylinders' chamber lags.
    fn fastest_time_constant(&self) -> Option<T> {
        self.joints
            .iter()
            .filter_map(|j| match &j.actuator {
                JointActuator::Muscle(m) => Some(m.config().valve.spool_time_constant),
                JointActuator::Motor(m) => Some(m.config().time_constant),
                JointActuator::Cylinder(c) => Some(c.config().time_constant),
                JointActuator::Passive => None,
            })
            .reduce(|a, b| a.min(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{JointKind, JointSpec, LinkInertia};
    use crate::pipeline::MusclePair;
    use crate::plant::actuator::MuscleJointConfig;
    use crate::plant::rig::{JointGeometry, RigConfig, RigGeometry, RigState};
    use crate::presets::seed000::Seed000Rig;
    use crate::presets::seed003::{seed003_arm, SEED003_JOINTS};
    use nalgebra::{Isometry3, Matrix3, Vector3};
    use proptest::prelude::*;

    /// The seed 000 rig as a one-joint arm: the arm link and the tip mass
    /// as one body turning about the horizontal `y` axis, `theta` from the
    /// upward vertical; arm-frame `(x along, y above)` is link-frame
    /// `(-y, 0, x)`.
    fn rig_as_arm(rig: &Seed000Rig<f64>) -> Arm<f64, 1> {
        let c = rig.config();
        let a = &c.arm;
        let (ma, mt) = (a.arm_mass, a.tip_mass);
        let to_link = |p: [f64; 2]| Vector3::new(-p[1], 0.0, p[0]);
        let (ca, ct) = (to_link(a.arm_cog), to_link(a.tip_position));
        let m = ma + mt;
        let com = (ca * ma + ct * mt) / m;
        // the arm's own inertia about its centre, eq. (10), about y only
        // (the axis that turns); the rest by Steiner about the common centre
        let own = ma * (a.arm_length * a.arm_length + a.arm_width * a.arm_width) / 12.0;
        let steiner = |mass: f64, r: Vector3<f64>| {
            let d = r - com;
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mass
        };
        let inertia = Matrix3::from_diagonal(&Vector3::new(own, own, own))
            + steiner(ma, ca)
            + steiner(mt, ct);
        let chain = SerialChain::new(
            [JointSpec {
                kind: JointKind::Revolute,
                axis: Vector3::y(),
                placement: Isometry3::identity(),
                link: LinkInertia {
                    mass: m,
                    com,
                    inertia,
                },
            }],
            Vector3::new(0.0, 0.0, -a.gravity),
        )
        .unwrap();
        let RigGeometry::Pulley(geometry) = c.geometry else {
            panic!("an arm's muscle joints are pulleys");
        };
        let muscle = MuscleJoint::new(
            MuscleJointConfig {
                muscle: c.muscle,
                geometry,
                pneumatics: c.pneumatics,
                valve: c.valve,
                hysteresis: c.hysteresis,
            },
            0.6,
        )
        .unwrap();
        Arm::new(
            chain,
            [ArmJoint {
                actuator: JointActuator::Muscle(muscle),
                friction: a.friction,
                limits: c.stops.limits(),
            }],
            [None; MAX_FORCE_SENSORS],
        )
        .unwrap()
    }

    fn command(up: f64, down: f64) -> ArmCommand<f64, 1> {
        let mut c = ArmCommand::uniform(0.0);
        c.joints[0].valve = MusclePair { up, down };
        c
    }

    proptest! {
        /// The one-joint arm and the rig are the same plant: the chain's
        /// forward dynamics reproduce eq. (8)-(12), the muscle joint and
        /// the stops are the rig's.
        #[test]
        fn a_one_joint_arm_is_the_seed_000_rig(angle_deg in 0.0f64..70.0, omega in -2.0f64..2.0,
            p_up in 1.0e5f64..7.0e5, p_down in 1.0e5f64..7.0e5, u_up in 0.0f64..10.0, u_down in 0.0f64..10.0,
            tip in 0.0f64..6.0) {
            let rig = Seed000Rig::new(RigConfig::seed000(tip).unwrap()).unwrap();
            let arm = rig_as_arm(&rig);
            let x = RigState::from([angle_deg.to_radians(), omega, p_up, p_down, 0.3, -0.2]);
            let d_rig = rig.derivatives(&x, &MusclePair { up: u_up, down: u_down });
            let d_arm = arm.derivatives(&ArmState::<f64, 1>::from_column_slice(x.as_slice()), &command(u_up, u_down));
            for (a, b) in d_rig.iter().zip(d_arm.iter()) {
                prop_assert!((a - b).abs() < 1e-9 * (1.0 + a.abs()), "{d_rig} vs {d_arm}");
            }
        }
    }

    #[test]
    fn a_turn_is_the_earliest_of_the_muscle_joints_with_hysteresis() {
        let arm = seed003_arm::<f64>().unwrap();
        let dt = 0.5;
        // velocities linear in the step (acceleration -2 rad/s^2, -1 per
        // unit of the step): each joint turns at its v0 as a fraction
        let turning = |v0: [f64; SEED003_JOINTS]| {
            let (mut from, mut from_rate) = (ArmState::<f64, 7>::zeros(), ArmState::zeros());
            let (mut to, mut to_rate) = (ArmState::<f64, 7>::zeros(), ArmState::zeros());
            for (k, v) in v0.iter().enumerate() {
                from[(1, k)] = *v;
                to[(1, k)] = *v - 1.0;
                from_rate[(1, k)] = -2.0;
                to_rate[(1, k)] = -2.0;
            }
            arm.event_within(&from, &from_rate, &to, &to_rate, dt)
        };
        // joints 0 and 3 are muscles (turning at 3/4 and 1/2), joint 2 a motor (1/4)
        let theta = turning([0.75, 2.0, 0.25, 0.5, 2.0, 2.0, 2.0]).unwrap();
        assert!((theta - 0.5).abs() < 1e-7, "{theta}");
        // a motor's turn does not count: it has no memory
        assert_eq!(turning([2.0, 2.0, 0.25, 2.0, 2.0, 2.0, 2.0]), None);
    }

    #[test]
    fn equilibrium_is_a_rest_state() {
        let mut arm = seed003_arm::<f64>().unwrap();
        let q = SVector::<f64, SEED003_JOINTS>::from([0.2, 0.5, -0.3, 0.7, 0.4, 0.3, -0.2]);
        let (x, dp) = arm.equilibrium(&q, 3e5).unwrap();
        arm.relax_hysteresis(&q);
        let mut idle = arm.idle_command();
        // motors commanded their holding torque, valves closed
        for (k, j) in arm.joints().iter().enumerate() {
            if let JointActuator::Motor(_) = j.actuator {
                idle.motor_torque[k] = x[(2, k)];
                assert_eq!(dp[k], 0.0);
            }
        }
        // (the valves' leak moves the pressures; the arm stays put)
        let dx = arm.derivatives(&x, &idle);
        for (k, j) in arm.joints().iter().enumerate() {
            assert!(
                dx[(1, k)].abs() < 1e-6,
                "joint {k} accelerates: {}",
                dx[(1, k)]
            );
            if let JointActuator::Motor(_) = j.actuator {
                assert!(dx[(2, k)].abs() < 1e-9, "motor torque moves: {dx}");
            }
        }
        // out of a joint's travel: named
        let mut far = q;
        far[1] = 2.0;
        assert_eq!(
            arm.equilibrium(&far, 3e5).err(),
            Some(Error::OutOfRange("initial_angle"))
        );
    }

    #[test]
    fn a_wrench_at_the_tool_enters_through_the_jacobian_and_the_sensor() {
        let mut arm = seed003_arm::<f64>().unwrap();
        let q = SVector::<f64, SEED003_JOINTS>::from([0.0, 0.4, 0.0, 0.6, 0.0, 0.2, 0.0]);
        let w = Wrench::<f64>::from([0.0, 0.0, -20.0, 0.0, 0.0, 0.0]);
        arm.set_external_wrench(0, w).unwrap();
        let site = arm.sites()[0].unwrap();
        let jac = arm.chain().jacobian(&q, site.link, &site.point).unwrap();
        let expected = arm.chain().gravity_torques(&q) - jac.transpose() * w;
        let (x, _) = arm.equilibrium(&q, 3e5).unwrap();
        let held = arm.actuator_torques(&x);
        for k in [0usize, 1, 3, 5, 6] {
            // the muscle joints hold g - J^T w (the hysteresis, unloaded at
            // q = 0, adds its band away from there: compare the static forces)
            let JointActuator::Muscle(m) = arm.joints()[k].actuator else {
                unreachable!()
            };
            let gauge = m.gauge(MusclePair {
                up: x[(2, k)],
                down: x[(3, k)],
            });
            let q_k = m.config().geometry.contractions(q[k]);
            let torque = m.torque(q[k], m.static_forces_at(q_k, gauge));
            assert!(
                (torque - expected[k]).abs() < 1e-6,
                "joint {k}: {torque} vs {}",
                expected[k]
            );
        }
        assert!(held.iter().all(|t| t.is_finite()));
        assert_eq!(arm.true_readings(&x).wrenches[0], w);
        assert_eq!(
            arm.set_external_wrench(1, w).err(),
            Some(Error::OutOfRange("site"))
        );
        let mut bad = w;
        bad[0] = f64::NAN;
        assert_eq!(
            arm.set_external_wrench(0, bad).err(),
            Some(Error::NonFinite("wrench"))
        );
    }
}
