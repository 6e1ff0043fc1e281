//! Joint actuators: an antagonistic muscle pair with its two valves, and a
//! torque-controlled electric motor. The 1-DoF rig of seed 000 drives its
//! joint with one [`MuscleJoint`]; an arm ([`crate::plant::arm`]) has one
//! actuator per joint, muscle pairs and motors mixed as in seed 003.
//!
//! # Muscle joint
//!
//! Seed 003 (Kastner et al., *Modeling and control of a seven axes hybrid
//! electric/pneumatic robot arm*, section 1): the contractions of the two
//! muscles are `h1/2 = h0 +/- (r/l)(q - q0)` and the joint torque is
//! `Q = r (F1 - F2)`, affine in the pressures. That is the pulley geometry
//! of the seed 000 rig ([`PulleyGeometry`](crate::plant::rig::PulleyGeometry)), read in the rig's names: the
//! `down` muscle of a [`MusclePair`] contracts as the angle grows and pulls
//! toward `+q` (seed 003's muscle 1), the `up` muscle pulls toward `-q`
//! (muscle 2). Each muscle has its force and volume model (seed 000 eq. 2-3
//! and the braid volume, [`MuscleModel`]), its chamber pressure dynamics
//! `p' V + p V' = m' R T` (polytropic, [`Pneumatics::pressure_rate`]), its
//! own valve ([`ValveConfig`]) and optional Maxwell-slip hysteresis.
//!
//! Actuator state, four numbers: `[p_up, p_down (absolute Pa), spool_up,
//! spool_down (-1..1)]`; input: the two valve voltages.
//!
//! # Motor joint
//!
//! A brushless DC motor behind a gear, torque-controlled by its drive
//! (seed 003's joints 3 and 5): the delivered torque `tau_m` follows the
//! command through the current loop as a first-order lag,
//! `tau_m' = (sat(u) - tau_m) / T_m`, the command saturated at the drive's
//! limit `|u| <= tau_max`; the gear loses `b qd + tau_c tanh(qd / v_s)`
//! (viscous plus Coulomb friction, the Coulomb step smoothed over `v_s` so
//! that RK4 sees a continuous right-hand side). Actuator state: `[tau_m, 0,
//! 0, 0]` (N m); input: the torque command (N m).

use crate::error::{non_negative, positive, Error};
use crate::pipeline::MusclePair;
use crate::plant::hysteresis::{MaxwellSlip, MaxwellSlipConfig};
use crate::plant::muscle::{AffineMuscle, MuscleModel};
use crate::plant::pneumatics::{Pneumatics, ValveConfig};
use crate::plant::rig::JointGeometry;
use crate::presets::seed000::SEED000_ELEMENTS;
use crate::real::Real;

/// Hysteresis parameters of one muscle: a Maxwell-slip model with
/// [`SEED000_ELEMENTS`] elements (both muscles of a pair alike).
pub type MuscleHysteresis<T> = MaxwellSlipConfig<T, SEED000_ELEMENTS>;

/// Everything that defines a muscle joint.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MuscleJointConfig<T, M, G> {
    /// Muscle model, the same for both muscles.
    pub muscle: M,
    /// Lever geometry: contractions and moment arms.
    pub geometry: G,
    /// Air and pressure levels.
    pub pneumatics: Pneumatics<T>,
    /// One valve per muscle, both alike.
    pub valve: ValveConfig<T>,
    /// Rate-independent muscle hysteresis, the same for both muscles;
    /// `None` is the static force model alone.
    pub hysteresis: Option<MuscleHysteresis<T>>,
}

/// A validated muscle joint, with the committed state of its muscles'
/// hysteresis elements (if any). The elements are memory outside the ODE
/// state: [`MuscleJoint::rates`] reads them, [`MuscleJoint::advance`]
/// commits a new angle after each integration step.
#[derive(Copy, Clone, Debug)]
pub struct MuscleJoint<T, M, G> {
    config: MuscleJointConfig<T, M, G>,
    hysteresis: Option<MusclePair<MaxwellSlip<T, SEED000_ELEMENTS>>>,
}

