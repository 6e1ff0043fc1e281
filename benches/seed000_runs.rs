// The seed 000 runs the tick benches replay (`benches/ticks.rs`) and the
// instruction counter counts (`crates/pam-core/examples/tick_calls.rs`):
// the flagship (Fig. 8 rig with a 3 kg tip, cascade, ramp 30 -> 40 deg),
// the hybrid loop in free motion and pushing on the lower stop, the
// impedance loop ramping into it; each recorded as the controller read it.
// Spliced in with `include!` as a module: the including module defines the
// `logging.rs` adapter and `replay_limits` (itself included) and
// `use seed000_runs::*`.

// Host-side set-up: a configuration the kernel rejects is a bug here.
#[allow(clippy::expect_used)]
mod seed000_runs {
    use super::{replay_limits, Logging};
    use pam_core::control::cascade::{CascadeConfig, CascadePositionLoop};
    use pam_core::control::hybrid::{HybridConfig, HybridLoop};
    use pam_core::control::impedance::{ImpedanceConfig, ImpedanceLoop};
    use pam_core::estimate::estimator::{HybridEstimatorConfig, RigModel};
    use pam_core::pipeline::{Actuation, ControlLoop, Loop, Measurements, Saturation, Stage};
    use pam_core::plant::hysteresis::MaxwellSlipConfig;
    use pam_core::plant::muscle::Dmsp20;
    use pam_core::plant::rig::{PulleyGeometry, RigConfig, RigState};
    use pam_core::presets::seed000::Seed000Rig;
    use pam_core::real::Finite;
    use pam_core::sim::sensors::{SensorConfig, Sensors};
    use pam_core::sim::setpoint::{Reference, Setpoint};
    use pam_core::sim::{Layout, Simulator, Trace, DEFAULT_PLANT_DT};
    use pam_core::Real;

    /// Control ticks in one simulated second at Ts = 2 ms.
    pub(super) const TICKS_PER_SECOND: usize = 500;
    /// Length of the recorded input sequence the per-tick benchmarks cycle through.
    pub(super) const RECORDED_TICKS: usize = 400;

    /// Everything one run of the flagship scenario starts from; all `Copy`, so
    /// each benchmark iteration starts from a fresh copy.
    #[derive(Copy, Clone)]
    pub(super) struct Flagship<T: Real> {
        pub(super) sim: Simulator<T, Seed000Rig<T>, Sensors<T>>,
        pub(super) control: CascadePositionLoop<T>,
        pub(super) setpoint: Setpoint<T, 1>,
        pub(super) state: RigState<T>,
    }

    /// Seed 000 rig with a 3 kg tip at rest at 30 deg (P0 = 3 bar, bumpless
    /// preset), set-point ramping to 40 deg at 20 deg/s from t = 0.1 s;
    /// no hysteresis, RK4 at the default step.
    pub(super) fn flagship<T: Real>() -> Flagship<T> {
        flagship_with(false, None)
    }

    /// [`flagship`] with the seed 000 muscle hysteresis or not (the Python
    /// rig's default has it), by RK4 at the default step or by
    /// Dormand-Prince 5(4) at `tolerance`.
    pub(super) fn flagship_with<T: Real>(hysteresis: bool, tolerance: Option<f64>) -> Flagship<T> {
        let mut config = RigConfig::seed000(T::lit(3.0)).expect("seed 000 rig config");
        if hysteresis {
            config = config.with_hysteresis(MaxwellSlipConfig::seed000());
        }
        let rig = Seed000Rig::new(config).expect("seed 000 rig is valid");
        let sensors = Sensors::new(SensorConfig::seed000()).expect("seed 000 sensors are valid");
        let sim = match tolerance {
            None => Simulator::new(rig, sensors, T::lit(DEFAULT_PLANT_DT)),
            // steps up to a tick, as `pam.simulate` takes them (none crosses one)
            Some(tol) => Simulator::error_controlled(rig, sensors, T::lit(tol), T::lit(f64::INFINITY)),
        }
        .expect("the stepping is valid");
        let cfg = CascadeConfig::<T>::seed000();
        let mut control = cfg.build().expect("seed 000 cascade is valid");
        let start = T::lit(30f64.to_radians());
        let (state, dp) = sim
            .plant()
            .equilibrium(start, T::lit(3e5))
            .expect("30 deg is reachable with a 3 kg tip");
        control
            .preset_pressure_difference(dp)
            .expect("equilibrium dP is finite");
        let setpoint = Setpoint::new(start, cfg.ts)
            .and_then(|s| s.with_slope(T::lit(20f64.to_radians())))
            .and_then(|s| s.then_at(T::lit(0.1), T::lit(40f64.to_radians())))
            .expect("ramp set-point is valid");
        Flagship {
            sim,
            control,
            setpoint,
            state,
        }
    }

