//! Force PID gain-scheduled over the impact angle (seed 000 section 5.2,
//! Table 1).
//!
//! Seed 000 tuned one force PID for impacts at each of four angles and
//! "linearly combines the outputs of the two PIDs delimiting the zone in
//! which the collision occurs". With the table's angles sorted,
//! `a_i < a_j` bounding the impact angle `a`, the weights are
//! `w_j = (a - a_i) / (a_j - a_i)`, `w_i = 1 - w_j`, and the output is
//! `w_i u_i + w_j u_j`; below the first or above the last angle the nearest
//! PID acts alone. The PIDs take force in newton and give the pressure
//! difference `dP` in bar, as the position PID does.

use crate::control::pid::{AntiWindup, DerivativeOn, Pid, PidConfig};
use crate::error::{finite, Error};
use crate::pipeline::finite_all;
use crate::real::Real;

/// Number of impact points in seed 000 Table 1.
pub const SCHEDULE_POINTS: usize = 4;

/// One row of the schedule: impact angle and the force PID tuned there.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SchedulePoint<T> {
    /// Impact angle from the vertical (rad).
    pub angle: T,
    /// Gains `(kp bar/N, ki bar/(N s), kd bar s/N)`.
    pub gains: (T, T, T),
}

/// Configuration of the scheduled force PID.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ForceScheduleConfig<T> {
    /// Sample time (s).
    pub ts: T,
    /// The impact points, in any order.
    pub points: [SchedulePoint<T>; SCHEDULE_POINTS],
    /// Derivative filter time constant (s).
    pub derivative_filter: T,
    /// Output limit (bar): `dP` stays in `-limit..limit`.
    pub output_limit: T,
}

/// Weights of the points for an impact at `angle` (rad): the two that
/// bound it share the weight linearly, outside the table the nearest takes
/// it all. `angles` need not be sorted; the weights sum to 1.
pub fn schedule_weights<T: Real>(angles: &[T; SCHEDULE_POINTS], angle: T) -> [T; SCHEDULE_POINTS] {
    let mut below: Option<(usize, T)> = None;
    let mut above: Option<(usize, T)> = None;
    for (i, &a) in angles.iter().enumerate() {
        if a <= angle && below.map_or(true, |(_, b)| a > b) {
            below = Some((i, a));
        }
        if a >= angle && above.map_or(true, |(_, b)| a < b) {
            above = Some((i, a));
        }
    }
    let mut w = [T::zero(); SCHEDULE_POINTS];
    let mut put = |i: usize, v: T| {
        if let Some(slot) = w.get_mut(i) {
            *slot += v;
        }
    };
    match (below, above) {
        (Some((i, a)), Some((j, b))) if b > a => {
            let wj = (angle - a) / (b - a);
            put(i, T::one() - wj);
            put(j, wj);
        }
        (Some((i, _)), _) | (None, Some((i, _))) => put(i, T::one()),
        // Only for a NaN angle: the first point.
        (None, None) => put(0, T::one()),
    }
    w
}

/// Four force PIDs blended by the impact angle.
#[derive(Copy, Clone, Debug)]
pub struct ScheduledForcePid<T> {
    pids: [Pid<T>; SCHEDULE_POINTS],
    angles: [T; SCHEDULE_POINTS],
    weights: [T; SCHEDULE_POINTS],
}

impl<T: Real> ScheduledForcePid<T> {
    /// Validates `config`; engaged at the first point until
    /// [`ScheduledForcePid::engage`].
    pub fn new(config: ForceScheduleConfig<T>) -> Result<Self, Error> {
        let limit = crate::error::positive("output_limit", config.output_limit)?;
        let mut pids = [Pid::new(PidConfig::builder(config.ts).build()?); SCHEDULE_POINTS];
        for (pid, point) in pids.iter_mut().zip(config.points.iter()) {
            finite("schedule_angle", point.angle)?;
            let (kp, ki, kd) = point.gains;
            *pid = Pid::new(
                PidConfig::builder(config.ts)
                    .gains(kp, ki, kd)
                    .derivative_filter(config.derivative_filter)
                    .derivative_on(DerivativeOn::Measurement)
                    .limits(-limit, limit)
                    .anti_windup(AntiWindup::Clamping)
                    .build()
                    .map_err(|e| {
                        e.renamed(match e.parameter() {
                            "kp" => "force_kp",
                            "ki" => "force_ki",
                            "kd" => "force_kd",
                            "derivative_filter" => "force_derivative_filter",
                            other => other,
                        })
                    })?,
            );
        }
        let angles = config.points.map(|p| p.angle);
        Ok(Self {
            pids,
            weights: schedule_weights(&angles, angles[0]),
            angles,
        })
    }

    /// Engages for an impact at `angle` (rad): fixes the blend weights and
    /// hands the PIDs that carry weight output `dp` (bar) for force
    /// reference `reference` and estimate `force` (N), so the next update
    /// with those values outputs exactly `dp` (bumpless).
    pub fn engage(&mut self, angle: T, dp: T, reference: T, force: T) -> Result<(), Error> {
        self.weights = schedule_weights(&self.angles, angle);
        for (pid, &w) in self.pids.iter_mut().zip(self.weights.iter()) {
            pid.reset();
            if w > T::zero() {
                pid.take_over(dp, reference, force)?;
            }
        }
        Ok(())
    }

    /// One sample: force reference and estimate (N) in, `dP` (bar) out.
    #[inline]
    pub fn update(&mut self, reference: T, force: T) -> T {
        // Every PID sees the same inputs and differentiates the measurement
        // (built so in `new`): the check and the error are formed once.
        let finite = finite_all([reference, force]);
        let (e, source) = (reference - force, -force);
        let mut out = T::zero();
        for (pid, &w) in self.pids.iter_mut().zip(self.weights.iter()) {
            if w > T::zero() {
                out += w * if finite {
                    pid.update_from(e, source)
                } else {
                    pid.output()
                };
            }
        }
        out
    }