/// What one evaluation of a muscle joint gives: its torque and the rates of
/// its four actuator states.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ActuatorRates<T> {
    /// Torque on the joint in the `+q` direction (N m).
    pub torque: T,
    /// `[p_up', p_down' (Pa/s), spool_up', spool_down' (1/s)]`.
    pub rates: [T; 4],
}

impl<T: Real, M: MuscleModel<T>, G: JointGeometry<T>> MuscleJoint<T, M, G> {
    /// Validates `config`; the hysteresis elements start unloaded at `angle`.
    pub fn new(config: MuscleJointConfig<T, M, G>, angle: T) -> Result<Self, Error> {
        config.pneumatics.validated()?;
        config.valve.validated()?;
        let hysteresis = config.hysteresis.map(|h| MusclePair {
            up: MaxwellSlip::relaxed(h, T::zero()),
            down: MaxwellSlip::relaxed(h, T::zero()),
        });
        let mut joint = Self { config, hysteresis };
        joint.relax(angle);
        Ok(joint)
    }

    /// The configuration.
    pub fn config(&self) -> &MuscleJointConfig<T, M, G> {
        &self.config
    }

    /// The hysteresis elements' committed state, `None` without hysteresis.
    pub fn hysteresis(&self) -> Option<&MusclePair<MaxwellSlip<T, SEED000_ELEMENTS>>> {
        self.hysteresis.as_ref()
    }

    /// Unloads both hysteresis elements at `angle` (no hysteresis force
    /// there). A no-op without hysteresis.
    pub fn relax(&mut self, angle: T) {
        let x = self.elongations(self.config.geometry.contractions(angle));
        if let Some(h) = self.hysteresis.as_mut() {
            h.up.relax(x.up);
            h.down.relax(x.down);
        }
    }

    /// Commits `angle` to the hysteresis elements: call after every
    /// integration step. A no-op without hysteresis.
    pub fn advance(&mut self, angle: T) {
        let x = self.elongations(self.config.geometry.contractions(angle));
        if let Some(h) = self.hysteresis.as_mut() {
            h.up.advance(x.up);
            h.down.advance(x.down);
        }
    }

    /// Where, as a fraction of a step of `dt` seconds in `(after, 1)`,
    /// the first hysteresis element of either muscle breaks away
    /// ([`MaxwellSlip::break_away_within`]), the joint moving from `angle`
    /// (rad) at `velocity` (rad/s) to `to_angle` at `to_velocity`; `None`
    /// without hysteresis.
    pub fn break_away_within(
        &self,
        (angle, velocity): (T, T),
        (to_angle, to_velocity): (T, T),
        dt: T,
        after: T,
    ) -> Option<T> {
        let h = self.hysteresis.as_ref()?;
        let g = &self.config.geometry;
        let (x0, x1) = (
            self.elongations(g.contractions(angle)),
            self.elongations(g.contractions(to_angle)),
        );
        let (m0, m1) = (
            self.elongations(g.contraction_rates(angle, velocity * dt)),
            self.elongations(g.contraction_rates(to_angle, to_velocity * dt)),
        );
        let up = h.up.break_away_within(x0.up, m0.up, x1.up, m1.up, after);
        let down = h
            .down
            .break_away_within(x0.down, m0.down, x1.down, m1.down, after);
        up.into_iter().chain(down).reduce(|a, b| a.min(b))
    }

    /// Muscle elongations `x = L - L0 = -L0 q` (m), the hysteresis input.
    fn elongations(&self, q: MusclePair<T>) -> MusclePair<T> {
        let l0 = self.config.muscle.rest_length();
        MusclePair {
            up: -l0 * q.up,
            down: -l0 * q.down,
        }
    }

