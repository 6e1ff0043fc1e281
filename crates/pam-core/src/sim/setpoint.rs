//! Set-point generator: a sequence of step targets followed through a slope
//! limit, so one block gives steps (infinite slope), ramps and sequences.
//!
//! At tick `k` (time `t_k = k Ts`) the target is the last entry whose time
//! is `<= t_k` (the initial value before the first; a time within 1 ppm of
//! a tick counts as that tick, so 0.7 s at 2 ms is tick 350 exactly in f32
//! and f64 alike), and the output moves
//! toward it by at most `slope Ts`:
//! `r_k = r_{k-1} + clamp(target(t_k) - r_{k-1}, -slope Ts, slope Ts)`,
//! with `r_{-1}` the initial value. Seed 000 Fig. 8 is one target 10 deg
//! away at a slope of 20 deg/s. Units are the caller's (the simulator uses
//! rad and rad/s).

use crate::error::{finite, non_negative, positive, Error};
use crate::real::{Finite, Real};
use crate::sim::trace::{Row, Signal};
use nalgebra::{SVector, Vector3};

/// A source of set-points, one per control tick: what a simulation feeds
/// its loop.
pub trait Reference<T> {
    /// One tick's set-point.
    type Value: Copy;
    /// The trace signals of a set-point.
    const SIGNALS: &'static [Signal];
    /// Sample time (s).
    fn ts(&self) -> T;
    /// The next tick's set-point.
    fn next_value(&mut self) -> Self::Value;
    /// Writes `value` into a trace row.
    fn record(value: &Self::Value, row: &mut Row<'_, T>);
}

impl<T: Real, const N: usize> Reference<T> for Setpoint<T, N> {
    type Value = T;
    const SIGNALS: &'static [Signal] = &[Signal::scalar("setpoint")];
    fn ts(&self) -> T {
        self.ts
    }
    fn next_value(&mut self) -> T {
        Setpoint::next_value(self)
    }
    fn record(value: &T, row: &mut Row<'_, T>) {
        row.push(*value);
    }
}

/// A slope-limited sequence of up to `N` step targets.
#[derive(Copy, Clone, Debug)]
pub struct Setpoint<T, const N: usize> {
    initial: T,
    ts: T,
    /// Tick at which each target takes effect.
    switch_ticks: [u64; N],
    targets: [T; N],
    last_time: T,
    /// Targets set (`u32`, like `next`: with the two 64-bit ticks the
    /// hybrid loop still fits the firmware's fixed storage).
    len: u32,
    /// `slope * ts` (infinite without a slope limit), formed once: the most
    /// the output moves in a tick.
    max_move: T,
    // state
    value: T,
    tick: u64,
    /// Index of the next target to take effect.
    next: u32,
    /// Its switch tick (`u64::MAX` when there is none), so that a tick
    /// asks one comparison.
    next_switch: u64,
    /// The target in effect.
    target: T,
}

impl<T: Real, const N: usize> Setpoint<T, N> {
    /// A constant set-point `initial`, sampled every `ts` seconds, with no
    /// slope limit until [`Setpoint::with_slope`].
    pub fn new(initial: T, ts: T) -> Result<Self, Error> {
        Ok(Self {
            initial: finite("initial", initial)?,
            ts: positive("ts", ts)?,
            switch_ticks: [0; N],
            targets: [T::zero(); N],
            last_time: T::zero(),
            len: 0,
            max_move: T::lit(f64::INFINITY),
            value: initial,
            tick: 0,
            next: 0,
            next_switch: u64::MAX,
            target: initial,
        })
    }

    /// Limits the slope (units per second, > 0; infinity means pure steps).
    pub fn with_slope(mut self, slope: T) -> Result<Self, Error> {
        if slope.is_nan() {
            return Err(Error::NonFinite("slope"));
        }
        if slope <= T::zero() {
            return Err(Error::NotPositive("slope"));
        }
        self.max_move = slope * self.ts;
        Ok(self)
    }

