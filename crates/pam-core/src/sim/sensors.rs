//! Sensor models: what the controller reads of the true state. The seed
//! 000 rig's encoder (quantised to whole counts), its pressure sensors
//! (white noise) and the load cell (read as is); an arm's encoders, pressure
//! sensors and 6-axis force/torque sensors.

use crate::error::{positive, Error};
use crate::pipeline::{ArmMeasurements, Measurements, MAX_FORCE_SENSORS};
use crate::real::Real;
use crate::sim::noise::WhiteNoise;

/// A sensor model: turns noise-free readings `R` of the true state into
/// what the controller reads.
pub trait SensorModel<R> {
    /// A reading of `truth`.
    fn read(&mut self, truth: &R) -> R;
}

/// Encoder and pressure-sensor configuration.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SensorConfig<T> {
    /// Encoder resolution (pulses per turn); seed 000's FAGOR S-D90 has 180 000.
    pub encoder_pulses_per_turn: u32,
    /// Standard deviation of the pressure sensors' white noise (Pa).
    pub pressure_noise: T,
    /// Seed of the noise generator (runs are bit-reproducible).
    pub seed: u64,
}

/// Turns the true state into what the controller reads: quantised angle,
/// noisy pressures, the load cell.
#[derive(Copy, Clone, Debug)]
pub struct Sensors<T> {
    resolution: T,
    pressure_noise: WhiteNoise<T>,
}

impl<T: Real> Sensors<T> {
    /// Validates `config`.
    pub fn new(config: SensorConfig<T>) -> Result<Self, Error> {
        if config.encoder_pulses_per_turn == 0 {
            return Err(Error::NotPositive("encoder_pulses_per_turn"));
        }
        Ok(Self {
            resolution: T::two_pi() / T::lit(config.encoder_pulses_per_turn as f64),
            pressure_noise: WhiteNoise::new(config.pressure_noise, config.seed)
                .map_err(|e| e.renamed("pressure_noise"))?,
        })
    }

    /// Restarts the noise sequence.
    pub fn reset(&mut self) {
        self.pressure_noise.reset();
    }

    /// Angle resolution of the encoder (rad per count).
    pub fn resolution(&self) -> T {
        self.resolution
    }

    /// Quantises `angle` to whole encoder counts.
    pub fn quantise(&self, angle: T) -> T {
        (angle / self.resolution).round() * self.resolution
    }
}

impl<T: Real> SensorModel<Measurements<T>> for Sensors<T> {
    /// The angle quantised, the pressures with noise (upper muscle's sample
    /// first), the load cell as it is.
    fn read(&mut self, truth: &Measurements<T>) -> Measurements<T> {
        Measurements {
            angle: self.quantise(truth.angle),
            pressure_up: truth.pressure_up + self.pressure_noise.sample(),
            pressure_down: truth.pressure_down + self.pressure_noise.sample(),
            contact_force: truth.contact_force,
        }
    }
}

/// An arm's encoders, pressure sensors and force/torque sensors.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ArmSensorConfig<T, const N: usize> {
    /// Encoder resolution per joint (rad per count, or m for a prismatic
    /// joint).
    pub resolution: [T; N],
    /// Standard deviation of the angle sensors' white noise before the
    /// quantisation (rad; seed 001's potentiometers), 0 for encoders.
    pub angle_noise: T,
    /// Standard deviation of the pressure sensors' white noise (Pa).
    pub pressure_noise: T,
    /// Standard deviation of the force/torque sensors' white noise, every
    /// component (N, N m).
    pub wrench_noise: T,
    /// Seed of the noise generators (runs are bit-reproducible).
    pub seed: u64,
}

impl<T: Real, const N: usize> ArmSensorConfig<T, N> {
    /// Absolute encoders of `bits` bits on every joint (seed 003: 17 bit,
    /// 2 pi / 2^17 = 4.8e-5 rad), with the given noises.
    pub fn encoders(bits: u32, pressure_noise: T, wrench_noise: T, seed: u64) -> Self {
        let counts = T::lit((1u64 << bits.min(52)) as f64);
        Self {
            resolution: [T::two_pi() / counts; N],
            angle_noise: T::zero(),
            pressure_noise,
            wrench_noise,
            seed,
        }
    }
}

