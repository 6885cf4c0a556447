//! The rod's effective properties for the lower part of a random bed,
//! measured on a sample of that bed. The rod's effective medium (eqs. 4.8,
//! 4.10, 4.34) is the affine one of a 3D simple cubic packing: a frictionless
//! random monolayer just past jamming (Z ~ 4.9 against an isostatic 4) is
//! far softer than its affine estimate (the chapter 6 bed: the rod with
//! phi Z from the measured Z and area fraction made the coupled top force
//! 21x the full bed's), and its conductance per unit area is not the cubic
//! cell's either.
//!
//! The sample: the discs whose centres lie in the bottom h pitches of the
//! box, on the box's bottom wall, under a lid of the discs within one pitch
//! above them, driven (src/bed/driven.rs) by a dummy top wall. Compressed by
//! the load case's nominal strain with the lid `dt_k` hotter than the
//! bottom wall, it gives a force F and a heat flow Q. The rod has two free
//! constants with separable effects: at a given strain its stress is
//! proportional to phi Z (4.10) and its conductivity k~ ~ sigma^(1/3) (4.34)
//! does not depend on phi Z, so the force is ~ phi Z A and the heat flow
//! ~ (phi Z)^(1/3) A. With s = F / F_rod and q = Q / Q_rod:
//! phi Z <- phi Z (s / q)^(3/2), A <- A q^(3/2) / s^(1/2), repeated with the
//! rod solved again until both match (the rod's thermal terms make the
//! scaling approximate). The cost is one bed solve of h + 1 layers.
//!
//! Not with the full alpha~ (5.25): that rod's stress is the simple cubic
//! pair law (5.19), independent of phi Z (measured: `hotpress continuum
//! --alpha-form full --coordination 0.72` and `5.458` give the same stress,
//! 2.791045e8 Pa), so phi Z moves nothing and only the area is left.

use crate::bed::predictor::Predictor;
use crate::bed::Bed;
use crate::continuum::RodSpec;
use crate::effective::{AlphaForm, ExpansionModel};
use crate::multiscale::bed_band::BedColumn;
use crate::multiscale::in_process::RodComponent;
use crate::packing::Packing;
use crate::system::{Vector, WallLoad, WallThermal};
use hotpress_coupler::multiscale::{InterfaceComponent, MultiscaleError, Port, Result};

const TOP: usize = 3;

/// What the sample measured and the rod fitted to it.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The rod's effective medium: `RodSpec::packing.coordination` (phi = pi/6).
    pub coordination: f64,
    /// The rod's cross-section (m^2).
    pub area_m2: f64,
    /// The sample's force (N) and heat flow into its lid (W), and the fitted rod's.
    pub sample: (f64, f64),
    pub rod: (f64, f64),
    /// Discs in the sample (free, lid).
    pub discs: (usize, usize),
}

fn err(e: impl std::fmt::Display) -> MultiscaleError {
    MultiscaleError::Component {
        component: "rod calibration sample".into(),
        message: e.to_string(),
    }
}