    /// Every value the set-point can take: the initial value and each
    /// target (the slope limit only moves between them).
    pub fn values(&self) -> impl Iterator<Item = T> + '_ {
        core::iter::once(self.initial).chain(self.targets.iter().take(self.len as usize).copied())
    }

    /// Appends a target taking effect at `time` (s). Times must not decrease.
    pub fn then_at(mut self, time: T, target: T) -> Result<Self, Error> {
        non_negative("time", time)?;
        finite("target", target)?;
        if self.len > 0 && time < self.last_time {
            return Err(Error::Inconsistent("time"));
        }
        let ticks = time / self.ts;
        let nearest = ticks.round();
        let tick = if (ticks - nearest).abs() <= T::lit(1e-6) * nearest.max(T::one()) {
            nearest
        } else {
            ticks.ceil()
        };
        match (
            self.switch_ticks.get_mut(self.len as usize),
            self.targets.get_mut(self.len as usize),
        ) {
            (Some(k), Some(v)) => {
                // Saturating float-to-int cast: absurdly late targets never fire.
                *k = tick.as_f64() as u64;
                *v = target;
                self.last_time = time;
                self.len += 1;
                self.next_switch = self.switch_tick(self.next);
                Ok(self)
            }
            _ => Err(Error::CapacityExceeded("targets")),
        }
    }

    /// The next sample.
    pub fn next_value(&mut self) -> T {
        while self.next_switch <= self.tick {
            self.target = self
                .targets
                .get(self.next as usize)
                .copied()
                .unwrap_or(self.initial);
            self.next += 1;
            self.next_switch = self.switch_tick(self.next);
        }
        self.value += (self.target - self.value).clamped(-self.max_move, self.max_move);
        self.tick += 1;
        self.value
    }

    /// The switch tick of target `i`, `u64::MAX` past the last.
    fn switch_tick(&self, i: u32) -> u64 {
        match self.switch_ticks.get(i as usize) {
            Some(&k) if i < self.len => k,
            _ => u64::MAX,
        }
    }

    /// Back to the initial value at time zero.
    pub fn reset(&mut self) {
        self.value = self.initial;
        self.tick = 0;
        self.next = 0;
        self.next_switch = self.switch_tick(0);
        self.target = self.initial;
    }

    /// The sample time (s).
    pub fn ts(&self) -> T {
        self.ts
    }
}

/// One tick's joint-space reference for an arm: where each joint should
/// be, and how fast it should be moving and accelerating there (what a
/// model-based feed-forward needs).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct JointTarget<T, const N: usize> {
    /// Positions (rad, or m for a prismatic joint).
    pub position: SVector<T, N>,
    /// Velocities (rad/s).
    pub velocity: SVector<T, N>,
    /// Accelerations (rad/s^2).
    pub acceleration: SVector<T, N>,
}

impl<T: Real, const N: usize> Finite for JointTarget<T, N> {
    fn all_finite(&self) -> bool {
        self.position.all_finite() && self.velocity.all_finite() && self.acceleration.all_finite()
    }
}

/// A joint-space trajectory of up to `K` moves from a start pose: each move
/// starts at its time and takes its duration to reach its target along a
/// minimum-jerk profile (Flash & Hogan, *The coordination of arm movements*,
/// J. Neurosci. 1985: `s(u) = 10 u^3 - 15 u^4 + 6 u^5`, `u = (t - t0)/D`),
/// so position, velocity and acceleration are continuous and start and end
/// at rest. A move of zero duration is a step (velocity and acceleration
/// zero). Between and after moves the pose holds.
#[derive(Copy, Clone, Debug)]
pub struct JointTrajectory<T, const N: usize, const K: usize> {
    start: SVector<T, N>,
    ts: T,
    times: [T; K],
    durations: [T; K],
    targets: [SVector<T, N>; K],
    len: usize,
    tick: u64,
}