/// An arm's sensor model: each angle (plus its white noise, if any)
/// quantised to whole counts of its
/// encoder, white noise on the pressures of the muscle joints and on the
/// wrenches of the sites that carry a sensor (joint by joint, up muscle
/// first; then site by site, component by component), motor joints'
/// pressures and empty sites' wrenches left at zero.
#[derive(Copy, Clone, Debug)]
pub struct ArmSensors<T, const N: usize> {
    resolution: [T; N],
    muscles: [bool; N],
    sites: [bool; MAX_FORCE_SENSORS],
    angle_noise: WhiteNoise<T>,
    pressure_noise: WhiteNoise<T>,
    wrench_noise: WhiteNoise<T>,
}

impl<T: Real, const N: usize> ArmSensors<T, N> {
    /// Validates `config` for an arm whose muscle joints are `muscles` and
    /// whose sensor sites are `sites`.
    pub fn new(
        config: ArmSensorConfig<T, N>,
        muscles: [bool; N],
        sites: [bool; MAX_FORCE_SENSORS],
    ) -> Result<Self, Error> {
        for r in &config.resolution {
            positive("encoder_resolution", *r)?;
        }
        Ok(Self {
            resolution: config.resolution,
            muscles,
            sites,
            angle_noise: WhiteNoise::new(config.angle_noise, config.seed.wrapping_add(2))
                .map_err(|e| e.renamed("angle_noise"))?,
            pressure_noise: WhiteNoise::new(config.pressure_noise, config.seed)
                .map_err(|e| e.renamed("pressure_noise"))?,
            wrench_noise: WhiteNoise::new(config.wrench_noise, config.seed.wrapping_add(1))
                .map_err(|e| e.renamed("wrench_noise"))?,
        })
    }
}

impl<T: Real, const N: usize> SensorModel<ArmMeasurements<T, N>> for ArmSensors<T, N> {
    fn read(&mut self, truth: &ArmMeasurements<T, N>) -> ArmMeasurements<T, N> {
        let mut out = *truth;
        for ((m, &res), &muscle) in out
            .joints
            .iter_mut()
            .zip(&self.resolution)
            .zip(&self.muscles)
        {
            // without angle noise nothing is drawn: the encoders' runs stay
            // bit for bit
            m.angle = ((m.angle + self.angle_noise.sample()) / res).round() * res;
            if muscle {
                m.pressure_up += self.pressure_noise.sample();
                m.pressure_down += self.pressure_noise.sample();
            }
        }
        for (w, &present) in out.wrenches.iter_mut().zip(&self.sites) {
            if present {
                for x in w.iter_mut() {
                    *x += self.wrench_noise.sample();
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoder_quantises_to_counts() {
        let s = Sensors::<f64>::new(SensorConfig::seed000()).unwrap();
        let step = core::f64::consts::TAU / 180_000.0;
        assert!((s.quantise(0.4 * step) - 0.0).abs() < 1e-15);
        assert!((s.quantise(10.6 * step) - 11.0 * step).abs() < 1e-15);
    }

    #[test]
    fn arm_sensors_quantise_every_joint_and_add_noise_where_there_are_sensors() {
        use crate::pipeline::Wrench;
        let config = ArmSensorConfig::<f64, 2>::encoders(17, 200.0, 0.1, 7);
        let step = core::f64::consts::TAU / 131_072.0;
        assert!((config.resolution[1] - step).abs() < 1e-18);
        let mut sensors = ArmSensors::new(config, [true, false], [true, false, false]).unwrap();
        let m = |a: f64| Measurements {
            angle: a,
            pressure_up: 3e5,
            pressure_down: 2e5,
            contact_force: 0.0,
        };
        let motor = Measurements {
            pressure_up: 0.0,
            pressure_down: 0.0,
            ..m(0.0)
        };
        let truth = ArmMeasurements {
            joints: [
                m(10.4 * step),
                Measurements {
                    angle: -3.6 * step,
                    ..motor
                },
            ],
            wrenches: [Wrench::from_element(1.0), Wrench::zeros(), Wrench::zeros()],
        };
        let read = sensors.read(&truth);
        assert!((read.joints[0].angle - 10.0 * step).abs() < 1e-15);
        assert!((read.joints[1].angle + 4.0 * step).abs() < 1e-15);
        assert!(
            read.joints[0].pressure_up != 3e5 && (read.joints[0].pressure_up - 3e5).abs() < 2e3
        );
        assert_eq!(
            (read.joints[1].pressure_up, read.joints[1].pressure_down),
            (0.0, 0.0)
        );
        assert!(read.wrenches[0] != truth.wrenches[0]);
        assert_eq!(read.wrenches[1], Wrench::zeros());
        let mut bad = config;
        bad.resolution[0] = 0.0;
        assert_eq!(
            ArmSensors::new(bad, [true, false], [false; 3]).err(),
            Some(Error::NotPositive("encoder_resolution"))
        );
    }
}
