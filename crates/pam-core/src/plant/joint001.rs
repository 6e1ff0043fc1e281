//! Seed 001's joint 3 (Richardson et al. 2005, section 3, Fig. 3-5): a link
//! turned by a pneumatic cylinder whose line of action meets the link at
//! an angle `C3` that changes with the joint angle, and the linearising
//! compensation `U_act = U_des / sin(C3)` (Fig. 5) that makes the joint
//! look linear to the controller.
//!
//! # What the paper fixes
//!
//! * "The force exerted on link 3 to rotate it depends not only upon the
//!   actuator force output but also upon the joint angle ... The
//!   non-linearity manifests itself as an apparent increase in gain for
//!   negative angles." The torque is `F r sin(C3)`.
//! * Fig. 5: the PID output `U_des` is divided by `sin(C3)` before it
//!   reaches the valves; with it the plant from `U_des` to `theta3` was
//!   identified as eq. (1), `y = 0.0845 z^-2 / (1 - 1.76 z^-1 + 0.76 z^-2) u`
//!   (rad, V). "The valves are pressure proportional" and approximate "a
//!   zero-order response": the cylinder force follows the voltage without
//!   dynamics of its own.
//! * Counterbalance weights reduce gravity, but "it is impossible to
//!   completely compensate for gravity effects".
//!
//! # What we chose
//!
//! * **Sample time 10 ms** (gap fill, docs/model.md: the paper gives none).
//! * **Geometry** (Fig. 3 has no dimensions; engineering estimates): the
//!   cylinder is pinned to link 2 at `d = 0.30 m` from joint 3 and to link 3
//!   at `r = 0.10 m`; the angle at the joint between the two pins is
//!   `beta = 115 deg + theta`. By the triangle of the pivot and the two pins,
//!   `|AB|^2 = d^2 + r^2 - 2 d r cos(beta)` and
//!   `sin(C3) = d sin(beta) / |AB|`: 0.77 at 0, 0.90 at -0.3 rad, 0.59 at
//!   +0.3 rad (`C3` reaches 90 deg at `beta = acos(r/d)`, theta = -0.78 rad,
//!   beyond the -0.6 rad stop),
//!   so negative angles have the larger gain, as the paper saw.
//! * **Valve and cylinder:** `F = K_F u_act`, `u_act` saturated at +-1 V
//!   (Fig. 4's control-signal axis); no valve dynamics.
//! * **Link:** a damped inertia,
//!   `I theta'' = K_F u_act r sin(C3) - c theta' - G_r cos(theta) + tau_stops`,
//!   `I = 0.05 kg m^2` (a 0.3 m, 1.5 kg link), residual (uncompensated)
//!   gravity `G_r = 0.5 N m` (estimate), stops at +-0.6 rad.
//! * **Matching eq. (1).** With the linearising element, the link from
//!   `U_des` is `K_v / (s (tau s + 1))`, `tau = I / c`, `K_v = K_F r / c`
//!   (gravity has no stiffness at 0). Eq. (1) factors as
//!   `(1 - z^-1)(1 - 0.76 z^-1)`: an integrator and a pole at 0.76, so
//!   `tau = -Ts / ln 0.76 = 36.4 ms`, and a step of `u` moves the joint by
//!   `0.0845 / 0.24 = 0.352` rad per sample per volt, `K_v = 35.2 rad/s/V`.
//!   Hence `c = I / tau = 1.372 N m s/rad` and `K_F = K_v c / r = 483 N/V`
//!   (about a 32 mm bore at 6 bar for 1 V). The delay of 2 samples is the
//!   zero-order hold plus one sample of transport delay (computation and
//!   valve) in [`Joint001Sampled`]. The sampled model is then
//!   `z^-2 (0.0442 + 0.0403 z^-1) / ((1 - z^-1)(1 - 0.76 z^-1))`: the same
//!   poles and gain as eq. (1), whose single `z^-2` tap the hold splits
//!   over two samples (about half a sample of extra lag).
//!
//! The cylinder's geometry and force law are [`CylinderDrive`]'s, shared
//! with the arm's cylinder joints ([`crate::plant::cylinder`]).
//!
//! Joint state `[theta (rad), omega (rad/s)]`; the continuous plant's input
//! is the valve voltage `u_act` (V).