    /// The blend weights in force.
    pub fn weights(&self) -> &[T; SCHEDULE_POINTS] {
        &self.weights
    }

    /// Clears every PID; the weights stay.
    pub fn reset(&mut self) {
        for pid in self.pids.iter_mut() {
            pid.reset();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::seed000::TABLE_1;
    use proptest::prelude::*;

    fn table_angles() -> [f64; 4] {
        TABLE_1.map(|(d, _)| d.to_radians())
    }

    #[test]
    fn weights_at_and_between_the_table_points() {
        let a = table_angles();
        assert_eq!(schedule_weights(&a, a[1]), [0.0, 1.0, 0.0, 0.0]);
        // 61.5 deg lies between 48.2 and 64.8: (61.5-48.2)/(64.8-48.2) to 64.8
        let w = schedule_weights(&a, 61.5f64.to_radians());
        assert!((w[0] - 13.3 / 16.6).abs() < 1e-12 && (w[1] - 3.3 / 16.6).abs() < 1e-12);
        assert_eq!(
            schedule_weights(&a, 70f64.to_radians()),
            [1.0, 0.0, 0.0, 0.0]
        );
        assert_eq!(
            schedule_weights(&a, 10f64.to_radians()),
            [0.0, 0.0, 0.0, 1.0]
        );
    }

    #[test]
    fn engage_is_bumpless() {
        let mut f = ScheduledForcePid::new(ForceScheduleConfig::<f64>::seed000()).unwrap();
        f.engage(61.5f64.to_radians(), -0.4, 12.0, 30.0).unwrap();
        assert!((f.update(12.0, 30.0) + 0.4).abs() < 1e-12);
        let mut f32s = ScheduledForcePid::new(ForceScheduleConfig::<f32>::seed000()).unwrap();
        f32s.engage(0.6, 1.2, 10.0, 10.0).unwrap();
        assert!((f32s.update(10.0, 10.0) - 1.2).abs() < 1e-6);
    }

    #[test]
    fn bad_gains_are_named() {
        let mut c = ForceScheduleConfig::<f64>::seed000();
        c.points[2].gains.0 = -1.0;
        assert_eq!(
            ScheduledForcePid::new(c).err(),
            Some(Error::Negative("force_kp"))
        );
        let mut c = ForceScheduleConfig::<f64>::seed000();
        c.points[1].angle = f64::NAN;
        assert_eq!(
            ScheduledForcePid::new(c).err(),
            Some(Error::NonFinite("schedule_angle"))
        );
    }

    proptest! {
        #[test]
        fn weights_are_a_partition_of_unity(angle in -1.0f64..2.5) {
            let w = schedule_weights(&table_angles(), angle);
            prop_assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            prop_assert!(w.iter().all(|&x| (0.0..=1.0).contains(&x)));
            prop_assert!(w.iter().filter(|&&x| x > 0.0).count() <= 2);
        }

        #[test]
        fn blended_output_is_the_weighted_sum(angle in 0.3f64..1.3, r in 0.0f64..60.0, y in 0.0f64..60.0,
                                              dp in -3.0f64..3.0, y2 in 0.0f64..60.0) {
            let c = ForceScheduleConfig::<f64>::seed000();
            let mut f = ScheduledForcePid::new(c).unwrap();
            f.engage(angle, dp, r, y).unwrap();
            prop_assert!((f.update(r, y) - dp).abs() < 1e-12);
            let w = *f.weights();
            let got = f.update(r, y2);
            let mut want = 0.0;
            for (p, wi) in c.points.iter().zip(w) {
                let mut pid = Pid::new(PidConfig::builder(0.002).gains(p.gains.0, p.gains.1, p.gains.2)
                    .derivative_filter(0.05).limits(-3.0, 3.0).build().unwrap());
                pid.take_over(dp, r, y).unwrap();
                pid.update(r, y);
                want += wi * pid.update(r, y2);
            }
            prop_assert!((got - want).abs() < 1e-12);
        }

        /// The schedule's one check of its inputs changes nothing: its
        /// output is, bit for bit, the weighted sum of lone PIDs given the
        /// same inputs, each holding on a non-finite one.
        #[test]
        fn update_is_the_weighted_sum_of_lone_pids(
            angle in 0.3f64..1.3,
            ticks in proptest::collection::vec(
                (0.0f64..60.0, prop_oneof![8 => 0.0f64..60.0, 1 => Just(f64::NAN), 1 => Just(f64::INFINITY)]),
                1..40),
        ) {
            let c = ForceScheduleConfig::<f64>::seed000();
            let mut f = ScheduledForcePid::new(c).unwrap();
            f.engage(angle, 0.5, 10.0, 10.0).unwrap();
            let w = *f.weights();
            let mut lone = c.points.map(|p| {
                let mut pid = Pid::new(PidConfig::builder(c.ts).gains(p.gains.0, p.gains.1, p.gains.2)
                    .derivative_filter(c.derivative_filter).derivative_on(DerivativeOn::Measurement)
                    .limits(-c.output_limit, c.output_limit).build().unwrap());
                pid.take_over(0.5, 10.0, 10.0).unwrap();
                pid
            });
            for (r, y) in ticks {
                let got = f.update(r, y);
                let mut want = 0.0;
                for (pid, &wi) in lone.iter_mut().zip(w.iter()) {
                    if wi > 0.0 {
                        want += wi * pid.update(r, y);
                    }
                }
                prop_assert_eq!(got.to_bits(), want.to_bits());
            }
        }
    }
}