    /// Hysteresis forces `F_h` (N) at `angle` with the committed slide
    /// positions; zero without hysteresis. Positive adds to the pull.
    pub fn hysteresis_forces(&self, angle: T) -> MusclePair<T> {
        self.hysteresis_at(self.config.geometry.contractions(angle))
    }

    fn hysteresis_at(&self, q: MusclePair<T>) -> MusclePair<T> {
        match &self.hysteresis {
            Some(h) => {
                let x = self.elongations(q);
                MusclePair {
                    up: h.up.force(x.up),
                    down: h.down.force(x.down),
                }
            }
            None => MusclePair::both(T::zero()),
        }
    }

    /// Static forces (N) of the model alone at contractions `q` and gauge
    /// pressures `gauge` (Pa): what a pressure-based estimate computes.
    pub fn static_forces_at(&self, q: MusclePair<T>, gauge: MusclePair<T>) -> MusclePair<T> {
        let m = &self.config.muscle;
        MusclePair {
            up: m.force(gauge.up, q.up),
            down: m.force(gauge.down, q.down),
        }
    }

    /// True forces (N) at contractions `q` and gauge pressures `gauge`: the
    /// static force plus the hysteresis force, `max(F_static + F_h, 0)`
    /// (a muscle cannot push).
    pub fn forces_at(&self, q: MusclePair<T>, gauge: MusclePair<T>) -> MusclePair<T> {
        let f = self.static_forces_at(q, gauge);
        if self.hysteresis.is_none() {
            return f;
        }
        let h = self.hysteresis_at(q);
        MusclePair {
            up: (f.up + h.up).max(T::zero()),
            down: (f.down + h.down).max(T::zero()),
        }
    }

    /// Gauge pressures (Pa) of absolute chamber pressures `absolute`.
    pub fn gauge(&self, absolute: MusclePair<T>) -> MusclePair<T> {
        let atm = self.config.pneumatics.atmosphere;
        MusclePair {
            up: absolute.up - atm,
            down: absolute.down - atm,
        }
    }

    /// Joint torque (N m, `+q` direction) of muscle forces `forces` at
    /// `angle`: seed 003's `Q = r (F1 - F2)` for the pulley, minus the
    /// geometry's lifting torque in general.
    pub fn torque(&self, angle: T, forces: MusclePair<T>) -> T {
        -self.config.geometry.lifting_torque(angle, forces)
    }

    /// One evaluation at `angle` (rad) moving at `velocity` (rad/s) with
    /// actuator states `x = [p_up, p_down, spool_up, spool_down]` and the
    /// valves at `volts`: the joint torque (hysteresis included) and the
    /// chamber and spool rates, the chamber volume moving with contraction.
    #[inline]
    pub fn rates(
        &self,
        angle: T,
        velocity: T,
        x: [T; 4],
        volts: MusclePair<T>,
    ) -> ActuatorRates<T> {
        let c = &self.config;
        let [p_up, p_down, s_up, s_down] = x;
        let q = c.geometry.contractions(angle);
        let q_rate = c.geometry.contraction_rates(angle, velocity);
        let forces = self.forces_at(
            q,
            self.gauge(MusclePair {
                up: p_up,
                down: p_down,
            }),
        );
        let pn = &c.pneumatics;
        let chamber = |p: T, spool: T, q: T, q_rate: T| {
            let volume = c.muscle.volume(q) + pn.dead_volume;
            let volume_rate = c.muscle.volume_slope(q) * q_rate;
            let mdot = c
                .valve
                .chamber_flow(p, spool, pn.supply, pn.atmosphere, pn.temperature);
            pn.pressure_rate(p, volume, volume_rate, mdot)
        };
        ActuatorRates {
            torque: self.torque(angle, forces),
            rates: [
                chamber(p_up, s_up, q.up, q_rate.up),
                chamber(p_down, s_down, q.down, q_rate.down),
                c.valve.spool_rate(s_up, volts.up),
                c.valve.spool_rate(s_down, volts.down),
            ],
        }
    }

