//! Valve flow and chamber pressure dynamics.
//!
//! Mass flow through an orifice follows ISO 6358 (sonic conductance `C`,
//! critical pressure ratio `b`); the chamber pressure follows the polytropic
//! energy balance of Richer & Hurmuzlu (2000), as used by seed 003:
//! `p' = (k R T / V) m' - k (p / V) V'`. All pressures here are absolute (Pa).
//! Valve numbers are engineering estimates for a Festo MPYE-5-1/8-HF
//! (docs/model.md says where each comes from).

use crate::error::{in_range, non_negative, positive, Error};
use crate::real::Real;

/// Pressure ratio above which the subsonic flow law is replaced by a line
/// through zero flow at ratio 1: the square root has an infinite slope
/// there, which would make the ODE needlessly stiff.
pub const LINEARISE_ABOVE_RATIO: f64 = 0.999;

/// ISO 6358 orifice.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Iso6358<T> {
    conductance: T,
    critical_ratio: T,
    reference_density: T,
    reference_temperature: T,
}

impl<T: Real> Iso6358<T> {
    /// An orifice of sonic conductance `conductance` (m^3/(s Pa)) and
    /// critical pressure ratio `critical_ratio` (0..1), with the ISO 6358
    /// reference density 1.185 kg/m^3 at 293.15 K.
    pub fn new(conductance: T, critical_ratio: T) -> Result<Self, Error> {
        Ok(Self {
            conductance: positive("conductance", conductance)?,
            critical_ratio: in_range("critical_ratio", critical_ratio, T::zero(), T::lit(0.99))?,
            reference_density: T::lit(1.185),
            reference_temperature: T::lit(293.15),
        })
    }

    /// Sonic conductance at full opening (m^3/(s Pa)).
    pub fn conductance(&self) -> T {
        self.conductance
    }

    /// Critical pressure ratio `b`.
    pub fn critical_ratio(&self) -> T {
        self.critical_ratio
    }

    /// Mass flow (kg/s) from `p_from` to `p_to` (absolute Pa) at upstream
    /// temperature `temperature` (K), through `opening` (0..1) of the full
    /// conductance. Choked for `p_to/p_from <= b`:
    /// `m' = p_from C rho0 sqrt(T0/Tu)`; subsonic above, times
    /// `sqrt(1 - ((r - b)/(1 - b))^2)`; linear in `1 - r` above
    /// [`LINEARISE_ABOVE_RATIO`]. Negative when `p_to > p_from`.
    #[inline]
    pub fn mass_flow(&self, p_from: T, p_to: T, temperature: T, opening: T) -> T {
        // the law from the higher pressure, negated for a reverse flow (not
        // by recursion, which would keep it from being inlined)
        let reverse = p_to > p_from;
        let (high, low) = if reverse {
            (p_to, p_from)
        } else {
            (p_from, p_to)
        };
        let flow = if high <= T::zero() || opening <= T::zero() {
            T::zero()
        } else {
            let choked = high
                * self.conductance
                * opening
                * self.reference_density
                * (self.reference_temperature / temperature).sqrt();
            choked * self.flow_factor(low / high)
        };
        if reverse {
            -flow
        } else {
            flow
        }
    }

    /// The subsonic reduction factor at pressure ratio `r` (0..1).
    fn flow_factor(&self, r: T) -> T {
        let b = self.critical_ratio;
        let subsonic = |r: T| {
            let x = (r - b) / (T::one() - b);
            (T::one() - x * x).max(T::zero()).sqrt()
        };
        let r_lin = T::lit(LINEARISE_ABOVE_RATIO);
        if r <= b {
            T::one()
        } else if r <= r_lin {
            subsonic(r)
        } else {
            subsonic(r_lin) * (T::one() - r) / (T::one() - r_lin)
        }
    }
}

/// Lowest command voltage of the valve's analog input (V): the Festo MPYE
/// takes a 0..10 V set-point (docs/model.md §7, "D (MPYE 0-10 V, 5 V mid
/// position)").
pub const VALVE_MIN_VOLTS: f64 = 0.0;

/// Highest command voltage of the valve's analog input (V), same source.
pub const VALVE_MAX_VOLTS: f64 = 10.0;