impl<T: Real, const N: usize, const K: usize> JointTrajectory<T, N, K> {
    /// Holds `start` (sampled every `ts` seconds) until a move is added.
    pub fn new(start: SVector<T, N>, ts: T) -> Result<Self, Error> {
        if !start.all_finite() {
            return Err(Error::NonFinite("start"));
        }
        Ok(Self {
            start,
            ts: positive("ts", ts)?,
            times: [T::zero(); K],
            durations: [T::zero(); K],
            targets: [start; K],
            len: 0,
            tick: 0,
        })
    }

    /// Adds a move to `target` starting at `time` (s) and taking `duration`
    /// (s, 0 for a step); moves must not overlap.
    pub fn then_move(mut self, time: T, duration: T, target: SVector<T, N>) -> Result<Self, Error> {
        non_negative("time", time)?;
        non_negative("duration", duration)?;
        if !target.all_finite() {
            return Err(Error::NonFinite("target"));
        }
        if let Some(i) = self.len.checked_sub(1) {
            let end = self.times.get(i).copied().unwrap_or(T::zero())
                + self.durations.get(i).copied().unwrap_or(T::zero());
            if time < end {
                return Err(Error::Inconsistent("time"));
            }
        }
        let slot = self.len;
        match (
            self.times.get_mut(slot),
            self.durations.get_mut(slot),
            self.targets.get_mut(slot),
        ) {
            (Some(t), Some(d), Some(x)) => {
                *t = time;
                *d = duration;
                *x = target;
            }
            _ => return Err(Error::CapacityExceeded("moves")),
        }
        self.len += 1;
        Ok(self)
    }

    /// The reference at time `t` (s).
    pub fn at(&self, t: T) -> JointTarget<T, N> {
        let mut from = self.start;
        let rest = SVector::<T, N>::zeros();
        let hold = |p: SVector<T, N>| JointTarget {
            position: p,
            velocity: rest,
            acceleration: rest,
        };
        let moves = self
            .times
            .iter()
            .zip(&self.durations)
            .zip(&self.targets)
            .take(self.len);
        for ((&t0, &d), &to) in moves {
            if t < t0 {
                return hold(from);
            }
            if t < t0 + d {
                let u = (t - t0) / d;
                let (u2, u3) = (u * u, u * u * u);
                let lit = T::lit;
                let s = u3 * (lit(10.0) - u * lit(15.0) + u2 * lit(6.0));
                let ds = u2 * (lit(30.0) - u * lit(60.0) + u2 * lit(30.0)) / d;
                let dds = u * (lit(60.0) - u * lit(180.0) + u2 * lit(120.0)) / (d * d);
                let delta = to - from;
                return JointTarget {
                    position: from + delta * s,
                    velocity: delta * ds,
                    acceleration: delta * dds,
                };
            }
            from = to;
        }
        hold(from)
    }

    /// Back to time zero.
    pub fn reset(&mut self) {
        self.tick = 0;
    }
}

impl<T: Real, const N: usize, const K: usize> Reference<T> for JointTrajectory<T, N, K> {
    type Value = JointTarget<T, N>;
    const SIGNALS: &'static [Signal] = &[
        Signal::per_joint("setpoint", N),
        Signal::per_joint("setpoint_velocity", N),
    ];
    fn ts(&self) -> T {
        self.ts
    }
    fn next_value(&mut self) -> JointTarget<T, N> {
        let t = T::lit(self.tick as f64) * self.ts;
        self.tick += 1;
        self.at(t)
    }
    fn record(value: &JointTarget<T, N>, row: &mut Row<'_, T>) {
        row.extend(value.position.iter().copied());
        row.extend(value.velocity.iter().copied());
    }
}