    /// The pressure difference `dP` (Pa) with the muscles at `mean - dP`
    /// (up) and `mean + dP` (down) gauge (seed 000 eq. 7) whose static
    /// torque at `angle` is `torque` (N m, `+q`), by 80 bisection steps on
    /// `[-mean, mean]`; `OutOfRange(parameter)` when no `dP` there gives it.
    /// Works for any muscle model (the force may saturate at zero).
    pub fn balancing_pressure_difference(
        &self,
        angle: T,
        mean: T,
        torque: T,
        parameter: &'static str,
    ) -> Result<T, Error> {
        positive("mean_pressure", mean)?;
        let q = self.config.geometry.contractions(angle);
        // Static torque minus the demand, increasing in dP.
        let shortfall = |dp: T| {
            let f = self.static_forces_at(
                q,
                MusclePair {
                    up: mean - dp,
                    down: mean + dp,
                },
            );
            self.torque(angle, f) - torque
        };
        let (mut lo, mut hi) = (-mean, mean);
        if shortfall(lo) > T::zero() || shortfall(hi) < T::zero() {
            return Err(Error::OutOfRange(parameter));
        }
        for _ in 0..80 {
            let mid = (lo + hi) * T::lit(0.5);
            if shortfall(mid) < T::zero() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok((lo + hi) * T::lit(0.5))
    }
}

/// The affine torque model of seed 003 for muscles with `F = a(h) p + b(h)`.
impl<T: Real, M: AffineMuscle<T>, G: JointGeometry<T>> MuscleJoint<T, M, G> {
    /// Seed 003 section 1: the joint torque is affine in the pressures. In
    /// this joint's names, `Q = A(q) p_down - B(q) p_up + C(q)` (N m, gauge
    /// Pa), `A = m_down a(h_down)`, `B = m_up a(h_up)`, `C = m_down
    /// b(h_down) - m_up b(h_up)`, with the moment arms `m` read off the
    /// geometry by unit forces. Valid while both muscles pull (`F > 0`);
    /// the model ignores hysteresis, as the estimators do.
    pub fn torque_coefficients(&self, angle: T) -> (T, T, T) {
        let c = &self.config;
        let q = c.geometry.contractions(angle);
        let arm_up = c.geometry.lifting_torque(
            angle,
            MusclePair {
                up: T::one(),
                down: T::zero(),
            },
        );
        let arm_down = -c.geometry.lifting_torque(
            angle,
            MusclePair {
                up: T::zero(),
                down: T::one(),
            },
        );
        let (a_up, b_up) = (c.muscle.force_gain(q.up), c.muscle.force_offset(q.up));
        let (a_down, b_down) = (c.muscle.force_gain(q.down), c.muscle.force_offset(q.down));
        (
            arm_down * a_down,
            arm_up * a_up,
            arm_down * b_down - arm_up * b_up,
        )
    }

    /// The pressure difference `dP` (Pa) that gives torque `torque` (N m,
    /// `+q`) at `angle` with the muscles at `mean -/+ dP` gauge (seed 000
    /// eq. 7 co-contraction), from the affine model in closed form:
    /// `Q = (A - B) P0 + (A + B) dP + C`, so
    /// `dP = (Q - C - (A - B) P0) / (A + B)`. Not clamped: the caller keeps
    /// the references inside the muscles' rating.
    pub fn pressure_difference_for(&self, angle: T, torque: T, mean: T) -> T {
        let (a, b, c) = self.torque_coefficients(angle);
        (torque - c - (a - b) * mean) / (a + b)
    }
}

/// What [`MuscleJoint::allocate`] chose.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Allocation<T> {
    /// The gauge pressure references (Pa).
    pub pressures: MusclePair<T>,
    /// The torque they give by the affine model (N m): the demand, unless
    /// the demand is beyond the pair's authority within the limits.
    pub torque: T,
    /// The mean pressure `(p_up + p_down) / 2` used (Pa): the requested
    /// co-contraction, or the nearest one that keeps both pressures inside
    /// the limits.
    pub mean: T,
}

