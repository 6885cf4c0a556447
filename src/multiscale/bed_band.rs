//! The 2D bed over the rod: the band of particles next to the moving,
//! heated top wall is a bed (src/bed's public API), the box below it the 1D
//! rod in uniaxial strain. The interface is the band's support layer: the
//! discs within one diameter below the cut, driven particles
//! (src/bed/driven.rs) that translate rigidly by the rod's top displacement
//! and sit at its top temperature; the rod's top end takes the force and
//! heat flow through the support's contacts with the band (the scheme's
//! Dirichlet-Dirichlet balance). A flat interface wall instead (the first
//! attempt) leaves a random band's lowest discs with gaps of up to R: the
//! band is floppy again and does not carry the load (docs/multiscale.md).
//! In the column's port terms the band is a right zone: its left end is the
//! support layer, its right end the top wall; the rod's left end is the
//! box's bottom wall.
//!
//! The column is counted in layers of one mean diameter (pitch 2 R_mean):
//! a band of h layers holds the particles whose centres lie in the top h
//! pitches of the box (above the cut), its support those whose centres lie
//! within one pitch below the cut. The rod stands for the bed from the
//! bottom wall to the support's mean centre height (where its top u and T
//! are the support's), cross-section the box width times the slab depth the
//! discs stand for, with the rod's effective-medium packing
//! (`RodSpec::packing`) given by the caller. The band's own bottom wall is
//! a dummy one radius below the support, moving with it, out of reach.
//!
//! Verified on the square lattice (tests/multiscale_bed.rs), where the
//! layers are the lattice rows, the band's cut is a contact plane, and the
//! rod of W columns of (2R)^2 each is the chain's rod: the answer is then
//! the 1D multiscale chain's. A random bed needs the rod's effective
//! properties of that bed (not the chain's), which is the caller's RodSpec.

use crate::bed::predictor::Predictor;
use crate::bed::{wall_names, Bed, BedSetup};
use crate::continuum::RodSpec;
use crate::material::Material;
use crate::multiscale::in_process::RodComponent;
use crate::packing::Packing;
use crate::system::{Laws, Vector, WallLoad, WallThermal};
use hotpress_coupler::multiscale::driver::{ZoneFactory, ZoneKind};
use hotpress_coupler::multiscale::{InterfaceComponent, MultiscaleError, Port, Result};

/// Walls of a 2D box: left, right, bottom, top.
const BOTTOM: usize = 2;
const TOP: usize = 3;

fn err(name: &str, e: impl std::fmt::Display) -> MultiscaleError {
    MultiscaleError::Component {
        component: name.to_string(),
        message: e.to_string(),
    }
}

/// A 2D bed as a column component: left ports = its bottom wall, right ports = its top wall.
pub struct BandComponent {
    name: String,
    bed: Bed<2>,
    loads: Vec<WallLoad>,
    saved: Option<Bed<2>>,
    solved: bool,
    /// Whether the bed holds the last successful evaluation (not the saved
    /// state): the next step starts from it (warm start).
    warm: bool,
    /// Whether the left end is a driven support layer (else the bottom wall).
    supported: bool,
    /// Added to a particle's reference height in the bed for its height in the column's field.
    x_offset_m: f64,
    /// Load increments per step from the saved state.
    pub increments: usize,
    /// Load increments per step from the previous evaluation (warm start).
    pub warm_increments: usize,
    /// Start a step from the previous evaluation when it succeeded (default).
    pub warm_start: bool,
    /// Steps that started from the previous evaluation / from the saved state.
    pub warm_steps: usize,
    pub cold_steps: usize,
}

