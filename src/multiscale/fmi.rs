//! Components through FMI: chain zones as instances of the `hotpress_chain`
//! FMU (design.md's variables) and the rod as an instance of `hotpress_rod`,
//! loaded by the coupler's importer. Every scheme runs the rod FMU: Newton
//! holds both its ends (displacement and temperature), the
//! Dirichlet-Neumann schemes give one end a force and a heat flow, which
//! the rod's ports reach through its switches (`ROD_BINDINGS`).
//!
//! A zone's interface wall is the perfect contact plane of the in-process
//! zone (h_w = inf, `setup.rs`); the chain FMU takes each wall's conductance
//! (`left.h_wall`, `right.h_wall`) up to 1e12 W/(m2 K), so the plane's
//! becomes 1e12 there. Its resistance 1 / (h_w pi a^2) is then ~2e-7 of one
//! contact's 1 / (4 a k) (ss304, a ~ 1e-4 m): ~2e-7 / N of the column's.

use hotpress_coupler::fmu::LoadReport;
use hotpress_coupler::multiscale::{FmiComponent, MultiscaleError, Port, PortBinding, Result};
use hotpress_coupler::{Fmu, ImportOptions, Instance};
use std::path::Path;
use std::sync::Arc;

pub const PORTS: [Port; 8] = [
    Port::LeftDisplacement,
    Port::LeftTemperature,
    Port::LeftForce,
    Port::LeftHeatFlow,
    Port::RightDisplacement,
    Port::RightTemperature,
    Port::RightForce,
    Port::RightHeatFlow,
];

/// The rod FMU's ports: a displacement (temperature) set holds the end,
/// a force (heat flow) set gives it (the switch `*.force_given`
/// (`*.heat_flow_given`) says which the FMU reads, as the in-process rod's
/// last port set does); the end's displacement and temperature are read
/// from `*.end_displacement` / `*.end_temperature` (as solved: a given end
/// moves), its force and heat flow from the chain's names.
pub const ROD_BINDINGS: [PortBinding<'static>; 8] = {
    const fn b(port: Port, input: &'static str, output: &'static str, switch: &'static str, on: bool) -> PortBinding<'static> {
        PortBinding {
            port,
            input,
            output,
            switch: Some((switch, on)),
        }
    }
    [
        b(
            Port::LeftDisplacement,
            "left.displacement",
            "left.end_displacement",
            "left.force_given",
            false,
        ),
        b(
            Port::LeftTemperature,
            "left.temperature",
            "left.end_temperature",
            "left.heat_flow_given",
            false,
        ),
        b(Port::LeftForce, "left.applied_force", "left.force", "left.force_given", true),
        b(
            Port::LeftHeatFlow,
            "left.applied_heat_flow",
            "left.heat_flow",
            "left.heat_flow_given",
            true,
        ),
        b(
            Port::RightDisplacement,
            "right.displacement",
            "right.end_displacement",
            "right.force_given",
            false,
        ),
        b(
            Port::RightTemperature,
            "right.temperature",
            "right.end_temperature",
            "right.heat_flow_given",
            false,
        ),
        b(Port::RightForce, "right.applied_force", "right.force", "right.force_given", true),
        b(
            Port::RightHeatFlow,
            "right.applied_heat_flow",
            "right.heat_flow",
            "right.heat_flow_given",
            true,
        ),
    ]
};

/// Loads a hotpress FMU through the unpack cache (`ImportOptions::cached`:
/// unpacked once per archive, shared by every instance in this process),
/// the chain and rod FMUs sharing their one library (`share_binaries`).
pub fn load(path: &Path) -> Result<Arc<Fmu>> {
    let options = ImportOptions {
        share_binaries: true,
        ..ImportOptions::cached()
    };
    Ok(load_reported(path, &options)?.0)
}

/// Loads with the given import options, and what the load cost.
pub fn load_reported(path: &Path, options: &ImportOptions) -> Result<(Arc<Fmu>, LoadReport)> {
    Fmu::load_reported(path, options).map_err(|e| MultiscaleError::Component {
        component: path.display().to_string(),
        message: e.to_string(),
    })
}

/// The hotpress FMUs report validity through `logValidity`; the component
/// asks for it only when its warnings are read (a replay of the last
/// evaluation: with the category on, the chain FMU runs its validity check
/// after every doStep). The FMUs keep one loggingOn flag for informational
/// messages (SetDebugLogging with a category list turns it on for every
/// enabled category), so the two chatty ones are turned off first.
fn with_validity(c: FmiComponent) -> FmiComponent {
    c.with_validity_logging("logValidity", &["logSolver", "logCalls"])
}

/// The parameters of one chain instance.
pub struct ChainParameters<'a> {
    pub n_particles: usize,
    pub material: &'a str,
    pub radius_m: f64,
    /// The left and right walls' surface conductances (inf: the contact plane).
    pub h_wall_left: f64,
    pub h_wall_right: f64,
    pub t_ref_k: f64,
}