    /// One tick's inputs as the controller saw them in a closed-loop run.
    pub(super) type TickInputs<T> = (T, Measurements<T>);

    /// Runs the flagship scenario for `RECORDED_TICKS` ticks, recording what
    /// the controller read (set-point, quantised angle, noisy pressures).
    pub(super) fn record_inputs<T: Real>() -> Vec<TickInputs<T>> {
        let Flagship {
            sim,
            mut control,
            setpoint,
            state,
        } = flagship::<T>();
        record_run(sim.plant(), &mut control, setpoint, state, RECORDED_TICKS)
    }

    /// Runs `control` in the simulator against `rig` from `state` for `ticks`
    /// ticks, recording what the controller read.
    pub(super) fn record_run<T: Real, L, const N: usize>(
        rig: &Seed000Rig<T>,
        control: &mut L,
        mut setpoint: Setpoint<T, N>,
        mut state: RigState<T>,
        ticks: usize,
    ) -> Vec<TickInputs<T>>
    where
        L: Loop<T, Setpoint = T, Measurements = Measurements<T>, Command = Actuation<T>>,
    {
        let sensors = Sensors::new(SensorConfig::seed000()).expect("seed 000 sensors are valid");
        let mut sim =
            Simulator::new(*rig, sensors, T::lit(DEFAULT_PLANT_DT)).expect("plant_dt is valid");
        let mut logging = Logging::new(control, ticks);
        let mut buffers = TraceBuffer::new(&sim, &logging, &setpoint, ticks);
        sim.run(
            &mut logging,
            &mut setpoint,
            &mut state,
            &mut buffers.trace(),
            ticks,
        )
        .expect("recording run is consistent");
        assert!(logging.fault().is_none(), "recording run faulted");
        logging.log
    }

    /// A caller-owned trace buffer, allocated once.
    pub(super) struct TraceBuffer<T> {
        data: Vec<T>,
        layout: Layout,
    }

    impl<T: Real> TraceBuffer<T> {
        pub(super) fn new<L, R>(
            sim: &Simulator<T, Seed000Rig<T>, Sensors<T>>,
            control: &L,
            setpoint: &R,
            ticks: usize,
        ) -> Self
        where
            L: Loop<T, Measurements = Measurements<T>, Command = Actuation<T>>,
            R: Reference<T>,
        {
            let layout = sim.layout(control, setpoint);
            Self {
                data: vec![T::zero(); layout.width() * ticks],
                layout,
            }
        }

