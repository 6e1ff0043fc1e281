//! Seed 001's pneumatic cylinder on a linkage (Richardson, Brown, Bhakta
//! & Levesley, *Impedance control for a pneumatic robot-based around
//! pole-placement joint space controllers*, sections 2-3, Fig. 3-5): the
//! geometry of Fig. 3, the force law and its saturation, Fig. 5's
//! linearising `1 / sin(C3)`, and the double-acting cylinder with one
//! pressure-regulating valve per chamber that an arm joint carries.
//!
//! # The drive ([`CylinderDrive`])
//!
//! The torque of a cylinder force `F` about the joint is `F r sin(C3)`
//! (section 3: "the force exerted on link 3 ... depends not only upon the
//! actuator force output but also upon the joint angle"), `C3` the angle
//! between the line of action and the driven link. "The valves are
//! pressure proportional", so the force follows the control voltage:
//! `F = K_F sat(u)` (N, V), saturated at `+/- u_max`. Fig. 5 divides the
//! controller output by `sin(C3)`: `u = U_des / sin(C3)`, so that the
//! torque is `K_F r U_des`, linear in `U_des`. [`Joint001`] (seed 001's
//! joint 3 alone) is this drive with no valve dynamics.
//!
//! # The cylinder joint of an arm ([`CylinderJoint`])
//!
//! Section 2: "both valves from a single control signal ... an equilibrium
//! pressure for which one valve has pressure increased and the other valve
//! has pressure decreased": the chamber set-points are
//! `p_1* = P_e + k sat(u)`, `p_2* = P_e - k sat(u)` (gauge Pa), and each
//! chamber follows its regulator with a first-order lag,
//! `p_i' = (p_i* - p_i) / T_v`. The force is `A (p_1 - p_2)`: both chambers
//! act on the same area `A` (the rod's area is neglected; on a single-rod
//! cylinder it adds the constant force `A_rod P_e`, a bias the
//! counterbalance and the controller absorb), so with no lag the force is
//! `2 A k sat(u)`, and `A = K_F / (2 k)` makes it the drive's `K_F sat(u)`.
//!
//! In an `ArmCommand` a cylinder joint's two regulators are the valve pair:
//! `valve.up` is chamber 1's regulator voltage `V_e + u`, `valve.down`
//! chamber 2's `V_e - u`, about the null `V_e` that sets `P_e`; each
//! regulator sets `P_e + k sat(v - V_e)`. `pressure_ref` carries the two
//! set-points. The actuator state is `[p_1, p_2 (gauge Pa), 0, 0]`.
//!
//! [`Joint001`]: crate::plant::joint001::Joint001

use crate::error::{in_range, positive, Error};
use crate::pipeline::{Actuation, MusclePair};
use crate::plant::pneumatics::null_swing;
use crate::real::Real;

/// The linearising gain never exceeds `1 / MIN_SINE` (a guard against a
/// line of action through the joint).
pub const MIN_SINE: f64 = 0.2;

/// Where the cylinder's pins sit (Fig. 3).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CylinderGeometry<T> {
    /// Distance from the joint to the cylinder's pin on the link before it (m).
    pub base_distance: T,
    /// Distance from the joint to the rod's pin on the driven link (m).
    pub rod_distance: T,
    /// Angle at the joint between the two pins at `theta = 0` (rad); it
    /// grows with `theta`.
    pub base_angle: T,
}

impl<T: Real> CylinderGeometry<T> {
    /// Checks every field.
    pub fn validated(self) -> Result<Self, Error> {
        positive("base_distance", self.base_distance)?;
        positive("rod_distance", self.rod_distance)?;
        in_range("base_angle", self.base_angle, T::zero(), T::pi())?;
        Ok(self)
    }

    fn beta(&self, angle: T) -> T {
        self.base_angle + angle
    }

    /// Pin-to-pin length of the cylinder (m) at joint angle `angle` (rad).
    pub fn actuator_length(&self, angle: T) -> T {
        self.length_at(self.beta(angle).periodic_sin_cos().1)
    }

