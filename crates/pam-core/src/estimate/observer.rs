//! The disturbance torque observer of seed 003 (Kastner, Gattringer, Bremer
//! & Naderer, *Modeling and control of a seven axes hybrid
//! electric/pneumatic robot arm*, section 2), per joint:
//!
//! ```text
//! Q_dis,i = K_O,i  integral( [M(q) q''^ + h(q, q'^) - Q]_i - Q_dis,i ) dt
//! ```
//!
//! `Q` is the nominal joint torque from the measured pressures and angles
//! (the actuators' models), `M q''^ + h` the torque the chain's model says
//! the measured motion needs (one RNEA call on the estimated velocity and
//! acceleration, plus the modelled viscous friction `d q'^` of each joint,
//! the `d q'` of seed 003's single joint). Their difference is what the nominal torques miss: model
//! errors, unmodelled friction and hysteresis, and external forces. The
//! observer is a first-order low-pass of that residual with bandwidth
//! `K_O,i` (1/s), discretised exactly for the sample time (`alpha = exp(-K_O
//! Ts)`, `Q_dis <- alpha Q_dis + (1 - alpha) r`), so a constant disturbance
//! is reached at the rate `K_O` whatever the sample time.
//!
//! The velocities and accelerations come from each joint's encoder through
//! the second-order state-variable filter of the seed 000 estimator
//! ([`Differentiator`]; seed 003 reads 17-bit absolute encoders). The
//! nominal torques go through the same filter, so that both sides of the
//! residual carry the same lag: with `q''^` filtered and `Q` not, the
//! residual holds the high-pass part of `Q` itself, `(F - 1) Q`, and fed
//! back it excites the pressure loops (the 7-axis arm limit-cycles at a
//! hold with `K_O = 20/s`). Seed 003 does not say how it filters; this is
//! our choice (docs/seed003.md).
//!
//! From the estimate, a sensorless estimate of a force at a tool point:
//! the disturbance is `J^T f` there, so `f` is its least-squares solution
//! `(J_v J_v^T + lambda 1)^-1 J_v Q_dis` over the translational Jacobian
//! (a 3 x 3 solve; `lambda` damps configurations where the tool cannot
//! push in some direction; redundant chains give the least-squares force).

use crate::dynamics::SerialChain;
use crate::error::{finite, non_negative, Error};
use crate::estimate::estimator::{Differentiator, DifferentiatorConfig};
use crate::real::Real;
use nalgebra::{Matrix3, SVector, Vector3};

/// Configuration of a [`DisturbanceObserver`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ObserverConfig<T, const N: usize> {
    /// The observer gains `K_O,i` (1/s), one per joint; 0 switches a joint's
    /// observer off.
    pub gains: SVector<T, N>,
    /// The encoders' velocity and acceleration filter (its sample time is
    /// the observer's).
    pub differentiator: DifferentiatorConfig<T>,
}

/// The disturbance observer of all joints of a chain (module docs).
#[derive(Copy, Clone, Debug)]
pub struct DisturbanceObserver<T, const N: usize> {
    model: SerialChain<T, N>,
    friction: SVector<T, N>,
    ts: T,
    alpha: SVector<T, N>,
    differentiators: [Differentiator<T>; N],
    nominal_filters: [Differentiator<T>; N],
    estimate: SVector<T, N>,
    velocity: SVector<T, N>,
}

impl<T: Real, const N: usize> DisturbanceObserver<T, N> {
    /// An observer on the controller's chain model `model` with viscous
    /// joint friction `friction` (N m s/rad per joint).
    pub fn new(
        config: ObserverConfig<T, N>,
        model: SerialChain<T, N>,
        friction: SVector<T, N>,
    ) -> Result<Self, Error> {
        for g in config.gains.iter() {
            non_negative("observer_gain", *g)?;
        }
        for d in friction.iter() {
            non_negative("friction", *d)?;
        }
        let d = Differentiator::new(config.differentiator)?;
        let ts = config.differentiator.ts;
        Ok(Self {
            model,
            friction,
            ts,
            alpha: config.gains.map(|k| (-k * ts).exp()),
            differentiators: [d; N],
            nominal_filters: [d; N],
            estimate: SVector::zeros(),
            velocity: SVector::zeros(),
        })
    }