/// The largest wall conductance the chain FMU takes (its variables' range),
/// which stands for a perfectly conducting plane (module comment).
pub const H_WALL_MAX: f64 = 1e12;

/// An initialised chain instance wrapped as a component.
pub fn chain(fmu: &Arc<Fmu>, name: &str, p: &ChainParameters) -> Result<FmiComponent> {
    let e = |e: hotpress_coupler::Error| MultiscaleError::Component {
        component: name.to_string(),
        message: e.to_string(),
    };
    let mut i = Instance::new(fmu, name, false).map_err(e)?;
    i.set_by_name("n_particles", &p.n_particles.to_string()).map_err(e)?;
    i.set_by_name("material", p.material).map_err(e)?;
    i.set_by_name("radius", &format!("{:e}", p.radius_m)).map_err(e)?;
    i.set_by_name("left.h_wall", &format!("{:e}", p.h_wall_left.min(H_WALL_MAX)))
        .map_err(e)?;
    i.set_by_name("right.h_wall", &format!("{:e}", p.h_wall_right.min(H_WALL_MAX)))
        .map_err(e)?;
    i.set_by_name("T_ref", &format!("{:e}", p.t_ref_k)).map_err(e)?;
    i.initialize(0.0, None).map_err(e)?;
    Ok(with_validity(FmiComponent::new(name, i, &PORTS)?))
}

/// The parameters of one rod instance.
pub struct RodParameters<'a> {
    pub n_particles: usize,
    pub cells: usize,
    pub material: &'a str,
    pub radius_m: f64,
    pub t_ref_k: f64,
    /// The rod FMU's `model`: improved-full is alpha~ of eq. 5.25.
    pub model: &'a str,
}

/// An initialised rod instance wrapped as a component.
pub fn rod(fmu: &Arc<Fmu>, name: &str, p: &RodParameters) -> Result<FmiComponent> {
    let e = |e: hotpress_coupler::Error| MultiscaleError::Component {
        component: name.to_string(),
        message: e.to_string(),
    };
    let mut i = Instance::new(fmu, name, false).map_err(e)?;
    i.set_by_name("n_particles", &p.n_particles.to_string()).map_err(e)?;
    i.set_by_name("cells", &p.cells.to_string()).map_err(e)?;
    i.set_by_name("material", p.material).map_err(e)?;
    i.set_by_name("radius", &format!("{:e}", p.radius_m)).map_err(e)?;
    i.set_by_name("T_ref", &format!("{:e}", p.t_ref_k)).map_err(e)?;
    i.set_by_name("model", p.model).map_err(e)?;
    i.initialize(0.0, None).map_err(e)?;
    // the rod FMU is the library's rod: its end heat flow is differenced over one of its cells
    Ok(with_validity(FmiComponent::with_bindings(name, i, &ROD_BINDINGS)?).with_heat_flow_roundoff_gain(p.cells as f64))
}
