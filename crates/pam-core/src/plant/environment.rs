//! What an arm touches at a force-sensor site, evaluated as the plant
//! steps (besides the held wrenches of [`Arm::set_external_wrench`]): a
//! simulated human holding the handle, or a wall.
//!
//! * **The human** (Yu, Rosen, Li, *PID admittance control for an upper
//!   limb exoskeleton*, section III): per base-frame axis a second-order
//!   impedance pushing the site towards the human's own target `r(t)`,
//!   `f(s) = K_m / (T_m^2 s^2 + 2 xi_m T_m s + 1) (r(s) - x(s))` (N from
//!   m). That filter is [`AdmittanceFilter`] with `M = T_m^2 / K_m`,
//!   `C = 2 xi_m T_m / K_m`, `K = 1 / K_m`, discretised once (exact
//!   zero-order hold) at the plant step `dt`; the force is held over each
//!   step and advanced after it ([`Environment::advance`], from
//!   [`Simulated::after_step`](crate::sim::simulator::Simulated::after_step)),
//!   as the muscles' hysteresis is. The target is a path of timed points,
//!   linearly interpolated, held before the first and after the last.
//! * **A wall**: a frictionless one-sided spring-damper on a plane
//!   (a point on it and its unit normal out into free space): with the
//!   penetration `delta = n . (p_0 - p) > 0`, the force on the site is
//!   `f = max(0, k delta - c n . p') n` (it pushes, never pulls; Hunt &
//!   Crossley, *Coefficient of restitution interpreted as damping in
//!   vibroimpact*, discuss why the clamp), evaluated in the derivatives.
//!
//! Both act as a pure force at the site's point (no moment).
//!
//! [`Arm::set_external_wrench`]: crate::plant::arm::Arm::set_external_wrench

use crate::error::{finite, non_negative, positive, Error};
use crate::pipeline::Wrench;
use crate::real::Real;
use crate::task::admittance::{AdmittanceFilter, AxisImpedance};
use crate::task::pid_admittance::HumanArm;
use nalgebra::Vector3;

/// Most points of a human's path.
pub const MAX_PATH_POINTS: usize = 32;

/// The simulated human at a site (module docs).
#[derive(Copy, Clone, Debug)]
pub struct Human<T> {
    arm: HumanArm<T>,
    filter: AdmittanceFilter<T, 3>,
    times: [T; MAX_PATH_POINTS],
    points: [Vector3<T>; MAX_PATH_POINTS],
    len: usize,
    dt: T,
    steps: u64,
    force: Vector3<T>,
}

impl<T: Real> Human<T> {
    /// A human of impedance `arm` (`K_m` N/m, `T_m` s, `xi_m`) following
    /// `path` (time (s), base-frame point (m)), times increasing, advanced
    /// every plant step `dt` (s). At rest: no force until the first step.
    /// `Err(BufferLength("path"))` for no point or more than
    /// [`MAX_PATH_POINTS`], `Inconsistent("path")` for times not
    /// increasing, `NonFinite("path")`, and the model's
    /// `NotPositive("gain" | "time_constant" | "damping_ratio" | "dt")`.
    pub fn new(arm: HumanArm<T>, path: &[(T, Vector3<T>)], dt: T) -> Result<Self, Error> {
        let k = positive("gain", arm.gain)?;
        let t = positive("time_constant", arm.time_constant)?;
        let xi = positive("damping_ratio", arm.damping_ratio)?;
        positive("dt", dt)?;
        if path.is_empty() || path.len() > MAX_PATH_POINTS {
            return Err(Error::BufferLength("path"));
        }
        let mut times = [T::zero(); MAX_PATH_POINTS];
        let mut points = [Vector3::zeros(); MAX_PATH_POINTS];
        for ((ti, pi), (time, point)) in times.iter_mut().zip(points.iter_mut()).zip(path) {
            if !(time.is_finite() && point.iter().all(|x| x.is_finite())) {
                return Err(Error::NonFinite("path"));
            }
            *ti = *time;
            *pi = *point;
        }
        if path.windows(2).any(|w| match w {
            [a, b] => b.0 <= a.0,
            _ => false,
        }) {
            return Err(Error::Inconsistent("path"));
        }
        let axis = AxisImpedance {
            mass: t * t / k,
            damping: T::lit(2.0) * xi * t / k,
            stiffness: T::one() / k,
        };
        Ok(Self {
            arm,
            filter: AdmittanceFilter::new([axis; 3], dt)?,
            times,
            points,
            len: path.len(),
            dt,
            steps: 0,
            force: Vector3::zeros(),
        })
    }

