//! Floor programs: the bare arithmetic of the seed 000 control ticks, with
//! no abstraction (no stages, no gate, no `Option`, no checks), every
//! constant folded at set-up, everything inlined into one function per
//! tick. Written from the equations, not from the kernel's code; what a
//! tick cannot do with less. `tick_calls check` runs each floor beside the
//! kernel's loop on the same recorded readings and requires the same valve
//! commands (`benches/instructions.py`, docs/performance.md).
//!
//! The equations, in the units the paper tunes them in (deg, bar, V):
//! the PID of Astrom & Murray, *Feedback Systems*, section 11.5 (filtered
//! derivative by backward Euler, clamping anti-windup; `control/pid.rs`),
//! seed 000 eq. (7) co-contraction `P_up = P0 - dP`, `P_down = P0 + dP`,
//! the hybrid estimator of seed 000 section 4 (eq. 2-6, 15), the force
//! schedule of Table 1, the impedance law eq. (14).

// Host-side measurement code: indices run over fixed four-point tables.
#![allow(clippy::indexing_slicing)]

use pam_core::control::cascade::CascadeConfig;
use pam_core::estimate::estimator::DifferentiatorConfig;
use pam_core::pipeline::Measurements;
use pam_core::plant::muscle::{DMSP20_FORCE, FORCE_FIT_CONTRACTION_MAX};
use pam_core::plant::pneumatics::null_swing;
use pam_core::plant::rig::{ArmConfig, PulleyGeometry};
use pam_core::presets::seed000::{SEED000_FORCE_LEVER, TABLE_1};
use pam_core::real::{DEG_PER_RAD, PA_PER_BAR};
use pam_core::Real;

/// A PID in paper units: `v = kp e + I + D`, `D` filtered, clamped output
/// and integrator (clamping anti-windup).
#[derive(Copy, Clone)]
pub struct FloorPid<T> {
    kp: T,
    /// `ki Ts`.
    ki_ts: T,
    /// `Tf / (Tf + Ts)` and `kd / (Tf + Ts)`.
    decay: T,
    kick: T,
    tf_ts_over_tf: T,
    lo: T,
    hi: T,
    integral: T,
    derivative: T,
    previous: T,
    primed: bool,
}

impl<T: Real> FloorPid<T> {
    fn new(gains: (T, T, T), tf: T, ts: T, limit: T) -> Self {
        Self {
            kp: gains.0,
            ki_ts: gains.1 * ts,
            decay: tf / (tf + ts),
            kick: gains.2 / (tf + ts),
            tf_ts_over_tf: if tf > T::zero() {
                (tf + ts) / tf
            } else {
                T::one()
            },
            lo: -limit,
            hi: limit,
            integral: T::zero(),
            derivative: T::zero(),
            previous: T::zero(),
            primed: false,
        }
    }

    /// One update for error `e` and derivative source `s` (the error, or
    /// the negated measurement).
    #[inline(always)]
    fn update(&mut self, e: T, s: T) -> T {
        if !self.primed {
            self.previous = s;
            self.primed = true;
        }
        self.derivative = self.decay * self.derivative + self.kick * (s - self.previous);
        self.previous = s;
        let v = self.kp * e + self.integral + self.derivative;
        if !((v > self.hi && e > T::zero()) || (v < self.lo && e < T::zero())) {
            self.integral = (self.integral + self.ki_ts * e).clamped(self.lo, self.hi);
        }
        v.clamped(self.lo, self.hi)
    }

    /// A PI (no derivative term): `v = kp e + I`.
    #[inline(always)]
    fn update_pi(&mut self, e: T) -> T {
        let v = self.kp * e + self.integral;
        if !((v > self.hi && e > T::zero()) || (v < self.lo && e < T::zero())) {
            self.integral = (self.integral + self.ki_ts * e).clamped(self.lo, self.hi);
        }
        v.clamped(self.lo, self.hi)
    }

    /// Takes over at output `u` for error `e` and derivative source `s`:
    /// the integrator carries `u - kp e` within the limits, the derivative
    /// state the rest (so that it has decayed to it at the next update).
    #[inline(always)]
    fn take_over(&mut self, u: T, e: T, s: T) {
        let u = u.clamped(self.lo, self.hi);
        let wanted = u - self.kp * e;
        self.integral = wanted.clamped(self.lo, self.hi);
        self.derivative = (wanted - self.integral) * self.tf_ts_over_tf;
        self.previous = s;
        self.primed = true;
    }
}

