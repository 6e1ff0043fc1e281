//! Seed 002's elbow (Caldwell et al. 1995, "Elbow Control"): five braided
//! muscles in parallel acting as a biceps, switched by PWM on/off valves
//! with a 25 ms period, the position read as a voltage. A nonlinear
//! continuous [`Plant`] ([`Elbow`]) and a per-sample PWM simulator
//! ([`PwmElbowSim`]) that a 25 ms controller drives with a duty cycle.
//!
//! # What the paper fixes
//!
//! * 5 muscles connected in parallel to the lower section of the elbow,
//!   working as a biceps; elbow flexion through 120 deg.
//! * Piezoelectric on/off valves, PWM under computer control: "the duty
//!   cycle is defined as a ratio of time intervals ti/tp, where tp is the
//!   valve pulse period (25ms) and ti denotes the time interval when the
//!   muscle is connected to the pressurized air supply". Read here as a 3/2
//!   valve: connected to the supply for `0 <= t < ti` of each period and to
//!   the exhaust (atmosphere) for the rest, one valve for the muscle bank.
//! * Supply 200 kPa (all records), raised to 300 kPa in Fig. 11; a 0.325 kg
//!   load added and removed in Fig. 12. Both are run-time scenario inputs
//!   here ([`PwmElbowSim::set_supply_gauge`], [`PwmElbowSim::set_load`]).
//! * The position sensor reads volts; "accuracies of 1 deg (0.045 volts)"
//!   gives the sensor gain, 0.045 V/deg. Fig. 4 (duty cycle against sensor
//!   reading) spans about 0.5-2.5 V, i.e. about 44 deg.
//!
//! # What we chose (engineering estimates, tuned to Fig. 4's range)
//!
//! * **Antagonist: gravity.** The paper names no triceps or spring and says
//!   "gravity effects are taken into account". The upper arm hangs
//!   vertically; `angle` is the flexion from the hanging forearm (rad, 0 =
//!   full extension), so gravity pulls back with `g (m_f l_f + m_L l_L) sin`.
//!   With the valve exhausting the arm rests at 0.
//! * **Lever: constant moment arm** `r = 25 mm` (pulley form, as the seed 000
//!   rig in [`crate::plant::rig::PulleyGeometry`]): muscle length
//!   `L = L_ext - r angle`, torque `n r F`. At full extension the muscles are
//!   stretched to `L_ext = 124.5 mm` (interweave angle 35 deg); they stop
//!   pulling at the neutral 87.8 mm, i.e. at 84 deg of flexion.
//! * **Forearm:** 2.5 kg with its centre of mass 0.24 m from the elbow
//!   (an aluminium forearm carrying the wrist unit and its muscles; 0.6 kg m),
//!   0.17 kg m^2 about the elbow; the load is a point mass 0.35 m out (the
//!   hand). Viscous friction 1.5 N m s/rad. Chosen, with `r` and `L_ext`,
//!   so that 200 kPa at duty 1 lifts the arm about 47 deg (2.6 V).
//! * **Stops** at 0 and 120 deg: one-sided spring-dampers, 500 N m/rad and
//!   10 N m s/rad.
//! * **Valve:** the ISO 6358 orifice of [`crate::plant::pneumatics`], fully open
//!   to one side (gap fill, docs/model.md: "seed 002's PWM on/off valve is the same orifice
//!   fully open or closed"), `C = 7e-10 m^3/(s Pa)` (about 25 l/min ANR at
//!   6 bar, a small piezo valve), `b = 0.3`. `C` is chosen so that after a
//!   small duty step at mid range the reading reaches 63 % of its change in
//!   0.65-0.8 s, near the slow pole of Table 3's model (0.96 per 25 ms, a
//!   0.61 s time constant).
//! * **Air:** one chamber for the five muscles (their small differences,
//!   which the paper mentions, are ignored), 8 cm^3 of tubing, polytropic
//!   1.2, supply air at 293 K ([`Pneumatics::standard`] otherwise).
//! * **Muscle temperature (Fig. 4's warm and cold muscle).** The air in the
//!   muscles is at `muscle_temperature`, the rubber wall's (the paper: "the
//!   difference in these plots may be due to temperature variations caused by
//!   air flow friction along the rubber wall"); the supply air stays at the
//!   line's `pneumatics.temperature`. Two laws carry it: the ISO 6358 mass
//!   flow scales with the *upstream* temperature as `sqrt(T0 / T1)` (Sanville,
//!   *A new method of specifying the flow capacity of pneumatic fluid power
//!   valves*; ISO 6358), so filling is set by the supply air and exhausting
//!   by the warm air; and the ideal-gas law `p V = m R T` at the chamber
//!   temperature turns the net mass flow into pressure, the polytropic
//!   balance of [`crate::plant::pneumatics`] (Richer & Hurmuzlu, *A high
//!   performance pneumatic force actuator system*, 2000) at `T_m`:
//!   `p' = k (R T_m m' - p V') / V`. Over a steady PWM cycle the mass that
//!   enters leaves again, `duty m_in(p) = (1 - duty) m_out(p, T_m)` for a small
//!   ripple; a warmer muscle exhausts less mass at the same pressure, so it
//!   holds a higher mean pressure and the arm higher at the same duty
//!   (+20 K, seed002-fig4's warm muscle: `sqrt(313/293) = 1.033`, a 3.3 %
//!   weaker exhaust). A cold muscle is at the supply temperature, the
//!   default; the rubber's own temperature-dependent stiffness is not
//!   modelled (eq. 10's efficiency factor lumps the rubber in).
//! * **Muscles:** [`CaldwellMuscle::seed002`], no passive rubber elasticity
//!   (eq. 10's efficiency factor lumps it in).
//! * **Sensor:** `volts = 0.5 + 0.045 V/deg * angle`, so duty 0 reads 0.5 V,
//!   read through a first-order RC anti-aliasing filter of 25 ms (cut-off
//!   6.4 Hz, -10 dB at the 20 Hz Nyquist frequency). The paper's identified
//!   model covers "valve, muscle, sensor, and anti-aliasing filter" and finds
//!   a delay of 3 periods; without the filter the simulated elbow answers a
//!   duty within one period, and a design on eq. (11)'s structure (delay 3)
//!   fitted to it limit-cycles on it at high frequency (docs/identification-and-design.md).
//!   The time constant is an engineering estimate; the sensor noise is added
//!   after the filter (the converter's).
//!
//! # The resulting static map (Fig. 4's analogue)
//!
//! Mean reading (V) after 10 s at each duty cycle, from rest (the
//! `elbow::tests` compute it):
//!
//! | duty               | 0    | 0.1  | 0.2  | 0.3  | 0.4  | 0.5  | 0.6  | 0.7  | 0.8  | 0.9  | 1.0  |
//! |--------------------|------|------|------|------|------|------|------|------|------|------|------|
//! | 200 kPa            | 0.50 | 0.60 | 0.91 | 1.39 | 1.86 | 2.21 | 2.42 | 2.53 | 2.59 | 2.61 | 2.62 |
//! | 300 kPa            | 0.50 | 0.67 | 1.16 | 1.78 | 2.30 | 2.63 | 2.81 | 2.91 | 2.96 | 2.97 | 2.98 |
//! | 200 kPa + 0.325 kg | 0.50 | 0.58 | 0.85 | 1.28 | 1.72 | 2.05 | 2.25 | 2.37 | 2.42 | 2.45 | 2.45 |
//!
//! An S-shaped curve: short pulses barely fill the muscles against the
//! exhaust, and near full duty the mean pressure approaches the supply.
//! Its steepest local slope is about 5 V per unit duty (duty 0.3-0.4).
//!
//! State `[angle (rad), velocity (rad/s), pressure (absolute Pa)]`; input:
//! `true` while the valve connects the muscles to the supply.