impl BandComponent {
    /// `support`: a flag per particle of the driven support layer (driven by
    /// the bottom wall's load), or `None` for a bed on its bottom wall.
    pub fn new(
        name: &str,
        setup: BedSetup<2>,
        remove_rattlers: bool,
        support: Option<Vec<bool>>,
        lateral_free: bool,
        x_offset_m: f64,
    ) -> Result<Self> {
        let mut bed = Bed::new(setup).map_err(|e| err(name, e))?;
        // the column's beds start from a jammed (touching) reference and are
        // solved as rigid beds: the extrapolated predictor is for the floppy
        // phase and would carry one evaluation's rearrangement into the next
        bed.predictor = Predictor::Affine;
        // and for the same reason no overlap projection (it is for floppy
        // beds): from a touching reference it stalls, hands its rearranged
        // state to the trust region, and that reaches another minimum (the
        // 300-disc column's full bed: top force 4e-4 lower)
        bed.projection = None;
        // nor FIRE before the trust region (`Bed::jammed_fire`): its inertia
        // would rearrange the rigid bed the column compares against
        bed.jammed_fire = None;
        bed.remove_rattlers = remove_rattlers;
        let supported = support.is_some();
        if let Some(flag) = support {
            bed.drive(flag, BOTTOM).map_err(|e| err(name, e))?;
            bed.driven.lateral_free = lateral_free;
        }
        let loads = bed.loads.clone();
        Ok(BandComponent {
            name: name.into(),
            bed,
            loads,
            saved: None,
            solved: false,
            warm: false,
            supported,
            x_offset_m,
            increments: 4,
            warm_increments: 1,
            warm_start: true,
            warm_steps: 0,
            cold_steps: 0,
        })
    }

    /// (force, heat) through the left end: the support's contacts with the
    /// band, or the bottom wall's.
    fn left_totals(&self) -> (f64, f64) {
        if self.supported {
            self.bed.driven_totals()
        } else {
            self.wall_totals(BOTTOM)
        }
    }

    pub fn bed(&self) -> &Bed<2> {
        &self.bed
    }

    fn restore_saved(&mut self) -> Result<()> {
        let b = self
            .saved
            .as_ref()
            .ok_or_else(|| err(&self.name, "restore without a saved state"))?;
        self.bed.clone_from(b);
        Ok(())
    }

    fn solve(&mut self, increments: usize) -> Result<()> {
        self.bed.advance(&self.loads, increments, 8).map_err(|e| err(&self.name, e))?;
        if !self.bed.jammed {
            return Err(err(&self.name, "the bed did not jam (carries no load) at these wall positions"));
        }
        if self.supported && self.wall_totals(BOTTOM).0 > 0.0 {
            return Err(err(&self.name, "a band disc reached the dummy wall below the support layer"));
        }
        Ok(())
    }

    /// (force on the wall, compressive positive; heat from the bed into the wall) summed over its contacts.
    fn wall_totals(&self, wall: usize) -> (f64, f64) {
        self.bed
            .contacts()
            .iter()
            .filter(|c| matches!(c.kind, crate::assembly::ContactKind::Wall { wall: w, .. } if w == wall) && c.force_n > 0.0)
            .fold((0.0, 0.0), |(f, q), c| (f + c.force_n, q + c.heat_w))
    }
}

impl InterfaceComponent for BandComponent {
    fn name(&self) -> &str {
        &self.name
    }

    fn set(&mut self, port: Port, v: f64) -> Result<()> {
        match port {
            Port::LeftDisplacement => self.loads[BOTTOM].displacement_m = v,
            Port::LeftTemperature => self.loads[BOTTOM].temperature_k = v,
            Port::RightDisplacement => self.loads[TOP].displacement_m = v,
            Port::RightTemperature => self.loads[TOP].temperature_k = v,
            p => return Err(err(&self.name, format!("{} is an output of a bed", p.fmi_name()))),
        }
        Ok(())
    }