/// Torque-to-pressure allocation with the affine model and pressure limits.
impl<T: Real, M: AffineMuscle<T>, G: JointGeometry<T>> MuscleJoint<T, M, G> {
    /// Seed 003 section 1: the two pressure references for a torque demand
    /// `torque` (N m, `+q`) at `angle` and a co-contraction condition, the
    /// mean pressure `mean` (gauge Pa), within `0..max` (gauge Pa).
    ///
    /// With `p_up = m - d`, `p_down = m + d` the affine model is
    /// `Q = (A - B) m + (A + B) d + C`, so for a mean `m` the difference is
    /// `d(m) = (Q - C - (A - B) m) / (A + B)`. Both pressures inside the
    /// limits means `|d(m)| <= min(m, max - m)`, an interval of means (the
    /// constraints are linear in `m`). The requested mean is used when it
    /// lies inside; otherwise the nearest mean that does; when no mean does,
    /// the torque is beyond the pair's authority and the pressures go to
    /// the limits that give the most torque toward the demand (`p_down =
    /// max, p_up = 0` for a positive demand).
    pub fn allocate(&self, angle: T, torque: T, mean: T, max: T) -> Allocation<T> {
        allocate(self.torque_coefficients(angle), torque, mean, max)
    }
}

/// The allocation of [`MuscleJoint::allocate`] for a joint whose affine
/// torque model at the current angle is `Q = A p_down - B p_up + C`,
/// `coefficients = (A, B, C)`: the pair's nominal model, or one calibrated
/// on the joint ([`crate::estimate::torque_model`]).
pub fn allocate<T: Real>(coefficients: (T, T, T), torque: T, mean: T, max: T) -> Allocation<T> {
    let (a, b, c) = coefficients;
    let zero = T::zero();
    let two = T::lit(2.0);
    let at = |m: T| {
        let d = (torque - c - (a - b) * m) / (a + b);
        Allocation {
            pressures: MusclePair {
                up: m - d,
                down: m + d,
            },
            torque,
            mean: m,
        }
    };
    let feasible = |x: &Allocation<T>| {
        let p = x.pressures;
        p.up >= zero && p.down >= zero && p.up <= max && p.down <= max
    };
    let wanted = at(mean.clamped(zero, max));
    if feasible(&wanted) {
        return wanted;
    }
    // Each pressure is affine in m: p_up(m) = m (1 + s) - u0,
    // p_down(m) = m (1 - s) + u0 with s = (A - B)/(A + B),
    // u0 = (Q - C)/(A + B). The feasible means are where all four
    // bounds hold: intersect their half-lines.
    let s = (a - b) / (a + b);
    let u0 = (torque - c) / (a + b);
    let (mut lo, mut hi) = (zero, max);
    let mut bound = |slope: T, offset: T, lower: T, upper: T| {
        // lower <= slope m + offset <= upper
        if slope > zero {
            lo = lo.max((lower - offset) / slope);
            hi = hi.min((upper - offset) / slope);
        } else if slope < zero {
            lo = lo.max((upper - offset) / slope);
            hi = hi.min((lower - offset) / slope);
        } else if offset < lower || offset > upper {
            hi = lo - T::one();
        }
    };
    bound(T::one() + s, -u0, zero, max);
    bound(T::one() - s, u0, zero, max);
    if lo <= hi {
        let m = mean.clamped(lo, hi);
        let x = at(m);
        // round-off at the interval's ends: clamp into the limits
        return Allocation {
            pressures: MusclePair {
                up: x.pressures.up.clamped(zero, max),
                down: x.pressures.down.clamped(zero, max),
            },
            ..x
        };
    }
    let pressures = if torque >= c + (a - b) * max / two {
        MusclePair {
            up: zero,
            down: max,
        }
    } else {
        MusclePair {
            up: max,
            down: zero,
        }
    };
    Allocation {
        torque: a * pressures.down - b * pressures.up + c,
        mean: (pressures.up + pressures.down) / two,
        pressures,
    }
}

