//! Rate-independent muscle hysteresis: a Maxwell-slip element.
//!
//! A gap fill (docs/model.md, "Hysteresis") asks for a rate-independent hysteresis element on
//! the muscle force, because seed 000 names the missing hysteresis as the
//! reason its pressure-based torque estimate (static force model, eq. 2-4)
//! is wrong in free motion. The model used here is the Maxwell-slip model
//! (Iwan's parallel elasto-slide elements, J. Appl. Mech. 33(4), 1966; in
//! the form of Lampaert, Al-Bender & Swevers, "A generalized Maxwell-slip
//! friction model appropriate for control purposes", IEEE PhysCon 2003,
//! without its velocity-dependent slip law; applied to pneumatic muscles by Vo-Minh,
//! Tjahjowidodo, Ramon & Van Brussel, "A new approach to modeling
//! hysteresis in a pneumatic artificial muscle using the Maxwell-slip
//! model", IEEE/ASME Trans. Mechatronics 16(1), 2011):
//!
//! ```text
//! N elasto-slide elements in parallel, all moved by one displacement x (m).
//! element i: spring k_i (N/m) in series with a slide that breaks away at W_i (N)
//!   F_i = k_i (x - s_i),   |F_i| <= W_i
//!   s_i (m), the slide's position, moves only while the element is saturated:
//!     k_i (x - s_i) >  W_i   =>   s_i = x - W_i / k_i
//!     k_i (x - s_i) < -W_i   =>   s_i = x + W_i / k_i
//! F_h(x) = sum_i F_i                                  N, |F_h| <= sum_i W_i
//! ```
//!
//! `W_i / k_i` (m) is element i's break-away displacement: after a reversal
//! of `x` the element's force swings from `+W_i` to `-W_i` over `2 W_i / k_i`.
//! Spreading these displacements rounds the corners of the loop. The force
//! depends on the path of `x` only, never on its rate: traversing a
//! monotone stretch in one step or in many small ones ends in the same state.
//!
//! The state is split in two calls so that a continuous plant can use it
//! inside one integration step: [`MaxwellSlip::force`] evaluates `F_h` at a
//! trial displacement with the slide positions frozen (exact for a step in
//! which `x` moves monotonically) and [`MaxwellSlip::advance`] commits a
//! displacement, moving the saturated slides. [`MaxwellSlip::relax`]
//! unloads every element at `x` (`s_i = x`, `F_h = 0`).
//!
//! The rig (rig.rs) drives one element per muscle with the muscle's
//! elongation `x = L - L0 = -L0 q` (m) and adds `F_h` to the static pulling
//! force: a lengthening muscle pulls more, a shortening one less than eq.
//! (2)-(3) say (braid friction opposing the change of length).

use crate::error::{positive, Error};
use crate::real::Real;
use crate::sim::integrate::sign_change_within;

/// Validated parameters of an `N`-element Maxwell-slip model.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MaxwellSlipConfig<T, const N: usize> {
    /// `k_i` (N/m).
    pub(crate) stiffness: [T; N],
    /// `W_i` (N).
    pub(crate) break_away: [T; N],
    /// `W_i / k_i` (m).
    pub(crate) slip: [T; N],
}

impl<T: Real, const N: usize> MaxwellSlipConfig<T, N> {
    /// Elements with stiffnesses `k_i` (N/m) and break-away forces `W_i`
    /// (N), all finite and positive.
    pub fn new(stiffness: [T; N], break_away: [T; N]) -> Result<Self, Error> {
        for k in stiffness {
            positive("hysteresis_stiffness", k)?;
        }
        for w in break_away {
            positive("hysteresis_break_away", w)?;
        }
        let mut slip = break_away;
        for (d, k) in slip.iter_mut().zip(stiffness.iter()) {
            *d = positive("hysteresis_stiffness", *d / *k)?;
        }
        Ok(Self {
            stiffness,
            break_away,
            slip,
        })
    }