use crate::error::{finite, in_range, non_negative, positive, Error};
use crate::plant::cylinder::CylinderDrive;
use crate::real::Real;
use crate::sim::integrate::{rk4_step, Plant};
use crate::sim::noise::WhiteNoise;
use nalgebra::SVector;

/// Joint 3 state: angle (rad), angular velocity (rad/s).
pub type Joint001State<T> = SVector<T, 2>;

/// Everything that defines joint 3.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Joint001Config<T> {
    /// The cylinder: pins, `K_F` (N/V) and the valve command's saturation
    /// (V).
    pub cylinder: CylinderDrive<T>,
    /// Link inertia about joint 3 (kg m^2).
    pub inertia: T,
    /// Viscous damping (N m s/rad).
    pub damping: T,
    /// Residual gravity torque at `theta = 0` (N m), acting as
    /// `-G_r cos(theta)`.
    pub residual_gravity: T,
    /// Lower joint stop (rad).
    pub lower_stop: T,
    /// Upper joint stop (rad).
    pub upper_stop: T,
    /// Stop stiffness (N m/rad).
    pub stop_stiffness: T,
    /// Stop damping (N m s/rad).
    pub stop_damping: T,
}

impl<T: Real> Joint001Config<T> {
    /// Checks every field; `sin(C3)` must stay at or above
    /// [`MIN_SINE`](crate::plant::cylinder::MIN_SINE) between the stops
    /// (`OutOfRange("geometry")` otherwise).
    pub fn validated(self) -> Result<Self, Error> {
        positive("inertia", self.inertia)?;
        non_negative("damping", self.damping)?;
        finite("residual_gravity", self.residual_gravity)?;
        let turn = T::pi();
        in_range("lower_stop", self.lower_stop, -turn, turn)?;
        in_range("upper_stop", self.upper_stop, -turn, turn)?;
        if self.lower_stop >= self.upper_stop {
            return Err(Error::Inconsistent("lower_stop"));
        }
        positive("stop_stiffness", self.stop_stiffness)?;
        non_negative("stop_damping", self.stop_damping)?;
        self.cylinder.validated(self.lower_stop, self.upper_stop)?;
        Ok(self)
    }
}

/// Validated joint 3: a continuous [`Plant`] driven by the valve voltage
/// `u_act` (V).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Joint001<T> {
    config: Joint001Config<T>,
}

