//! Bindings of the N-joint arm (`pam_core::plant::arm`) as `pam.Arm`: a
//! `pam.Chain` with one actuator per joint. Python has no const generics:
//! the class holds an enum over `N = 1..=8` (as `pam.Chain` does).
//! Conversion and forwarding only; degrees and bar where a keyword says so.

use nalgebra::{SVector, Vector3};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pam_core::dynamics::SerialChain;
use pam_core::pipeline::{Wrench, MAX_FORCE_SENSORS};
use pam_core::plant::actuator::{MotorJoint, MotorJointConfig, MuscleJoint, MuscleJointConfig};
use pam_core::plant::arm::{Arm, ArmJoint, ArmState, ForceSite, JointActuator};
use pam_core::plant::cylinder::{
    CylinderDrive, CylinderGeometry, CylinderJoint, CylinderJointConfig,
};
use pam_core::plant::hysteresis::MaxwellSlipConfig;
use pam_core::plant::joint001::Joint001Config;
use pam_core::plant::muscle::Dmsp20;
use pam_core::plant::pneumatics::{Pneumatics, ValveConfig};
use pam_core::plant::rig::PulleyGeometry;
use pam_core::plant::stops::LimitStops;
use pam_core::presets::seed001::{seed001_arm, SEED001_REGULATORS};
use pam_core::presets::seed003::{seed003_arm, seed003_rig};
use pam_core::presets::seed004::seed004_arm;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{entries, floats, number, vector3, whole};
use crate::dynamics::{AnyChain, PyChain};
use crate::objects::{kwargs, object_pymethods, Built};
use crate::{bad, KernelError, PA_PER_BAR};

/// An arm state `(6, N)` and the per-joint hold values `(N,)`.
type StateAndHold<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// An arm of any supported length.
#[derive(Clone)]
#[allow(clippy::large_enum_variant)]
pub(crate) enum AnyArm {
    A1(Arm<f64, 1>),
    A2(Arm<f64, 2>),
    A3(Arm<f64, 3>),
    A4(Arm<f64, 4>),
    A5(Arm<f64, 5>),
    A6(Arm<f64, 6>),
    A7(Arm<f64, 7>),
    A8(Arm<f64, 8>),
}

/// Runs `$body` with `$a` bound to the arm of whatever length it has.
macro_rules! arm_dispatch {
    ($arm:expr, $a:ident => $body:expr) => {
        match $arm {
            AnyArm::A1($a) => $body,
            AnyArm::A2($a) => $body,
            AnyArm::A3($a) => $body,
            AnyArm::A4($a) => $body,
            AnyArm::A5($a) => $body,
            AnyArm::A6($a) => $body,
            AnyArm::A7($a) => $body,
            AnyArm::A8($a) => $body,
        }
    };
}
pub(crate) use arm_dispatch;

/// Keys a joint's dict may hold, by kind.
const COMMON_KEYS: [&str; 6] = [
    "kind",
    "friction",
    "limits_deg",
    "limit_stiffness",
    "limit_damping",
    "name",
];
const MUSCLE_KEYS: [&str; 7] = [
    "rest_length",
    "lever_radius",
    "neutral_angle_deg",
    "neutral_contraction",
    "hysteresis",
    "hysteresis_band_n",
    "supply_bar",
];
const MOTOR_KEYS: [&str; 5] = [
    "torque_limit",
    "time_constant",
    "viscous_friction",
    "coulomb_friction",
    "friction_velocity",
];
const CYLINDER_KEYS: [&str; 9] = [
    "base_distance",
    "rod_distance",
    "base_angle_deg",
    "force_gain",
    "voltage_limit",
    "equilibrium_pressure_bar",
    "pressure_gain_bar",
    "null_voltage",
    "valve_time_constant",
];

/// `d[key]` as a number, or `default`.
fn get(d: &Bound<'_, PyDict>, key: &'static str, default: f64) -> PyResult<f64> {
    match d.get_item(key)? {
        Some(v) => number(key, &v),
        None => Ok(default),
    }
}