    /// The impedance.
    pub fn arm(&self) -> &HumanArm<T> {
        &self.arm
    }

    /// The plant step the filter runs at (s).
    pub fn dt(&self) -> T {
        self.dt
    }

    /// The path's points `(time, point)`.
    pub fn path(&self) -> impl Iterator<Item = (T, Vector3<T>)> + '_ {
        self.times
            .iter()
            .copied()
            .zip(self.points.iter().copied())
            .take(self.len)
    }

    /// The target `r(t)` (m): the path interpolated linearly in time.
    pub fn target(&self, time: T) -> Vector3<T> {
        let mut last = self.points.first().copied().unwrap_or_else(Vector3::zeros);
        let mut last_t = self.times.first().copied().unwrap_or_else(T::zero);
        for (&t, &p) in self.times.iter().zip(self.points.iter()).take(self.len) {
            if time <= t {
                if t <= last_t {
                    return p;
                }
                let s = (time - last_t) / (t - last_t);
                return last + (p - last) * s.max(T::zero());
            }
            last = p;
            last_t = t;
        }
        last
    }

    /// The time the human has reached (s): steps taken times `dt`.
    pub fn time(&self) -> T {
        T::lit(self.steps as f64) * self.dt
    }

    /// The force it applies now (N, base frame).
    pub fn force(&self) -> Vector3<T> {
        self.force
    }

    /// The filter fed the error `r(t) - x` with the site at `position` at
    /// the human's time; returns the filter's output now.
    fn feed(&mut self, position: &Vector3<T>) -> Vector3<T> {
        // a 3-axis filter's vectors are `Vector3`s
        self.filter.step(&(self.target(self.time()) - position))
    }

    /// After one plant step, the site at `position`: time moves on by `dt`,
    /// the error there enters the filter, and its output (the response to
    /// the errors held over the steps before) is the force over the next
    /// step. A non-finite position holds the filter.
    fn advance(&mut self, position: &Vector3<T>) {
        self.steps += 1;
        self.force = self.feed(position);
    }

    /// Back to time zero at rest with the site at `position`: no force
    /// over the first step, the error now fed for the next.
    fn restart(&mut self, position: &Vector3<T>) {
        self.filter.reset();
        self.steps = 0;
        self.force = self.feed(position);
    }
}

/// A frictionless one-sided spring-damper plane (module docs).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Wall<T> {
    point: Vector3<T>,
    normal: Vector3<T>,
    stiffness: T,
    damping: T,
}

impl<T: Real> Wall<T> {
    /// The plane through `point` (m, base frame) with `normal` (pointing
    /// into free space; normalised here), `stiffness` (N/m, positive) and
    /// `damping` (N s/m, not negative). `Err(NonFinite("point" |
    /// "normal"))`, `NotPositive("normal")` for a zero normal, and the
    /// gains' errors.
    pub fn new(
        point: Vector3<T>,
        normal: Vector3<T>,
        stiffness: T,
        damping: T,
    ) -> Result<Self, Error> {
        if !point.iter().all(|x| x.is_finite()) {
            return Err(Error::NonFinite("point"));
        }
        if !normal.iter().all(|x| x.is_finite()) {
            return Err(Error::NonFinite("normal"));
        }
        let length = normal.norm();
        if length <= T::zero() {
            return Err(Error::NotPositive("normal"));
        }
        Ok(Self {
            point,
            normal: normal / length,
            stiffness: positive("stiffness", finite("stiffness", stiffness)?)?,
            damping: non_negative("damping", finite("damping", damping)?)?,
        })
    }

    /// A point on the plane (m).
    pub fn point(&self) -> Vector3<T> {
        self.point
    }

    /// The unit normal, into free space.
    pub fn normal(&self) -> Vector3<T> {
        self.normal
    }

    /// Stiffness (N/m).
    pub fn stiffness(&self) -> T {
        self.stiffness
    }