    /// One sample: the measured joint positions and the nominal joint
    /// torques (N m) the actuators give in; the disturbance estimate out.
    /// A non-finite sample leaves the estimate and the filters as they are
    /// (a loop's gate has latched already).
    pub fn update(&mut self, q: &SVector<T, N>, nominal: &SVector<T, N>) -> SVector<T, N> {
        if !(q.iter().chain(nominal.iter()).all(|x| x.is_finite())) {
            return self.estimate;
        }
        let residual = self.residual(q, nominal);
        if residual.iter().all(|x| x.is_finite()) {
            for ((e, &r), &alpha) in self
                .estimate
                .iter_mut()
                .zip(residual.iter())
                .zip(self.alpha.iter())
            {
                *e = alpha * *e + (T::one() - alpha) * r;
            }
        }
        self.estimate
    }

    /// Starts the observer at rest at positions `q` (rad) with nominal
    /// torques `nominal` (N m): the filters primed there and the estimate
    /// already at the resting residual, so that a loop switched on with
    /// the observer feeding back does not first apply the ramp from zero
    /// to the disturbance it holds (a bumpless start).
    pub fn preset(&mut self, q: &SVector<T, N>, nominal: &SVector<T, N>) -> Result<(), Error> {
        for &x in q.iter() {
            finite("q", x)?;
        }
        for &x in nominal.iter() {
            finite("nominal", x)?;
        }
        self.reset();
        let residual = self.residual(q, nominal);
        for &r in residual.iter() {
            finite("q", r)?;
        }
        self.estimate = residual;
        Ok(())
    }

    /// `M q''^ + h + d q'^ - Q`, the filters advanced by one sample.
    fn residual(&mut self, q: &SVector<T, N>, nominal: &SVector<T, N>) -> SVector<T, N> {
        let mut qd = SVector::<T, N>::zeros();
        let mut qdd = SVector::<T, N>::zeros();
        for (((d, &x), v), a) in self
            .differentiators
            .iter_mut()
            .zip(q.iter())
            .zip(qd.iter_mut())
            .zip(qdd.iter_mut())
        {
            let out = d.update(x);
            *v = out.first;
            *a = out.second;
        }
        self.velocity = qd;
        let needed = self
            .model
            .inverse_dynamics(q, &qd, &qdd, None)
            .unwrap_or_else(|_| SVector::from_element(T::lit(f64::NAN)))
            + self.friction.component_mul(&qd);
        let ts = self.ts;
        let mut filtered = SVector::<T, N>::zeros();
        for ((f, d), &x) in filtered
            .iter_mut()
            .zip(self.nominal_filters.iter_mut())
            .zip(nominal.iter())
        {
            let o = d.update(x);
            *f = o.value + ts * (o.first + ts * o.second);
        }
        needed - filtered
    }

    /// The last disturbance estimate (N m per joint).
    pub fn estimate(&self) -> SVector<T, N> {
        self.estimate
    }

    /// The last velocity estimate (rad/s per joint).
    pub fn velocity(&self) -> SVector<T, N> {
        self.velocity
    }

    /// The force (N, base frame) at `point` on link `link` (link frame, m)
    /// that would explain the current disturbance estimate at joint
    /// positions `q`: damped least squares on the translational Jacobian
    /// (module docs), damping `lambda` (m^2).
    pub fn tool_force(
        &self,
        q: &SVector<T, N>,
        link: usize,
        point: &Vector3<T>,
        lambda: T,
    ) -> Result<Vector3<T>, Error> {
        non_negative("lambda", lambda)?;
        let jac = self.model.jacobian(q, link, point)?;
        let jv = jac.fixed_rows::<3>(0);
        let normal: Matrix3<T> = jv * jv.transpose() + Matrix3::identity() * lambda;
        let rhs = jv * self.estimate;
        normal
            .cholesky()
            .map(|c| c.solve(&rhs))
            .ok_or(Error::OutOfRange("jacobian"))
    }