    /// Warm-started: from the previous evaluation when the last step
    /// succeeded (the interface iterates are close, so one increment from
    /// there is a small move of a jammed bed), from the step's saved state
    /// when it failed or when the warm start fails (rollback).
    fn step(&mut self) -> Result<()> {
        self.solved = false;
        let first = if self.warm {
            self.warm_steps += 1;
            match self.solve(self.warm_increments) {
                Ok(()) => Ok(()),
                Err(_) => {
                    log::debug!("{}: warm-started step failed; again from the saved state", self.name);
                    self.warm = false;
                    self.restore_saved()?;
                    self.cold_steps += 1;
                    self.solve(self.increments)
                }
            }
        } else {
            self.cold_steps += 1;
            self.solve(self.increments)
        };
        self.warm = first.is_ok() && self.warm_start;
        first?;
        self.solved = true;
        Ok(())
    }

    fn get(&mut self, port: Port) -> Result<f64> {
        if !self.solved {
            return Err(err(&self.name, "no solved state"));
        }
        Ok(match port {
            Port::LeftForce => self.left_totals().0,
            Port::LeftHeatFlow => self.left_totals().1,
            Port::RightForce => self.wall_totals(TOP).0,
            Port::RightHeatFlow => self.wall_totals(TOP).1,
            Port::LeftDisplacement => self.loads[BOTTOM].displacement_m,
            Port::LeftTemperature => self.loads[BOTTOM].temperature_k,
            Port::RightDisplacement => self.loads[TOP].displacement_m,
            Port::RightTemperature => self.loads[TOP].temperature_k,
        })
    }

    fn save(&mut self) -> Result<()> {
        self.saved = Some(self.bed.clone());
        // a new step: its first evaluation starts from here
        self.warm = false;
        Ok(())
    }

    /// Keeps the last successful evaluation to warm-start the next (see
    /// `step`); the saved state is restored only after a failure.
    fn restore(&mut self) -> Result<()> {
        self.solved = false;
        if self.warm {
            return Ok(());
        }
        self.restore_saved()
    }

    /// Every free particle: (reference height in the column's field, displacement along y, temperature).
    fn profile(&mut self) -> Result<Option<Vec<[f64; 3]>>> {
        if !self.solved {
            return Ok(None);
        }
        let pos = self.bed.positions();
        let mut out: Vec<[f64; 3]> = self
            .bed
            .system
            .particles
            .iter()
            .zip(&pos)
            .zip(&self.bed.state.temperatures_k)
            .enumerate()
            .filter(|(i, _)| !self.bed.driven.is(*i))
            .map(|(_, ((p, x), &t))| [p.position_ref[1] + self.x_offset_m, x[1] - p.position_ref[1], t])
            .collect();
        out.sort_by(|a, b| a[0].total_cmp(&b[0]));
        Ok(Some(out))
    }
}

/// A 2D bed in a box, pressed by its top wall: what the column factory needs.
#[derive(Debug, Clone)]
pub struct BedColumn {
    /// The full bed's packing; the box is [0, W] x [0, H].
    pub packing: Packing<2>,
    pub materials: Vec<Material>,
    pub laws: Laws,
    /// h_w of the top and bottom walls (the sides are insulated).
    pub h_wall: f64,
    /// The rod standing for the part below a band: its material, packing
    /// model and expansion; length, cells and cross-section are set per layout.
    pub rod: RodSpec,
    /// Cross-section of the whole box width (m^2): W x the slab depth.
    pub area_m2: f64,
    /// Layer pitch (m): one mean diameter.
    pub pitch_m: f64,
    pub rod_cells_max: usize,
    /// Take rattlers out of the bed solves (off for lattices).
    pub remove_rattlers: bool,
    /// Leave the support layer's (and the calibration lid's) discs free
    /// sideways: only their height and temperature are driven (`Driven::lateral_free`).
    pub support_lateral_free: bool,
    /// Warm-start the band's solves from the previous evaluation (`BandComponent::step`).
    pub warm_start: bool,
}

impl BedColumn {
    /// Layers of the column (the box height in pitches, rounded).
    pub fn layers(&self) -> usize {
        (self.packing.box_size[1] / self.pitch_m).round() as usize
    }