    /// Damping (N s/m).
    pub fn damping(&self) -> T {
        self.damping
    }

    /// The force on a site at `position` moving at `velocity` (N).
    pub fn force(&self, position: &Vector3<T>, velocity: &Vector3<T>) -> Vector3<T> {
        let depth = self.normal.dot(&(self.point - position));
        if depth <= T::zero() {
            return Vector3::zeros();
        }
        let push = self.stiffness * depth - self.damping * self.normal.dot(velocity);
        self.normal * push.max(T::zero())
    }
}

/// What touches one site.
#[derive(Copy, Clone, Debug, Default)]
pub enum Environment<T> {
    /// Nothing.
    #[default]
    Free,
    /// A simulated human.
    Human(Human<T>),
    /// A wall.
    Wall(Wall<T>),
}

impl<T: Real> Environment<T> {
    /// True unless [`Environment::Free`].
    pub fn touches(&self) -> bool {
        !matches!(self, Environment::Free)
    }

    /// The wrench it puts on a site at `position` moving at `velocity`
    /// (base frame): a force at the point, no moment.
    pub fn wrench(&self, position: &Vector3<T>, velocity: &Vector3<T>) -> Wrench<T> {
        let f = match self {
            Environment::Free => Vector3::zeros(),
            Environment::Human(h) => h.force(),
            Environment::Wall(w) => w.force(position, velocity),
        };
        Wrench::from([f.x, f.y, f.z, T::zero(), T::zero(), T::zero()])
    }

    /// After a plant step with the site at `position`: the human's filter
    /// commits its step.
    pub fn advance(&mut self, position: &Vector3<T>) {
        if let Environment::Human(h) = self {
            h.advance(position);
        }
    }