/// Everything that defines a motor joint.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MotorJointConfig<T> {
    /// Time constant `T_m` of the drive's torque (current) loop (s).
    pub time_constant: T,
    /// The drive's torque limit `tau_max` at the joint, after the gear (N m).
    pub torque_limit: T,
    /// Viscous gear friction `b` (N m s/rad).
    pub viscous_friction: T,
    /// Coulomb gear friction `tau_c` (N m).
    pub coulomb_friction: T,
    /// Velocity `v_s` over which the Coulomb friction reverses (rad/s).
    pub friction_velocity: T,
}

impl<T: Real> MotorJointConfig<T> {
    /// Checks every field.
    pub fn validated(self) -> Result<Self, Error> {
        positive("time_constant", self.time_constant)?;
        positive("torque_limit", self.torque_limit)?;
        non_negative("viscous_friction", self.viscous_friction)?;
        non_negative("coulomb_friction", self.coulomb_friction)?;
        positive("friction_velocity", self.friction_velocity)?;
        Ok(self)
    }
}

/// A validated motor joint (module docs: first-order torque lag,
/// saturation, gear friction).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MotorJoint<T> {
    config: MotorJointConfig<T>,
}

impl<T: Real> MotorJoint<T> {
    /// Validates `config`.
    pub fn new(config: MotorJointConfig<T>) -> Result<Self, Error> {
        Ok(Self {
            config: config.validated()?,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MotorJointConfig<T> {
        &self.config
    }

    /// The delivered torque's rate (N m/s) for command `command` (N m):
    /// `(sat(u) - tau_m) / T_m`. A non-finite command is not clamped away:
    /// it propagates, so the simulation shows it.
    #[inline]
    pub fn torque_rate(&self, torque: T, command: T) -> T {
        let c = &self.config;
        let limited = if command.is_finite() {
            command.clamped(-c.torque_limit, c.torque_limit)
        } else {
            command
        };
        (limited - torque) / c.time_constant
    }

    /// Torque on the joint (N m, `+q`) with the drive delivering `torque`
    /// at joint velocity `velocity`: minus the gear friction.
    #[inline]
    pub fn joint_torque(&self, torque: T, velocity: T) -> T {
        let c = &self.config;
        torque
            - c.viscous_friction * velocity
            - c.coulomb_friction * (velocity / c.friction_velocity).tanh()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::muscle::Dmsp20;
    use crate::plant::rig::PulleyGeometry;
    use proptest::prelude::*;

    type Joint = MuscleJoint<f64, Dmsp20<f64>, PulleyGeometry<f64>>;

    fn joint() -> Joint {
        MuscleJoint::new(
            MuscleJointConfig {
                muscle: Dmsp20::new(0.2).unwrap(),
                geometry: PulleyGeometry::seed000().unwrap(),
                pneumatics: Pneumatics::standard(),
                valve: ValveConfig::mpye_5_1_8_hf().unwrap(),
                hysteresis: None,
            },
            0.6,
        )
        .unwrap()
    }

    proptest! {
        /// Seed 003: the torque is affine in the pressures; the
        /// coefficients reproduce the force model wherever both muscles
        /// pull, and the closed-form dP inverts it.
        #[test]
        fn affine_torque_model_matches_the_forces(angle_deg in 5.0f64..65.0,
            p_up in 0.5e5f64..6e5, p_down in 0.5e5f64..6e5, mean in 1e5f64..4e5, torque in -8.0f64..8.0) {
            let j = joint();
            let angle = angle_deg.to_radians();
            let q = j.config().geometry.contractions(angle);
            let gauge = MusclePair { up: p_up, down: p_down };
            let f = j.static_forces_at(q, gauge);
            let (a, b, c) = j.torque_coefficients(angle);
            if f.up > 0.0 && f.down > 0.0 {
                let direct = j.torque(angle, f);
                prop_assert!((a * p_down - b * p_up + c - direct).abs() < 1e-9 * (1.0 + direct.abs()));
            }
            let dp = j.pressure_difference_for(angle, torque, mean);
            let pair = MusclePair { up: mean - dp, down: mean + dp };
            let f = j.static_forces_at(q, pair);
            if pair.up > 0.0 && pair.down > 0.0 && f.up > 0.0 && f.down > 0.0 {
                prop_assert!((j.torque(angle, f) - torque).abs() < 1e-9);
                let bisected = j.balancing_pressure_difference(angle, mean, torque, "torque").unwrap();
                prop_assert!((bisected - dp).abs() < 1e-6, "{bisected} vs {dp}");
            }
        }
    }

    #[test]
    fn motor_lags_saturates_and_loses_to_friction() {
        let m = MotorJoint::<f64>::new(MotorJointConfig {
            time_constant: 1e-3,
            torque_limit: 20.0,
            viscous_friction: 0.5,
            coulomb_friction: 0.3,
            friction_velocity: 0.01,
        })
        .unwrap();
        assert!((m.torque_rate(0.0, 10.0) - 1e4).abs() < 1e-9);
        assert!((m.torque_rate(0.0, 50.0) - 2e4).abs() < 1e-9);
        assert!((m.torque_rate(5.0, -50.0) + 2.5e4).abs() < 1e-9);
        assert!(m.torque_rate(0.0, f64::NAN).is_nan());
        assert_eq!(m.joint_torque(2.0, 0.0), 2.0);
        assert!((m.joint_torque(2.0, 1.0) - (2.0 - 0.5 - 0.3)).abs() < 1e-9);
        assert!((m.joint_torque(2.0, -1.0) - (2.0 + 0.5 + 0.3)).abs() < 1e-9);
        let bad = MotorJointConfig {
            time_constant: 0.0,
            ..*m.config()
        };
        assert_eq!(
            MotorJoint::new(bad).err(),
            Some(Error::NotPositive("time_constant"))
        );
    }

    proptest! {
        /// The allocation gives the demanded torque by the affine model
        /// with both pressures inside the limits, at the requested mean
        /// when that is possible; beyond the pair's authority it saturates
        /// toward the demand.
        #[test]
        fn allocation_meets_the_torque_inside_the_limits(angle_deg in 5.0f64..65.0, torque in -40.0f64..40.0,
            mean in 0.5e5f64..5.5e5) {
            let j = joint();
            let angle = angle_deg.to_radians();
            let max = 6e5;
            let x = j.allocate(angle, torque, mean, max);
            let (a, b, c) = j.torque_coefficients(angle);
            let p = x.pressures;
            prop_assert!(p.up >= 0.0 && p.down >= 0.0 && p.up <= max && p.down <= max, "{x:?}");
            let achieved = a * p.down - b * p.up + c;
            prop_assert!((achieved - x.torque).abs() < 1e-6, "{achieved} vs {x:?}");
            let best_up = a * max - b * 0.0 + c;
            let best_down = a * 0.0 - b * max + c;
            if torque <= best_up && torque >= best_down {
                prop_assert!((x.torque - torque).abs() < 1e-6, "{x:?} for {torque}");
                let plain = j.pressure_difference_for(angle, torque, mean);
                if mean - plain >= 0.0 && mean + plain <= max && mean + plain >= 0.0 && mean - plain <= max {
                    prop_assert!((x.mean - mean).abs() < 1e-6, "{x:?}");
                }
            } else if torque > best_up {
                prop_assert_eq!(p, MusclePair { up: 0.0, down: max });
            } else {
                prop_assert_eq!(p, MusclePair { up: max, down: 0.0 });
            }
        }
    }
}