    /// Clears the estimate and the filters.
    pub fn reset(&mut self) {
        for d in self
            .differentiators
            .iter_mut()
            .chain(self.nominal_filters.iter_mut())
        {
            d.reset();
        }
        self.estimate = SVector::zeros();
        self.velocity = SVector::zeros();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::seed003::seed003_chain;

    fn observer(gain: f64) -> DisturbanceObserver<f64, 7> {
        DisturbanceObserver::new(
            ObserverConfig {
                gains: SVector::from_element(gain),
                differentiator: DifferentiatorConfig {
                    ts: 0.5e-3,
                    cutoff_hz: 30.0,
                    damping: 1.0,
                },
            },
            seed003_chain().unwrap(),
            SVector::zeros(),
        )
        .unwrap()
    }

    #[test]
    fn a_constant_disturbance_is_reached_at_the_observer_rate() {
        // at rest at q, the actuators give g(q) - d: the residual is d,
        // and the estimate follows 1 - exp(-K_O t) exactly
        let k = 20.0;
        let mut o = observer(k);
        let q = SVector::<f64, 7>::from([0.1, 0.5, -0.2, 0.7, 0.3, 0.2, 0.0]);
        let d = SVector::<f64, 7>::from([0.5, -2.0, 0.3, 1.0, -0.2, 0.1, 0.05]);
        let nominal = o.model.gravity_torques(&q) - d;
        for step in 1..=400 {
            let e = o.update(&q, &nominal);
            let t = step as f64 * 0.5e-3;
            let expected = d * (1.0 - (-k * t).exp());
            assert!(
                (e - expected).norm() < 1e-9 * d.norm() + 1e-12,
                "step {step}: {e} vs {expected}"
            );
        }
    }

    #[test]
    fn a_preset_observer_starts_at_the_resting_disturbance() {
        let mut o = observer(20.0);
        let q = SVector::<f64, 7>::from([0.1, 0.5, -0.2, 0.7, 0.3, 0.2, 0.0]);
        let d = SVector::<f64, 7>::from([0.5, -2.0, 0.3, 1.0, -0.2, 0.1, 0.05]);
        let nominal = o.model.gravity_torques(&q) - d;
        o.preset(&q, &nominal).unwrap();
        assert!((o.estimate() - d).norm() < 1e-12);
        for _ in 0..100 {
            let e = o.update(&q, &nominal);
            assert!((e - d).norm() < 1e-9, "{e} vs {d}");
        }
        let mut bad = q;
        bad[2] = f64::NAN;
        assert_eq!(o.preset(&bad, &nominal), Err(Error::NonFinite("q")));
        assert_eq!(
            o.preset(&q, &SVector::from_element(f64::INFINITY)),
            Err(Error::NonFinite("nominal"))
        );
    }

    #[test]
    fn a_tool_force_is_recovered_from_its_joint_torques() {
        // the disturbance J^T f of a force at the tool gives f back
        let mut o = observer(1000.0);
        let q = SVector::<f64, 7>::from([0.2, 0.6, -0.3, 0.8, 0.4, 0.3, -0.1]);
        let point = Vector3::new(0.0, 0.0, 0.07);
        let f = Vector3::new(5.0, -3.0, 8.0);
        let jac = o.model.jacobian(&q, 6, &point).unwrap();
        let wrench = nalgebra::SVector::<f64, 6>::from([f.x, f.y, f.z, 0.0, 0.0, 0.0]);
        let nominal = o.model.gravity_torques(&q) - jac.transpose() * wrench;
        for _ in 0..200 {
            o.update(&q, &nominal);
        }
        let back = o.tool_force(&q, 6, &point, 0.0).unwrap();
        assert!((back - f).norm() < 1e-6, "{back} vs {f}");
        assert_eq!(
            o.tool_force(&q, 9, &point, 0.0).err(),
            Some(Error::OutOfRange("link"))
        );
    }

    #[test]
    fn bad_gains_and_samples() {
        let cfg = ObserverConfig {
            gains: SVector::<f64, 7>::from_element(-1.0),
            differentiator: DifferentiatorConfig {
                ts: 0.5e-3,
                cutoff_hz: 30.0,
                damping: 1.0,
            },
        };
        assert_eq!(
            DisturbanceObserver::new(cfg, seed003_chain().unwrap(), SVector::zeros()).err(),
            Some(Error::Negative("observer_gain"))
        );
        let mut good = cfg;
        good.gains = SVector::from_element(1.0);
        assert_eq!(
            DisturbanceObserver::new(good, seed003_chain().unwrap(), SVector::from_element(-0.1))
                .err(),
            Some(Error::Negative("friction"))
        );
        let mut o = observer(10.0);
        let q = SVector::<f64, 7>::zeros();
        o.update(&q, &SVector::from_element(1.0));
        let before = o.estimate();
        o.update(&q, &SVector::from_element(f64::NAN));
        assert_eq!(o.estimate(), before);
    }
}