use crate::error::{finite, in_range, non_negative, positive, Error};
use crate::plant::caldwell::CaldwellMuscle;
use crate::plant::muscle::MuscleModel;
use crate::plant::pneumatics::{Iso6358, Pneumatics};
use crate::presets::seed002::PWM_PERIOD;
use crate::real::Real;
use crate::sim::integrate::{rk4_step, Plant};
use crate::sim::noise::WhiteNoise;
use nalgebra::SVector;

/// Elbow state: angle (rad), velocity (rad/s), muscle pressure (absolute Pa).
pub type ElbowState<T> = SVector<T, 3>;
/// Default RK4 step inside a pulse period (s).
pub const PWM_SUBSTEP: f64 = 0.5e-3;

/// Everything that defines the elbow. Defaults and their sources: the
/// module documentation.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ElbowConfig<T> {
    /// The muscle model, the same for every muscle.
    pub muscle: CaldwellMuscle<T>,
    /// Muscles in parallel (seed 002: 5).
    pub muscle_count: u32,
    /// Moment arm of the muscle bank about the elbow (m).
    pub moment_arm: T,
    /// Muscle length at full extension, angle 0 (m).
    pub extended_muscle_length: T,
    /// Forearm mass (kg), without the load.
    pub forearm_mass: T,
    /// Distance from the elbow to the forearm's centre of mass (m).
    pub forearm_cog: T,
    /// Forearm inertia about the elbow (kg m^2), without the load.
    pub forearm_inertia: T,
    /// Load mass (kg), a point mass.
    pub load_mass: T,
    /// Distance from the elbow to the load (m).
    pub load_distance: T,
    /// Gravitational acceleration (m/s^2).
    pub gravity: T,
    /// Viscous friction at the elbow (N m s/rad).
    pub friction: T,
    /// Full-extension stop (rad).
    pub extension_stop: T,
    /// Full-flexion stop (rad).
    pub flexion_stop: T,
    /// Stop stiffness (N m/rad).
    pub stop_stiffness: T,
    /// Stop damping (N m s/rad).
    pub stop_damping: T,
    /// The on/off valve's orifice, fully open to supply or to exhaust.
    pub valve: Iso6358<T>,
    /// Air, supply (absolute) and atmosphere, tubing volume; its
    /// `temperature` is the supply air's (K).
    pub pneumatics: Pneumatics<T>,
    /// Temperature of the air in the muscles (K): the rubber wall's, warmer
    /// than the supply after continuous operation (Fig. 4).
    pub muscle_temperature: T,
    /// Sensor reading at angle 0 (V).
    pub sensor_offset: T,
    /// Sensor gain (V/rad).
    pub sensor_gain: T,
    /// Time constant of the sensor's first-order anti-aliasing filter (s;
    /// 0: none).
    pub sensor_filter: T,
}