    /// Elements with break-away forces `W_i` (N) reached after the
    /// break-away displacements `d_i` (m) from the unloaded state, i.e.
    /// `k_i = W_i / d_i`.
    pub fn from_slip_displacements(break_away: [T; N], slip: [T; N]) -> Result<Self, Error> {
        let mut stiffness = break_away;
        for (k, d) in stiffness.iter_mut().zip(slip.iter()) {
            positive("hysteresis_slip_displacement", *d)?;
            *k /= *d;
        }
        Self::new(stiffness, break_away)
    }

    /// The same break-away displacements with the break-away forces (and so
    /// the stiffnesses) scaled so that they sum to `band` (N). Errors if
    /// `band` is not positive or there are no elements.
    pub fn with_band(self, band: T) -> Result<Self, Error> {
        positive("hysteresis_band", band)?;
        if N == 0 {
            return Err(Error::Inconsistent("hysteresis_band"));
        }
        let factor = band / self.band();
        let mut stiffness = self.stiffness;
        let mut break_away = self.break_away;
        for (k, w) in stiffness.iter_mut().zip(break_away.iter_mut()) {
            *k *= factor;
            *w *= factor;
        }
        Self::new(stiffness, break_away).map_err(|e| e.renamed("hysteresis_band"))
    }

    /// Stiffnesses `k_i` (N/m).
    pub fn stiffness(&self) -> &[T; N] {
        &self.stiffness
    }

    /// Break-away forces `W_i` (N).
    pub fn break_away(&self) -> &[T; N] {
        &self.break_away
    }

    /// Break-away displacements `W_i / k_i` (m).
    pub fn slip_displacements(&self) -> &[T; N] {
        &self.slip
    }

    /// Half-width of the band, `sum W_i` (N): the largest force the element
    /// carries; a loop traversed beyond every break-away displacement is
    /// twice this wide.
    pub fn band(&self) -> T {
        self.break_away.iter().fold(T::zero(), |acc, w| acc + *w)
    }

    /// Stiffness right after a reversal, `sum k_i` (N/m).
    pub fn initial_stiffness(&self) -> T {
        self.stiffness.iter().fold(T::zero(), |acc, k| acc + *k)
    }
}

/// One element's force with its slide at `s`: `k (x - s)` limited to
/// `+/- w`. NaN passes through (no comparison holds for it).
#[inline]
fn element_force<T: Real>(k: T, w: T, x: T, s: T) -> T {
    let f = k * (x - s);
    if f > w {
        w
    } else if f < -w {
        -w
    } else {
        f
    }
}

/// An `N`-element Maxwell-slip model: its configuration and its slide
/// positions (the state), `Copy`, no allocation.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MaxwellSlip<T, const N: usize> {
    config: MaxwellSlipConfig<T, N>,
    /// Slide positions `s_i` (m).
    slip_points: [T; N],
}

impl<T: Real, const N: usize> MaxwellSlip<T, N> {
    /// Every element unloaded at displacement `x` (m).
    pub fn relaxed(config: MaxwellSlipConfig<T, N>, x: T) -> Self {
        Self {
            config,
            slip_points: [x; N],
        }
    }

    /// The configuration.
    pub fn config(&self) -> &MaxwellSlipConfig<T, N> {
        &self.config
    }

    /// Slide positions `s_i` (m).
    pub fn slip_points(&self) -> &[T; N] {
        &self.slip_points
    }

    /// Total force `F_h` (N) at displacement `x` (m) with the slides where
    /// they are; does not change the state.
    pub fn force(&self, x: T) -> T {
        let c = &self.config;
        c.stiffness
            .iter()
            .zip(c.break_away.iter())
            .zip(self.slip_points.iter())
            .fold(T::zero(), |acc, ((k, w), s)| {
                acc + element_force(*k, *w, x, *s)
            })
    }

    /// Commits displacement `x` (m): every element loaded past its
    /// break-away force drags its slide along, so that it carries exactly
    /// `+/- W_i`. A non-finite `x` leaves the state unchanged.
    pub fn advance(&mut self, x: T) {
        if !x.is_finite() {
            return;
        }
        let c = &self.config;
        for ((s, k), (w, d)) in self
            .slip_points
            .iter_mut()
            .zip(c.stiffness.iter())
            .zip(c.break_away.iter().zip(c.slip.iter()))
        {
            let f = *k * (x - *s);
            if f > *w {
                *s = x - *d;
            } else if f < -*w {
                *s = x + *d;
            }
        }
    }