/// The largest swing (V) a command may take either side of `null_voltage`
/// and stay inside the valve's input range `VALVE_MIN_VOLTS..VALVE_MAX_VOLTS`:
/// `min(null - 0 V, 10 V - null)` (5 V for the MPYE's 5 V null). A null
/// voltage outside the open range `(0, 10)` V is `OutOfRange("null_voltage")`.
pub fn null_swing<T: Real>(null_voltage: T) -> Result<T, Error> {
    let (lo, hi) = (T::lit(VALVE_MIN_VOLTS), T::lit(VALVE_MAX_VOLTS));
    let null = crate::error::finite("null_voltage", null_voltage)?;
    if null <= lo || null >= hi {
        return Err(Error::OutOfRange("null_voltage"));
    }
    Ok((null - lo).min(hi - null))
}

/// A proportional 5/3 spool valve driven by a voltage: `null_voltage` is
/// closed, above fills the chamber from supply, below exhausts it to
/// atmosphere; the spool follows its command with a first-order lag.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ValveConfig<T> {
    /// The orifice at full opening, both directions.
    pub orifice: Iso6358<T>,
    /// Spool time constant (s).
    pub spool_time_constant: T,
    /// Command voltage of the closed mid position (V).
    pub null_voltage: T,
    /// Voltage from null to full opening (V).
    pub span: T,
    /// Half-width of the dead band around null (V).
    pub dead_band: T,
    /// Leakage conductance at any spool position, as a fraction of the full
    /// conductance, to supply and to exhaust alike.
    pub leak_fraction: T,
}

impl<T: Real> ValveConfig<T> {
    /// Festo MPYE-5-1/8-HF estimates: C = 2.7e-8 m^3/(s Pa) (consistent with
    /// its 700 l/min nominal flow), b = 0.3, 0-10 V with 5 V closed, spool
    /// lag 2.5 ms, dead band 0.05 V, leakage 0.5 % of full flow.
    pub fn mpye_5_1_8_hf() -> Result<Self, Error> {
        Self {
            orifice: Iso6358::new(T::lit(2.7e-8), T::lit(0.3))?,
            spool_time_constant: T::lit(2.5e-3),
            null_voltage: T::lit(5.0),
            span: T::lit(5.0),
            dead_band: T::lit(0.05),
            leak_fraction: T::lit(0.005),
        }
        .validated()
    }

    /// Checks every field. The null lies inside the input range and the
    /// full opening `null +/- span` on it ([`null_swing`]), so every
    /// command [`ValveConfig::command_for_flow`] gives is a valid input.
    pub fn validated(self) -> Result<Self, Error> {
        positive("spool_time_constant", self.spool_time_constant)?;
        positive("span", self.span)?;
        if self.span > null_swing(self.null_voltage)? {
            return Err(Error::Inconsistent("span"));
        }
        in_range(
            "dead_band",
            self.dead_band,
            T::zero(),
            self.span * T::lit(0.5),
        )?;
        in_range("leak_fraction", self.leak_fraction, T::zero(), T::lit(0.1))?;
        Ok(self)
    }

    /// The spool position (-1 exhaust .. 0 closed .. 1 fill) a command
    /// voltage asks for, after the dead band; a command beyond full opening
    /// (`null +/- span`) asks for full opening.
    pub fn spool_command(&self, volts: T) -> T {
        let u = volts - self.null_voltage;
        let mag = (u.abs() - self.dead_band).max(T::zero()) / (self.span - self.dead_band);
        let mag = mag.min(T::one());
        if u >= T::zero() {
            mag
        } else {
            -mag
        }
    }

    /// Spool velocity (1/s) toward the commanded position.
    pub fn spool_rate(&self, spool: T, volts: T) -> T {
        (self.spool_command(volts) - spool) / self.spool_time_constant
    }

    /// The fraction `e^(-t / tau)` of a spool's distance to its command
    /// left after `t` seconds of the lag ([`Self::spool_after`]).
    pub fn spool_decay(&self, t: T) -> T {
        (-t / self.spool_time_constant).exp()
    }