/// Co-contraction (eq. 7) and the two pressure PIs: `dP` (bar) in, valve
/// volts out; also the references (Pa).
#[derive(Copy, Clone)]
pub struct FloorTail<T> {
    p0: T,
    p_max: T,
    null: T,
    up: FloorPid<T>,
    down: FloorPid<T>,
}

impl<T: Real> FloorTail<T> {
    fn seed000() -> Self {
        let c = CascadeConfig::<T>::seed000();
        let (kp, ki) = c.pressure_gains;
        let swing = null_swing(c.null_voltage).expect("seed 000 null voltage");
        let pi = FloorPid::new((kp, ki, T::zero()), T::zero(), c.ts, swing);
        Self {
            p0: c.mean_pressure_bar,
            p_max: c.max_pressure_bar,
            null: c.null_voltage,
            up: pi,
            down: pi,
        }
    }

    /// Valve voltages for `dp_bar` at the measured pressures (Pa).
    #[inline(always)]
    fn step(&mut self, dp_bar: T, meas: &Measurements<T>) -> [T; 2] {
        let bar = T::lit(1.0 / PA_PER_BAR);
        let up = (self.p0 - dp_bar).clamped(T::zero(), self.p_max);
        let down = (self.p0 + dp_bar).clamped(T::zero(), self.p_max);
        [
            self.null + self.up.update_pi(up - meas.pressure_up * bar),
            self.null + self.down.update_pi(down - meas.pressure_down * bar),
        ]
    }
}

/// The seed 000 cascade: position PID (deg in, bar out), co-contraction,
/// two pressure PIs.
#[derive(Copy, Clone)]
pub struct CascadeFloor<T> {
    position: FloorPid<T>,
    tail: FloorTail<T>,
}

impl<T: Real> CascadeFloor<T> {
    pub fn seed000() -> Self {
        let c = CascadeConfig::<T>::seed000();
        Self {
            position: FloorPid::new(
                c.position_gains,
                c.position_derivative_filter,
                c.ts,
                c.mean_pressure_bar,
            ),
            tail: FloorTail::seed000(),
        }
    }

    #[inline(never)]
    pub fn tick(&mut self, setpoint: T, meas: &Measurements<T>) -> [T; 2] {
        let deg = T::lit(DEG_PER_RAD);
        let e = (setpoint - meas.angle) * deg;
        let dp = self.position.update(e, e);
        self.tail.step(dp, meas)
    }
}

/// A state-variable filter giving a signal's value, rate and acceleration.
#[derive(Copy, Clone)]
struct FloorFilter<T> {
    w2: T,
    two_zw: T,
    ts: T,
    value: T,
    rate: T,
    primed: bool,
}

impl<T: Real> FloorFilter<T> {
    fn seed000() -> Self {
        let c = DifferentiatorConfig::<T>::seed000();
        let w = T::two_pi() * c.cutoff_hz;
        Self {
            w2: w * w,
            two_zw: T::lit(2.0) * c.damping * w,
            ts: c.ts,
            value: T::zero(),
            rate: T::zero(),
            primed: false,
        }
    }

    /// `(value, rate, acceleration)` before the update.
    #[inline(always)]
    fn update(&mut self, x: T) -> (T, T, T) {
        if !self.primed {
            self.value = x;
            self.primed = true;
        }
        let (value, rate) = (self.value, self.rate);
        let acc = self.w2 * (x - value) - self.two_zw * rate;
        self.rate = rate + self.ts * acc;
        self.value = value + self.ts * self.rate;
        (value, rate, acc)
    }
}

/// The hybrid estimator of seed 000 section 4 on the 3 kg rig.
#[derive(Copy, Clone)]
struct FloorEstimator<T> {
    /// `S = sin_gain sin(theta) - cos_gain cos(theta)` (N m).
    sin_gain: T,
    cos_gain: T,
    inertia: T,
    friction: T,
    inv_lever: T,
    /// Pulley: `q = q0 -/+ r/L0 (theta - theta_c)`, torque `r (F_up - F_down)`.
    q0: T,
    r_over_l0: T,
    theta_c: T,
    radius: T,
    d: [T; 3],
    phi: [T; 5],
    angle: FloorFilter<T>,
    pressure: FloorFilter<T>,
    enter: T,
    leave: T,
    enter_samples: u32,
    leave_samples: u32,
    contact: bool,
    count: u32,
}

/// What the loops use of one estimate.
struct FloorEstimate<T> {
    static_torque: T,
    velocity: T,
    torque: T,
    force: T,
    contact: bool,
}

