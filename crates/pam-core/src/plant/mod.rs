//! Continuous plant models: what the controllers drive.
//!
//! General blocks: muscle force and volume models ([`muscle`], the DMSP-20
//! fit of seed 000 eq. 2-3; [`caldwell`], seed 002's braided-muscle model),
//! valve flow and chamber pressure ([`pneumatics`]), rate-independent muscle
//! hysteresis ([`hysteresis`]) and the 1-DoF antagonistic rig of seed 000
//! ([`rig`]). The plants of one paper each: the published ARX models
//! ([`arx`]), seed 001's cylinder-driven joint ([`joint001`], its cylinder and the
//! arm's cylinder joints in [`cylinder`]) and seed
//! 002's PWM-switched elbow ([`elbow`]). What an arm touches at a sensor
//! site, the simulated human and a wall: [`environment`].

pub mod actuator;
pub mod arm;
pub mod arx;
pub mod caldwell;
pub mod cylinder;
pub mod elbow;
pub mod environment;
pub mod hysteresis;
pub mod joint001;
pub mod muscle;
pub mod pneumatics;
pub mod rig;
pub mod stops;