impl<T: Real> ElbowConfig<T> {
    /// Checks every field.
    pub fn validated(self) -> Result<Self, Error> {
        if self.muscle_count == 0 {
            return Err(Error::NotPositive("muscle_count"));
        }
        positive("moment_arm", self.moment_arm)?;
        positive("extended_muscle_length", self.extended_muscle_length)?;
        positive("forearm_mass", self.forearm_mass)?;
        non_negative("forearm_cog", self.forearm_cog)?;
        positive("forearm_inertia", self.forearm_inertia)?;
        if self.forearm_inertia < self.forearm_mass * self.forearm_cog * self.forearm_cog {
            // Steiner: the inertia about the elbow is at least m d^2.
            return Err(Error::Inconsistent("forearm_inertia"));
        }
        non_negative("load_mass", self.load_mass)?;
        non_negative("load_distance", self.load_distance)?;
        non_negative("gravity", self.gravity)?;
        non_negative("friction", self.friction)?;
        let turn = T::two_pi();
        in_range("extension_stop", self.extension_stop, -turn, turn)?;
        in_range("flexion_stop", self.flexion_stop, -turn, turn)?;
        if self.extension_stop >= self.flexion_stop {
            return Err(Error::Inconsistent("extension_stop"));
        }
        positive("stop_stiffness", self.stop_stiffness)?;
        non_negative("stop_damping", self.stop_damping)?;
        self.pneumatics.validated()?;
        positive("muscle_temperature", self.muscle_temperature)?;
        finite("sensor_offset", self.sensor_offset)?;
        positive("sensor_gain", self.sensor_gain)?;
        non_negative("sensor_filter", self.sensor_filter)?;
        Ok(self)
    }
}

/// A validated elbow: a continuous [`Plant`] with three states, driven by
/// the valve position (`true`: supply, `false`: exhaust).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Elbow<T> {
    config: ElbowConfig<T>,
    /// The pneumatics with the muscles' air temperature, for the pressure
    /// rate of the air in the muscles.
    chamber_air: Pneumatics<T>,
    count: T,
    inertia: T,
    gravity_moment: T,
}

