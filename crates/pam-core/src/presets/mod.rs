//! The papers' numbers, one file per paper: every default a paper fixes or
//! that we chose to reproduce it, as constructors of the general blocks
//! (`CascadeConfig::seed000()`, `Joint001Config::seed001()`, ...) and as
//! the published data (Table 1, Table 3, ...). The general blocks in
//! `plant/`, `control/`, `estimate/`, `linear/` and `sim/` carry no paper's
//! numbers themselves, so a preset is found here and nowhere else.
//!
//! * [`seed000`]: Pujana-Arrese et al., *Position/force control of a 1-DoF
//!   set-up powered by pneumatic muscles*: the rig, the cascade, the
//!   estimators, the hybrid and impedance loops, the tip-mass calibration.
//! * [`seed001`]: Richardson et al., *Impedance control for a pneumatic
//!   robot-based around pole-placement joint space controllers*: the eq. (1)
//!   ARX model and the cylinder-driven joint 3.
//! * [`seed002`]: Caldwell, Medrano-Cerda & Goodwin, *Control of pneumatic
//!   muscle actuators*: the braided muscle (Table 2), the PWM elbow, the
//!   Table 3 model and the adaptive pole-placement loop.
//! * [`seed003`]: Kastner, Gattringer, Bremer & Naderer, *Modeling and
//!   control of a seven axes hybrid electric/pneumatic robot arm*: the
//!   7-axis arm (chain, muscles and motors, sensors) and its decentralised
//!   cascade.
//! * [`seed004`]: Yu, Rosen & Li, *PID admittance control for an upper
//!   limb exoskeleton*: the EXO-UL7 with its wearer's arm.

pub mod seed000;
pub mod seed001;
pub mod seed002;
pub mod seed003;
pub mod seed004;