/// One joint from its dict (module docs of `pam.Arm`).
fn joint_of(value: &Bound<'_, PyAny>, index: usize) -> PyResult<ArmJoint<f64>> {
    let mut allowed: Vec<&str> = COMMON_KEYS.to_vec();
    allowed.extend(MUSCLE_KEYS);
    allowed.extend(MOTOR_KEYS);
    allowed.extend(CYLINDER_KEYS);
    let d = entries("joints", value, &allowed)?;
    const KINDS: &str = "must be 'muscle', 'motor', 'cylinder' or 'passive'";
    let kind: String = match d.get_item("kind")? {
        Some(k) => k.extract().map_err(|_| bad("kind", KINDS))?,
        None => return Err(bad("kind", &format!("is missing from joint {index}"))),
    };
    let own: &[&str] = match kind.as_str() {
        "muscle" => &MUSCLE_KEYS,
        "motor" => &MOTOR_KEYS,
        "cylinder" => &CYLINDER_KEYS,
        "passive" => &[],
        _ => return Err(bad("kind", KINDS)),
    };
    for key in d.keys() {
        let k: String = key.extract()?;
        if !(COMMON_KEYS.contains(&k.as_str()) || own.contains(&k.as_str())) {
            return Err(bad(
                "joints",
                &format!("entry {index} is a {kind} joint and takes no {k:?}"),
            ));
        }
    }
    let rename = |e: pam_core::Error| -> PyErr { KernelError(e).into() };
    let (lo, hi) = match d.get_item("limits_deg")? {
        Some(v) => {
            let l = floats("limits_deg", &v, &[2])?;
            (l[0], l[1])
        }
        None => (-170.0, 170.0),
    };
    let limits = LimitStops {
        min: lo.to_radians(),
        max: hi.to_radians(),
        stiffness: get(&d, "limit_stiffness", 2000.0)?,
        damping: get(&d, "limit_damping", 20.0)?,
    }
    .validated()
    .map_err(|e| {
        KernelError(e.renamed(match e.parameter() {
            "limit_min" | "limit_max" => "limits_deg",
            other => other,
        }))
    })?;
    let actuator = match kind.as_str() {
        "muscle" => {
            let rest_length = get(&d, "rest_length", 0.2)?;
            let lever_radius = get(&d, "lever_radius", 0.03)?;
            let mut pneumatics = Pneumatics::standard();
            pneumatics.supply = get(&d, "supply_bar", 7.0)? * PA_PER_BAR;
            let hysteresis: bool = match d.get_item("hysteresis")? {
                Some(v) => v
                    .extract()
                    .map_err(|_| bad("hysteresis", "must be True or False"))?,
                None => true,
            };
            let band = MaxwellSlipConfig::seed000()
                .with_band(get(&d, "hysteresis_band_n", 40.0)?)
                .map_err(|e| KernelError(e.renamed("hysteresis_band_n")))?;
            let geometry = PulleyGeometry::new(
                lever_radius,
                rest_length,
                get(&d, "neutral_angle_deg", 0.0)?.to_radians(),
                get(&d, "neutral_contraction", 0.1)?,
            )
            .map_err(rename)?;
            JointActuator::Muscle(
                MuscleJoint::new(
                    MuscleJointConfig {
                        muscle: Dmsp20::new(rest_length).map_err(rename)?,
                        geometry,
                        pneumatics: pneumatics.validated().map_err(|e| {
                            KernelError(e.renamed(match e.parameter() {
                                "supply" => "supply_bar",
                                other => other,
                            }))
                        })?,
                        valve: ValveConfig::mpye_5_1_8_hf().map_err(rename)?,
                        hysteresis: hysteresis.then_some(band),
                    },
                    0.0,
                )
                .map_err(rename)?,
            )
        }
        "cylinder" => {
            let j3 = Joint001Config::<f64>::seed001().map_err(rename)?;
            let (pe, k, null, lag) = SEED001_REGULATORS;
            let g = j3.cylinder.geometry;
            let config = CylinderJointConfig {
                drive: CylinderDrive {
                    geometry: CylinderGeometry {
                        base_distance: get(&d, "base_distance", g.base_distance)?,
                        rod_distance: get(&d, "rod_distance", g.rod_distance)?,
                        base_angle: get(&d, "base_angle_deg", g.base_angle.to_degrees())?
                            .to_radians(),
                    },
                    force_gain: get(&d, "force_gain", j3.cylinder.force_gain)?,
                    voltage_limit: get(&d, "voltage_limit", j3.cylinder.voltage_limit)?,
                },
                equilibrium_pressure: get(&d, "equilibrium_pressure_bar", pe / PA_PER_BAR)?
                    * PA_PER_BAR,
                pressure_gain: get(&d, "pressure_gain_bar", k / PA_PER_BAR)? * PA_PER_BAR,
                null_voltage: get(&d, "null_voltage", null)?,
                time_constant: get(&d, "valve_time_constant", lag)?,
            };
            JointActuator::Cylinder(CylinderJoint::new(config, limits.min, limits.max).map_err(
                |e| {
                    KernelError(e.renamed(match e.parameter() {
                        "base_angle" => "base_angle_deg",
                        "equilibrium_pressure" => "equilibrium_pressure_bar",
                        "pressure_gain" => "pressure_gain_bar",
                        "time_constant" => "valve_time_constant",
                        "geometry" => "limits_deg",
                        other => other,
                    }))
                },
            )?)
        }
        "motor" => JointActuator::Motor(
            MotorJoint::new(MotorJointConfig {
                time_constant: get(&d, "time_constant", 1e-3)?,
                torque_limit: get(&d, "torque_limit", 20.0)?,
                viscous_friction: get(&d, "viscous_friction", 0.2)?,
                coulomb_friction: get(&d, "coulomb_friction", 0.2)?,
                friction_velocity: get(&d, "friction_velocity", 0.01)?,
            })
            .map_err(rename)?,
        ),
        _ => JointActuator::Passive,
    };
    Ok(ArmJoint {
        actuator,
        friction: get(&d, "friction", 0.0)?,
        limits,
    })
}