    /// Height of the cut of a band of the top `h` layers (m): h pitches below the top.
    pub fn cut_m(&self, h: usize) -> f64 {
        (self.packing.box_size[1] - h as f64 * self.pitch_m).max(0.0)
    }

    /// The band of the top `h` layers (the discs whose centres lie above the
    /// cut) and its support (those whose centres lie within one pitch below it).
    fn split(&self, h: usize) -> (Vec<usize>, Vec<usize>) {
        let cut = self.cut_m(h);
        let y = |i: usize| self.packing.positions[i][1];
        let band = (0..self.packing.len()).filter(|&i| y(i) >= cut).collect();
        let support = (0..self.packing.len())
            .filter(|&i| y(i) < cut && y(i) >= cut - self.pitch_m)
            .collect();
        (band, support)
    }

    /// Length of the rod below a band of the top `h` layers (m): up to the
    /// support's mean centre height, where the rod's top (u, T) is the
    /// support's (on a lattice: half a pitch below the cut, so the rod
    /// counts the support row's lower half-contact, as the 1D rod from
    /// contact plane to contact plane does). No band: the box height.
    pub fn rod_length_m(&self, h: usize) -> f64 {
        if h == 0 {
            return self.packing.box_size[1];
        }
        let (_, support) = self.split(h);
        if support.is_empty() {
            return self.cut_m(h);
        }
        support.iter().map(|&i| self.packing.positions[i][1]).sum::<f64>() / support.len() as f64
    }

    /// The band of the top `h` layers (all of them for h = layers) as a bed
    /// of its own: its setup, the support flags (driven by the bottom wall's
    /// load; none for the full bed) and the offset of its reference heights
    /// in the column's field (the driver places a right zone's profile at
    /// (layers - h) pitches).
    pub fn band(&self, h: usize) -> Result<(BedSetup<2>, Option<Vec<bool>>, f64)> {
        let n = self.layers();
        let big_h = self.packing.box_size[1];
        let held = WallThermal::Temperature { h_w: self.h_wall };
        if h >= n {
            let setup = BedSetup {
                packing: self.packing.clone(),
                materials: self.materials.clone(),
                wall_names: wall_names(2),
                wall_thermal: vec![WallThermal::Insulated, WallThermal::Insulated, held, held],
                laws: self.laws,
            };
            return Ok((setup, None, 0.0));
        }
        let (band, support) = self.split(h);
        if band.is_empty() || support.is_empty() {
            return Err(MultiscaleError::Invalid {
                field: "band layers",
                value: h.to_string(),
                allowed: "a band holding at least one particle above a support layer",
            });
        }
        // the dummy bottom wall: half a pitch below the support's lowest bottom, out of reach
        let base = support
            .iter()
            .map(|&i| self.packing.positions[i][1] - self.packing.radii[i])
            .fold(big_h, f64::min)
            - 0.5 * self.pitch_m;
        let mut p = Packing {
            positions: Vec::new(),
            radii: Vec::new(),
            materials: Vec::new(),
            box_size: Vector::<2>::new(self.packing.box_size[0], big_h - base),
        };
        let mut flag = Vec::new();
        for (i, driven) in band.iter().map(|&i| (i, false)).chain(support.iter().map(|&i| (i, true))) {
            let x = self.packing.positions[i];
            p.positions.push(Vector::<2>::new(x[0], x[1] - base));
            p.radii.push(self.packing.radii[i]);
            p.materials.push(self.packing.materials[i]);
            flag.push(driven);
        }
        let setup = BedSetup {
            packing: p,
            materials: self.materials.clone(),
            wall_names: wall_names(2),
            wall_thermal: vec![WallThermal::Insulated, WallThermal::Insulated, held, held],
            laws: self.laws,
        };
        Ok((setup, Some(flag), base - (n - h) as f64 * self.pitch_m))
    }
}