impl<T: Real> FloorEstimator<T> {
    fn seed000(tip_mass: f64) -> Self {
        let arm = ArmConfig::<T>::seed000(T::lit(tip_mass));
        let g = PulleyGeometry::<T>::seed000().expect("seed 000 pulley");
        let obs = pam_core::estimate::estimator::ContactObserverConfig::<T>::seed000();
        let [xa, ya] = arm.arm_cog;
        let [xt, yt] = arm.tip_position;
        Self {
            sin_gain: arm.gravity * (arm.arm_mass * xa + arm.tip_mass * xt),
            cos_gain: arm.gravity * (arm.arm_mass * ya + arm.tip_mass * yt),
            inertia: arm.inertia(),
            friction: arm.friction,
            inv_lever: T::one() / T::lit(SEED000_FORCE_LEVER),
            q0: g.neutral_contraction(),
            r_over_l0: g.lever_radius() / g.rest_length(),
            theta_c: g.neutral_angle(),
            radius: g.lever_radius(),
            d: DMSP20_FORCE.d.map(T::lit),
            phi: DMSP20_FORCE.phi.map(T::lit),
            angle: FloorFilter::seed000(),
            pressure: FloorFilter::seed000(),
            enter: obs.enter_force,
            leave: obs.leave_force,
            enter_samples: obs.enter_samples,
            leave_samples: obs.leave_samples,
            contact: false,
            count: 0,
        }
    }

    /// Seed 000 eq. (2)-(3): muscle force (N) at gauge `p` (Pa), contraction `q`.
    #[inline(always)]
    fn force(&self, p: T, q: T) -> T {
        let q = q.clamped(T::zero(), T::lit(FORCE_FIT_CONTRACTION_MAX));
        let [d1, d2, d3] = self.d;
        let [a, b, c, d, e] = self.phi;
        let p_bar = p.max(T::zero()) * T::lit(1.0 / PA_PER_BAR);
        ((d1 + q * (d2 + q * d3)) * p_bar + a + q * (b + q * (c + q * (d + q * e)))).max(T::zero())
    }

    #[inline(always)]
    fn update(&mut self, meas: &Measurements<T>) -> FloorEstimate<T> {
        let (_, velocity, acc) = self.angle.update(meas.angle);
        // the kernel's own sin/cos: a floor is a lower bound of the same computation
        let (s, c) = meas.angle.bounded_sin_cos();
        let static_torque = self.sin_gain * s - self.cos_gain * c;
        let dq = self.r_over_l0 * (meas.angle - self.theta_c);
        let pressure = self.radius
            * (self.force(meas.pressure_up, self.q0 - dq)
                - self.force(meas.pressure_down, self.q0 + dq));
        let newton = static_torque - self.inertia * acc - self.friction * velocity;
        let (filtered, _, _) = self.pressure.update(pressure);
        let residual = (newton - filtered) * self.inv_lever;
        let (crossing, needed) = if self.contact {
            (residual < self.leave, self.leave_samples)
        } else {
            (residual > self.enter, self.enter_samples)
        };
        self.count = if crossing { self.count + 1 } else { 0 };
        if self.count >= needed {
            self.contact = !self.contact;
            self.count = 0;
        }
        // seed 000: no cross-fade, tau_pres in contact, tau_newt free
        let torque = if self.contact { pressure } else { newton };
        FloorEstimate {
            static_torque,
            velocity,
            torque,
            force: (static_torque - torque) * self.inv_lever,
            contact: self.contact,
        }
    }
}

/// The seed 000 hybrid position/force loop (section 5): the estimator,
/// the position PID in free motion, Table 1's force PIDs blended by the
/// impact angle in contact, the force reference ramping to the force
/// set-point (30 N, 50 N from 5 s), co-contraction and the pressure PIs.
#[derive(Copy, Clone)]
pub struct HybridFloor<T> {
    estimator: FloorEstimator<T>,
    position: FloorPid<T>,
    force: [FloorPid<T>; 4],
    angles: [T; 4],
    weights: [T; 4],
    in_force: bool,
    last_dp: T,
    reference: T,
    step: T,
    margin: T,
    tick: u32,
    tail: FloorTail<T>,
}

impl<T: Real> HybridFloor<T> {
    pub fn seed000() -> Self {
        let c = CascadeConfig::<T>::seed000();
        let force = TABLE_1.map(|(_, (kp, ki, kd))| {
            FloorPid::new(
                (T::lit(kp), T::lit(ki), T::lit(kd)),
                T::lit(0.05),
                c.ts,
                T::lit(3.0),
            )
        });
        Self {
            estimator: FloorEstimator::seed000(3.0),
            position: CascadeFloor::seed000().position,
            force,
            angles: TABLE_1.map(|(deg, _)| T::lit(deg.to_radians())),
            weights: [T::zero(); 4],
            in_force: false,
            last_dp: T::zero(),
            reference: T::zero(),
            step: T::lit(100.0) * c.ts,
            margin: T::lit(1f64.to_radians()),
            tick: 0,
            tail: FloorTail::seed000(),
        }
    }