    /// The length by the law of cosines, from `cos(beta)`.
    fn length_at(&self, cos_beta: T) -> T {
        let (d, r) = (self.base_distance, self.rod_distance);
        (d * d + r * r - T::lit(2.0) * d * r * cos_beta)
            .max(T::zero())
            .sqrt()
    }

    /// `sin(C3)`, the sine of the angle between the line of action and
    /// the driven link (by the law of sines, `d sin(beta) / |AB|`; 0 if the pins
    /// coincide).
    pub fn sin_angle_of_action(&self, angle: T) -> T {
        let (sin_beta, cos_beta) = self.beta(angle).periodic_sin_cos();
        let len = self.length_at(cos_beta);
        if len > T::zero() {
            self.base_distance * sin_beta / len
        } else {
            T::zero()
        }
    }

    /// `C3` (rad, 0..pi).
    pub fn angle_of_action(&self, angle: T) -> T {
        // cos(C3) from the triangle: (r^2 + |AB|^2 - d^2) / (2 r |AB|).
        let (d, r) = (self.base_distance, self.rod_distance);
        let len = self.actuator_length(angle);
        if len <= T::zero() {
            return T::zero();
        }
        ((r * r + len * len - d * d) / (T::lit(2.0) * r * len))
            .clamped(-T::one(), T::one())
            .acos()
    }

    /// Moment arm of the cylinder force about the joint (m): `r sin(C3)`.
    pub fn moment_arm(&self, angle: T) -> T {
        self.rod_distance * self.sin_angle_of_action(angle)
    }

    /// Fig. 5's linearising element, `1 / sin(C3)`, with `sin(C3)` kept at
    /// or above [`MIN_SINE`].
    pub fn linearising_gain(&self, angle: T) -> T {
        T::one() / self.sin_angle_of_action(angle).max(T::lit(MIN_SINE))
    }
}

/// A cylinder on its linkage: the geometry, the force per volt and the
/// command's saturation.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CylinderDrive<T> {
    /// Cylinder pins.
    pub geometry: CylinderGeometry<T>,
    /// Cylinder force per control volt `K_F` (N/V).
    pub force_gain: T,
    /// Control voltage saturation `u_max` (V, symmetric).
    pub voltage_limit: T,
}

impl<T: Real> CylinderDrive<T> {
    /// Checks every field, and that `sin(C3)` stays at or above
    /// [`MIN_SINE`] over the travel `lower..upper` (rad;
    /// `OutOfRange("geometry")` otherwise).
    pub fn validated(self, lower: T, upper: T) -> Result<Self, Error> {
        let g = self.geometry.validated()?;
        positive("force_gain", self.force_gain)?;
        positive("voltage_limit", self.voltage_limit)?;
        for i in 0..=64 {
            let a = lower + (upper - lower) * T::lit(i as f64 / 64.0);
            if g.sin_angle_of_action(a) < T::lit(MIN_SINE) {
                return Err(Error::OutOfRange("geometry"));
            }
        }
        Ok(self)
    }

    /// Clamps a control voltage to the limit; non-finite gives 0.
    pub fn saturate(&self, volts: T) -> T {
        if volts.is_finite() {
            volts.clamped(-self.voltage_limit, self.voltage_limit)
        } else {
            T::zero()
        }
    }

    /// Fig. 5's `1 / sin(C3(angle))`.
    pub fn linearising_gain(&self, angle: T) -> T {
        self.geometry.linearising_gain(angle)
    }

    /// The control voltage for a controller output `u_des` at `angle`:
    /// `u_des / sin(C3)`, saturated (Fig. 5). A non-finite `u_des` gives 0.
    pub fn compensate(&self, angle: T, u_des: T) -> T {
        self.saturate(u_des * self.linearising_gain(angle))
    }

    /// Torque (N m) at `angle` for control voltage `u`:
    /// `K_F sat(u) r sin(C3)`.
    pub fn torque(&self, angle: T, u: T) -> T {
        self.force_gain * self.saturate(u) * self.geometry.moment_arm(angle)
    }

