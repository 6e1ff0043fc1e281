//! Bindings of the proportional valve's static flow law
//! (`pam_core::plant::pneumatics::ValveConfig`): the forward law
//! `chamber_flow` and its inverse `command_for_flow` (seed 003), element-wise
//! over numpy arrays. Pressures absolute Pa, as `valve_mass_flow`; the MPYE
//! valve (0..10 V, 5 V closed) and standard air by default.

use crate::convert::{owned_finite, same_shape};
use crate::{bad, KernelError};
use numpy::ndarray::{ArrayD, Zip};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayDyn, PyArrayLikeDyn};
use pam_core::plant::pneumatics::{Iso6358, Pneumatics, ValveConfig};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The MPYE valve with the orifice, leak and (if given) dead band.
fn valve_of(
    conductance: f64,
    critical_ratio: f64,
    dead_band: Option<f64>,
    leak_fraction: f64,
) -> PyResult<ValveConfig<f64>> {
    let mut v = ValveConfig::mpye_5_1_8_hf().map_err(KernelError)?;
    v.orifice = Iso6358::new(conductance, critical_ratio).map_err(KernelError)?;
    if let Some(d) = dead_band {
        v.dead_band = d;
    }
    v.leak_fraction = leak_fraction;
    Ok(v.validated().map_err(KernelError)?)
}

/// Standard air at the pressure levels and temperature given.
fn air_of(supply_pa: f64, atmosphere_pa: f64, temperature: f64) -> PyResult<Pneumatics<f64>> {
    let mut pn = Pneumatics::standard();
    pn.supply = supply_pa;
    pn.atmosphere = atmosphere_pa;
    pn.temperature = temperature;
    Ok(pn.validated().map_err(|e| {
        KernelError(e.renamed(match e.parameter() {
            "supply" => "supply_pa",
            "atmosphere" => "atmosphere_pa",
            other => other,
        }))
    })?)
}

/// A finite array of absolute pressures (no negative entry).
fn pressures(
    name: &'static str,
    a: PyArrayLikeDyn<'_, f64, AllowTypeChange>,
) -> PyResult<ArrayD<f64>> {
    let a = owned_finite(name, a)?;
    if a.iter().any(|&p| p < 0.0) {
        return Err(bad(name, "must not be negative (absolute Pa)"));
    }
    Ok(a)
}

/// The valve command (V) and spool position that give the net mass flow
/// `mass_flow` (kg/s) into a chamber at absolute pressure `pressure_pa`,
/// the spool settled: the inverse of `valve_chamber_flow`, dead band
/// compensated; `saturated` where the flow is beyond the valve's authority
/// there (the spool at its stop). Element-wise; a dict of arrays `volts`,
/// `spool` and `saturated` (bool).
#[pyfunction]
#[pyo3(signature = (mass_flow, pressure_pa, *, supply_pa = 7.0e5, atmosphere_pa = 1.013e5,
    temperature = 293.15, conductance = 2.7e-8, critical_ratio = 0.3, dead_band = 0.05,
    leak_fraction = 0.005))]
#[allow(clippy::too_many_arguments)]
fn valve_command_for_flow<'py>(
    py: Python<'py>,
    mass_flow: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    pressure_pa: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    supply_pa: f64,
    atmosphere_pa: f64,
    temperature: f64,
    conductance: f64,
    critical_ratio: f64,
    dead_band: f64,
    leak_fraction: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let valve = valve_of(conductance, critical_ratio, Some(dead_band), leak_fraction)?;
    let air = air_of(supply_pa, atmosphere_pa, temperature)?;
    let mdot = owned_finite("mass_flow", mass_flow)?;
    let p = pressures("pressure_pa", pressure_pa)?;
    same_shape("pressure_pa", &mdot, &p)?;
    let commands = Zip::from(&mdot).and(&p).map_collect(|&m, &p| {
        valve.command_for_flow(m, p, air.supply, air.atmosphere, air.temperature)
    });
    let d = PyDict::new(py);
    d.set_item("volts", commands.mapv(|c| c.volts).into_pyarray(py))?;
    d.set_item("spool", commands.mapv(|c| c.spool).into_pyarray(py))?;
    d.set_item("saturated", commands.mapv(|c| c.saturated).into_pyarray(py))?;
    Ok(d)
}

/// Net mass flow (kg/s) into a chamber at absolute pressure `pressure_pa`
/// with the spool at `spool` (-1 exhaust .. 0 closed .. 1 fill): the fill
/// orifice from `supply_pa` minus the exhaust orifice to `atmosphere_pa`
/// (ISO 6358, each at its opening plus the leak). Element-wise.
#[pyfunction]
#[pyo3(signature = (pressure_pa, spool, *, supply_pa = 7.0e5, atmosphere_pa = 1.013e5,
    temperature = 293.15, conductance = 2.7e-8, critical_ratio = 0.3, leak_fraction = 0.005))]
#[allow(clippy::too_many_arguments)]
fn valve_chamber_flow<'py>(
    py: Python<'py>,
    pressure_pa: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    spool: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    supply_pa: f64,
    atmosphere_pa: f64,
    temperature: f64,
    conductance: f64,
    critical_ratio: f64,
    leak_fraction: f64,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let valve = valve_of(conductance, critical_ratio, None, leak_fraction)?;
    let air = air_of(supply_pa, atmosphere_pa, temperature)?;
    let p = pressures("pressure_pa", pressure_pa)?;
    let s = owned_finite("spool", spool)?;
    same_shape("spool", &p, &s)?;
    if s.iter().any(|s| s.abs() > 1.0) {
        return Err(bad("spool", "must lie in -1..1"));
    }
    Ok(Zip::from(&p)
        .and(&s)
        .map_collect(|&p, &s| valve.chamber_flow(p, s, air.supply, air.atmosphere, air.temperature))
        .into_pyarray(py))
}

/// Registers the valve functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(valve_command_for_flow, m)?)?;
    m.add_function(wrap_pyfunction!(valve_chamber_flow, m)?)?;
    Ok(())
}