/// Solves the sample of the bottom `h` layers of `column` at `strain` with
/// its lid `dt_k` above `t_ref`, and fits the rod (see the module comment).
pub fn calibrate(column: &BedColumn, h: usize, strain: f64, dt_k: f64) -> Result<Calibration> {
    if !(strain > 0.0 && strain < 0.5) {
        return Err(MultiscaleError::Invalid {
            field: "calibration strain",
            value: strain.to_string(),
            allowed: "between 0 and 0.5 (exclusive)",
        });
    }
    if !(dt_k > 0.0 && dt_k.is_finite()) {
        return Err(MultiscaleError::Invalid {
            field: "calibration temperature step",
            value: dt_k.to_string(),
            allowed: "> 0 K, finite",
        });
    }
    if column.rod.expansion == ExpansionModel::Improved(AlphaForm::Full) {
        return Err(MultiscaleError::Invalid {
            field: "rod expansion model",
            value: "improved, full alpha~ (5.25)".into(),
            allowed: "a form whose stress depends on phi Z: approx (5.26), first-order, conventional or fitted",
        });
    }
    let pk = &column.packing;
    let top = h as f64 * column.pitch_m;
    let y = |i: usize| pk.positions[i][1];
    let free: Vec<usize> = (0..pk.len()).filter(|&i| y(i) < top).collect();
    let lid: Vec<usize> = (0..pk.len()).filter(|&i| y(i) >= top && y(i) < top + column.pitch_m).collect();
    if free.is_empty() || lid.is_empty() || h >= column.layers() {
        return Err(MultiscaleError::Invalid {
            field: "calibration layers",
            value: h.to_string(),
            allowed: "fewer than the column's layers, with discs below and a lid above",
        });
    }
    // the dummy top wall half a pitch above the lid's highest top, out of reach
    let height = lid.iter().map(|&i| y(i) + pk.radii[i]).fold(0.0, f64::max) + 0.5 * column.pitch_m;
    let mut p = Packing {
        positions: Vec::new(),
        radii: Vec::new(),
        materials: Vec::new(),
        box_size: Vector::<2>::new(pk.box_size[0], height),
    };
    let mut flag = Vec::new();
    for (i, d) in free.iter().map(|&i| (i, false)).chain(lid.iter().map(|&i| (i, true))) {
        p.positions.push(pk.positions[i]);
        p.radii.push(pk.radii[i]);
        p.materials.push(pk.materials[i]);
        flag.push(d);
    }
    // the rod of the sample spans the bottom wall to the lid's mean centre height
    let length = lid.iter().map(|&i| y(i)).sum::<f64>() / lid.len() as f64;
    let held = WallThermal::Temperature { h_w: column.h_wall };
    let setup = crate::bed::BedSetup {
        packing: p,
        materials: column.materials.clone(),
        wall_names: crate::bed::wall_names(2),
        wall_thermal: vec![WallThermal::Insulated, WallThermal::Insulated, held, held],
        laws: column.laws,
    };
    let mut bed = Bed::<2>::new(setup).map_err(err)?;
    bed.predictor = Predictor::Affine; // as the column's beds (bed_band.rs)
    bed.remove_rattlers = column.remove_rattlers;
    bed.drive(flag, TOP).map_err(err)?;
    bed.driven.lateral_free = column.support_lateral_free;
    let t_ref = column.laws.t_ref_k;
    let stroke = strain * length;
    let mut loads = vec![
        WallLoad {
            displacement_m: 0.0,
            temperature_k: t_ref
        };
        4
    ];
    loads[TOP] = WallLoad {
        displacement_m: stroke,
        temperature_k: t_ref + dt_k,
    };
    let reports = bed.advance(&loads, 4, 8).map_err(err)?;
    if !bed.jammed {
        let last = reports.last().map(|r| r.fire);
        return Err(err(format!(
            "the sample did not jam (carries no load) at the calibration strain {strain}: last relaxation {last:?}"
        )));
    }
    let (f, q_in) = bed.driven_totals();
    // heat leaving the sample at its top (the rod's right heat-flow port): into the lid
    let (f_s, q_s) = (f, q_in);
    let rod_at = |coordination: f64, area: f64| -> Result<(f64, f64)> {
        let mut spec: RodSpec = column.rod.clone();
        spec.length_m = length;
        spec.area_m2 = area;
        spec.cells = h.min(column.rod_cells_max).max(1);
        spec.t_ref_k = t_ref;
        spec.packing.coordination = coordination;
        let mut r = RodComponent::new("calibration rod", spec)?;
        r.set(Port::LeftDisplacement, 0.0)?;
        r.set(Port::LeftTemperature, t_ref)?;
        r.set(Port::RightDisplacement, stroke)?;
        r.set(Port::RightTemperature, t_ref + dt_k)?;
        r.step()?;
        Ok((r.get(Port::RightForce)?, r.get(Port::RightHeatFlow)?))
    };
    // Newton on (ln Z, ln A) for (ln F, ln |Q|), the Jacobian by differences
    // (rod solves cost ~1e-4 of the sample's); its start is the scaling above
    let target = [f_s.ln(), q_s.abs().ln()];
    let resid = |x: [f64; 2]| -> Result<([f64; 2], (f64, f64))> {
        let r = rod_at(x[0].exp(), x[1].exp())?;
        if !(r.0 > 0.0 && r.1 * q_s > 0.0) {
            return Err(err(format!(
                "sample and rod disagree in sign: force {f_s:e} vs {:e} N, heat {q_s:e} vs {:e} W",
                r.0, r.1
            )));
        }
        Ok(([r.0.ln() - target[0], r.1.abs().ln() - target[1]], r))
    };
    let mut x = [column.rod.packing.coordination.ln(), column.area_m2.ln()];
    let (r0, _) = resid(x)?;
    // the scaling: ln s = -r0[0], ln q = -r0[1]
    x[0] += 1.5 * (r0[1] - r0[0]);
    x[1] += -1.5 * r0[1] + 0.5 * r0[0];
    let (mut r, mut rod) = resid(x)?;
    let mut converged = false;
    for _ in 0..30 {
        if r[0].abs() < 1e-9 && r[1].abs() < 1e-9 {
            converged = true;
            break;
        }
        let h = 1e-6;
        let (ra, _) = resid([x[0] + h, x[1]])?;
        let (rb, _) = resid([x[0], x[1] + h])?;
        let j = [[(ra[0] - r[0]) / h, (rb[0] - r[0]) / h], [(ra[1] - r[1]) / h, (rb[1] - r[1]) / h]];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det.abs() <= 1e-12 || !det.is_finite() {
            break;
        }
        let dx = [(-r[0] * j[1][1] + r[1] * j[0][1]) / det, (r[0] * j[1][0] - r[1] * j[0][0]) / det];
        // damped: at most a factor e per step in either constant
        let scale = 1.0f64.min(1.0 / dx[0].abs().max(dx[1].abs()).max(1e-300));
        x = [x[0] + scale * dx[0], x[1] + scale * dx[1]];
        (r, rod) = resid(x)?;
    }
    if !converged {
        return Err(err(format!(
            "no rod constants fit the sample: force {f_s:e} N vs the rod's {:e}, heat {q_s:e} W vs {:e} (Z {:e}, A {:e} m^2)",
            rod.0,
            rod.1,
            x[0].exp(),
            x[1].exp()
        )));
    }
    let (z, a) = (x[0].exp(), x[1].exp());
    Ok(Calibration {
        coordination: z,
        area_m2: a,
        sample: (f_s, q_s),
        rod,
        discs: (free.len(), lid.len()),
    })
}