/// A value a [`Sampled`] reference holds, one per tick.
pub trait Sample<T>: Copy + Finite {
    /// The trace signals of one value.
    const SIGNALS: &'static [Signal];
    /// What holds after the last sample: the same place, at rest.
    fn at_rest(&self) -> Self;
    /// Writes the value into a trace row.
    fn record(&self, row: &mut Row<'_, T>);
}

/// A reference sampled beforehand, one value per tick, over a caller-owned
/// slice (e.g. joint references from inverse kinematics of a task-space
/// path, or the task-space path itself). After the last sample its value
/// holds at rest ([`Sample::at_rest`]).
#[derive(Copy, Clone, Debug)]
pub struct Sampled<'a, T, V> {
    samples: &'a [V],
    rest: V,
    ts: T,
    tick: usize,
}

/// A joint-space reference sampled beforehand, one [`JointTarget`] a tick.
pub type SampledTrajectory<'a, T, const N: usize> = Sampled<'a, T, JointTarget<T, N>>;

impl<'a, T: Real, V: Sample<T>> Sampled<'a, T, V> {
    /// The samples `samples`, one every `ts` seconds; at least one, all
    /// finite.
    pub fn new(samples: &'a [V], ts: T) -> Result<Self, Error> {
        let last = samples.last().ok_or(Error::BufferLength("samples"))?;
        if !samples.iter().all(Finite::all_finite) {
            return Err(Error::NonFinite("samples"));
        }
        Ok(Self {
            samples,
            rest: last.at_rest(),
            ts: positive("ts", ts)?,
            tick: 0,
        })
    }

    /// The reference at tick `k`.
    pub fn at_tick(&self, k: usize) -> V {
        self.samples.get(k).copied().unwrap_or(self.rest)
    }

    /// Back to the first sample.
    pub fn reset(&mut self) {
        self.tick = 0;
    }
}

impl<T: Real, V: Sample<T>> Reference<T> for Sampled<'_, T, V> {
    type Value = V;
    const SIGNALS: &'static [Signal] = V::SIGNALS;
    fn ts(&self) -> T {
        self.ts
    }
    fn next_value(&mut self) -> V {
        let value = self.at_tick(self.tick);
        self.tick = self.tick.saturating_add(1);
        value
    }
    fn record(value: &V, row: &mut Row<'_, T>) {
        value.record(row);
    }
}

impl<T: Real, const N: usize> Sample<T> for JointTarget<T, N> {
    const SIGNALS: &'static [Signal] = JointTrajectory::<T, N, 1>::SIGNALS;
    fn at_rest(&self) -> Self {
        Self {
            position: self.position,
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        }
    }
    fn record(&self, row: &mut Row<'_, T>) {
        JointTrajectory::<T, N, 1>::record(self, row);
    }
}