        pub(super) fn trace(&mut self) -> Trace<'_, T> {
            Trace::new(&mut self.data, self.layout, 1).expect("the buffer fits the layout")
        }
    }

    /// Simulates one second from a fresh copy of `start`; returns the final
    /// true angle (rad).
    pub(super) fn simulate_one_second<T: Real>(mut run: Flagship<T>, buffer: &mut TraceBuffer<T>) -> T {
        run.sim
            .run(
                &mut run.control,
                &mut run.setpoint,
                &mut run.state,
                &mut buffer.trace(),
                TICKS_PER_SECOND,
            )
            .expect("flagship run is consistent");
        assert!(run.control.fault().is_none(), "the flagship run faulted");
        run.state.x // the angle
    }

    /// The estimator's model of the seed 000 rig with the 3 kg tip it carries.
    pub(super) type Model<T> = RigModel<T, Dmsp20<T>, PulleyGeometry<T>>;
    pub(super) type Hybrid<T> = HybridLoop<T, Dmsp20<T>, PulleyGeometry<T>>;
    pub(super) type Impedance<T> = ImpedanceLoop<T, Dmsp20<T>, PulleyGeometry<T>>;

    /// Tip mass of the interaction benches (kg), known to the estimator.
    pub(super) const INTERACTION_TIP_MASS: f64 = 3.0;
    /// Lower stop of the contact scenarios (deg): seed 000 Fig. 9's obstacle.
    pub(super) const BLOCKED_STOP_DEG: f64 = 61.5;

    pub(super) fn estimator_model<T: Real>() -> Model<T> {
        RigModel::seed000(T::lit(INTERACTION_TIP_MASS)).expect("seed 000 estimator model is valid")
    }

    /// A one-joint loop with [`replay_limits`] (`benches/arm7.rs`).
    pub(super) fn replayable<T: Real, S: Stage<T>>(control: ControlLoop<T, S>) -> ControlLoop<T, S>
    where
        S::Out: Finite + Saturation,
    {
        control
            .with_measurement_limits(replay_limits())
            .expect("the replay limits are valid")
    }

    pub(super) fn seed000_hybrid<T: Real>() -> Hybrid<T> {
        HybridConfig::seed000(HybridEstimatorConfig::seed000(estimator_model()))
            .and_then(|c| c.build())
            .expect("seed 000 hybrid loop is valid")
    }

    pub(super) fn seed000_impedance<T: Real>() -> Impedance<T> {
        ImpedanceConfig::seed000(HybridEstimatorConfig::seed000(estimator_model()))
            .build()
            .expect("seed 000 impedance loop is valid")
    }

    /// The 3 kg seed 000 rig, optionally with the lower stop at `lower_deg`.
    pub(super) fn interaction_rig<T: Real>(lower_deg: Option<f64>) -> Seed000Rig<T> {
        let mut cfg = RigConfig::seed000(T::lit(INTERACTION_TIP_MASS)).expect("seed 000 rig config");
        if let Some(deg) = lower_deg {
            cfg.stops.lower = T::lit(deg.to_radians());
        }
        Seed000Rig::new(cfg).expect("interaction rig is valid")
    }

    /// From rest at `start_deg`, slope-limited steps `(time s, target deg)` at
    /// `slope_deg_s`; the rest state and its pressure difference (Pa).
    pub(super) fn interaction_scenario<T: Real>(
        rig: &Seed000Rig<T>,
        start_deg: f64,
        slope_deg_s: f64,
        steps: &[(f64, f64)],
    ) -> (Setpoint<T, 4>, RigState<T>, T) {
        let rad = |d: f64| T::lit(d.to_radians());
        let mut setpoint = Setpoint::new(rad(start_deg), T::lit(0.002))
            .and_then(|s| s.with_slope(rad(slope_deg_s)))
            .expect("interaction set-point is valid");
        for &(time, target) in steps {
            setpoint = setpoint
                .then_at(T::lit(time), rad(target))
                .expect("interaction set-point step is valid");
        }
        let (state, dp) = rig
            .equilibrium(rad(start_deg), T::lit(3e5))
            .expect("start angle is reachable");
        (setpoint, state, dp)
    }

    /// Free motion: 40 -> 50 deg at 0.2 s, back to 40 deg at 1.6 s, at
    /// 10 deg/s; 3 s, so the recording ends at rest where it starts and cycles
    /// without a jump. (At 20 deg/s the differentiator's lag alone pushes the
    /// contact observer's residual past its 15 N threshold at the start of a
    /// ramp, and the loop would run the force PID in free air for 58 ms.)
    pub(super) fn record_hybrid_free<T: Real>() -> Vec<TickInputs<T>> {
        let rig = interaction_rig::<T>(None);
        let (setpoint, state, dp) = interaction_scenario(&rig, 40.0, 10.0, &[(0.2, 50.0), (1.6, 40.0)]);
        let mut control = seed000_hybrid::<T>();
        control
            .preset_pressure_difference(dp)
            .expect("equilibrium dP is finite");
        record_run(&rig, &mut control, setpoint, state, 1500)
    }

    /// Ramps from 55 deg toward 64 deg into the stop at 61.5 deg; returns
    /// `window` ticks of the run from `skip` on.
    pub(super) fn record_blocked<T: Real, L>(
        mut control: L,
        preset: impl Fn(&mut L, T),
        skip: usize,
        window: usize,
    ) -> Vec<TickInputs<T>>
    where
        L: Loop<T, Setpoint = T, Measurements = Measurements<T>, Command = Actuation<T>>,
    {
        let rig = interaction_rig::<T>(Some(BLOCKED_STOP_DEG));
        let (setpoint, state, dp) = interaction_scenario(&rig, 55.0, 20.0, &[(0.0, 64.0)]);
        preset(&mut control, dp);
        let mut out = record_run(&rig, &mut control, setpoint, state, skip + window);
        out.drain(..skip);
        out
    }
}
use seed000_runs::*;