impl<T: Real> Elbow<T> {
    /// Validates `config`.
    pub fn new(config: ElbowConfig<T>) -> Result<Self, Error> {
        let c = config.validated()?;
        Ok(Self {
            count: T::lit(c.muscle_count as f64),
            inertia: c.forearm_inertia + c.load_mass * c.load_distance * c.load_distance,
            gravity_moment: c.gravity
                * (c.forearm_mass * c.forearm_cog + c.load_mass * c.load_distance),
            chamber_air: Pneumatics {
                temperature: c.muscle_temperature,
                ..c.pneumatics
            },
            config: c,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ElbowConfig<T> {
        &self.config
    }

    /// The same elbow at another supply pressure (Pa gauge).
    pub fn with_supply_gauge(&self, supply_gauge: T) -> Result<Self, Error> {
        positive("supply_gauge", supply_gauge)?;
        let mut c = self.config;
        c.pneumatics.supply = c.pneumatics.atmosphere + supply_gauge;
        Self::new(c)
    }

    /// The same elbow with another load (kg).
    pub fn with_load(&self, load_mass: T) -> Result<Self, Error> {
        let mut c = self.config;
        c.load_mass = non_negative("load_mass", load_mass)?;
        Self::new(c)
    }

    /// The same elbow with the muscles' air at `muscle_temperature` (K).
    pub fn with_muscle_temperature(&self, muscle_temperature: T) -> Result<Self, Error> {
        let mut c = self.config;
        c.muscle_temperature = positive("muscle_temperature", muscle_temperature)?;
        Self::new(c)
    }

    /// Supply pressure (Pa gauge).
    pub fn supply_gauge(&self) -> T {
        self.config.pneumatics.supply - self.config.pneumatics.atmosphere
    }

    /// Inertia about the elbow with the load (kg m^2).
    pub fn inertia(&self) -> T {
        self.inertia
    }

    /// Muscle length (m) at `angle` (rad): `L_ext - r angle`.
    pub fn muscle_length(&self, angle: T) -> T {
        self.config.extended_muscle_length - self.config.moment_arm * angle
    }

    /// Muscle contraction at `angle`, `(L0 - L) / L0` (negative: stretched).
    pub fn contraction(&self, angle: T) -> T {
        let l0 = self.config.muscle.rest_length();
        (l0 - self.muscle_length(angle)) / l0
    }

    /// Gravity torque against flexion (N m): `g (m_f l_f + m_L l_L) sin(angle)`.
    pub fn gravity_torque(&self, angle: T) -> T {
        self.gravity_moment * angle.sin()
    }

    /// Flexing torque of the muscle bank (N m) at gauge pressure
    /// `pressure` (Pa) and `angle` (rad): `n r F`.
    pub fn muscle_torque(&self, pressure: T, angle: T) -> T {
        self.count
            * self.config.moment_arm
            * self.config.muscle.force(pressure, self.contraction(angle))
    }

    /// Stop torque along flexion (N m).
    pub fn stop_torque(&self, angle: T, velocity: T) -> T {
        let c = &self.config;
        if angle < c.extension_stop {
            (c.stop_stiffness * (c.extension_stop - angle) - c.stop_damping * velocity)
                .max(T::zero())
        } else if angle > c.flexion_stop {
            -(c.stop_stiffness * (angle - c.flexion_stop) + c.stop_damping * velocity)
                .max(T::zero())
        } else {
            T::zero()
        }
    }

    /// Total air volume (m^3) at `angle`: the muscles plus tubing.
    pub fn air_volume(&self, angle: T) -> T {
        self.count * self.config.muscle.volume(self.contraction(angle))
            + self.config.pneumatics.dead_volume
    }

    /// Sensor reading (V) at `angle` (rad).
    pub fn sensor_volts(&self, angle: T) -> T {
        self.config.sensor_offset + self.config.sensor_gain * angle
    }

    /// The angle (rad) a sensor reading (V) stands for.
    pub fn angle_from_volts(&self, volts: T) -> T {
        (volts - self.config.sensor_offset) / self.config.sensor_gain
    }

    /// Where the arm rests with the muscles at gauge pressure `pressure`
    /// (Pa): the angle between the stops where muscle torque balances
    /// gravity (bisection), or a stop if the balance lies beyond it.
    pub fn equilibrium_angle(&self, pressure: T) -> Result<T, Error> {
        let p = finite("pressure", pressure)?;
        let (lo0, hi0) = (self.config.extension_stop, self.config.flexion_stop);
        let excess = |a: T| self.muscle_torque(p, a) - self.gravity_torque(a);
        if excess(lo0) <= T::zero() {
            return Ok(lo0);
        }
        if excess(hi0) >= T::zero() {
            return Ok(hi0);
        }
        let (mut lo, mut hi) = (lo0, hi0);
        for _ in 0..60 {
            let mid = (lo + hi) * T::lit(0.5);
            if excess(mid) > T::zero() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok((lo + hi) * T::lit(0.5))
    }

    /// At rest at full extension with the muscles exhausted.
    pub fn rest_state(&self) -> ElbowState<T> {
        ElbowState::new(
            self.config.extension_stop,
            T::zero(),
            self.config.pneumatics.atmosphere,
        )
    }

    /// Net mass flow into the muscles (kg/s) at absolute pressure `p` with
    /// the valve to supply (`true`) or exhaust (`false`), each at its
    /// upstream temperature (ISO 6358): the supply air's filling, the
    /// muscles' exhausting. A backflow (`p` above the supply) leaves at the
    /// muscles' temperature.
    pub fn valve_flow(&self, p: T, to_supply: bool) -> T {
        let c = &self.config;
        let pn = &c.pneumatics;
        if to_supply && pn.supply >= p {
            c.valve.mass_flow(pn.supply, p, pn.temperature, T::one())
        } else if to_supply {
            -c.valve
                .mass_flow(p, pn.supply, c.muscle_temperature, T::one())
        } else {
            -c.valve
                .mass_flow(p, pn.atmosphere, c.muscle_temperature, T::one())
        }
    }
}

impl<T: Real> Plant<T> for Elbow<T> {
    type State = SVector<T, 3>;
    type Input = bool;

    /// `I angle'' = n r F(p - p_atm, q(angle)) - g (m_f l_f + m_L l_L) sin(angle)
    /// - b angle' + tau_stops`; the pressure by the polytropic balance
    /// `p' = k (R T_m m' - p V') / V` with `V = n V_muscle(q) + V_dead` and
    /// `T_m` the muscles' air temperature.
    fn derivatives(&self, x: &ElbowState<T>, to_supply: &bool) -> ElbowState<T> {
        let (angle, velocity, p) = (x.x, x.y, x.z);
        let c = &self.config;
        let pn = &c.pneumatics;
        let accel = (self.muscle_torque(p - pn.atmosphere, angle)
            - self.gravity_torque(angle)
            - c.friction * velocity
            + self.stop_torque(angle, velocity))
            / self.inertia;
        let q = self.contraction(angle);
        let q_rate = c.moment_arm * velocity / c.muscle.rest_length();
        let volume = self.air_volume(angle);
        let volume_rate = self.count * c.muscle.volume_slope(q) * q_rate;
        let mdot = self.valve_flow(p, *to_supply);
        ElbowState::new(
            velocity,
            accel,
            self.chamber_air.pressure_rate(p, volume, volume_rate, mdot),
        )
    }
}

/// Seed 002's elbow sampled every valve period: [`PwmElbowSim::step`] takes
/// the duty cycle for the next 25 ms, switches the valve to supply for
/// `ti = duty * 25 ms` and to exhaust for the rest (the RK4 step holding the
/// switching instant is split there, so `ti` is exact), and returns the
/// sensor reading at the end of the period, when the controller reads it
/// (seed 002's loop: read, compute the duty cycle, update, redesign),
/// through the sensor's anti-aliasing filter.
#[derive(Copy, Clone, Debug)]
pub struct PwmElbowSim<T> {
    elbow: Elbow<T>,
    state: ElbowState<T>,
    /// The anti-aliasing filter's output, the noise-free reading (V).
    filtered: T,
    period: T,
    substep: T,
    substeps: usize,
    noise: WhiteNoise<T>,
}

impl<T: Real> PwmElbowSim<T> {
    /// A simulator with the 25 ms period, RK4 steps of about `substep`
    /// seconds (the period is split into a whole number of equal steps,
    /// 1..=10 000), at rest ([`Elbow::rest_state`]), noise-free.
    pub fn new(elbow: Elbow<T>, substep: T) -> Result<Self, Error> {
        let period = T::lit(PWM_PERIOD);
        positive("substep", substep)?;
        let n = (period / substep).round().as_f64();
        if !(1.0..=10_000.0).contains(&n) {
            return Err(Error::OutOfRange("substep"));
        }
        let substeps = n as usize;
        let state = elbow.rest_state();
        Ok(Self {
            filtered: elbow.sensor_volts(state.x),
            state,
            elbow,
            period,
            substep: period / T::lit(n),
            substeps,
            noise: WhiteNoise::off(),
        })
    }

    /// Adds white Gaussian noise of `std` volts to the readings.
    pub fn with_sensor_noise(mut self, std: T, seed: u64) -> Result<Self, Error> {
        self.noise = WhiteNoise::new(std, seed).map_err(|e| e.renamed("sensor_noise"))?;
        Ok(self)
    }

    /// The plant.
    pub fn elbow(&self) -> &Elbow<T> {
        &self.elbow
    }

    /// Swaps the plant (e.g. another supply or load) without touching the
    /// state.
    pub fn set_elbow(&mut self, elbow: Elbow<T>) {
        self.elbow = elbow;
    }

    /// Changes the supply pressure (Pa gauge) from the next period on
    /// (seed 002 Fig. 11: 200 -> 300 kPa).
    pub fn set_supply_gauge(&mut self, supply_gauge: T) -> Result<(), Error> {
        self.elbow = self.elbow.with_supply_gauge(supply_gauge)?;
        Ok(())
    }

    /// Changes the load (kg) from the next period on (seed 002 Fig. 12:
    /// adding and removing 0.325 kg).
    pub fn set_load(&mut self, load_mass: T) -> Result<(), Error> {
        self.elbow = self.elbow.with_load(load_mass)?;
        Ok(())
    }

    /// The state.
    pub fn state(&self) -> &ElbowState<T> {
        &self.state
    }

    /// Sets the state (must be finite, pressure positive); the filter
    /// starts settled at its reading.
    pub fn set_state(&mut self, state: ElbowState<T>) -> Result<(), Error> {
        finite("angle", state.x)?;
        finite("velocity", state.y)?;
        positive("pressure", state.z)?;
        self.state = state;
        self.filtered = self.elbow.sensor_volts(state.x);
        Ok(())
    }

    /// Back to rest; the noise sequence restarts.
    pub fn reset(&mut self) {
        self.state = self.elbow.rest_state();
        self.filtered = self.elbow.sensor_volts(self.state.x);
        self.noise.reset();
    }

    /// The RK4 step actually used (s).
    pub fn substep(&self) -> T {
        self.substep
    }

    /// Noise-free sensor reading (V): the anti-aliasing filter's output.
    pub fn true_volts(&self) -> T {
        self.filtered
    }

    /// Runs one 25 ms period at `duty` (clamped to 0..1; non-finite counts
    /// as 0, the exhausting safe state) and returns the sensor reading at
    /// its end (V).
    pub fn step(&mut self, duty: T) -> T {
        let duty = if duty.is_finite() {
            duty.clamped(T::zero(), T::one())
        } else {
            T::zero()
        };
        let t_on = duty * self.period;
        let h = self.substep;
        // the RC filter, exact for its input held over each substep
        let tau = self.elbow.config().sensor_filter;
        let decay = if tau > T::zero() {
            (-h / tau).exp()
        } else {
            T::zero()
        };
        let mut x = self.state;
        for k in 0..self.substeps {
            let t0 = T::lit(k as f64) * h;
            let t1 = t0 + h;
            if duty >= T::one() || t_on >= t1 {
                x = rk4_step(&self.elbow, &x, &true, h);
            } else if t_on <= t0 {
                x = rk4_step(&self.elbow, &x, &false, h);
            } else {
                x = rk4_step(&self.elbow, &x, &true, t_on - t0);
                x = rk4_step(&self.elbow, &x, &false, t1 - t_on);
            }
            let volts = self.elbow.sensor_volts(x.x);
            self.filtered = volts + decay * (self.filtered - volts);
        }
        self.state = x;
        self.true_volts() + self.noise.sample()
    }

    /// A point of the static duty-to-reading map (Fig. 4): runs
    /// `settle_periods` at `duty`, then `average_periods` more and returns
    /// the mean noise-free reading over those (V); the state is left where
    /// it ends.
    pub fn settle(&mut self, duty: T, settle_periods: usize, average_periods: usize) -> T {
        for _ in 0..settle_periods {
            self.step(duty);
        }
        let mut sum = T::zero();
        for _ in 0..average_periods {
            self.step(duty);
            sum += self.true_volts();
        }
        if average_periods == 0 {
            self.true_volts()
        } else {
            sum / T::lit(average_periods as f64)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::seed002::SEED002_TEST_LOAD;

    const SETTLE: usize = 400; // 10 s
    const AVERAGE: usize = 40; // 1 s

    fn map(supply: f64, load: f64, duties: &[f64]) -> Vec<f64> {
        let mut sim = PwmElbowSim::<f64>::seed002(supply, load).unwrap();
        duties
            .iter()
            .map(|&d| {
                sim.reset();
                sim.settle(d, SETTLE, AVERAGE)
            })
            .collect()
    }

    fn duties() -> Vec<f64> {
        (0..=10).map(|i| i as f64 * 0.1).collect()
    }

    #[test]
    fn static_map_is_monotone_in_the_fig_4_range() {
        let d = duties();
        let v = map(2e5, 0.0, &d);
        eprintln!("duty -> volts at 200 kPa, no load:");
        for (a, b) in d.iter().zip(&v) {
            eprintln!("  {a:.1} -> {b:.3} V");
        }
        assert!((v[0] - 0.5).abs() < 1e-3, "duty 0 rests at 0.5 V: {}", v[0]);
        for w in v.windows(2) {
            assert!(w[1] > w[0] + 0.005, "not increasing: {v:?}");
        }
        let top = *v.last().unwrap();
        assert!((2.3..=2.8).contains(&top), "duty 1: {top} V");
        assert!(v.iter().all(|x| (0.45..=2.8).contains(x)));
    }

    #[test]
    fn full_duty_rests_at_the_supply_equilibrium() {
        let mut sim = PwmElbowSim::<f64>::seed002(2e5, 0.0).unwrap();
        let v = sim.settle(1.0, SETTLE, AVERAGE);
        let eq = sim.elbow().equilibrium_angle(2e5).unwrap();
        assert!((sim.elbow().angle_from_volts(v) - eq).abs() < 1e-4);
        assert!((sim.state()[2] - sim.elbow().config().pneumatics.supply).abs() < 1.0);
        assert!((eq.to_degrees() - 47.0).abs() < 1.0, "{}", eq.to_degrees());
    }

    #[test]
    fn more_supply_pressure_deflects_more() {
        let d = [0.2, 0.5, 0.8, 1.0];
        let low = map(2e5, 0.0, &d);
        let high = map(3e5, 0.0, &d);
        eprintln!("200 kPa {low:?}\n300 kPa {high:?}");
        for (l, h) in low.iter().zip(&high) {
            assert!(h > &(l + 0.05), "{l} vs {h}");
        }
    }

    #[test]
    fn the_load_lowers_the_arm() {
        let d = [0.3, 0.6, 1.0];
        let free = map(2e5, 0.0, &d);
        let loaded = map(2e5, SEED002_TEST_LOAD, &d);
        eprintln!("no load {free:?}\n0.325 kg {loaded:?}");
        for (f, l) in free.iter().zip(&loaded) {
            assert!(l < &(f - 0.02), "{f} vs {l}");
        }
    }

    #[test]
    fn a_warm_muscle_holds_the_arm_higher() {
        // Fig. 4: a weaker exhaust of the warmer air raises the mean
        // pressure at every duty; at the supply temperature nothing changes.
        let cold = Elbow::<f64>::seed002(2e5, 0.0).unwrap();
        let same = cold
            .with_muscle_temperature(cold.config().pneumatics.temperature)
            .unwrap();
        assert_eq!(same, cold);
        let warm = cold
            .with_muscle_temperature(cold.config().pneumatics.temperature + 20.0)
            .unwrap();
        for duty in [0.2, 0.4, 0.6] {
            let mut a = PwmElbowSim::new(cold, PWM_SUBSTEP).unwrap();
            let mut b = PwmElbowSim::new(warm, PWM_SUBSTEP).unwrap();
            let (vc, vw) = (
                a.settle(duty, SETTLE, AVERAGE),
                b.settle(duty, SETTLE, AVERAGE),
            );
            assert!(vw > vc + 0.005, "duty {duty}: cold {vc} warm {vw}");
            assert!(b.state()[2] > a.state()[2]);
        }
        assert_eq!(
            cold.with_muscle_temperature(0.0).err(),
            Some(Error::NotPositive("muscle_temperature"))
        );
    }

    #[test]
    fn the_reading_lags_the_angle_through_the_filter() {
        // First order: after a duty step the filtered reading trails the
        // angle's; at rest it equals it (unit static gain).
        let mut sim = PwmElbowSim::<f64>::seed002(2e5, 0.0).unwrap();
        sim.settle(0.3, SETTLE, 1);
        let rest = sim.elbow().sensor_volts(sim.state()[0]);
        assert!((sim.true_volts() - rest).abs() < 2e-3);
        for _ in 0..20 {
            sim.step(0.6);
            let angle_volts = sim.elbow().sensor_volts(sim.state()[0]);
            assert!(
                sim.true_volts() < angle_volts,
                "{} vs {angle_volts}",
                sim.true_volts()
            );
        }
        let mut c = *sim.elbow().config();
        c.sensor_filter = 0.0;
        let mut raw = PwmElbowSim::new(Elbow::new(c).unwrap(), PWM_SUBSTEP).unwrap();
        raw.step(0.5);
        assert_eq!(raw.true_volts(), raw.elbow().sensor_volts(raw.state()[0]));
        c.sensor_filter = -1.0;
        assert_eq!(Elbow::new(c).err(), Some(Error::Negative("sensor_filter")));
    }

    #[test]
    fn switching_instant_is_exact() {
        // Against a brute-force run with 100x finer steps and the switch
        // on that grid (duty 0.37 -> ti = 9.25 ms, on the fine grid).
        let elbow = Elbow::<f64>::seed002(2e5, 0.0).unwrap();
        let mut sim = PwmElbowSim::new(elbow, 0.5e-3).unwrap();
        let mut fine = elbow.rest_state();
        let h = 0.5e-5;
        for period in 0..40 {
            sim.step(0.37);
            for k in 0..5000 {
                let open = (k as f64) * h < 0.37 * PWM_PERIOD - 1e-12;
                fine = rk4_step(&elbow, &fine, &open, h);
            }
            let s = sim.state();
            assert!((s[0] - fine[0]).abs() < 1e-7, "period {period}");
            assert!(
                (s[2] - fine[2]).abs() < 1e-2,
                "period {period}: {} vs {}",
                s[2],
                fine[2]
            );
        }
        // The pressure actually rose.
        assert!(sim.state()[2] > 1.5e5);
    }

    #[test]
    fn scenario_inputs_change_the_plant_not_the_state() {
        let mut sim = PwmElbowSim::<f64>::seed002(2e5, 0.0).unwrap();
        let v200 = sim.settle(0.6, SETTLE, AVERAGE);
        let before = *sim.state();
        sim.set_supply_gauge(3e5).unwrap();
        assert_eq!(*sim.state(), before);
        let v300 = sim.settle(0.6, SETTLE, AVERAGE);
        assert!(v300 > v200 + 0.05);
        sim.set_load(SEED002_TEST_LOAD).unwrap();
        let loaded = sim.settle(0.6, SETTLE, AVERAGE);
        assert!(loaded < v300);
        assert_eq!(
            sim.set_supply_gauge(-1.0),
            Err(Error::NotPositive("supply_gauge"))
        );
        assert_eq!(sim.set_load(-1.0), Err(Error::Negative("load_mass")));
        sim.reset();
        assert_eq!(sim.true_volts(), 0.5);
        // Bad duties are the exhausting safe state.
        let mut a = sim;
        let mut b = sim;
        a.step(f64::NAN);
        b.step(0.0);
        assert_eq!(a.state(), b.state());
        a.step(3.0);
        b.step(1.0);
        assert_eq!(a.state(), b.state());
    }

    #[test]
    fn plant_derivatives_make_sense() {
        let e = Elbow::<f64>::seed002(2e5, 0.0).unwrap();
        let rest = e.rest_state();
        let d = e.derivatives(&rest, &false);
        assert_eq!(d, ElbowState::zeros());
        let d = e.derivatives(&rest, &true);
        assert!(d[2] > 0.0);
        // Muscles stop pulling at the neutral length (84 deg of flexion).
        assert_eq!(e.muscle_torque(2e5, 90f64.to_radians()), 0.0);
        assert!(e.muscle_torque(2e5, 60f64.to_radians()) > 0.0);
        // Flexing shortens the stretched muscles toward their neutral
        // angle, so their volume grows: at atmospheric pressure (no exhaust
        // flow) flexion lowers the pressure and extension raises it.
        assert!(e.air_volume(0.8) > e.air_volume(0.2));
        let atm = e.config().pneumatics.atmosphere;
        assert!(e.derivatives(&ElbowState::new(0.5, 1.0, atm), &false)[2] < 0.0);
        assert!(e.derivatives(&ElbowState::new(0.5, -1.0, atm), &false)[2] > 0.0);
    }

    #[test]
    fn f32_runs_and_tracks_f64() {
        let mut a = PwmElbowSim::<f64>::seed002(2e5, 0.0).unwrap();
        let mut b = PwmElbowSim::<f32>::seed002(2e5, 0.0).unwrap();
        for k in 0..400 {
            let duty = if (k / 80) % 2 == 0 { 0.7 } else { 0.3 };
            let va = a.step(duty);
            let vb = b.step(duty as f32) as f64;
            assert!(vb.is_finite());
            assert!((va - vb).abs() < 0.01, "k={k}: {va} vs {vb}");
        }
    }

    #[test]
    fn sensor_noise_is_seeded() {
        let mut a = PwmElbowSim::<f64>::seed002(2e5, 0.0)
            .unwrap()
            .with_sensor_noise(0.003, 4)
            .unwrap();
        let mut b = a;
        let ra: Vec<f64> = (0..50).map(|_| a.step(0.5)).collect();
        let rb: Vec<f64> = (0..50).map(|_| b.step(0.5)).collect();
        assert_eq!(ra, rb);
        assert!(ra.iter().any(|&v| (v - 0.5).abs() > 1e-4));
    }

    #[test]
    fn bad_configurations_are_named() {
        assert_eq!(
            ElbowConfig::<f64>::seed002(0.0, 0.0).err(),
            Some(Error::NotPositive("supply_gauge"))
        );
        assert_eq!(
            ElbowConfig::<f64>::seed002(2e5, -0.1).err(),
            Some(Error::Negative("load_mass"))
        );
        let mut c = ElbowConfig::<f64>::seed002(2e5, 0.0).unwrap();
        c.muscle_count = 0;
        assert_eq!(
            Elbow::new(c).err(),
            Some(Error::NotPositive("muscle_count"))
        );
        let mut c = ElbowConfig::<f64>::seed002(2e5, 0.0).unwrap();
        c.forearm_inertia = 0.1;
        assert_eq!(
            Elbow::new(c).err(),
            Some(Error::Inconsistent("forearm_inertia"))
        );
        let mut c = ElbowConfig::<f32>::seed002(2e5, 0.0).unwrap();
        c.flexion_stop = -1.0;
        assert_eq!(
            Elbow::new(c).err(),
            Some(Error::Inconsistent("extension_stop"))
        );
        let e = Elbow::<f64>::seed002(2e5, 0.0).unwrap();
        assert_eq!(
            PwmElbowSim::new(e, 1.0).err(),
            Some(Error::OutOfRange("substep"))
        );
        assert_eq!(
            PwmElbowSim::new(e, 0.0).err(),
            Some(Error::NotPositive("substep"))
        );
    }
}