/// The arm for `chain` and the parsed joints and sites.
fn build_arm<const N: usize>(
    chain: &SerialChain<f64, N>,
    joints: Vec<ArmJoint<f64>>,
    sites: [Option<ForceSite<f64>>; MAX_FORCE_SENSORS],
) -> PyResult<Arm<f64, N>> {
    let table: [ArmJoint<f64>; N] = joints.try_into().map_err(|j: Vec<ArmJoint<f64>>| {
        bad(
            "joints",
            &format!("must have one entry per chain joint ({N}, got {})", j.len()),
        )
    })?;
    Ok(Arm::new(*chain, table, sites).map_err(KernelError)?)
}

/// A joint-position vector from degrees (or m for a prismatic joint:
/// callers say so), shape `(N,)`.
pub(crate) fn angles<const N: usize>(
    name: &'static str,
    value: &Bound<'_, PyAny>,
) -> PyResult<SVector<f64, N>> {
    Ok(SVector::from_iterator(
        floats(name, value, &[N])?.into_iter().map(f64::to_radians),
    ))
}

/// The kinds of the joints, in order.
pub(crate) fn kinds<const N: usize>(arm: &Arm<f64, N>) -> Vec<&'static str> {
    arm.joints()
        .iter()
        .map(|j| match j.actuator {
            JointActuator::Muscle(_) => "muscle",
            JointActuator::Motor(_) => "motor",
            JointActuator::Cylinder(_) => "cylinder",
            JointActuator::Passive => "passive",
        })
        .collect()
}

/// `1 / sin(C3)` per joint of `arm` at `q_deg` (NaN without a cylinder).
fn linearising_gains<const N: usize>(
    arm: &Arm<f64, N>,
    q_deg: &Bound<'_, PyAny>,
) -> PyResult<Vec<f64>> {
    let q: SVector<f64, N> = angles("q_deg", q_deg)?;
    Ok(arm
        .joints()
        .iter()
        .zip(q.iter())
        .map(|(j, &qi)| match j.actuator {
            JointActuator::Cylinder(c) => c.config().drive.linearising_gain(qi),
            _ => f64::NAN,
        })
        .collect())
}