    /// At a run's start with the site at `position`: the human back to
    /// time zero, at rest.
    pub fn restart(&mut self, position: &Vector3<T>) {
        if let Environment::Human(h) = self {
            h.restart(position);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    #[test]
    fn the_wall_pushes_by_hand_computed_forces_and_never_pulls() {
        let wall = Wall::new(
            Vector3::new(0.5, 0.0, 0.0),
            Vector3::new(-2.0, 0.0, 0.0),
            1000.0,
            20.0,
        )
        .unwrap();
        // 1 cm inside, moving in at 0.1 m/s: 1000 * 0.01 + 20 * 0.1 = 12 N along -x
        let f = wall.force(&Vector3::new(0.51, 0.3, -0.2), &Vector3::new(0.1, 0.5, 0.0));
        assert!((f - Vector3::new(-12.0, 0.0, 0.0)).norm() < 1e-12, "{f}");
        // moving out fast: the damper would pull; the wall gives zero
        let f = wall.force(&Vector3::new(0.51, 0.0, 0.0), &Vector3::new(-1.0, 0.0, 0.0));
        assert_eq!(f, Vector3::zeros());
        // outside: nothing
        assert_eq!(
            wall.force(&Vector3::new(0.49, 0.0, 0.0), &Vector3::new(1.0, 0.0, 0.0)),
            Vector3::zeros()
        );
        assert_eq!(
            Wall::new(Vector3::zeros(), Vector3::zeros(), 1.0, 0.0).err(),
            Some(Error::NotPositive("normal"))
        );
        assert_eq!(
            Wall::new(Vector3::zeros(), Vector3::x(), 0.0, 0.0).err(),
            Some(Error::NotPositive("stiffness"))
        );
    }

    /// The human held away from its fixed target by a constant error `e`
    /// pushes with the continuous step response of
    /// `K_m / (T^2 s^2 + 2 xi T s + 1)`: under-damped
    /// `K_m e (1 - e^{-xi w t} (cos w_d t + xi / sqrt(1 - xi^2) sin w_d t))`,
    /// `w = 1/T`, `w_d = w sqrt(1 - xi^2)`.
    #[test]
    fn the_human_follows_the_continuous_second_order_step() {
        let arm = HumanArm {
            gain: 300.0,
            time_constant: 0.1,
            damping_ratio: 0.4,
        };
        let dt = 1e-3;
        let target = Vector3::new(0.1, -0.05, 0.02);
        let mut env = Environment::Human(Human::new(arm, &[(0.0, target)], dt).unwrap());
        let x = Vector3::zeros();
        env.restart(&x);
        let (w, xi) = (1.0 / arm.time_constant, arm.damping_ratio);
        let wd = w * (1.0f64 - xi * xi).sqrt();
        for k in 1..=600 {
            env.advance(&x);
            let t = k as f64 * dt;
            let step = 1.0
                - (-xi * w * t).exp()
                    * ((wd * t).cos() + xi / (1.0 - xi * xi).sqrt() * (wd * t).sin());
            let f = env.wrench(&x, &x);
            for (fi, ei) in f.iter().zip(target.iter()) {
                assert!((fi - arm.gain * ei * step).abs() < 1e-9, "t = {t}: {f}");
            }
        }
        // a moving target, interpolated; restart clears the force
        let path = [
            (0.0, Vector3::zeros()),
            (1.0, Vector3::new(1.0, 2.0, 0.0)),
            (2.0, Vector3::new(1.0, 2.0, 4.0)),
        ];
        let h = Human::new(arm, &path, dt).unwrap();
        assert_eq!(h.target(-1.0), Vector3::zeros());
        assert!((h.target(0.25) - Vector3::new(0.25, 0.5, 0.0)).norm() < 1e-15);
        assert!((h.target(1.5) - Vector3::new(1.0, 2.0, 2.0)).norm() < 1e-15);
        assert_eq!(h.target(3.0), Vector3::new(1.0, 2.0, 4.0));
        env.restart(&x);
        assert_eq!(env.wrench(&x, &x), Wrench::zeros());
        let back = [(1.0, Vector3::zeros()), (1.0, Vector3::zeros())];
        assert_eq!(
            Human::new(arm, &back, dt).err(),
            Some(Error::Inconsistent("path"))
        );
        assert_eq!(
            Human::new(arm, &[], dt).err(),
            Some(Error::BufferLength("path"))
        );
    }

    /// On the arm a wall acts as the same wrench held at the site would:
    /// the readings, the contact wrench and the derivatives agree.
    #[test]
    fn on_the_arm_a_wall_is_its_wrench_at_the_site() {
        use crate::plant::arm::ArmState;
        use crate::presets::seed004::seed004_arm;
        use crate::sim::integrate::Plant;
        use nalgebra::Point3;
        let mut arm = seed004_arm::<f64>().unwrap();
        let q = SVector::<f64, 7>::from([0.5, 0.2, 0.1, 1.2, 0.1, 0.2, 0.1]);
        let qd = SVector::<f64, 7>::from([0.3, -0.2, 0.1, 0.4, 0.0, 0.1, -0.1]);
        let site = arm.sites()[0].unwrap();
        let p = (arm.chain().forward_kinematics(&q)[site.link] * Point3::from(site.point)).coords;
        let v = (arm.chain().jacobian(&q, site.link, &site.point).unwrap() * qd)
            .fixed_rows::<3>(0)
            .into_owned();
        let wall = Wall::new(p + Vector3::new(0.0, 0.0, 0.01), Vector3::z(), 2000.0, 30.0).unwrap();
        let expected = (2000.0 * 0.01 - 30.0 * v.z).max(0.0);
        let (mut x, _) = arm.equilibrium(&q, 3e5).unwrap();
        x.row_mut(1).copy_from(&qd.transpose());
        let mut held = arm;
        held.set_external_wrench(0, Wrench::from([0.0, 0.0, expected, 0.0, 0.0, 0.0]))
            .unwrap();
        arm.set_environment(0, Environment::Wall(wall)).unwrap();
        assert!((arm.contact_wrenches(&x)[0][2] - expected).abs() < 1e-9);
        assert!(
            (arm.true_readings(&x).wrenches[0] - held.true_readings(&x).wrenches[0]).norm() < 1e-9
        );
        let command = arm.idle_command();
        let (a, b): (ArmState<f64, 7>, ArmState<f64, 7>) = (
            arm.derivatives(&x, &command),
            held.derivatives(&x, &command),
        );
        assert!((a - b).norm() < 1e-9 * (1.0 + b.norm()), "{a} vs {b}");
        assert_eq!(
            arm.set_environment(3, Environment::Free).err(),
            Some(Error::OutOfRange("site"))
        );
    }
}