    /// How long (s) a spool at `spool` moving at `rate` (1/s, its lag's
    /// rate toward a held command) takes to reach the closed position, if
    /// its lag crosses it: the command is `c = spool + tau rate`, and
    /// `s(t) = 0` at `t = tau ln((c - s0) / c)` when `s0` and `c` lie on
    /// opposite sides. There the flow law has a kink (fill and exhaust
    /// openings meet, [`Self::chamber_flow`]).
    pub fn closing_time(&self, spool: T, rate: T) -> Option<T> {
        let command = spool + self.spool_time_constant * rate;
        (spool * command < T::zero())
            .then(|| self.spool_time_constant * ((command - spool) / command).ln())
    }

    /// The spool position once `decay` ([`Self::spool_decay`]) of its
    /// distance to the command of `volts` is left, from `spool`: the
    /// closed form of [`Self::spool_rate`]'s lag with the command `c` held,
    /// `s(t) = c + (s0 - c) e^(-t / tau)`.
    pub fn spool_after(&self, spool: T, volts: T, decay: T) -> T {
        let command = self.spool_command(volts);
        command + (spool - command) * decay
    }

    /// Net mass flow (kg/s) into a chamber at absolute pressure `p` with
    /// the spool at `spool`, fed from `supply` and exhausting to
    /// `atmosphere` (absolute Pa, air at `temperature` K).
    pub fn chamber_flow(&self, p: T, spool: T, supply: T, atmosphere: T, temperature: T) -> T {
        let fill = spool.max(T::zero()) + self.leak_fraction;
        let exhaust = (-spool).max(T::zero()) + self.leak_fraction;
        self.orifice.mass_flow(supply, p, temperature, fill)
            - self.orifice.mass_flow(p, atmosphere, temperature, exhaust)
    }
}

/// What [`ValveConfig::command_for_flow`] asks of the valve.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct FlowCommand<T> {
    /// The command voltage (V).
    pub volts: T,
    /// The spool position it asks for (-1 exhaust .. 1 fill).
    pub spool: T,
    /// True when the flow asked for is beyond the valve's authority at this
    /// pressure (the spool is at a stop, or the flow law is flat there).
    pub saturated: bool,
}

impl<T: Real> ValveConfig<T> {
    /// The inverse of the valve's static flow law (seed 003 section 1: the
    /// mass flow is "adjusted by changing the voltage of the proportional
    /// valves"): the command that gives net mass flow `mdot` (kg/s) into a
    /// chamber at absolute pressure `p`, the spool settled.
    ///
    /// The flow is affine in the spool on each side of the closed position
    /// (ISO 6358 is linear in the opening), with the leak on both sides:
    /// `m'(s) = F_sup (s + l) - F_exh l` for `s >= 0`, `F_sup l - F_exh (l - s)`
    /// for `s < 0`, where `F_sup = m'(supply -> p)` and `F_exh = m'(p ->
    /// atmosphere)` at full opening. So `s = (m' - m'(0)) / F_sup` when
    /// filling, `(m' - m'(0)) / F_exh` when exhausting, clamped to `-1..1`.
    /// Where the law is flat (the chamber at supply pressure cannot fill,
    /// at atmosphere cannot exhaust) or the flow asked for exceeds the full
    /// opening's (choked or not), the spool goes to its stop and
    /// `saturated` says so. Where it is reversed (a chamber above supply
    /// flows back through the fill orifice, one below atmosphere draws air
    /// in through the exhaust), every opening on the side asked for moves
    /// the flow away from the demand, so the valve closes, `saturated`; near zero flow the inverse is continuous and
    /// crosses the dead band (dead-band compensation: a small spool demand
    /// maps to just outside the band). The voltage inverts
    /// [`ValveConfig::spool_command`].
    pub fn command_for_flow(
        &self,
        mdot: T,
        p: T,
        supply: T,
        atmosphere: T,
        temperature: T,
    ) -> FlowCommand<T> {
        let one = T::one();
        let full_fill = self.orifice.mass_flow(supply, p, temperature, one);
        let full_exhaust = self.orifice.mass_flow(p, atmosphere, temperature, one);
        let leak = self.leak_fraction;
        let closed = (full_fill - full_exhaust) * leak;
        let excess = mdot - closed;
        let side = if excess >= T::zero() {
            full_fill
        } else {
            full_exhaust
        };
        let (spool, flat) = if side > T::zero() {
            (excess / side, false)
        } else if excess == T::zero() {
            (T::zero(), false)
        } else if side < T::zero() {
            // reversed on that side: closed is the nearest
            (T::zero(), true)
        } else {
            // no authority on that side: the stop in the direction asked
            let stop = if excess > T::zero() { one } else { -one };
            (stop, true)
        };
        let saturated = flat || spool.abs() > one || !spool.is_finite();
        let spool = if spool.is_finite() {
            spool.clamped(-one, one)
        } else {
            T::zero()
        };
        let volts = if spool == T::zero() {
            self.null_voltage
        } else {
            let span = self.span - self.dead_band;
            let magnitude = self.dead_band + spool.abs() * span;
            if spool > T::zero() {
                self.null_voltage + magnitude
            } else {
                self.null_voltage - magnitude
            }
        };
        FlowCommand {
            volts,
            spool,
            saturated,
        }
    }
}