/// A `(6, N)` state array (rows `q, qd, a0..a3`).
fn state_to_py<'py, const N: usize>(
    py: Python<'py>,
    x: &ArmState<f64, N>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = x.row_iter().map(|r| r.iter().copied().collect()).collect();
    PyArray2::from_vec2(py, &rows).map_err(|e| bad("state", &e.to_string()))
}

/// A state from a `(6, N)` array.
fn state_of<const N: usize>(value: &Bound<'_, PyAny>) -> PyResult<ArmState<f64, N>> {
    Ok(ArmState::from_row_slice(&floats("state", value, &[6, N])?))
}

/// An arm of 1 to 8 joints: a `pam.Chain` with one actuator per joint
/// (`pam_core::plant::arm`; docs/arm.md). Each joint is a dict:
///
/// * `kind`: `"muscle"` (an antagonistic DMSP-20 pair on a pulley, seed
///   003's `h = h0 +/- (r/l)(q - q0)`, `Q = r (F1 - F2)`, with valves,
///   chambers and Maxwell-slip hysteresis), `"motor"` (a torque-controlled
///   motor: first-order lag, saturation, gear friction), `"cylinder"` or
///   `"passive"`;
/// * all kinds: `friction` (bearing, N m s/rad, 0), `limits_deg` ((min,
///   max), (-170, 170)), `limit_stiffness` (N m/rad, 2000),
///   `limit_damping` (N m s/rad, 20);
/// * muscle: `rest_length` (m, 0.2), `lever_radius` (m, 0.03),
///   `neutral_angle_deg` (0), `neutral_contraction` (0.1), `hysteresis`
///   (True), `hysteresis_band_n` (40), `supply_bar` (7, absolute);
/// * motor: `torque_limit` (N m, 20), `time_constant` (s, 1e-3),
///   `viscous_friction` (0.2), `coulomb_friction` (0.2),
///   `friction_velocity` (rad/s, 0.01);
/// * cylinder (seed 001: `F = A (p_1 - p_2)`, torque `F r sin(C3)`, one
///   pressure regulator per chamber at `P_e +/- k u` with a first-order
///   lag; defaults seed 001's joint 3): `base_distance` (m, 0.30),
///   `rod_distance` (m, 0.10), `base_angle_deg` (115), `force_gain` (N/V,
///   `K_F = 2 A k`, 483.1), `voltage_limit` (V, 1), `equilibrium_pressure_bar`
///   (gauge, 3), `pressure_gain_bar` (bar/V, 3), `null_voltage` (V, 5),
///   `valve_time_constant` (s, 0.005).
///
/// `sites`: up to three force/torque sensor sites `(link, (x, y, z))`
/// (link frame, m); site 0 is the tool by convention.
#[pyclass(name = "Arm", module = "pam._pam")]
pub(crate) struct PyArm {
    pub(crate) inner: AnyArm,
    built: Built,
}