impl<T: Real> Joint001<T> {
    /// Validates `config`.
    pub fn new(config: Joint001Config<T>) -> Result<Self, Error> {
        Ok(Self {
            config: config.validated()?,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Joint001Config<T> {
        &self.config
    }

    /// Fig. 5's `1 / sin(C3(theta))`.
    pub fn linearising_gain(&self, angle: T) -> T {
        self.config.cylinder.linearising_gain(angle)
    }

    /// The valve voltage for a controller output `u_des` at `angle`:
    /// `u_des / sin(C3)`, saturated. A non-finite `u_des` gives 0.
    pub fn compensate(&self, angle: T, u_des: T) -> T {
        self.config.cylinder.compensate(angle, u_des)
    }

    /// Clamps a valve voltage to the limit; non-finite gives 0.
    pub fn saturate(&self, volts: T) -> T {
        self.config.cylinder.saturate(volts)
    }

    /// Torque of the cylinder (N m) at `angle` for valve voltage `u_act`:
    /// `K_F sat(u_act) r sin(C3)`.
    pub fn actuator_torque(&self, angle: T, u_act: T) -> T {
        self.config.cylinder.torque(angle, u_act)
    }

    /// Residual gravity torque (N m): `-G_r cos(theta)`.
    pub fn gravity_torque(&self, angle: T) -> T {
        -self.config.residual_gravity * angle.cos()
    }

    /// Valve voltage that holds the joint still at `angle` (V, unsaturated).
    pub fn holding_voltage(&self, angle: T) -> T {
        self.config
            .cylinder
            .voltage_for(angle, -self.gravity_torque(angle))
    }

    /// Stop torque (N m).
    pub fn stop_torque(&self, angle: T, velocity: T) -> T {
        let c = &self.config;
        if angle < c.lower_stop {
            (c.stop_stiffness * (c.lower_stop - angle) - c.stop_damping * velocity).max(T::zero())
        } else if angle > c.upper_stop {
            -(c.stop_stiffness * (angle - c.upper_stop) + c.stop_damping * velocity).max(T::zero())
        } else {
            T::zero()
        }
    }
}

impl<T: Real> Plant<T> for Joint001<T> {
    type State = SVector<T, 2>;
    type Input = T;

    /// `I theta'' = K_F sat(u_act) r sin(C3) - G_r cos(theta) - c theta' + tau_stops`.
    fn derivatives(&self, x: &Joint001State<T>, u_act: &T) -> Joint001State<T> {
        let (angle, velocity) = (x.x, x.y);
        let c = &self.config;
        let accel = (self.actuator_torque(angle, *u_act) + self.gravity_torque(angle)
            - c.damping * velocity
            + self.stop_torque(angle, velocity))
            / c.inertia;
        Joint001State::new(velocity, accel)
    }
}

/// Whether [`Joint001Sampled`] applies Fig. 5's linearising element.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Compensation {
    /// The input goes to the valves as it is ("Normal" in Fig. 4).
    Off,
    /// `U_act = U_des / sin(C3(theta))` with the measured angle ("With
    /// linearisation").
    Linearising,
}

/// Joint 3 sampled every `Ts`: [`Joint001Sampled::step`] takes the
/// controller output of sample `k`, computed from the reading `theta(k)`,
/// and returns `theta(k + 1)`. The command reaches the valves one sample
/// later (transport delay) and is held there for one sample (zero-order
/// hold), so with [`Compensation::Linearising`] the plant from `U_des`
/// has eq. (1)'s poles, gain and two-sample delay (module documentation).
#[derive(Copy, Clone, Debug)]
pub struct Joint001Sampled<T> {
    joint: Joint001<T>,
    compensation: Compensation,
    state: Joint001State<T>,
    sample_time: T,
    substep: T,
    substeps: usize,
    pending: T,
    noise: WhiteNoise<T>,
    measured: T,
}

impl<T: Real> Joint001Sampled<T> {
    /// A sampled joint at rest at 0 rad, holding it against gravity,
    /// integrated with `substeps` RK4 steps (1..=10 000) per sample.
    pub fn new(
        joint: Joint001<T>,
        sample_time: T,
        substeps: usize,
        compensation: Compensation,
    ) -> Result<Self, Error> {
        positive("sample_time", sample_time)?;
        if substeps == 0 || substeps > 10_000 {
            return Err(Error::OutOfRange("substeps"));
        }
        let mut s = Self {
            joint,
            compensation,
            state: Joint001State::zeros(),
            sample_time,
            substep: sample_time / T::lit(substeps as f64),
            substeps,
            pending: T::zero(),
            noise: WhiteNoise::off(),
            measured: T::zero(),
        };
        s.rest_at(T::zero())?;
        Ok(s)
    }

    /// Adds white Gaussian noise of `std` rad to the readings (the
    /// potentiometer).
    pub fn with_measurement_noise(mut self, std: T, seed: u64) -> Result<Self, Error> {
        self.noise = WhiteNoise::new(std, seed).map_err(|e| e.renamed("measurement_noise"))?;
        Ok(self)
    }

    /// The plant.
    pub fn joint(&self) -> &Joint001<T> {
        &self.joint
    }

    /// The compensation in use.
    pub fn compensation(&self) -> Compensation {
        self.compensation
    }

    /// The sample time (s).
    pub fn sample_time(&self) -> T {
        self.sample_time
    }

    /// The state.
    pub fn state(&self) -> &Joint001State<T> {
        &self.state
    }

    /// The reading `theta(k)` (rad).
    pub fn output(&self) -> T {
        self.measured
    }

    /// Puts the joint at rest at `angle` with the valves already holding it
    /// against gravity; the noise restarts.
    pub fn rest_at(&mut self, angle: T) -> Result<(), Error> {
        let c = self.joint.config();
        in_range("angle", angle, c.lower_stop, c.upper_stop)?;
        self.state = Joint001State::new(angle, T::zero());
        self.pending = self.joint.saturate(self.joint.holding_voltage(angle));
        self.noise.reset();
        self.measured = angle;
        Ok(())
    }

    /// The controller output that holds the joint at `angle`: the holding
    /// voltage, times `sin(C3)` with the linearising element.
    pub fn holding_input(&self, angle: T) -> T {
        let v = self.joint.holding_voltage(angle);
        match self.compensation {
            Compensation::Off => v,
            Compensation::Linearising => v / self.joint.linearising_gain(angle),
        }
    }

    /// Applies controller output `u` (V) of this sample (through the
    /// linearising element at the current reading if enabled) and returns
    /// the next reading (rad).
    pub fn step(&mut self, u: T) -> T {
        let u_act = match self.compensation {
            Compensation::Off => self.joint.saturate(u),
            Compensation::Linearising => self.joint.compensate(self.measured, u),
        };
        let applied = self.pending;
        let mut x = self.state;
        for _ in 0..self.substeps {
            x = rk4_step(&self.joint, &x, &applied, self.substep);
        }
        self.state = x;
        self.pending = u_act;
        self.measured = x.x + self.noise.sample();
        self.measured
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::identify::{identify_arx, ArxStructure};
    use crate::plant::arx::ArxNoise;
    use crate::plant::cylinder::CylinderGeometry;
    use crate::presets::seed001::Seed001Arx;

    /// Velocity per volt (rad/s/V) after 25 samples of `hold + delta`,
    /// starting at rest at `angle`.
    fn small_signal_gain(compensation: Compensation, angle: f64) -> f64 {
        let mut j = Joint001Sampled::<f64>::seed001(compensation).unwrap();
        j.rest_at(angle).unwrap();
        let u = j.holding_input(angle) + 0.005;
        let mut theta = Vec::new();
        for _ in 0..25 {
            theta.push(j.step(u));
        }
        (theta[24] - theta[14]) / (10.0 * 0.01) / 0.005
    }

    #[test]
    fn geometry_gives_more_gain_at_negative_angles() {
        let g = CylinderGeometry::<f64>::seed001();
        let s = |a: f64| g.sin_angle_of_action(a);
        assert!((s(0.0) - 0.768).abs() < 1e-3, "{}", s(0.0));
        assert!((s(-0.3) - 0.904).abs() < 1e-3, "{}", s(-0.3));
        assert!((s(0.3) - 0.593).abs() < 1e-3, "{}", s(0.3));
        for a in [-0.6, -0.2, 0.1, 0.5] {
            assert!((g.angle_of_action(a).sin() - s(a)).abs() < 1e-12);
            assert!((g.linearising_gain(a) * s(a) - 1.0).abs() < 1e-12);
        }
        // C3 = 90 deg where cos(beta) = r/d.
        let peak = (1.0f64 / 3.0).acos() - 115f64.to_radians();
        assert!((g.angle_of_action(peak) - core::f64::consts::FRAC_PI_2).abs() < 1e-9);
        // the torque is F times the perpendicular distance from the joint to the line of action
        let a = 0.25;
        let beta = 115f64.to_radians() + a;
        let pin_a = (0.30, 0.0);
        let pin_b = (0.10 * beta.cos(), 0.10 * beta.sin());
        let (dx, dy) = (pin_b.0 - pin_a.0, pin_b.1 - pin_a.1);
        let dist = (pin_a.0 * dy - pin_a.1 * dx).abs() / (dx * dx + dy * dy).sqrt();
        assert!((dist - g.moment_arm(a)).abs() < 1e-12);
    }

    #[test]
    fn derived_parameters_match_eq_1() {
        let c = Joint001Config::<f64>::seed001().unwrap();
        let tau = c.inertia / c.damping;
        assert!(((-0.01 / tau).exp() - 0.76).abs() < 1e-12);
        let kv = c.cylinder.force_gain * c.cylinder.geometry.rod_distance / c.damping;
        assert!((kv * 0.01 * 0.24 - 0.0845).abs() < 1e-12);
        assert!(
            (c.cylinder.force_gain - 483.1).abs() < 0.1,
            "{}",
            c.cylinder.force_gain
        );
        assert!((c.damping - 1.3722).abs() < 1e-3);
    }

    #[test]
    fn linearised_gain_is_flat_and_the_plain_one_is_not() {
        let angles = [-0.4, -0.2, 0.0, 0.2, 0.4];
        let lin: Vec<f64> = angles
            .iter()
            .map(|&a| small_signal_gain(Compensation::Linearising, a))
            .collect();
        let plain: Vec<f64> = angles
            .iter()
            .map(|&a| small_signal_gain(Compensation::Off, a))
            .collect();
        eprintln!("angle {angles:?}\nlinearised {lin:?}\nplain {plain:?}");
        let spread = |v: &[f64]| {
            v.iter().cloned().fold(f64::MIN, f64::max) / v.iter().cloned().fold(f64::MAX, f64::min)
        };
        // Residual gravity's small stiffness away from 0 is all that is left.
        assert!(spread(&lin) < 1.04, "{lin:?}");
        for g in &lin {
            assert!((g / 35.208 - 1.0).abs() < 0.03, "eq. (1) gain: {g}");
        }
        // "an apparent increase in gain for negative angles"
        for w in plain.windows(2) {
            assert!(w[0] > w[1], "{plain:?}");
        }
        assert!(spread(&plain) > 1.5, "{plain:?}");
        // The ratio of the two is sin(C3), to within the stiffness the plain
        // joint's holding force adds through d sin(C3) / d theta (5 % at 0.4 rad).
        for ((g, l), &a) in plain.iter().zip(&lin).zip(&angles) {
            let expect = CylinderGeometry::<f64>::seed001().sin_angle_of_action(a);
            assert!(
                (g / l / expect - 1.0).abs() < 0.07,
                "{a}: {} vs {expect}",
                g / l
            );
        }
    }

    #[test]
    fn linearised_joint_identifies_as_eq_1() {
        // Without residual gravity the linearised joint is LTI apart from the
        // one-sample-old angle in the compensation; a (2, 2, delay 2) ARX
        // fit gives eq. (1)'s denominator and gain, the gain split by the hold.
        let mut c = Joint001Config::<f64>::seed001().unwrap();
        c.residual_gravity = 0.0;
        let joint = Joint001::new(c).unwrap();
        let mut j = Joint001Sampled::new(joint, 0.01, 10, Compensation::Linearising).unwrap();
        let mut noise = WhiteNoise::<f64>::new(1.0, 21).unwrap();
        let (mut us, mut ys) = (Vec::new(), Vec::new());
        let mut level = 0.0;
        for k in 0..600 {
            if k % 3 == 0 {
                // zero-mean PRBS with a weak pull back to 0 keeps the angle small
                level = if noise.standard_normal() > 0.0 {
                    0.01
                } else {
                    -0.01
                };
            }
            let u = level - 0.2 * j.output();
            ys.push(j.output());
            us.push(u);
            j.step(u);
            assert!(j.output().abs() < 0.5);
        }
        let s = ArxStructure::new(2, 2, 2, false).unwrap();
        let fit = identify_arx::<f64, 4>(s, &us, &ys, 1.0).unwrap();
        let a = fit.model.a();
        let b = fit.model.b();
        eprintln!("a {a:?} b {b:?}");
        assert!(
            (a[0] + 1.76).abs() < 2e-3 && (a[1] - 0.76).abs() < 2e-3,
            "{a:?}"
        );
        assert!((b[0] + b[1] - 0.0845).abs() < 1e-3, "{b:?}");
        assert!(
            (b[0] - 0.0442).abs() < 1e-3 && (b[1] - 0.0403).abs() < 1e-3,
            "{b:?}"
        );
    }

    #[test]
    fn step_response_follows_eq_1() {
        let mut c = Joint001Config::<f64>::seed001().unwrap();
        c.residual_gravity = 0.0;
        let joint = Joint001::new(c).unwrap();
        let mut j = Joint001Sampled::new(joint, 0.01, 10, Compensation::Linearising).unwrap();
        let mut arx = Seed001Arx::<f64>::seed001(ArxNoise::none()).unwrap();
        let du = 0.002;
        let (mut yj, mut ya) = (0.0, 0.0);
        for k in 0..40 {
            let (pj, pa) = (yj, ya);
            yj = j.step(du);
            ya = arx.step(du);
            if k < 1 {
                assert_eq!(yj, 0.0, "moved before the two-sample delay");
            }
            // The hold lags eq. (1) by 0.0403/0.24 rad per volt (a bit more
            // as the compensation uses the angle of one sample before).
            let lag = ya - yj;
            assert!(
                lag >= -1e-9 && lag <= 0.168 * du * 1.05,
                "k={k}: {lag} ({yj} vs {ya})"
            );
            if k > 30 {
                let ratio = (yj - pj) / (ya - pa);
                assert!((ratio - 1.0).abs() < 2e-3, "k={k}: slope ratio {ratio}");
            }
        }
    }

    #[test]
    fn saturation_noise_and_bad_input() {
        let j = Joint001::<f64>::seed001().unwrap();
        assert_eq!(j.saturate(5.0), 1.0);
        assert_eq!(j.saturate(f64::NAN), 0.0);
        assert_eq!(j.compensate(0.0, f64::INFINITY), 0.0);
        assert!((j.compensate(0.3, 0.1) - 0.1 / 0.593).abs() < 1e-3);
        let mut a = Joint001Sampled::<f64>::seed001(Compensation::Off)
            .unwrap()
            .with_measurement_noise(0.002, 3)
            .unwrap();
        let mut b = a;
        let ra: Vec<f64> = (0..30).map(|_| a.step(0.0)).collect();
        let rb: Vec<f64> = (0..30).map(|_| b.step(0.0)).collect();
        assert_eq!(ra, rb);
        assert!(ra.iter().any(|v| v.abs() > 1e-4));
        // Held at rest with the holding input.
        let mut h = Joint001Sampled::<f64>::seed001(Compensation::Linearising).unwrap();
        h.rest_at(0.3).unwrap();
        let u = h.holding_input(0.3);
        for _ in 0..100 {
            h.step(u);
        }
        assert!((h.state()[0] - 0.3).abs() < 1e-3, "{}", h.state()[0]);
    }

    #[test]
    fn f32_tracks_f64() {
        let mut a = Joint001Sampled::<f64>::seed001(Compensation::Linearising).unwrap();
        let mut b = Joint001Sampled::<f32>::seed001(Compensation::Linearising).unwrap();
        for k in 0..300 {
            let r = if (k / 60) % 2 == 0 { 0.2 } else { -0.2 };
            let ua = 0.5 * (r - a.output());
            let ub = 0.5 * (r as f32 - b.output());
            let ya = a.step(ua);
            let yb = b.step(ub) as f64;
            assert!((ya - yb).abs() < 1e-3, "k={k}: {ya} vs {yb}");
        }
    }

    #[test]
    fn bad_configurations_are_named() {
        let mut c = Joint001Config::<f64>::seed001().unwrap();
        c.cylinder.geometry.base_angle = 175f64.to_radians();
        assert_eq!(Joint001::new(c).err(), Some(Error::OutOfRange("geometry")));
        let mut c = Joint001Config::<f64>::seed001().unwrap();
        c.inertia = -1.0;
        assert_eq!(Joint001::new(c).err(), Some(Error::NotPositive("inertia")));
        let mut c = Joint001Config::<f32>::seed001().unwrap();
        c.upper_stop = -0.7;
        assert_eq!(
            Joint001::new(c).err(),
            Some(Error::Inconsistent("lower_stop"))
        );
        let j = Joint001::<f64>::seed001().unwrap();
        assert_eq!(
            Joint001Sampled::new(j, 0.01, 0, Compensation::Off).err(),
            Some(Error::OutOfRange("substeps"))
        );
        let mut s = Joint001Sampled::new(j, 0.01, 10, Compensation::Off).unwrap();
        assert_eq!(s.rest_at(1.0), Err(Error::OutOfRange("angle")));
    }
}