/// The air and the pressure levels around the chambers.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Pneumatics<T> {
    /// Gas constant of air (J/(kg K)).
    pub gas_constant: T,
    /// Air temperature (K).
    pub temperature: T,
    /// Polytropic exponent (1 isothermal .. 1.4 adiabatic).
    pub polytropic: T,
    /// Supply pressure (absolute Pa).
    pub supply: T,
    /// Atmospheric pressure (absolute Pa).
    pub atmosphere: T,
    /// Dead volume of fittings and tubes per chamber (m^3).
    pub dead_volume: T,
}

impl<T: Real> Pneumatics<T> {
    /// R = 287.05 J/(kg K), T = 293.15 K, k = 1.2 (between the isothermal
    /// and adiabatic limits, gap fill, docs/model.md), 7 bar absolute supply, 1.013 bar
    /// atmosphere, 10 cm^3 dead volume.
    pub fn standard() -> Self {
        Self {
            gas_constant: T::lit(287.05),
            temperature: T::lit(293.15),
            polytropic: T::lit(1.2),
            supply: T::lit(7.0e5),
            atmosphere: T::lit(1.013e5),
            dead_volume: T::lit(10e-6),
        }
    }

    /// Checks every field.
    pub fn validated(self) -> Result<Self, Error> {
        positive("gas_constant", self.gas_constant)?;
        positive("temperature", self.temperature)?;
        in_range("polytropic", self.polytropic, T::one(), T::lit(1.4))?;
        positive("atmosphere", self.atmosphere)?;
        positive("supply", self.supply)?;
        if self.supply <= self.atmosphere {
            return Err(Error::Inconsistent("supply"));
        }
        non_negative("dead_volume", self.dead_volume)?;
        Ok(self)
    }