/// Builds the column's components: the band (a right zone), the full bed, the rod.
pub struct BedColumnFactory<'a> {
    pub column: &'a BedColumn,
}

impl ZoneFactory for BedColumnFactory<'_> {
    fn total_particles(&self) -> usize {
        self.column.layers()
    }

    fn pitch_m(&self) -> f64 {
        self.column.pitch_m
    }

    fn t_ref_k(&self) -> f64 {
        self.column.laws.t_ref_k
    }

    fn zone(&mut self, kind: ZoneKind, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        let c = self.column;
        let ((setup, support, x_offset), name) = match kind {
            ZoneKind::Right => (c.band(n)?, format!("band ({n} layers)")),
            ZoneKind::Full => (c.band(c.layers())?, "full bed".to_string()),
            ZoneKind::Left => {
                return Err(MultiscaleError::Invalid {
                    field: "zones",
                    value: "a particle zone at the bottom wall".into(),
                    allowed: "a band next to the top wall only (zones 0,N)",
                })
            }
        };
        let mut band = BandComponent::new(&name, setup, c.remove_rattlers, support, c.support_lateral_free, x_offset)?;
        band.warm_start = c.warm_start;
        Ok(Box::new(band))
    }

    /// The rod below the band of the other layers: up to that band's support layer.
    fn rod(&mut self, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        let c = self.column;
        let len = c.rod_length_m(c.layers().saturating_sub(n));
        self.rod_of_length(n, len)
    }

    /// The indicator's rod over a band of n layers: n pitches.
    fn indicator_rod(&mut self, n: usize) -> Result<Box<dyn InterfaceComponent>> {
        let len = n as f64 * self.column.pitch_m;
        self.rod_of_length(n, len)
    }
}

impl BedColumnFactory<'_> {
    fn rod_of_length(&self, n: usize, length_m: f64) -> Result<Box<dyn InterfaceComponent>> {
        let c = self.column;
        let mut spec = c.rod.clone();
        spec.length_m = length_m;
        spec.area_m2 = c.area_m2;
        spec.cells = n.min(c.rod_cells_max).max(1);
        spec.t_ref_k = c.laws.t_ref_k;
        Ok(Box::new(RodComponent::new(&format!("rod ({n} layers)"), spec)?))
    }
}

/// Max over the layers of |mean T_coupled - mean T_full| (K): the full bed's
/// particles binned by reference height into layers of one pitch; in the
/// coupled field (x from the bottom wall) the band's particles (x >=
/// `band_from_m`) are averaged in the same layers, and below it the rod's
/// nodes (which sit on the layer boundaries, the contact planes) are
/// interpolated at the layer centre.
pub fn layer_temperature_error(full: &[[f64; 3]], coupled: &[[f64; 3]], pitch: f64, layers: usize, band_from_m: f64) -> f64 {
    let mean_in = |f: &[[f64; 3]], k: usize| {
        let (lo, hi) = (k as f64 * pitch, (k + 1) as f64 * pitch);
        let v: Vec<f64> = f.iter().filter(|p| p[0] >= lo && p[0] < hi).map(|p| p[2]).collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let mut c = coupled.to_vec();
    c.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let interp = |x: f64| -> Option<f64> {
        let k = c.partition_point(|p| p[0] < x);
        if k == 0 || k >= c.len() {
            return None;
        }
        let (a, b) = (c[k - 1], c[k]);
        let w = if b[0] > a[0] { (x - a[0]) / (b[0] - a[0]) } else { 0.0 };
        Some(a[2] + w * (b[2] - a[2]))
    };
    let mut worst = 0.0f64;
    for k in 0..layers {
        let Some(tf) = mean_in(full, k) else { continue };
        let centre = (k as f64 + 0.5) * pitch;
        let tc = if centre >= band_from_m {
            mean_in(coupled, k)
        } else {
            interp(centre)
        };
        if let Some(tc) = tc {
            worst = worst.max((tc - tf).abs());
        }
    }
    worst
}
