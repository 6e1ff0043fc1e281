//! Seed 001: Richardson, Brown, Bhakta & Levesley, *Impedance control for
//! a pneumatic robot-based around pole-placement joint space controllers*:
//! the identified eq. (1) model of joint 3, its ARX structure, and the
//! cylinder-driven joint whose linearised response identifies as eq. (1)
//! (plant/joint001.rs gives the reasons for each chosen number).

use crate::error::Error;
use crate::estimate::identify::{ArxModel, ArxStructure};
use crate::plant::arx::{ArxNoise, ArxPlant};
use crate::plant::joint001::{
    Compensation, CylinderGeometry, Joint001, Joint001Config, Joint001Sampled,
};
use crate::real::Real;

/// Seed 001 default measurement noise (rad): 2 mrad (0.11 deg) on the joint
/// potentiometer. Engineering estimate; the paper only says the
/// potentiometers are "susceptible to noise".
pub const SEED001_MEASUREMENT_NOISE: f64 = 0.002;

/// Seed 001 gives no sample time; a gap fill chooses one: 10 ms.
pub const SEED001_SAMPLE_TIME: f64 = 0.010;

/// Seed 001 eq. (1): `a1, a2` of `1 - 1.76 z^-1 + 0.76 z^-2`.
pub const SEED001_A: [f64; 2] = [-1.76, 0.76];

/// Seed 001 eq. (1): `b0` of `0.0845 z^-2` (rad per V).
pub const SEED001_B: [f64; 1] = [0.0845];

/// Seed 001's plant type: 3 parameters.
pub type Seed001Arx<T> = ArxPlant<T, 3>;

impl<T: Real> ArxPlant<T, 3> {
    /// Seed 001 eq. (1): `y = 0.0845 z^-2 / (1 - 1.76 z^-1 + 0.76 z^-2) u`,
    /// `y` joint 3's angle (rad), `u` the control signal `U_des` (V, before
    /// the linearising element), no offset, `Ts = 10 ms` (chosen: the paper
    /// gives none). `A` has a root at 1: a constant input makes the joint
    /// move at `0.0845 / 0.24 = 0.352` rad per sample per volt (35 rad/s/V
    /// at 10 ms). Starts at rest at 0 rad. No input limits.
    pub fn seed001(noise: ArxNoise<T>) -> Result<Self, Error> {
        let model = ArxModel::from_coefficients(
            ArxStructure::SEED001,
            &SEED001_A.map(T::lit),
            &SEED001_B.map(T::lit),
            T::zero(),
        )?;
        Self::new(model, T::lit(SEED001_SAMPLE_TIME), noise)
    }
}

impl<T: Real> CylinderGeometry<T> {
    /// `d = 0.30 m`, `r = 0.10 m`, 115 deg (engineering estimates, see the
    /// module documentation).
    pub fn seed001() -> Self {
        Self {
            base_distance: T::lit(0.30),
            rod_distance: T::lit(0.10),
            base_angle: T::lit(115f64.to_radians()),
        }
    }
}

impl<T: Real> Joint001Config<T> {
    /// The joint matched to eq. (1) at 10 ms (module documentation):
    /// `I = 0.05 kg m^2`, damping and force gain derived from eq. (1),
    /// +-1 V, `G_r = 0.5 N m`, stops at +-0.6 rad (200 N m/rad, 2 N m s/rad).
    pub fn seed001() -> Result<Self, Error> {
        let geometry = CylinderGeometry::seed001();
        let ts = T::lit(SEED001_SAMPLE_TIME);
        // 1 - 1.76 z^-1 + 0.76 z^-2 = (1 - z^-1)(1 - p z^-1) with p = a2.
        let [_, pole] = SEED001_A.map(T::lit);
        let [b0] = SEED001_B.map(T::lit);
        let tau = -ts / pole.ln();
        let velocity_gain = b0 / ((T::one() - pole) * ts);
        let inertia = T::lit(0.05);
        let damping = inertia / tau;
        Self {
            force_gain: velocity_gain * damping / geometry.rod_distance,
            geometry,
            voltage_limit: T::one(),
            inertia,
            damping,
            residual_gravity: T::lit(0.5),
            lower_stop: T::lit(-0.6),
            upper_stop: T::lit(0.6),
            stop_stiffness: T::lit(200.0),
            stop_damping: T::lit(2.0),
        }
        .validated()
    }
}

impl<T: Real> Joint001<T> {
    /// [`Joint001Config::seed001`].
    pub fn seed001() -> Result<Self, Error> {
        Self::new(Joint001Config::seed001()?)
    }
}

impl<T: Real> Joint001Sampled<T> {
    /// Seed 001's joint at `Ts = 10 ms`, 10 RK4 steps per sample.
    pub fn seed001(compensation: Compensation) -> Result<Self, Error> {
        Self::new(
            Joint001::seed001()?,
            T::lit(SEED001_SAMPLE_TIME),
            10,
            compensation,
        )
    }
}

impl ArxStructure {
    /// Seed 001 eq. (1): `na = 2`, `nb = 1`, `delay = 2`, no offset.
    pub const SEED001: Self = Self {
        na: 2,
        nb: 1,
        delay: 2,
        offset: false,
    };
}
