//! Closed-loop simulation: the integrators ([`integrate`]: fixed-step RK4,
//! the error-controlled Dormand-Prince 5(4) pair), the
//! set-point generators ([`setpoint`]), sensor models ([`sensors`]),
//! seeded noise ([`noise`]), the simulator that ticks a loop against any
//! plant ([`simulator`]) and the traces it records ([`trace`]).

pub mod integrate;
pub mod noise;
pub mod sensors;
pub mod setpoint;
pub mod simulator;
pub mod trace;

pub use simulator::{
    Simulated, Simulator, Stepping, DEFAULT_PLANT_DT, DEFAULT_TOLERANCE, MAX_SUBSTEPS,
};
pub use trace::{Layout, Recorded, Row, Signal, Trace};