    /// The controller output `U_des` (V) per N m of torque through the
    /// linearising element: `1 / (K_F r)`, since `u = U_des / sin(C3)`
    /// gives `K_F u r sin(C3) = K_F r U_des`.
    pub fn output_per_torque(&self) -> T {
        T::one() / (self.force_gain * self.geometry.rod_distance)
    }

    /// The control voltage (V, unsaturated) whose torque at `angle` is
    /// `torque` (N m).
    pub fn voltage_for(&self, angle: T, torque: T) -> T {
        torque / (self.force_gain * self.geometry.moment_arm(angle))
    }
}

/// Everything that defines a double-acting cylinder joint (module docs).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CylinderJointConfig<T> {
    /// Geometry, `K_F` (the force per volt with no lag) and `u_max`.
    pub drive: CylinderDrive<T>,
    /// Equilibrium pressure `P_e` of both chambers at `u = 0` (gauge Pa).
    pub equilibrium_pressure: T,
    /// Set-point pressure per control volt `k` (Pa/V).
    pub pressure_gain: T,
    /// Regulator voltage `V_e` that sets `P_e` (V, inside 0..10).
    pub null_voltage: T,
    /// Time constant `T_v` of each chamber's pressure lag (s).
    pub time_constant: T,
}

/// A validated cylinder joint: torque and chamber-pressure rates.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CylinderJoint<T> {
    config: CylinderJointConfig<T>,
}

impl<T: Real> CylinderJoint<T> {
    /// Validates `config` for the travel `lower..upper` (rad): the
    /// set-points `P_e +/- k u_max` must stay at or above 0 gauge
    /// (`Inconsistent("equilibrium_pressure")`), `V_e +/- u_max` inside the
    /// regulators' 0..10 V (`OutOfRange("null_voltage")`).
    pub fn new(config: CylinderJointConfig<T>, lower: T, upper: T) -> Result<Self, Error> {
        let d = config.drive.validated(lower, upper)?;
        positive("equilibrium_pressure", config.equilibrium_pressure)?;
        positive("pressure_gain", config.pressure_gain)?;
        positive("time_constant", config.time_constant)?;
        if config.equilibrium_pressure < config.pressure_gain * d.voltage_limit {
            return Err(Error::Inconsistent("equilibrium_pressure"));
        }
        in_range(
            "null_voltage",
            d.voltage_limit,
            T::zero(),
            null_swing(config.null_voltage)?,
        )?;
        Ok(Self { config })
    }

    /// The configuration.
    pub fn config(&self) -> &CylinderJointConfig<T> {
        &self.config
    }

    /// The piston area `A = K_F / (2 k)` (m^2).
    pub fn area(&self) -> T {
        self.config.drive.force_gain / (T::lit(2.0) * self.config.pressure_gain)
    }

    /// The regulators' set-points `P_e + k sat(v - V_e)` (gauge Pa) for
    /// their voltages `volts` (V).
    pub fn set_pressures(&self, volts: MusclePair<T>) -> MusclePair<T> {
        let c = &self.config;
        let set =
            |v: T| c.equilibrium_pressure + c.pressure_gain * c.drive.saturate(v - c.null_voltage);
        MusclePair {
            up: set(volts.up),
            down: set(volts.down),
        }
    }

    /// The command of control voltage `u` (V): the regulators at
    /// `V_e +/- sat(u)` and their set-points.
    pub fn command(&self, u: T) -> Actuation<T> {
        let u = self.config.drive.saturate(u);
        let v = self.config.null_voltage;
        let valve = MusclePair {
            up: v + u,
            down: v - u,
        };
        Actuation {
            valve,
            pressure_ref: self.set_pressures(valve),
        }
    }

    /// Torque (N m) at `angle` with chamber pressures `p_1`, `p_2` (Pa):
    /// `A (p_1 - p_2) r sin(C3)`.
    pub fn torque(&self, angle: T, p_1: T, p_2: T) -> T {
        self.area() * (p_1 - p_2) * self.config.drive.geometry.moment_arm(angle)
    }