/// A planned tool position (base frame, m): seed 001's Fig. 10 input.
impl<T: Real> Sample<T> for Vector3<T> {
    const SIGNALS: &'static [Signal] = &[Signal::vector("planned_position", 3)];
    fn at_rest(&self) -> Self {
        *self
    }
    fn record(&self, row: &mut Row<'_, T>) {
        row.extend(self.iter().copied());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_then_hold() {
        let mut s: Setpoint<f64, 4> = Setpoint::new(30.0, 0.01)
            .unwrap()
            .with_slope(20.0)
            .unwrap()
            .then_at(0.1, 40.0)
            .unwrap();
        let v: Vec<f64> = (0..200).map(|_| s.next_value()).collect();
        assert_eq!(v[9], 30.0);
        assert!((v[10] - 30.2).abs() < 1e-12);
        assert!((v[59] - 40.0).abs() < 1e-9);
        assert_eq!(v[199], 40.0);
        s.reset();
        assert_eq!(s.next_value(), 30.0);
    }

    #[test]
    fn pure_steps_and_sequence_f32() {
        let mut s: Setpoint<f32, 2> = Setpoint::new(0.0, 0.5)
            .unwrap()
            .then_at(1.0, 2.0)
            .unwrap()
            .then_at(1.5, -1.0)
            .unwrap();
        let v: Vec<f32> = (0..5).map(|_| s.next_value()).collect();
        assert_eq!(v, vec![0.0, 0.0, 2.0, -1.0, -1.0]);
    }

    #[test]
    fn switch_times_land_on_their_tick_in_f32_and_f64() {
        for time in [0.7, 1.3, 2.2, 0.1] {
            let k = (time / 0.002f64).round() as usize;
            let mut a: Setpoint<f64, 1> = Setpoint::new(0.0, 0.002)
                .unwrap()
                .then_at(time, 1.0)
                .unwrap();
            let mut b: Setpoint<f32, 1> = Setpoint::new(0.0, 0.002)
                .unwrap()
                .then_at(time as f32, 1.0)
                .unwrap();
            let va: Vec<f64> = (0..=k).map(|_| a.next_value()).collect();
            let vb: Vec<f32> = (0..=k).map(|_| b.next_value()).collect();
            assert_eq!((va[k - 1], va[k]), (0.0, 1.0), "f64 at {time}");
            assert_eq!((vb[k - 1], vb[k]), (0.0, 1.0), "f32 at {time}");
        }
    }

    proptest::proptest! {
        /// The generator against the module docs' definition, written
        /// plainly: the target at tick `k` is the last whose switch tick is
        /// `<= k`, the initial value before the first. Targets share ticks,
        /// start at 0 and some are appended after the generator has run.
        #[test]
        fn follows_its_definition(
            steps in proptest::collection::vec((0u32..40, -5.0f64..5.0), 0..6),
            slope in proptest::option::of(1.0f64..200.0),
            appended_after in 0usize..60,
        ) {
            let ts = 0.01;
            let mut times = Vec::new();
            let mut t = 0.0;
            for (gap, _) in &steps {
                t += *gap as f64 * ts;
                times.push(t);
            }
            let start: Setpoint<f64, 8> = Setpoint::new(1.0, ts).unwrap();
            let mut s = match slope {
                Some(slope) => start.with_slope(slope).unwrap(),
                None => start,
            };
            // Half the targets before running, the rest after
            // `appended_after` ticks.
            let split = steps.len() / 2;
            let mut got = Vec::new();
            for (time, (_, target)) in times.iter().zip(&steps).take(split) {
                s = s.then_at(*time, *target).unwrap();
            }
            for _ in 0..appended_after {
                got.push(s.next_value());
            }
            for (time, (_, target)) in times.iter().zip(&steps).skip(split) {
                s = s.then_at(*time, *target).unwrap();
            }
            for _ in 0..60 {
                got.push(s.next_value());
            }
            let max_move = slope.map_or(f64::INFINITY, |v| v * ts);
            let mut value = 1.0f64;
            for (k, &g) in got.iter().enumerate() {
                let known = if k < appended_after { split } else { steps.len() };
                let target = times
                    .iter()
                    .zip(&steps)
                    .take(known)
                    .rfind(|(time, _)| (**time / ts).round() as usize <= k)
                    .map_or(1.0, |(_, (_, target))| *target);
                value += (target - value).clamp(-max_move, max_move);
                proptest::prop_assert_eq!(g, value, "tick {}", k);
            }
        }
    }

    #[test]
    fn rejects_bad_input() {
        let s: Setpoint<f64, 1> = Setpoint::new(0.0, 0.01).unwrap();
        assert_eq!(s.with_slope(0.0).err(), Some(Error::NotPositive("slope")));
        assert_eq!(
            s.then_at(f64::NAN, 1.0).err(),
            Some(Error::NonFinite("time"))
        );
        let one = s.then_at(1.0, 1.0).unwrap();
        assert_eq!(
            one.then_at(2.0, 1.0).err(),
            Some(Error::CapacityExceeded("targets"))
        );
        let two: Setpoint<f64, 2> = Setpoint::new(0.0, 0.01).unwrap().then_at(1.0, 1.0).unwrap();
        assert_eq!(
            two.then_at(0.5, 1.0).err(),
            Some(Error::Inconsistent("time"))
        );
        assert_eq!(
            Setpoint::<f64, 1>::new(0.0, 0.0).err(),
            Some(Error::NotPositive("ts"))
        );
    }

    #[test]
    fn minimum_jerk_moves_are_smooth_and_end_at_rest() {
        let start = SVector::<f64, 2>::new(0.1, -0.2);
        let target = SVector::<f64, 2>::new(0.6, -0.2);
        let traj: JointTrajectory<f64, 2, 2> = JointTrajectory::new(start, 0.001)
            .unwrap()
            .then_move(1.0, 0.5, target)
            .unwrap()
            .then_move(2.0, 0.0, start)
            .unwrap();
        assert_eq!(traj.at(0.5).position, start);
        let mid = traj.at(1.25);
        assert!((mid.position[0] - 0.35).abs() < 1e-12);
        // peak velocity of a minimum-jerk move: 1.875 distance / duration
        assert!((mid.velocity[0] - 1.875 * 0.5 / 0.5).abs() < 1e-12);
        assert!(mid.acceleration[0].abs() < 1e-9);
        assert_eq!(mid.position[1], -0.2);
        let end = traj.at(1.5);
        assert_eq!(end.position, target);
        assert_eq!(end.velocity, SVector::<f64, 2>::zeros());
        // velocity and acceleration are the derivatives of position
        let h = 1e-6;
        for t in [1.1, 1.2, 1.33, 1.45] {
            let (a, b, c) = (traj.at(t - h), traj.at(t), traj.at(t + h));
            assert!(((c.position[0] - a.position[0]) / (2.0 * h) - b.velocity[0]).abs() < 1e-6);
            assert!(((c.velocity[0] - a.velocity[0]) / (2.0 * h) - b.acceleration[0]).abs() < 1e-4);
        }
        // the step back at 2 s
        assert_eq!(traj.at(2.0).position, start);
        assert_eq!(
            JointTrajectory::<f64, 2, 1>::new(start, 0.001)
                .unwrap()
                .then_move(1.0, 1.0, target)
                .unwrap()
                .then_move(2.5, 0.0, start)
                .err(),
            Some(Error::CapacityExceeded("moves"))
        );
        assert_eq!(
            JointTrajectory::<f64, 2, 2>::new(start, 0.001)
                .unwrap()
                .then_move(1.0, 1.0, target)
                .unwrap()
                .then_move(1.5, 0.0, start)
                .err(),
            Some(Error::Inconsistent("time"))
        );
    }

    #[test]
    fn a_sampled_trajectory_plays_its_samples_then_holds_at_rest() {
        let sample = |x: f64| JointTarget {
            position: SVector::<f64, 2>::from([x, -x]),
            velocity: SVector::from([1.0, -1.0]),
            acceleration: SVector::from([0.5, 0.5]),
        };
        let samples = [sample(0.1), sample(0.2)];
        let mut r = SampledTrajectory::new(&samples, 0.01).unwrap();
        assert_eq!(r.next_value(), samples[0]);
        assert_eq!(r.next_value(), samples[1]);
        let after = r.next_value();
        assert_eq!(after.position, samples[1].position);
        assert_eq!(after.velocity, SVector::<f64, 2>::zeros());
        assert_eq!(after.acceleration, SVector::<f64, 2>::zeros());
        r.reset();
        assert_eq!(r.next_value(), samples[0]);
        assert_eq!(
            SampledTrajectory::<f64, 2>::new(&[], 0.01).err(),
            Some(Error::BufferLength("samples"))
        );
        let mut bad = samples;
        bad[1].velocity[0] = f64::NAN;
        assert_eq!(
            SampledTrajectory::new(&bad, 0.01).err(),
            Some(Error::NonFinite("samples"))
        );
        assert_eq!(
            SampledTrajectory::new(&samples, 0.0).err(),
            Some(Error::NotPositive("ts"))
        );
    }
}