object_pymethods!(PyArm {
    #[new]
    #[pyo3(signature = (chain, joints, *, sites = None))]
    fn new(
        py: Python<'_>,
        chain: &Bound<'_, PyChain>,
        joints: &Bound<'_, PyAny>,
        sites: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let rows: Vec<Bound<'_, PyAny>> = joints
            .try_iter()
            .map_err(|_| bad("joints", "must be a sequence of dicts"))?
            .collect::<PyResult<_>>()?;
        let parsed = rows
            .iter()
            .enumerate()
            .map(|(i, r)| joint_of(r, i))
            .collect::<PyResult<Vec<_>>>()?;
        let mut table = [None; MAX_FORCE_SENSORS];
        if let Some(s) = sites {
            let list: Vec<(i128, Bound<'_, PyAny>)> = s
                .extract()
                .map_err(|_| bad("sites", "must be a sequence of (link, (x, y, z)) pairs"))?;
            if list.len() > MAX_FORCE_SENSORS {
                return Err(bad(
                    "sites",
                    &format!("holds at most {MAX_FORCE_SENSORS} sites"),
                ));
            }
            for (slot, (link, point)) in table.iter_mut().zip(list) {
                let point: Vector3<f64> = vector3("sites", &point)?;
                let link = usize::try_from(link).map_err(|_| bad("sites", "links count from 0"))?;
                *slot = Some(ForceSite { link, point });
            }
        }
        let built = Built::new(kwargs!(py, chain, joints = &rows, sites))?;
        let inner = match &chain.borrow().inner {
            AnyChain::C1(c) => AnyArm::A1(build_arm(c, parsed, table)?),
            AnyChain::C2(c) => AnyArm::A2(build_arm(c, parsed, table)?),
            AnyChain::C3(c) => AnyArm::A3(build_arm(c, parsed, table)?),
            AnyChain::C4(c) => AnyArm::A4(build_arm(c, parsed, table)?),
            AnyChain::C5(c) => AnyArm::A5(build_arm(c, parsed, table)?),
            AnyChain::C6(c) => AnyArm::A6(build_arm(c, parsed, table)?),
            AnyChain::C7(c) => AnyArm::A7(build_arm(c, parsed, table)?),
            AnyChain::C8(c) => AnyArm::A8(build_arm(c, parsed, table)?),
        };
        Ok(Self { inner, built })
    }

    /// The seed 003 7-axis arm as the kernel's preset builds it
    /// (`pam_core::presets::seed003`: joints 1, 2, 4, 6, 7 muscle pairs,
    /// 3 and 5 motors, a force/torque sensor at the tool).
    #[staticmethod]
    fn seed003(py: Python<'_>) -> PyResult<Self> {
        Ok(Self {
            inner: AnyArm::A7(seed003_arm().map_err(KernelError)?),
            built: Built::by(Some("seed003"), kwargs!(py))?,
        })
    }

    /// Seed 004's EXO-UL7 worn by a 75 kg, 1.75 m adult
    /// (`pam_core::presets::seed004`: a modified DH chain, Winter's segment
    /// table, seven motor joints with human ranges; sites 0 handle, 1
    /// upper-arm cuff, 2 forearm cuff).
    #[staticmethod]
    fn seed004(py: Python<'_>) -> PyResult<Self> {
        Ok(Self {
            inner: AnyArm::A7(seed004_arm().map_err(KernelError)?),
            built: Built::by(Some("seed004"), kwargs!(py))?,
        })
    }

    /// Seed 003's single-joint test rig (`pam_core::presets::seed003`,
    /// section 2: `J q'' - m g s cos(q - q0) + d q' = Q`): a 3 kg arm,
    /// centre of gravity 0.25 m out, `J = 0.2 kg m^2`, `d = 0.5 N m s/rad`,
    /// on a horizontal axis, horizontal at 0 deg, driven by a 400 mm muscle
    /// pair on a 50 mm pulley (+/- 45.8 deg), a force site at its end (0.5 m).
    #[staticmethod]
    fn seed003_rig(py: Python<'_>) -> PyResult<Self> {
        Ok(Self {
            inner: AnyArm::A1(seed003_rig().map_err(KernelError)?),
            built: Built::by(Some("seed003_rig"), kwargs!(py))?,
        })
    }

    /// Seed 001's robot as the kernel's preset builds it
    /// (`pam_core::presets::seed001`; docs/arm.md, "Seed 001's robot"):
    /// joints 2 and 3 in a vertical plane (links 0.45 m and 0.40 m, both
    /// axes `-y`, `z` up), each a double-acting cylinder on its linkage
    /// (joint 3 `Joint001`'s), counter-masses leaving a residual gravity, a
    /// 3-axis force sensor at the hand (site 0).
    #[staticmethod]
    fn seed001(py: Python<'_>) -> PyResult<Self> {
        Ok(Self {
            inner: AnyArm::A2(seed001_arm().map_err(KernelError)?),
            built: Built::by(Some("seed001"), kwargs!(py))?,
        })
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        arm_dispatch!(&self.inner, a => a.joints().len())
    }

    /// The force/torque sensor sites `(link, (x, y, z))` (link frame, m).
    #[getter]
    fn sites(&self) -> Vec<(usize, (f64, f64, f64))> {
        arm_dispatch!(&self.inner, a => a
            .sites()
            .iter()
            .flatten()
            .map(|s| (s.link, (s.point.x, s.point.y, s.point.z)))
            .collect())
    }

    /// The chain.
    #[getter]
    fn chain(&self, py: Python<'_>) -> PyResult<PyChain> {
        let inner = match &self.inner {
            AnyArm::A1(a) => AnyChain::C1(*a.chain()),
            AnyArm::A2(a) => AnyChain::C2(*a.chain()),
            AnyArm::A3(a) => AnyChain::C3(*a.chain()),
            AnyArm::A4(a) => AnyChain::C4(*a.chain()),
            AnyArm::A5(a) => AnyChain::C5(*a.chain()),
            AnyArm::A6(a) => AnyChain::C6(*a.chain()),
            AnyArm::A7(a) => AnyChain::C7(*a.chain()),
            AnyArm::A8(a) => AnyChain::C8(*a.chain()),
        };
        PyChain::derived(py, inner)
    }

    /// `"muscle"`, `"motor"` or `"passive"` per joint.
    #[getter]
    fn joint_kinds(&self) -> Vec<&'static str> {
        arm_dispatch!(&self.inner, a => kinds(a))
    }

    /// Each joint's travel `(min, max)` (deg).
    #[getter]
    fn limits_deg(&self) -> Vec<(f64, f64)> {
        arm_dispatch!(&self.inner, a => a
            .joints()
            .iter()
            .map(|j| (j.limits.min.to_degrees(), j.limits.max.to_degrees()))
            .collect())
    }

    /// Every joint's parameters as dicts, in the constructor's keys and
    /// units: `pam.Arm(arm.chain, arm.parameters(), sites=arm.sites)`
    /// rebuilds the arm (edit a dict first for a variant of it).
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        arm_dispatch!(&self.inner, a => {
            for j in a.joints() {
                let d = PyDict::new(py);
                d.set_item("friction", j.friction)?;
                d.set_item("limits_deg", (j.limits.min.to_degrees(), j.limits.max.to_degrees()))?;
                d.set_item("limit_stiffness", j.limits.stiffness)?;
                d.set_item("limit_damping", j.limits.damping)?;
                match &j.actuator {
                    JointActuator::Muscle(m) => {
                        let c = m.config();
                        d.set_item("kind", "muscle")?;
                        d.set_item("rest_length", c.geometry.rest_length())?;
                        d.set_item("lever_radius", c.geometry.lever_radius())?;
                        d.set_item("neutral_angle_deg", c.geometry.neutral_angle().to_degrees())?;
                        d.set_item("neutral_contraction", c.geometry.neutral_contraction())?;
                        d.set_item("hysteresis", c.hysteresis.is_some())?;
                        if let Some(h) = c.hysteresis {
                            d.set_item("hysteresis_band_n", h.band())?;
                        }
                        d.set_item("supply_bar", c.pneumatics.supply / PA_PER_BAR)?;
                    }
                    JointActuator::Motor(m) => {
                        let c = m.config();
                        d.set_item("kind", "motor")?;
                        d.set_item("torque_limit", c.torque_limit)?;
                        d.set_item("time_constant", c.time_constant)?;
                        d.set_item("viscous_friction", c.viscous_friction)?;
                        d.set_item("coulomb_friction", c.coulomb_friction)?;
                        d.set_item("friction_velocity", c.friction_velocity)?;
                    }
                    JointActuator::Cylinder(c) => {
                        let c = c.config();
                        let g = c.drive.geometry;
                        d.set_item("kind", "cylinder")?;
                        d.set_item("base_distance", g.base_distance)?;
                        d.set_item("rod_distance", g.rod_distance)?;
                        d.set_item("base_angle_deg", g.base_angle.to_degrees())?;
                        d.set_item("force_gain", c.drive.force_gain)?;
                        d.set_item("voltage_limit", c.drive.voltage_limit)?;
                        d.set_item("equilibrium_pressure_bar", c.equilibrium_pressure / PA_PER_BAR)?;
                        d.set_item("pressure_gain_bar", c.pressure_gain / PA_PER_BAR)?;
                        d.set_item("null_voltage", c.null_voltage)?;
                        d.set_item("valve_time_constant", c.time_constant)?;
                    }
                    JointActuator::Passive => d.set_item("kind", "passive")?,
                }
                out.append(d)?;
            }
        });
        Ok(out)
    }

    /// The state at rest at `q_deg` held against gravity (and the applied
    /// wrenches): muscle pairs at `mean_pressure_bar -/+ dP`, motors at
    /// their holding torque. Returns `(state, hold)`: the `(6, N)` state
    /// (rows `q, qd, a0..a3`, SI, absolute Pa) and per joint `dP` (bar) on
    /// a muscle joint, the torque (N m) on a motor joint, the control
    /// voltage (V) on a cylinder joint (its chambers at `P_e +/- k u`;
    /// `mean_pressure_bar` is the muscles' only), 0 on a passive one.
    #[pyo3(signature = (q_deg, mean_pressure_bar = 3.0))]
    fn equilibrium<'py>(
        &self,
        py: Python<'py>,
        q_deg: &Bound<'py, PyAny>,
        mean_pressure_bar: f64,
    ) -> PyResult<StateAndHold<'py>> {
        arm_dispatch!(&self.inner, a => {
            let q = angles("q_deg", q_deg)?;
            let (x, dp) = a
                .equilibrium(&q, mean_pressure_bar * PA_PER_BAR)
                .map_err(|e| KernelError(e.renamed(match e.parameter() {
                    "initial_angle" => "q_deg",
                    _ => "mean_pressure_bar",
                })))?;
            let hold: Vec<f64> = a
                .joints()
                .iter()
                .zip(dp.iter())
                .zip(x.row(2).iter())
                .map(|((j, &d), &torque)| match j.actuator {
                    JointActuator::Muscle(_) => d / PA_PER_BAR,
                    JointActuator::Cylinder(_) => d,
                    JointActuator::Motor(_) => torque,
                    JointActuator::Passive => 0.0,
                })
                .collect();
            Ok((state_to_py(py, &x)?, hold.into_pyarray(py)))
        })
    }

    /// Each joint's actuator torque (N m) in `state` (a `(6, N)` array),
    /// hysteresis and gear friction included.
    fn actuator_torques<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        arm_dispatch!(&self.inner, a => {
            let x = state_of(state)?;
            Ok(a.actuator_torques(&x).iter().copied().collect::<Vec<_>>().into_pyarray(py))
        })
    }

    /// Fig. 5's linearising gain `1 / sin(C3)` of each cylinder joint at
    /// the joint angles `q_deg` (NaN on a joint without a cylinder).
    fn linearising_gains<'py>(
        &self,
        py: Python<'py>,
        q_deg: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        arm_dispatch!(&self.inner, a => Ok(linearising_gains(a, q_deg)?.into_pyarray(py)))
    }

    /// Kinetic plus potential energy of the chain (J) in `state`.
    fn mechanical_energy(&self, state: &Bound<'_, PyAny>) -> PyResult<f64> {
        arm_dispatch!(&self.inner, a => Ok(a.mechanical_energy(&state_of(state)?)))
    }

    /// Applies `wrench` `(fx, fy, fz, mx, my, mz)` (N, N m, base frame) at
    /// sensor site `site` from now on (also what that sensor reads).
    fn set_external_wrench(&mut self, site: i128, wrench: &Bound<'_, PyAny>) -> PyResult<()> {
        let site = whole("site", site, 0, usize::MAX)?;
        let w = Wrench::from_row_slice(&floats("wrench", wrench, &[6])?);
        arm_dispatch!(&mut self.inner, a => Ok(a.set_external_wrench(site, w).map_err(KernelError)?))
    }
});

/// Registers `pam.Arm`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyArm>()?;
    Ok(())
}