    /// The torque at `angle` and the chamber pressures' rates (Pa/s)
    /// `(p_i* - p_i) / T_v` with the regulators at `volts`.
    pub fn rates(&self, angle: T, pressures: MusclePair<T>, volts: MusclePair<T>) -> (T, [T; 2]) {
        let set = self.set_pressures(volts);
        let tv = self.config.time_constant;
        (
            self.torque(angle, pressures.up, pressures.down),
            [
                (set.up - pressures.up) / tv,
                (set.down - pressures.down) / tv,
            ],
        )
    }

    /// The control voltage `(p_1 - p_2) / (2 k)` (V) whose set-points the
    /// chambers hold.
    pub fn voltage_held(&self, pressures: MusclePair<T>) -> T {
        (pressures.up - pressures.down) / (T::lit(2.0) * self.config.pressure_gain)
    }

    /// The control voltage (V) and chamber pressures that hold `torque`
    /// (N m) at `angle` in steady state; `OutOfRange(parameter)` beyond
    /// `u_max`.
    pub fn holding(
        &self,
        angle: T,
        torque: T,
        parameter: &'static str,
    ) -> Result<(T, MusclePair<T>), Error> {
        let u = self.config.drive.voltage_for(angle, torque);
        if !u.is_finite() || u.abs() > self.config.drive.voltage_limit {
            return Err(Error::OutOfRange(parameter));
        }
        let (pe, k) = (self.config.equilibrium_pressure, self.config.pressure_gain);
        Ok((
            u,
            MusclePair {
                up: pe + k * u,
                down: pe - k * u,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::joint001::Joint001;
    use crate::presets::seed001::{seed001_arm, SEED001_REGULATORS};
    use proptest::prelude::*;

    fn joint3() -> CylinderJoint<f64> {
        let j = Joint001::<f64>::seed001().unwrap();
        let (pe, k, null, lag) = SEED001_REGULATORS;
        CylinderJoint::new(
            CylinderJointConfig {
                drive: j.config().cylinder,
                equilibrium_pressure: pe,
                pressure_gain: k,
                null_voltage: null,
                time_constant: lag,
            },
            -0.6,
            0.6,
        )
        .unwrap()
    }

    #[test]
    fn torque_is_the_pressure_difference_on_the_area_times_the_perpendicular_distance() {
        let c = joint3();
        // by hand: the pins of Fig. 3, the perpendicular from the joint to
        // the line of action, the area K_F / (2 k)
        let angle = 0.25;
        let beta = 115f64.to_radians() + angle;
        let pin_a = (0.30, 0.0);
        let pin_b = (0.10 * beta.cos(), 0.10 * beta.sin());
        let (dx, dy) = (pin_b.0 - pin_a.0, pin_b.1 - pin_a.1);
        let dist = (pin_a.0 * dy - pin_a.1 * dx).abs() / (dx * dx + dy * dy).sqrt();
        let area = c.config().drive.force_gain / (2.0 * 3.0e5);
        let want = area * (4.5e5 - 1.5e5) * dist;
        assert!((c.torque(angle, 4.5e5, 1.5e5) - want).abs() < 1e-12 * want);
        // a 32 mm bore
        let bore = (4.0 * c.area() / core::f64::consts::PI).sqrt();
        assert!((bore - 0.032).abs() < 0.001, "{bore}");
    }

    #[test]
    fn chambers_lag_toward_the_regulators_set_points() {
        let c = joint3();
        let cmd = c.command(0.4);
        assert_eq!(cmd.valve.up, 5.4);
        assert!((cmd.valve.down - 4.6).abs() < 1e-15);
        assert!((cmd.pressure_ref.up - 4.2e5).abs() < 1e-6);
        assert!((cmd.pressure_ref.down - 1.8e5).abs() < 1e-6);
        let (_, rates) = c.rates(0.0, MusclePair { up: 3e5, down: 3e5 }, cmd.valve);
        assert!((rates[0] - 1.2e5 / 0.005).abs() < 1e-3);
        assert!((rates[1] + 1.2e5 / 0.005).abs() < 1e-3);
        // beyond +/-1 V the set-points are the supply and the atmosphere
        let sat = c.command(3.0);
        assert!((sat.pressure_ref.up - 6e5).abs() < 1e-6 && sat.pressure_ref.down.abs() < 1e-6);
        assert_eq!(c.command(f64::NAN).valve, MusclePair::both(5.0));
        // holding: the voltage back from the pressures, refused beyond 1 V
        let (u, p) = c.holding(0.1, 20.0, "initial_angle").unwrap();
        assert!((c.torque(0.1, p.up, p.down) - 20.0).abs() < 1e-9);
        assert!((c.voltage_held(p) - u).abs() < 1e-15);
        assert_eq!(
            c.holding(0.1, 80.0, "initial_angle").err(),
            Some(Error::OutOfRange("initial_angle"))
        );
    }

    proptest! {
        /// With no lag (the chambers at their set-points) the cylinder joint
        /// is Joint001's `K_F sat(u) r sin(C3)`.
        #[test]
        fn zero_lag_is_joint001(angle in -0.6f64..0.6, u in -2.0f64..2.0) {
            let c = joint3();
            let j = Joint001::<f64>::seed001().unwrap();
            let set = c.command(u).pressure_ref;
            let t = c.torque(angle, set.up, set.down);
            let want = j.actuator_torque(angle, u);
            prop_assert!((t - want).abs() < 1e-12 * (1.0 + want.abs()), "{t} vs {want}");
        }
    }

    #[test]
    fn bad_configurations_are_named() {
        let good = *joint3().config();
        let with = |f: &dyn Fn(&mut CylinderJointConfig<f64>)| {
            let mut c = good;
            f(&mut c);
            CylinderJoint::new(c, -0.6, 0.6).err()
        };
        assert_eq!(
            with(&|c| c.equilibrium_pressure = 2e5),
            Some(Error::Inconsistent("equilibrium_pressure"))
        );
        assert_eq!(
            with(&|c| c.time_constant = 0.0),
            Some(Error::NotPositive("time_constant"))
        );
        assert_eq!(
            with(&|c| c.null_voltage = 9.5),
            Some(Error::OutOfRange("null_voltage"))
        );
        assert_eq!(
            with(&|c| c.drive.force_gain = f64::NAN),
            Some(Error::NonFinite("force_gain"))
        );
        assert_eq!(
            with(&|c| c.drive.geometry.base_angle = 175f64.to_radians()),
            Some(Error::OutOfRange("geometry"))
        );
    }

    #[test]
    fn the_robot_knows_its_fastest_lag_and_holds_still_at_equilibrium() {
        use crate::plant::arm::JointActuator;
        use crate::sim::integrate::Plant;
        use crate::sim::simulator::Simulated;
        let arm = seed001_arm::<f64>().unwrap();
        assert_eq!(arm.fastest_time_constant(), Some(0.005));
        let q = nalgebra::SVector::<f64, 2>::new(0.15, -1.1);
        let (x, u) = arm.equilibrium(&q, 3e5).unwrap();
        let mut cmd = arm.idle_command();
        for ((a, j), &v) in cmd.joints.iter_mut().zip(arm.joints()).zip(u.iter()) {
            let JointActuator::Cylinder(c) = j.actuator else {
                unreachable!()
            };
            *a = c.command(v);
        }
        let dx = arm.derivatives(&x, &cmd);
        // (pressure rates in Pa/s: rounding of 3e5 Pa over 5 ms)
        assert!(dx.row(1).iter().all(|d| d.abs() < 1e-9), "{dx}");
        assert!(dx.iter().all(|d| d.abs() < 1e-6), "{dx}");
        // the idle command (no force) sends both chambers to P_e
        let idle = arm.derivatives(&x, &arm.idle_command());
        for k in 0..2 {
            for row in [2, 3] {
                assert!(idle[(row, k)] * (x[(row, k)] - 3e5) < 0.0, "{idle}");
            }
        }
    }
}