    /// Chamber pressure rate (Pa/s) for absolute pressure `p`, volume `v`
    /// (m^3, muscle plus dead volume), volume rate `v_rate` (m^3/s) and net
    /// mass inflow `mdot` (kg/s): `p' = (k R T / V) m' - k (p / V) V'`.
    pub fn pressure_rate(&self, p: T, v: T, v_rate: T, mdot: T) -> T {
        let k = self.polytropic;
        k * (self.gas_constant * self.temperature * mdot - p * v_rate) / v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn choked_and_subsonic_limits() {
        let o = Iso6358::<f64>::new(2.7e-8, 0.3).unwrap();
        let choked = o.mass_flow(7e5, 1e5, 293.15, 1.0);
        assert!((choked - 7e5 * 2.7e-8 * 1.185).abs() < 1e-12);
        assert_eq!(o.mass_flow(5e5, 5e5, 293.15, 1.0), 0.0);
        assert!(o.mass_flow(1e5, 7e5, 293.15, 1.0) < 0.0);
        // nominal flow check: 6 bar gauge in, 1 bar drop: about 700 l/min ANR
        let q_anr = o.mass_flow(7.013e5, 6.013e5, 293.15, 1.0) / 1.185 * 60_000.0;
        assert!((q_anr - 700.0).abs() < 40.0, "{q_anr}");
    }

    #[test]
    fn valve_null_and_dead_band() {
        let v = ValveConfig::<f64>::mpye_5_1_8_hf().unwrap();
        assert_eq!(v.spool_command(5.0), 0.0);
        assert_eq!(v.spool_command(5.04), 0.0);
        assert_eq!(v.spool_command(10.0), 1.0);
        assert_eq!(v.spool_command(0.0), -1.0);
        assert_eq!(v.spool_command(20.0), 1.0);
    }

    /// The closed form is the lag's solution (against RK4 at a fine step),
    /// and the closing time is where it crosses zero.
    #[test]
    fn the_spool_lag_in_closed_form_and_its_closing_time() {
        let v = ValveConfig::<f64>::mpye_5_1_8_hf().unwrap();
        let (s0, volts, t) = (-0.6, 8.0, 4e-3);
        let (mut s, n) = (s0, 4000);
        let h = t / n as f64;
        for _ in 0..n {
            let k1 = v.spool_rate(s, volts);
            let k2 = v.spool_rate(s + 0.5 * h * k1, volts);
            let k3 = v.spool_rate(s + 0.5 * h * k2, volts);
            let k4 = v.spool_rate(s + h * k3, volts);
            s += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        let exact = v.spool_after(s0, volts, v.spool_decay(t));
        assert!((exact - s).abs() < 1e-14, "{exact} vs {s}");
        let closing = v
            .closing_time(s0, v.spool_rate(s0, volts))
            .unwrap_or(f64::NAN);
        assert!(closing > 0.0 && closing < t, "{closing}");
        assert!(v.spool_after(s0, volts, v.spool_decay(closing)).abs() < 1e-15);
        // toward a command on its own side, or from closed: no crossing
        assert_eq!(v.closing_time(0.3, v.spool_rate(0.3, 8.0)), None);
        assert_eq!(v.closing_time(0.0, v.spool_rate(0.0, 8.0)), None);
        assert_eq!(v.closing_time(-0.3, v.spool_rate(-0.3, 5.0)), None);
    }

    #[test]
    fn the_null_and_full_opening_lie_inside_the_input_range() {
        assert_eq!(null_swing(5.0), Ok(5.0));
        assert_eq!(null_swing(9.0), Ok(1.0));
        assert_eq!(null_swing(1e300), Err(Error::OutOfRange("null_voltage")));
        assert_eq!(null_swing(0.0), Err(Error::OutOfRange("null_voltage")));
        assert_eq!(null_swing(f64::NAN), Err(Error::NonFinite("null_voltage")));
        let mut v = ValveConfig::<f64>::mpye_5_1_8_hf().unwrap();
        v.null_voltage = 9.0;
        assert_eq!(v.validated(), Err(Error::Inconsistent("span")));
        v.null_voltage = 11.0;
        assert_eq!(v.validated(), Err(Error::OutOfRange("null_voltage")));
    }

    proptest! {
        #[test]
        fn f32_flow_tracks_f64(p_from in 1e5f64..8e5, ratio in 0.0f64..1.2, opening in 0.0f64..1.0) {
            let o = Iso6358::<f64>::new(2.7e-8, 0.3).unwrap();
            let a = o.mass_flow(p_from, ratio * p_from, 293.15, opening);
            let b = Iso6358::<f32>::new(2.7e-8, 0.3).unwrap()
                .mass_flow(p_from as f32, (ratio * p_from) as f32, 293.15, opening as f32) as f64;
            // Near ratio 1 the flow depends on 1 - p_to/p_from, which f32
            // resolves only to ~1e-7 absolute: judge against the flow scale.
            let scale = o.mass_flow(p_from, 0.0, 293.15, opening);
            prop_assert!((a - b).abs() < 1e-4 * scale + 1e-12, "{a} vs {b}");
        }

        #[test]
        fn chamber_pressure_rises_when_filling(p in 1.1e5f64..6.5e5, spool in 0.05f64..1.0) {
            let v = ValveConfig::<f64>::mpye_5_1_8_hf().unwrap();
            let pn = Pneumatics::<f64>::standard();
            let mdot = v.chamber_flow(p, spool, pn.supply, pn.atmosphere, pn.temperature);
            prop_assert!(mdot > 0.0);
            prop_assert!(pn.pressure_rate(p, 1e-4, 0.0, mdot) > 0.0);
            let out = v.chamber_flow(p, -spool, pn.supply, pn.atmosphere, pn.temperature);
            prop_assert!(out < 0.0);
        }

        #[test]
        fn flow_is_continuous_and_monotone(r1 in 0.0f64..1.0, dr in 0.0f64..0.01) {
            let o = Iso6358::<f64>::new(2.7e-8, 0.3).unwrap();
            let r2 = (r1 + dr).min(1.0);
            let m1 = o.mass_flow(6e5, r1 * 6e5, 293.15, 1.0);
            let m2 = o.mass_flow(6e5, r2 * 6e5, 293.15, 1.0);
            prop_assert!(m2 <= m1 + 1e-15);
        }
    }

    proptest! {
        /// The inverse round-trips through the forward law wherever the
        /// flow asked for is within the valve's authority.
        #[test]
        fn the_flow_inverse_round_trips(p in 1.05e5f64..6.9e5, fraction in -1.2f64..1.2) {
            let v = ValveConfig::<f64>::mpye_5_1_8_hf().unwrap();
            let (supply, atm, t) = (7e5, 1.013e5, 293.15);
            let full_fill = v.orifice.mass_flow(supply, p, t, 1.0);
            let full_exhaust = v.orifice.mass_flow(p, atm, t, 1.0);
            let mdot = if fraction >= 0.0 { fraction * full_fill } else { fraction * full_exhaust };
            let c = v.command_for_flow(mdot, p, supply, atm, t);
            let back = v.chamber_flow(p, v.spool_command(c.volts), supply, atm, t);
            let limit = full_fill * (1.0 + v.leak_fraction) - full_exhaust * v.leak_fraction;
            let floor = full_fill * v.leak_fraction - full_exhaust * (1.0 + v.leak_fraction);
            if mdot < limit && mdot > floor {
                prop_assert!(!c.saturated);
                prop_assert!((back - mdot).abs() < 1e-9 * (1.0 + mdot.abs()) + 1e-12, "{back} vs {mdot}");
            } else {
                prop_assert!(c.saturated);
                prop_assert!(c.spool.abs() == 1.0);
            }
        }
    }

    #[test]
    fn the_flow_inverse_saturates_where_the_law_is_flat() {
        let v = ValveConfig::<f64>::mpye_5_1_8_hf().unwrap();
        let (supply, atm, t) = (7e5, 1.013e5, 293.15);
        // at supply pressure no fill is possible: full fill, saturated
        let c = v.command_for_flow(1e-3, supply, supply, atm, t);
        assert!(c.saturated && c.spool == 1.0 && (c.volts - 10.0).abs() < 1e-12);
        // at atmosphere no exhaust is possible
        let c = v.command_for_flow(-1e-3, atm, supply, atm, t);
        assert!(c.saturated && c.spool == -1.0 && c.volts.abs() < 1e-12);
        // the leak balance is the closed position
        let closed = v.chamber_flow(3e5, 0.0, supply, atm, t);
        let c = v.command_for_flow(closed, 3e5, supply, atm, t);
        assert_eq!((c.spool, c.volts, c.saturated), (0.0, 5.0, false));
        // a tiny demand crosses the dead band
        let c = v.command_for_flow(closed + 1e-9, 3e5, supply, atm, t);
        assert!(c.volts > 5.0 + v.dead_band && c.volts < 5.0 + v.dead_band + 1e-3);
        // choked: asking for more than the full opening gives saturates
        let c = v.command_for_flow(1.0, 2e5, supply, atm, t);
        assert!(c.saturated && c.spool == 1.0);
        // above supply the fill orifice flows back, below atmosphere the
        // exhaust draws in: no opening on the side asked for helps
        for (p, mdot) in [(7.5e5, 1e-3), (0.8e5, -1e-3)] {
            let c = v.command_for_flow(mdot, p, supply, atm, t);
            assert_eq!((c.spool, c.volts, c.saturated), (0.0, 5.0, true), "{p} Pa");
        }
        // a NaN demand stays closed (the gate catches the NaN upstream)
        assert_eq!(v.command_for_flow(f64::NAN, 3e5, supply, atm, t).spool, 0.0);
    }
}