    /// Where, as a fraction of a step in `(after, 1)`, the first element
    /// that is elastic at the step's start breaks away, the displacement
    /// following the cubic Hermite through `from` and `to` (m) with slopes
    /// `from_slope` and `to_slope` (m per step; [`sign_change_within`]):
    /// the force's kink there. Only elements that end the step beyond
    /// their break-away displacement are looked at; one that goes past and
    /// back within the step also turns round, where the step ends anyway.
    pub fn break_away_within(
        &self,
        from: T,
        from_slope: T,
        to: T,
        to_slope: T,
        after: T,
    ) -> Option<T> {
        self.slip_points
            .iter()
            .zip(self.config.slip.iter())
            .filter(|(s, d)| (from - **s).abs() < **d)
            .filter_map(|(s, d)| {
                let edge = if to - *s > *d {
                    *s + *d
                } else if to - *s < -*d {
                    *s - *d
                } else {
                    return None;
                };
                sign_change_within(from - edge, from_slope, to - edge, to_slope)
            })
            .filter(|&theta| theta > after)
            .reduce(|a, b| a.min(b))
    }

    /// Unloads every element at displacement `x` (m): `F_h(x) = 0`. A
    /// non-finite `x` leaves the state unchanged.
    pub fn relax(&mut self, x: T) {
        if x.is_finite() {
            self.slip_points = [x; N];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::seed000::{
        SEED000_BREAK_AWAY, SEED000_ELEMENTS, SEED000_SLIP_DISPLACEMENT,
    };
    use proptest::prelude::*;

    fn seed() -> MaxwellSlip<f64, SEED000_ELEMENTS> {
        MaxwellSlip::relaxed(MaxwellSlipConfig::seed000(), 0.0)
    }

    /// Advances through `path` and returns the force after each point.
    fn forces<T: Real, const N: usize>(h: &mut MaxwellSlip<T, N>, path: &[T]) -> Vec<T> {
        path.iter()
            .map(|&x| {
                h.advance(x);
                h.force(x)
            })
            .collect()
    }

    #[test]
    fn seed000_defaults() {
        let c = MaxwellSlipConfig::<f64, 4>::seed000();
        assert!((c.band() - 40.0).abs() < 1e-12);
        for ((k, w), d) in c
            .stiffness()
            .iter()
            .zip(c.break_away())
            .zip(c.slip_displacements())
        {
            assert!((k * d - w).abs() < 1e-9);
        }
        // the same numbers through the validating constructor
        let v = MaxwellSlipConfig::from_slip_displacements(
            SEED000_BREAK_AWAY,
            SEED000_SLIP_DISPLACEMENT,
        )
        .unwrap();
        for (a, b) in v.stiffness().iter().zip(c.stiffness()) {
            assert!((a - b).abs() < 1e-9 * b);
        }
        let c32 = MaxwellSlipConfig::<f32, 4>::seed000();
        assert!((c32.band() - 40.0).abs() < 1e-5);
    }

    /// Relaxed at 0, moved at a steady rate from 0.1 mm to 0.5 mm: the
    /// first element (0.28 mm) breaks away at (0.28 - 0.1) / 0.4 of the
    /// step, and its force has its kink there.
    #[test]
    fn the_first_element_to_break_away_within_a_step() {
        let h = seed();
        let (from, to) = (0.1e-3, 0.5e-3);
        let slope = to - from;
        let theta = h
            .break_away_within(from, slope, to, slope, 0.01)
            .unwrap_or(f64::NAN);
        let want = (SEED000_SLIP_DISPLACEMENT[0] - from) / slope;
        assert!((theta - want).abs() < 1e-7, "{theta} vs {want}");
        let at = |t: f64| h.force(from + t * slope);
        let (dt, k) = (1e-4, h.config().stiffness()[0]);
        let (before, after) = (at(want) - at(want - dt), at(want + dt) - at(want));
        assert!(
            (before - after - k * dt * slope).abs() < 1e-6 * before.abs(),
            "the kink"
        );
        // already past the fraction asked for, back the other way, or not reaching it
        assert_eq!(
            h.break_away_within(from, slope, to, slope, want + 0.01),
            None
        );
        assert_eq!(
            h.break_away_within(from, -slope, from - 0.1e-3, -slope, 0.01),
            None
        );
        assert_eq!(
            h.break_away_within(from, 0.1e-3, 0.2e-3, 0.1e-3, 0.01),
            None
        );
        // a slide committed at the edge is not elastic: no break-away at its start
        let mut slid = seed();
        slid.advance(0.6e-3);
        let edge = slid.break_away_within(0.6e-3, 0.1e-3, 0.7e-3, 0.1e-3, 0.01);
        assert_eq!(edge, None, "the saturated elements stay saturated");
    }

    #[test]
    fn relaxed_element_carries_no_force_and_is_elastic_at_first() {
        let mut h = seed();
        assert_eq!(h.force(0.0), 0.0);
        // within the smallest break-away displacement every element is a spring
        let x = 0.5 * SEED000_SLIP_DISPLACEMENT[0];
        let k = h.config().initial_stiffness();
        assert!((h.force(x) - k * x).abs() < 1e-9);
        assert!((h.force(-x) + k * x).abs() < 1e-9);
        h.advance(0.01);
        assert!((h.force(0.01) - 40.0).abs() < 1e-9);
        h.relax(0.003);
        assert_eq!(h.force(0.003), 0.0);
        assert!(h.slip_points().iter().all(|s| *s == 0.003));
    }

    #[test]
    fn loop_width_is_twice_the_band() {
        // cycle +/- 5 mm, far beyond the largest break-away displacement
        let mut h = seed();
        let a = 5e-3;
        let n = 200;
        let mut up = 0.0;
        let mut down = 0.0;
        for cycle in 0..3 {
            for i in 0..=n {
                let x = -a + 2.0 * a * i as f64 / n as f64;
                h.advance(x);
                if cycle == 2 && i == n / 2 {
                    up = h.force(x);
                }
            }
            for i in 0..=n {
                let x = a - 2.0 * a * i as f64 / n as f64;
                h.advance(x);
                if cycle == 2 && i == n / 2 {
                    down = h.force(x);
                }
            }
        }
        assert!((up - 40.0).abs() < 1e-9, "ascending branch at 0: {up}");
        assert!((down + 40.0).abs() < 1e-9, "descending branch at 0: {down}");
        // after a reversal the force is back to the opposite edge within
        // twice the largest break-away displacement, and not before it
        let mut h = seed();
        h.advance(a);
        let d = 2.0 * SEED000_SLIP_DISPLACEMENT[3];
        h.advance(a - 0.99 * d);
        assert!(h.force(a - 0.99 * d) > -40.0 + 1e-6);
        h.advance(a - d);
        assert!((h.force(a - d) + 40.0).abs() < 1e-9);
    }

    #[test]
    fn with_band_scales_forces_and_keeps_the_displacements() {
        let c = MaxwellSlipConfig::<f64, 4>::seed000()
            .with_band(30.0)
            .unwrap();
        assert!((c.band() - 30.0).abs() < 1e-12);
        for (a, b) in c.slip_displacements().iter().zip(SEED000_SLIP_DISPLACEMENT) {
            assert!((a - b).abs() < 1e-15);
        }
        let base = MaxwellSlipConfig::<f64, 4>::seed000();
        assert_eq!(
            base.with_band(0.0),
            Err(Error::NotPositive("hysteresis_band"))
        );
        assert_eq!(
            base.with_band(f64::NAN),
            Err(Error::NonFinite("hysteresis_band"))
        );
        assert_eq!(
            base.with_band(1e308),
            Err(Error::NonFinite("hysteresis_band"))
        );
        let empty = MaxwellSlipConfig::<f64, 0>::new([], []).unwrap();
        assert_eq!(
            empty.with_band(1.0),
            Err(Error::Inconsistent("hysteresis_band"))
        );
    }

    #[test]
    fn bad_parameters_are_named() {
        assert_eq!(
            MaxwellSlipConfig::new([1.0, 0.0], [1.0, 1.0]),
            Err(Error::NotPositive("hysteresis_stiffness"))
        );
        assert_eq!(
            MaxwellSlipConfig::new([1.0, 1.0], [1.0, -1.0]),
            Err(Error::NotPositive("hysteresis_break_away"))
        );
        assert_eq!(
            MaxwellSlipConfig::new([f64::INFINITY], [1.0]),
            Err(Error::NonFinite("hysteresis_stiffness"))
        );
        assert_eq!(
            MaxwellSlipConfig::from_slip_displacements([1.0f32], [0.0]),
            Err(Error::NotPositive("hysteresis_slip_displacement"))
        );
        assert_eq!(
            MaxwellSlipConfig::from_slip_displacements([1.0], [1e-320]),
            Err(Error::NonFinite("hysteresis_stiffness"))
        );
    }

    #[test]
    fn non_finite_displacement_neither_panics_nor_sticks() {
        let mut h = seed();
        assert!(h.force(f64::NAN).is_nan());
        h.advance(f64::NAN);
        h.advance(f64::INFINITY);
        h.relax(f64::NAN);
        assert_eq!(h.force(0.0), 0.0);
    }

    fn path() -> impl Strategy<Value = Vec<f64>> {
        prop::collection::vec(-5e-3f64..5e-3, 1..60)
    }

    proptest! {
        #[test]
        fn force_stays_in_the_band(p in path(), probe in -1e-2f64..1e-2) {
            let mut h = seed();
            for x in p {
                h.advance(x);
                prop_assert!(h.force(x).abs() <= 40.0 + 1e-9);
                prop_assert!(h.force(probe).abs() <= 40.0 + 1e-9);
            }
        }

        /// Rate independence: a monotone stretch taken in one step or
        /// subdivided into many ends in the same state (the time taken
        /// between the points does not enter at all).
        #[test]
        fn subdividing_a_path_changes_nothing(p in path(), cuts in prop::collection::vec(0.0f64..1.0, 1..8)) {
            let mut coarse = seed();
            let mut fine = seed();
            let mut last = 0.0;
            for &x in &p {
                let mut fractions = cuts.clone();
                fractions.sort_by(|a, b| a.partial_cmp(b).unwrap());
                for f in fractions {
                    fine.advance(last + f * (x - last));
                }
                fine.advance(x);
                coarse.advance(x);
                prop_assert!((fine.force(x) - coarse.force(x)).abs() < 1e-9);
                last = x;
            }
        }

        /// Evaluating the force never moves the state; committing the same
        /// displacement twice is the same as once.
        #[test]
        fn force_is_pure_and_advance_idempotent(p in path(), probe in -1e-2f64..1e-2) {
            let mut h = seed();
            for x in p {
                h.advance(x);
                let once = h;
                let _ = h.force(probe);
                prop_assert_eq!(h, once);
                h.advance(x);
                prop_assert_eq!(h, once);
            }
        }

        /// The loop is odd-symmetric: the mirrored path gives the mirrored force.
        #[test]
        fn mirrored_path_mirrors_the_force(p in path()) {
            let mut a = seed();
            let mut b = seed();
            for x in p {
                a.advance(x);
                b.advance(-x);
                prop_assert!((a.force(x) + b.force(-x)).abs() < 1e-9);
            }
        }

        #[test]
        fn f32_tracks_f64(p in path()) {
            let mut h64 = seed();
            let mut h32 = MaxwellSlip::<f32, 4>::relaxed(MaxwellSlipConfig::seed000(), 0.0);
            let f64s = forces(&mut h64, &p);
            let p32: Vec<f32> = p.iter().map(|x| *x as f32).collect();
            let f32s = forces(&mut h32, &p32);
            for (a, b) in f64s.iter().zip(f32s) {
                // f32 resolves the displacement to ~1e-9 m; k_i = 14 kN/m
                prop_assert!((a - b as f64).abs() < 1e-3, "{a} vs {b}");
            }
        }
    }
}