    #[inline(never)]
    pub fn tick(&mut self, setpoint: T, meas: &Measurements<T>) -> [T; 2] {
        let est = self.estimator.update(meas);
        let target = T::lit(if self.tick < 2500 { 30.0 } else { 50.0 });
        self.tick += 1;
        let deg = T::lit(DEG_PER_RAD);
        let pressing = est.contact && setpoint >= meas.angle - self.margin;
        if pressing && !self.in_force {
            // Table 1: the two angles around the impact share the weight.
            let a = meas.angle;
            let mut w = [T::zero(); 4];
            let (mut lo, mut hi) = (None::<usize>, None::<usize>);
            for (i, &x) in self.angles.iter().enumerate() {
                if x <= a && lo.map_or(true, |j| x > self.angles[j]) {
                    lo = Some(i);
                }
                if x >= a && hi.map_or(true, |j| x < self.angles[j]) {
                    hi = Some(i);
                }
            }
            match (lo, hi) {
                (Some(i), Some(j)) if self.angles[j] > self.angles[i] => {
                    let wj = (a - self.angles[i]) / (self.angles[j] - self.angles[i]);
                    w[i] = T::one() - wj;
                    w[j] = wj;
                }
                (Some(i), _) | (None, Some(i)) => w[i] = T::one(),
                (None, None) => w[0] = T::one(),
            }
            self.weights = w;
            for (pid, &wi) in self.force.iter_mut().zip(&w) {
                pid.integral = T::zero();
                pid.derivative = T::zero();
                pid.primed = false;
                if wi > T::zero() {
                    pid.take_over(self.last_dp, -est.force, -est.force);
                }
            }
            self.reference = T::zero();
            self.in_force = true;
        } else if !pressing && self.in_force {
            let e = (setpoint - meas.angle) * deg;
            self.position.take_over(self.last_dp, e, e);
            self.in_force = false;
        }
        let dp = if self.in_force {
            let e = self.reference - est.force;
            let mut dp = T::zero();
            for (pid, &w) in self.force.iter_mut().zip(&self.weights) {
                if w > T::zero() {
                    dp += w * pid.update(e, -est.force);
                }
            }
            dp
        } else {
            let e = (setpoint - meas.angle) * deg;
            self.position.update(e, e)
        };
        self.last_dp = dp;
        self.reference += (target - self.reference).clamped(-self.step, self.step);
        self.tail.step(dp, meas)
    }
}

/// The seed 000 impedance loop (section 6): the estimator, eq. (14)
/// without the interaction term, the torque PID on the negated torques,
/// co-contraction and the pressure PIs.
#[derive(Copy, Clone)]
pub struct ImpedanceFloor<T> {
    estimator: FloorEstimator<T>,
    /// `(I/M) K` per degree of error, `(I/M) B` per degree per second.
    stiffness: T,
    damping: T,
    inv_ts: T,
    previous: T,
    primed: bool,
    torque: FloorPid<T>,
    tail: FloorTail<T>,
}

impl<T: Real> ImpedanceFloor<T> {
    pub fn seed000() -> Self {
        let c = CascadeConfig::<T>::seed000();
        let estimator = FloorEstimator::seed000(3.0);
        let ratio = estimator.inertia / T::lit(0.5);
        Self {
            estimator,
            stiffness: ratio * T::lit(3.1),
            damping: ratio * T::zero(),
            inv_ts: T::one() / c.ts,
            previous: T::zero(),
            primed: false,
            torque: FloorPid::new(
                (T::lit(0.12), T::lit(0.6), T::lit(0.0024)),
                T::lit(0.01),
                c.ts,
                c.mean_pressure_bar,
            ),
            tail: FloorTail::seed000(),
        }
    }

    #[inline(never)]
    pub fn tick(&mut self, setpoint: T, meas: &Measurements<T>) -> [T; 2] {
        let est = self.estimator.update(meas);
        let deg = T::lit(DEG_PER_RAD);
        let reference_velocity = if self.primed {
            (setpoint - self.previous) * self.inv_ts
        } else {
            T::zero()
        };
        self.previous = setpoint;
        self.primed = true;
        let tau_ref = est.static_torque
            - self.stiffness * (setpoint - meas.angle) * deg
            - self.damping * (reference_velocity - est.velocity) * deg;
        let e = est.torque - tau_ref;
        let dp = self.torque.update(e, e);
        self.tail.step(dp, meas)
    }
}
