//! Random and regular beds in 2D (sphere centres in a plane) and 3D: the
//! discrete system built from a packing in a box, and the load path solved
//! with the globalisation physics.md section 5 asks for:
//!
//! 1. predictor: the walls' increments spread affinely through the box, plus
//!    the last increment's non-affine motion extrapolated (`predictor.rs`);
//! 2. relaxation of the mechanics at fixed temperatures: while the bed is
//!    unjammed, first the overlaps projected away (`projection.rs`, O(pairs)
//!    a sweep: an unjammed bed carries no load, so any overlap-free
//!    arrangement is its equilibrium); then, or when that stalls (the bed
//!    jams), the trust-region minimisation of the Hertz energy
//!    (`trust_region.rs`, default; minimal motion) or FIRE (`fire.rs`),
//!    until the bed is in equilibrium (jammed) or every overlap has relaxed
//!    (unjammed: no load);
//! 3. on the coupled path of a jammed bed: heat at fixed contacts
//!    alternated with 2 until the radii settle (`settle`). An unjammed
//!    increment (every overlap below the relaxation's tolerance) ends here:
//!    its contacts carry no load, so by Hertz their contact radii are zero
//!    and they conduct nothing; no heat is solved and the particles keep
//!    their temperatures (undetermined, like floating clusters');
//! 4. candidate pairs rebuilt from the current positions (cell list with a
//!    margin) and a new relative [`Geometry`] built from them;
//! 5. rattlers found (fewer than D + 1 load-bearing contacts, pruned
//!    repeatedly) and taken out of the solve: their pairs are dropped and
//!    their unknowns fixed; floating clusters are fixed out of the heat;
//! 6. Newton (heat and mechanics together when expansion couples them) on
//!    the rest, to the tight tolerance of [`NewtonOptions`]; on failure the
//!    relaxation and Newton again, then the increment is halved.
//!
//! Rattlers get the mean temperature of their non-rattler neighbours
//! (`rattlers::assign_temperatures`). With `Bed::jumps` (opt-in) an
//! unjammed bed relaxes to a later increment of the move in one step,
//! bisecting to where a jump finds load (`advance`).

pub mod bench;
pub mod boundary;
pub mod driven;
pub mod energy;
pub mod fire;
pub mod linear_system;
pub mod picture;
pub mod predictor;
pub mod projection;
pub mod rattlers;
pub mod run;
#[cfg(test)]
mod test_discs;
pub mod trust_region;

use crate::assembly::{self, ContactKind, ContactRecord};
use crate::error::{Error, Result};
use crate::geometry::Geometry;
use crate::linear::{SparseCholesky, SparseLu};
use crate::load_path::{choose_path, SolvePath};
use crate::material::Material;
use crate::neighbors::candidate_pairs;
use crate::newton::{self, NewtonOptions, State, Workspace};
use crate::packing::Packing;
use crate::system::{Laws, Particle, ParticleSystem, Vector, Wall, WallLoad, WallThermal};
use fire::{FireLaw, FireOptions, FireReport};
pub use linear_system::BedLu;
use predictor::{History, Predictor, EXTRAPOLATION_CAP_REL};
use projection::{ProjectionOptions, ProjectionReport};
use serde::Serialize;
use trust_region::{TrustRegionOptions, TrustRegionReport};

/// How the mechanics of an increment is relaxed before Newton.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Relaxation {
    /// Levenberg-Marquardt on the Hertz energy (`trust_region.rs`): minimal
    /// motion, no inertia; the default.
    TrustRegion,
    /// FIRE (`fire.rs`): inertial, lets floppy beds flow before they jam.
    Fire,
}

/// The thermal condition of each box wall, in the order
/// (axis 0 low, axis 0 high, axis 1 low, axis 1 high, ...).
#[derive(Debug, Clone)]
pub struct BedSetup<const D: usize> {
    pub packing: Packing<D>,
    pub materials: Vec<Material>,
    pub wall_names: Vec<String>,
    pub wall_thermal: Vec<WallThermal>,
    pub laws: Laws,
}

/// Names of the box walls, low then high for each axis.
pub fn wall_names(d: usize) -> Vec<String> {
    let names: &[&str] = match d {
        1 => &["left", "right"],
        2 => &["left", "right", "bottom", "top"],
        _ => &["left", "right", "front", "back", "bottom", "top"],
    };
    names.iter().map(|s| s.to_string()).collect()
}

/// A minimisation that stopped unconverged with every overlap below this
/// times its tolerance (1e-6 R at 1e-10: a force 3e-5 of a 1e-3 R
/// contact's) has left no load: unjammed; with larger overlaps it is
/// loaded and Newton finishes it.
const UNJAMMED_CONSISTENT: f64 = 1e4;

/// A projection that stalls with every overlap below this times the
/// smaller radius hands its state to the trust region, which finishes the
/// tail (2D 1e4 bed at 3%: 22 iterations, against 200 from the
/// predictor); with larger overlaps (a bed near jamming that does not fit)
/// the trust region starts from the predictor as before (2077 bed 0 -> 18%:
/// 2285 iterations, against 2631 from the stalled projections).
const PROJECTION_HANDOFF: f64 = 1e-2;

/// FIRE before the trust region stops as unjammed once every overlap is
/// below this times the radius, when the projection can finish from there
/// (`Bed::fire_then_project`): FIRE crawls down the last decades of
/// overlap of a bed on the verge of jamming (the bed2077 peer's 16%
/// increment: 8.6e-4 -> 1e-4 R in 1647 iterations, -> 1e-6 R in 5205),
/// the projection closes them in ~1000 sweeps of a third of the cost.
/// Should the projection not converge, FIRE goes on to its own 1e-6 R.
const FIRE_PROJECTION_HANDOFF: f64 = 1e-4;

/// How one load increment was solved.
#[derive(Debug, Clone, Serialize)]
pub struct IncrementReport {
    pub fire: FireReport,
    /// Whether the increment ended load-bearing. An unjammed increment does
    /// no heat solve: its contacts carry no load, so by Hertz their contact
    /// radii are zero and they conduct nothing; the particles keep their
    /// temperatures (undetermined, like floating clusters').
    pub jammed: bool,
    pub rattlers: usize,
    pub newton_iterations: usize,
    pub force_residual: f64,
    pub heat_residual: f64,
    pub path: Option<SolvePath>,
    pub retries: usize,
    /// The trust-region minimisations of this increment (all sweeps summed), when that relaxation was used.
    pub trust_region: Option<TrustRegionReport>,
    /// The overlap projection that began the increment (`Bed::projection`),
    /// when the bed was unjammed before it.
    pub projection: Option<ProjectionReport>,
    /// The overlap projection that finished a FIRE which ended unjammed
    /// (`Bed::finish_unjammed_fire`), the last one when there were several;
    /// kept when converged or within 1e-6 R.
    pub fire_finish: Option<ProjectionReport>,
    /// The harmonic FIRE that went on where that projection did not
    /// converge (`Bed::harmonic_finish`); its iterations are in `fire`'s.
    pub fire_harmonic: Option<FireReport>,
    /// Heat / mechanics sweeps before the coupled Newton (coupled path only).
    pub coupling_sweeps: usize,
    /// Of those, the sweeps whose heat moved the radii far enough to be
    /// relaxed FIRE first (`Bed::sweep_fire_change`); their FIRE
    /// iterations are in `fire`'s.
    pub fire_sweeps: usize,
    /// The rough first FIRE of a heated bed's jamming increment
    /// (`Bed::rough_first_relaxation`); its iterations are in `fire`'s.
    pub fire_rough: Option<FireReport>,
    /// Whether the temperatures are a converged steady heat solution: false
    /// for an unjammed increment, which does no heat solve (its particles
    /// keep their temperatures, see `jammed`); a failed heat solve of a
    /// jammed increment is a failed increment.
    pub heat_converged: bool,
    /// The fraction of the `advance` move this increment covered: 1/n for
    /// one of n increments, less after a cut, k/n for a jump over k of them
    /// through the unjammed phase (`Bed::jumps`).
    pub fraction: f64,
}

/// Trust-region iterations a jump through the unjammed phase may take per
/// increment it spans (`Bed::jumps`): the floppy 2077 bed's single
/// relaxation 0 -> 8% took 42-43 per 1% (three seeds), stepping 1% at a
/// time 65-130 (docs/performance.md, "Beds"); a jump slower than this is
/// not cheaper than the steps it replaces.
pub const JUMP_ITERATIONS_PER_INCREMENT: usize = 60;

/// A bed and its current solved state.
#[derive(Debug, Clone)]
pub struct Bed<const D: usize> {
    pub system: ParticleSystem<D>,
    pub state: State<D>,
    pub loads: Vec<WallLoad>,
    /// Rattler flags of the last solve.
    pub rattler: Vec<bool>,
    /// Rattlers that had no non-rattler neighbour and kept their temperature.
    pub rattlers_without_neighbours: usize,
    /// Neighbour margin relative to the smallest radius.
    pub margin_rel: f64,
    pub jac: BedLu,
    /// The heat at fixed contacts: one temperature per particle (`HeatOnly`).
    pub heat_lu: SparseLu<1>,
    /// Whether `jac`'s and `heat_lu`'s patterns are those of the current candidate pairs.
    jac_pattern_current: bool,
    /// The Hessian of the Hertz energy (blocks of D) for the trust region.
    pub mech_lu: SparseCholesky<D>,
    ws: Workspace<D>,
    pub newton: NewtonOptions,
    pub fire: FireOptions,
    pub relaxation: Relaxation,
    pub trust_region: TrustRegionOptions,
    /// Begin an increment of an unjammed bed by projecting its overlaps away
    /// (`projection.rs`); the trust region finishes what it leaves (a bed
    /// that jams). `None`: the trust region alone.
    pub projection: Option<ProjectionOptions>,
    /// Relax a loaded increment (the last one ended jammed, or this one's
    /// projection stalled: the bed is jamming) by FIRE first, within these
    /// options' iteration budget, then by the trust region from where FIRE
    /// left it (`relax`). `None`: the trust region alone.
    pub jammed_fire: Option<FireOptions>,
    /// An unjammed increment after one whose projection stalled (or was
    /// skipped for this) goes to `jammed_fire` without projecting: a bed on
    /// the verge of jamming stalls again, and the stalled projection is
    /// undone, so the answer is the same. On the bed2077 peer scene the 16
    /// -> 18% projection stalled after 800 sweeps (docs/performance.md,
    /// "L-BFGS in place of FIRE, and no projection on the verge of jamming").
    pub verge_skips_projection: bool,
    /// The last increment's projection stalled, or was skipped.
    on_the_verge: bool,
    /// Most heat / mechanics sweeps before the coupled Newton of a jammed increment.
    pub max_coupling_sweeps: usize,
    /// A heat sweep (`settle`) that moves some radius by more than this
    /// fraction of the largest overlap is relaxed FIRE first, as a loaded
    /// increment is (`jammed_fire`): the first heat solve of a heated
    /// bed's jamming increment expands its particles by more than their
    /// overlaps (1.4x on the bench's 2D path of 2e4 discs), and the trust
    /// region from there crawled through the rearrangement that follows
    /// (to its cap of 2000 iterations, unconverged, in two sweeps running:
    /// the increment 215 s of CPU, 119 s with FIRE first; docs/performance.md,
    /// "FIRE after a heat sweep that moves the radii"). Smaller moves stay
    /// with the trust region's Newton steps (10-20 iterations). `INFINITY`:
    /// the trust region alone, as before 2026-12-25.
    pub sweep_fire_change: f64,
    /// A heated bed's jamming increment (the last one ended unjammed, so
    /// no heat has flowed through the network it now forms) is first
    /// relaxed by FIRE alone to this multiple of FIRE's force tolerance
    /// (`relax_rough`): its first heat sweep moves the radii by more than
    /// the overlaps, and the relaxation after it starts over from there,
    /// so the first one need not be tight; the sweeps end with a full
    /// relaxation as before. 100 (1e-2 of the mean contact force): the 2D
    /// 2e4 discs' jamming increment 117 -> 58 s of CPU; sixteen heated
    /// 2077 beds, with the FIRE-first sweeps, 81.5 -> 49.0 s against the
    /// trust region alone, the top-wall force at 18% -1.5% +/- 1.5% off
    /// (docs/performance.md, "FIRE after a heat sweep that moves the
    /// radii"). `None`: the full relaxation first.
    pub rough_first_relaxation: Option<f64>,
    /// Whether the last increment ended jammed (load-bearing).
    pub jammed: bool,
    /// Take rattlers out of the solve (default). Off for lattices, whose
    /// particles carry load through two collinear contacts only.
    pub remove_rattlers: bool,
    /// Particles held at a prescribed translation and temperature (`driven.rs`).
    pub driven: driven::Driven,
    /// How an increment's particles are moved before the relaxation.
    pub predictor: Predictor,
    /// Through the unjammed phase, relax to a later increment of the move in
    /// one step ("jump") and bisect to the jamming point (`advance`).
    pub jumps: bool,
    /// The last converged increment's motion, for the extrapolated predictor.
    history: Option<History<D>>,
    /// The projection that last finished an unjammed FIRE in this
    /// increment (`finish_unjammed_fire`), for its report.
    fire_finish: Option<ProjectionReport>,
    /// Where FIRE before the trust region ends unjammed and the projection
    /// cannot finish it (a bed that barely fits), FIRE goes on with the
    /// harmonic law (`FireLaw::Harmonic`) to the trust region's overlap
    /// tolerance: an unjammed bed's relaxed states are the same under any
    /// law that vanishes at touching, and the harmonic one's last overlaps
    /// relax geometrically, where Hertz's (stiffness ~ overlap^(1/2))
    /// crawl. The 1e4 cube's 16.5 -> 17% increment: 352 s of CPU against
    /// 765 s by Hertz's FIRE to 1e-6 R and 562 trust-region iterations
    /// (docs/performance.md, "A harmonic finish for a bed that barely
    /// fits"). Off: FIRE by Hertz's law to 1e-6 R, and the trust region.
    pub harmonic_finish: bool,
    /// The last harmonic finish of this increment, for its report.
    fire_harmonic: Option<FireReport>,
    /// This increment's heat sweeps relaxed FIRE first, for its report.
    fire_sweeps: usize,
    /// This increment's rough first FIRE (`relax_rough`), for its report.
    fire_rough: Option<FireReport>,
}

impl<const D: usize> Bed<D> {
    pub fn new(setup: BedSetup<D>) -> Result<Self> {
        let p = &setup.packing;
        p.validate()?;
        if setup.materials.is_empty() {
            return Err(Error::invalid("materials", 0, "at least one"));
        }
        for (i, &m) in p.materials.iter().enumerate() {
            if m >= setup.materials.len() {
                return Err(Error::invalid(
                    &format!("particle {i} material"),
                    m,
                    &format!("0 to {}", setup.materials.len() - 1),
                ));
            }
        }
        for m in &setup.materials {
            m.validate()?;
        }
        if setup.wall_thermal.len() != 2 * D || setup.wall_names.len() != 2 * D {
            return Err(Error::invalid(
                "walls",
                setup.wall_thermal.len(),
                &format!("{} box walls in {D}D", 2 * D),
            ));
        }
        let particles: Vec<Particle<D>> = (0..p.len())
            .map(|i| Particle {
                position_ref: p.positions[i],
                radius_ref: p.radii[i],
                material: p.materials[i],
            })
            .collect();
        let mut walls = Vec::with_capacity(2 * D);
        for c in 0..D {
            for high in [false, true] {
                let w = 2 * c + high as usize;
                let mut normal = Vector::<D>::zeros();
                normal[c] = if high { -1.0 } else { 1.0 };
                let offset_ref = if high { -p.box_size[c] } else { 0.0 };
                walls.push(Wall {
                    name: setup.wall_names[w].clone(),
                    normal,
                    offset_ref,
                    thermal: setup.wall_thermal[w],
                    candidates: Vec::new(),
                });
            }
        }
        let n = p.len();
        let system = ParticleSystem::new(setup.materials.clone(), particles, walls, setup.laws);
        let t_ref = setup.laws.t_ref_k;
        let loads = vec![
            WallLoad {
                displacement_m: 0.0,
                temperature_k: t_ref
            };
            2 * D
        ];
        let state = State {
            geometry: Geometry::reference(&system),
            temperatures_k: vec![t_ref; n],
        };
        let mut bed = Bed {
            system,
            state,
            loads,
            rattler: vec![false; n],
            rattlers_without_neighbours: 0,
            margin_rel: 0.25,
            jac: BedLu::for_dimension(D),
            heat_lu: SparseLu::new(),
            jac_pattern_current: false,
            mech_lu: SparseCholesky::new(),
            ws: Workspace::default(),
            newton: NewtonOptions {
                max_iterations: 60,
                ..Default::default()
            },
            fire: FireOptions::default(),
            jammed_fire: Some(FireOptions::before_trust_region()),
            relaxation: Relaxation::TrustRegion,
            trust_region: TrustRegionOptions::default(),
            projection: Some(ProjectionOptions::default()),
            max_coupling_sweeps: 6,
            sweep_fire_change: 0.1,
            rough_first_relaxation: Some(100.0),
            jammed: false,
            verge_skips_projection: true,
            on_the_verge: false,
            remove_rattlers: true,
            driven: Default::default(),
            predictor: Predictor::Extrapolated,
            jumps: false,
            history: None,
            fire_finish: None,
            harmonic_finish: true,
            fire_harmonic: None,
            fire_sweeps: 0,
            fire_rough: None,
        };
        bed.rebuild(None);
        Ok(bed)
    }

    pub fn n_particles(&self) -> usize {
        self.system.n_particles()
    }

    /// Current absolute centres.
    pub fn positions(&self) -> Vec<Vector<D>> {
        (0..self.n_particles())
            .map(|i| self.state.geometry.position(&self.system, i))
            .collect()
    }

    /// Current radii (at the current temperatures).
    pub fn radii(&self) -> Vec<f64> {
        (0..self.n_particles())
            .map(|i| self.system.particles[i].radius_ref + self.system.radius_change(i, self.state.temperatures_k[i]).0)
            .collect()
    }

    /// The wall plane position along its axis (absolute coordinate) at a load.
    pub fn wall_coordinate(&self, w: usize, load: &WallLoad) -> f64 {
        let wall = &self.system.walls[w];
        // normal . x = offset_ref + displacement, normal = +-e_c
        let c = wall.normal.iamax();
        (wall.offset_ref + load.displacement_m) / wall.normal[c]
    }

    /// Rebuilds candidate pairs and wall candidates at the current positions
    /// and the relative geometry from them; pairs touching an `excluded`
    /// particle are left out. A contact that was a candidate before keeps
    /// its relative geometry (centre vector, gap, temperature step), which
    /// the commits carry to round-off of their increments: recomputed from
    /// absolute positions and temperatures, a gap would carry an error of
    /// ~1e-18 m (an ulp of the coordinates) and a temperature step ~6e-14 K,
    /// 1e-9 of the force of a 1e-6 R overlap and 6e-8 of the heat across
    /// 1e-6 K, above Newton's 1e-10 (the lattice at strain 1e-6 and the
    /// checkerboard 1e-6 K hotter failed so). New contacts start from the
    /// absolute values, a gap within 1e-12 of the radii snapped to touching
    /// as in `Geometry::reference`.
    fn rebuild(&mut self, excluded: Option<&[bool]>) {
        let positions = self.positions();
        let radii = self.radii();
        let r_min = radii.iter().copied().fold(f64::INFINITY, f64::min);
        let margin = self.margin_rel * r_min;
        let all = candidate_pairs(&positions, &radii, margin);
        let keep = |i: usize| excluded.is_none_or(|e| !e[i]);
        let pairs: Vec<(usize, usize)> = all
            .into_iter()
            .filter(|&(m, n)| keep(m) && keep(n) && !self.driven.both(m, n))
            .collect();
        let old_pairs: Vec<(usize, usize)> = self.system.pairs.iter().map(|p| (p.m, p.n)).collect();
        let old_walls: Vec<Vec<usize>> = self.system.walls.iter().map(|w| w.candidates.clone()).collect();
        let old = std::mem::replace(&mut self.state.geometry, empty_geometry());
        self.system.pairs.clear();
        for &(m, n) in &pairs {
            self.system.add_pair(m, n);
        }
        let sys = &mut self.system;
        let temps = &self.state.temperatures_k;
        let snap = |gap: f64, size: f64| if gap.abs() < 1e-12 * size { 0.0 } else { gap };
        let mut g = Geometry {
            pair_vector: Vec::with_capacity(pairs.len()),
            pair_length: Vec::with_capacity(pairs.len()),
            pair_gap: Vec::with_capacity(pairs.len()),
            wall_gap: Vec::with_capacity(sys.walls.len()),
            wall_displacement: self.loads.iter().map(|l| l.displacement_m).collect(),
            displacement: old.displacement,
            pair_dt: Vec::with_capacity(pairs.len()),
            wall_dt: Vec::with_capacity(sys.walls.len()),
            wall_temperature: self.loads.iter().map(|l| l.temperature_k).collect(),
        };
        // old and new pairs are both sorted (m < n, lexicographic): merge
        let mut k_old = 0;
        for &(m, n) in &pairs {
            while k_old < old_pairs.len() && old_pairs[k_old] < (m, n) {
                k_old += 1;
            }
            if k_old < old_pairs.len() && old_pairs[k_old] == (m, n) {
                g.pair_vector.push(old.pair_vector[k_old]);
                g.pair_length.push(old.pair_length[k_old]);
                g.pair_gap.push(old.pair_gap[k_old]);
                g.pair_dt.push(old.pair_dt[k_old]);
            } else {
                let d = positions[n] - positions[m];
                let len = d.norm();
                let size = sys.particles[m].radius_ref + sys.particles[n].radius_ref;
                g.pair_vector.push(d);
                g.pair_length.push(len);
                g.pair_gap.push(snap(size - len, size));
                g.pair_dt.push(temps[m] - temps[n]);
            }
        }
        for (w, wall) in sys.walls.iter_mut().enumerate() {
            let plane = wall.offset_ref + self.loads[w].displacement_m;
            wall.candidates = (0..positions.len())
                .filter(|&i| keep(i) && radii[i] - (wall.normal.dot(&positions[i]) - plane) > -margin)
                .collect();
            // the old base's gaps moved to the current wall position
            let shift = self.loads[w].displacement_m - old.wall_displacement[w];
            let shift_t = self.loads[w].temperature_k - old.wall_temperature[w];
            let (mut gaps, mut dts) = (Vec::with_capacity(wall.candidates.len()), Vec::with_capacity(wall.candidates.len()));
            let mut c_old = 0;
            for &i in &wall.candidates {
                let prev = &old_walls[w];
                while c_old < prev.len() && prev[c_old] < i {
                    c_old += 1;
                }
                if c_old < prev.len() && prev[c_old] == i {
                    gaps.push(old.wall_gap[w][c_old] + shift);
                    dts.push(old.wall_dt[w][c_old] - shift_t);
                } else {
                    let r = sys.particles[i].radius_ref;
                    gaps.push(snap(r - (wall.normal.dot(&positions[i]) - plane), r));
                    dts.push(temps[i] - self.loads[w].temperature_k);
                }
            }
            g.wall_gap.push(gaps);
            g.wall_dt.push(dts);
        }
        self.state.geometry = g;
        // the Newton's pattern is set when a Newton runs (`newton_pattern`):
        // an unjammed bed never needs it (230 MB at 1e5 spheres)
        self.jac_pattern_current = false;
    }

    /// Sets the Newton's sparse patterns (the coupled system's and the
    /// heat's alone) to the current candidate pairs if a rebuild changed
    /// them since.
    fn newton_pattern(&mut self) {
        if !self.jac_pattern_current {
            let pairs: Vec<(usize, usize)> = self.system.pairs.iter().map(|p| (p.m, p.n)).collect();
            self.jac.set_pattern(self.system.n_particles(), &pairs);
            self.heat_lu.set_pattern(self.system.n_particles(), pairs.iter().copied());
            self.jac_pattern_current = true;
        }
    }

    /// Sets the temperatures (absolute); the temperature steps of the
    /// contacts of particles whose temperature changed are recomputed from
    /// them, the others keep their committed precision.
    fn set_temperatures(&mut self, t: &[f64]) {
        let changed: Vec<bool> = t.iter().zip(&self.state.temperatures_k).map(|(a, b)| a != b).collect();
        self.state.temperatures_k.copy_from_slice(t);
        let g = &mut self.state.geometry;
        for (k, p) in self.system.pairs.iter().enumerate() {
            if changed[p.m] || changed[p.n] {
                g.pair_dt[k] = t[p.m] - t[p.n];
            }
        }
        for (w, wall) in self.system.walls.iter().enumerate() {
            for (c, &i) in wall.candidates.iter().enumerate() {
                if changed[i] {
                    g.wall_dt[w][c] = t[i] - g.wall_temperature[w];
                }
            }
        }
    }

    /// Moves the bed to `to` in `increments` equal steps (halved on failure,
    /// up to `max_cuts` times). Returns one report per converged increment.
    pub fn advance(&mut self, to: &[WallLoad], increments: usize, max_cuts: usize) -> Result<Vec<IncrementReport>> {
        // the factorisations and the CG products may run on rayon's pool:
        // their CPU is this solve's (parallel.rs)
        crate::parallel::charging_helpers(|| self.advance_charged(to, increments, max_cuts))
    }

    fn advance_charged(&mut self, to: &[WallLoad], increments: usize, max_cuts: usize) -> Result<Vec<IncrementReport>> {
        if to.len() != self.system.walls.len() {
            return Err(Error::invalid(
                "wall loads",
                to.len(),
                &format!("{} walls", self.system.walls.len()),
            ));
        }
        for (w, l) in to.iter().enumerate() {
            if !(l.displacement_m.is_finite() && l.temperature_k > 0.0 && l.temperature_k.is_finite()) {
                return Err(Error::invalid(
                    &format!("wall {} load", self.system.walls[w].name),
                    format!("{l:?}"),
                    "finite displacement, temperature > 0 K",
                ));
            }
        }
        let from = self.loads.clone();
        let interp = |lam: f64| -> Vec<WallLoad> {
            from.iter()
                .zip(to)
                .map(|(a, b)| WallLoad {
                    displacement_m: a.displacement_m + lam * (b.displacement_m - a.displacement_m),
                    temperature_k: a.temperature_k + lam * (b.temperature_k - a.temperature_k),
                })
                .collect()
        };
        let full = 1.0 / increments.max(1) as f64;
        let (mut lam, mut dlam, mut cuts) = (0.0f64, full, 0usize);
        let mut reports = Vec::new();
        // the first increment of this move found loaded by a jump (bisection bound)
        let mut loaded_at = increments + 1;
        while lam < 1.0 - 1e-12 {
            // through the unjammed phase: one relaxation to a later increment
            // (docs/beds.md, "Jumps through the unjammed phase"; opt-in,
            // `jumps`); an unjammed state carries no load, so any overlap-free
            // state at the later walls is also one at the earlier, and the
            // jump's answer is the increments' answer
            let done = (lam / full).round() as usize;
            let on_grid = (lam / full - done as f64).abs() < 1e-9;
            // all the rest, or half the way to where a jump found load
            let span = if loaded_at > increments {
                increments.saturating_sub(done)
            } else {
                loaded_at.saturating_sub(done) / 2
            };
            if self.jumps && !self.jammed && self.relaxation == Relaxation::TrustRegion && on_grid && dlam == full && span >= 2 {
                let to_k = done + span;
                let saved = (self.state.clone(), self.loads.clone(), self.system.clone(), self.rattler.clone());
                let cap = self.trust_region.max_iterations;
                self.trust_region.max_iterations = cap.min(JUMP_ITERATIONS_PER_INCREMENT * span);
                let lam_to = if to_k == increments { 1.0 } else { to_k as f64 * full };
                let r = self.increment(&interp(lam_to), true);
                self.trust_region.max_iterations = cap;
                if let Ok(Some(mut r)) = r {
                    r.fraction = lam_to - lam;
                    reports.push(r);
                    lam = lam_to;
                } else {
                    // loaded, slow or failed: back, and bisect below it
                    self.state = saved.0;
                    self.loads = saved.1;
                    self.system = saved.2;
                    self.rattler = saved.3;
                    let ex = self.rattler.clone();
                    self.rebuild(Some(&ex));
                    loaded_at = to_k;
                }
                continue;
            }
            let lam_try = if lam + dlam > 1.0 - 1e-12 { 1.0 } else { lam + dlam };
            let target = interp(lam_try);
            let saved = (self.state.clone(), self.loads.clone(), self.system.clone(), self.rattler.clone());
            match self.increment(&target, false).map(|r| r.expect("not a jump")) {
                Ok(mut r) => {
                    r.fraction = lam_try - lam;
                    reports.push(r);
                    lam = lam_try;
                    dlam = (dlam * 2.0).min(full);
                }
                Err(e) => {
                    log::debug!("increment to {lam_try} of the move failed, cut {}: {e}", cuts + 1);
                    self.state = saved.0;
                    self.loads = saved.1;
                    self.system = saved.2;
                    self.rattler = saved.3;
                    let ex = self.rattler.clone();
                    self.rebuild(Some(&ex));
                    cuts += 1;
                    dlam *= 0.5;
                    if cuts > max_cuts {
                        // name the increment that failed: its number on this
                        // move, the load fraction tried and the one reached
                        return Err(match e {
                            Error::NoConvergence {
                                iterations,
                                force_residual,
                                heat_residual,
                                tolerance,
                                worst_particle,
                                ..
                            } => Error::NoConvergence {
                                step: reports.len() + 1,
                                fraction: lam_try,
                                reached: lam,
                                iterations,
                                force_residual,
                                heat_residual,
                                tolerance,
                                worst_particle,
                            },
                            other => other,
                        });
                    }
                }
            }
        }
        Ok(reports)
    }

    /// Relaxes the mechanics at the current temperatures and loads from the
    /// current state (FIRE or the trust region), the state left relaxed.
    /// `damping`: the trust region's initial lambda (relative), to resume
    /// where the last minimisation ended instead of from overdamped.
    /// `loaded`: the increment is loaded (`jammed_fire`: FIRE goes first).
    fn relax(&mut self, target: &[WallLoad], tighten: i32, damping: Option<f64>, loaded: bool) -> (FireReport, Option<TrustRegionReport>) {
        // the trust region cannot hold particles: driven beds relax with FIRE
        let relaxation = if self.driven.is_empty() {
            self.relaxation
        } else {
            Relaxation::Fire
        };
        match relaxation {
            Relaxation::Fire => {
                let opts = FireOptions {
                    force_tolerance: self.fire.force_tolerance * 1e-3f64.powi(tighten),
                    ..self.fire
                };
                let fixed = self.driven.mask(self.n_particles());
                let rep = self.fire_move(target, &opts, &fixed);
                self.rebuild(None);
                (rep, None)
            }
            Relaxation::TrustRegion => {
                // FIRE's iterations cost a gradient, the trust region's a
                // factorisation: FIRE crosses a jammed bed's rearrangements
                // for less, the trust region converges where FIRE crawls
                // (docs/performance.md, "FIRE before the trust region")
                let mut fire_iterations = 0;
                if let (true, Some(opts)) = (loaded, self.jammed_fire) {
                    fire_iterations = self.fire_then_project(target, &opts);
                }
                self.rebuild(None);
                let mut opts = self.trust_region;
                if let Some(d) = damping {
                    opts.initial_damping = d.clamp(1e-12, opts.initial_damping);
                }
                let r = self.minimise_energy(&opts);
                // one factor alive at a time (a lagged step would reuse this one)
                if opts.lagged.is_none() {
                    self.mech_lu.release_factor();
                }
                log::debug!("relax: FIRE {fire_iterations} iterations, then the trust region {r:?}");
                let fire = FireReport {
                    iterations: fire_iterations,
                    force_residual: r.force_residual,
                    max_overlap_rel: r.max_overlap_rel,
                    jammed: r.jammed,
                    converged: r.converged,
                };
                (fire, Some(r))
            }
        }
    }

    /// The first relaxation of a heated bed's jamming increment: FIRE alone,
    /// to `factor` times its tolerance. The heat that first flows through
    /// the new network moves the radii by more than its overlaps, and the
    /// sweep after it relaxes again from there. `None` where it does not
    /// apply (FIRE does not go first); the report as it ended otherwise, the
    /// state left where FIRE took it.
    fn relax_rough(&mut self, target: &[WallLoad], factor: f64) -> Option<FireReport> {
        let opts = self.jammed_fire?;
        if self.relaxation != Relaxation::TrustRegion || !self.driven.is_empty() {
            return None;
        }
        // an unjammed end hands over at the projection's overlap, as in
        // `fire_then_project`, which then finishes from there
        let rough = FireOptions {
            force_tolerance: opts.force_tolerance * factor,
            ..self.handing_over(&opts)
        };
        let free = vec![false; self.n_particles()];
        let rep = self.fire_move(target, &rough, &free);
        self.rebuild(None);
        log::debug!("rough FIRE before the first heat sweep: {rep:?}");
        self.fire_rough = Some(rep);
        Some(rep)
    }

    /// Relaxes by FIRE from the current state at the current radii, the
    /// particles with `fixed[i]` held, and commits the move.
    fn fire_move(&mut self, target: &[WallLoad], opts: &FireOptions, fixed: &[bool]) -> FireReport {
        let radii = self.radii();
        let start = self.positions();
        let mut pos = start.clone();
        let rep = fire::relax(&self.system, &mut pos, &radii, target, fixed, opts);
        log::debug!("FIRE: {rep:?}");
        self.commit_move(&start, &pos, target);
        rep
    }

    /// Steady heat at fixed contacts: the radii (and with them every overlap
    /// and conductance) frozen at the current temperatures, so the problem is
    /// linear. With the radii free to follow the temperatures at fixed
    /// positions, the expansion of a particle heated by 100 K (1.7e-3 R for
    /// SS304) opens and closes contacts whose overlaps are far smaller, and
    /// Newton cannot converge (the heated primary bed failed so).
    fn heat_at_fixed_contacts(&mut self, target: &[WallLoad], free: &[bool]) -> newton::NewtonReport {
        let n = self.n_particles();
        let mut sys = self.system.clone();
        sys.laws.expansion = crate::laws::ExpansionLaw::None;
        let dr: Vec<f64> = (0..n)
            .map(|i| self.system.radius_change(i, self.state.temperatures_k[i]).0)
            .collect();
        for (p, d) in sys.particles.iter_mut().zip(&dr) {
            p.radius_ref += d;
        }
        let mut st = self.state.clone();
        for (k, p) in sys.pairs.iter().enumerate() {
            st.geometry.pair_gap[k] += dr[p.m] + dr[p.n];
        }
        for (w, wall) in sys.walls.iter().enumerate() {
            for (c, &i) in wall.candidates.iter().enumerate() {
                st.geometry.wall_gap[w][c] += dr[i];
            }
        }
        // every displacement is fixed: a scalar system of the temperatures
        // (the blocks of D + 1 filled as the coupled system, `HeatOnly`)
        debug_assert!(free.iter().enumerate().all(|(r, &f)| !f || r % (D + 1) == D));
        self.newton_pattern();
        let mut lu = crate::linear::HeatOnly::<_, D> { inner: &mut self.heat_lu };
        let r = newton::solve(&sys, &mut st, target, free, &self.newton, &mut lu, &mut self.ws);
        self.heat_lu.release_factor();
        if r.converged {
            // the temperature steps as Newton committed them (a difference of
            // absolute temperatures would lose 6e-14 K of each)
            let g = &mut self.state.geometry;
            g.pair_dt = st.geometry.pair_dt;
            g.wall_dt = st.geometry.wall_dt;
            g.wall_temperature = st.geometry.wall_temperature;
            self.state.temperatures_k = st.temperatures_k;
        }
        r
    }

    /// Projects the overlaps of an unjammed bed away (`projection.rs`), at
    /// the current temperatures and `target` walls. Only from an unjammed
    /// state with the trust region (FIRE and driven beds relax as they
    /// did). A projection that stalls is kept as the trust region's start
    /// when its overlaps are small (`PROJECTION_HANDOFF`), else undone.
    fn project_unjammed(&mut self, target: &[WallLoad]) -> Option<ProjectionReport> {
        let opts = self.projection?;
        if self.jammed || self.relaxation != Relaxation::TrustRegion || !self.driven.is_empty() {
            return None;
        }
        Some(self.project_and_keep(target, &opts, |r| r.converged || r.max_overlap_rel <= PROJECTION_HANDOFF))
    }

    /// Runs the overlap projection from the current state at the current
    /// radii and `target` walls, and commits its move if `keep` accepts
    /// the report (else the state is left as it was).
    fn project_and_keep(
        &mut self,
        target: &[WallLoad],
        opts: &ProjectionOptions,
        keep: impl Fn(&ProjectionReport) -> bool,
    ) -> ProjectionReport {
        let radii = self.radii();
        let start = self.positions();
        let mut pos = start.clone();
        let fixed = vec![false; pos.len()];
        let rep = projection::project(&self.system, &mut pos, &radii, target, &fixed, opts);
        if keep(&rep) {
            self.commit_move(&start, &pos, target);
        }
        rep
    }

    /// `opts` stopping as unjammed at `FIRE_PROJECTION_HANDOFF` where the
    /// projection can finish an unjammed FIRE (the looser stop only there).
    fn handing_over(&self, opts: &FireOptions) -> FireOptions {
        match self.projection {
            Some(_) => FireOptions {
                overlap_tolerance: opts.overlap_tolerance.max(FIRE_PROJECTION_HANDOFF),
                ..*opts
            },
            None => *opts,
        }
    }

    /// FIRE first on a loaded increment, its iterations returned. A FIRE
    /// that ends unjammed is finished by the overlap projection
    /// (`finish_unjammed_fire`); FIRE then stops at the looser
    /// `FIRE_PROJECTION_HANDOFF`. Where the projection does not converge
    /// from there (a bed that barely fits), FIRE goes on with the harmonic
    /// law to the trust region's overlap tolerance (`harmonic_finish`),
    /// and only if that does not end unjammed, with Hertz's to `opts`' own
    /// tolerance, the trust region finishing.
    fn fire_then_project(&mut self, target: &[WallLoad], opts: &FireOptions) -> usize {
        let free = vec![false; self.n_particles()];
        let first = self.handing_over(opts);
        let rep = self.fire_move(target, &first, &free);
        let mut iterations = rep.iterations;
        let unjammed = rep.converged && !rep.jammed;
        if !unjammed || self.finish_unjammed_fire(target) {
            return iterations;
        }
        if self.projection.is_some() && self.harmonic_finish {
            let h = FireOptions {
                law: FireLaw::Harmonic,
                overlap_tolerance: self.trust_region.overlap_tolerance,
                ..*opts
            };
            let rep = self.fire_move(target, &h, &free);
            log::debug!("harmonic FIRE after an unjammed FIRE: {rep:?}");
            iterations += rep.iterations;
            self.fire_harmonic = Some(rep);
            if rep.converged && !rep.jammed {
                return iterations;
            }
        }
        if first.overlap_tolerance > opts.overlap_tolerance {
            let rep = self.fire_move(target, opts, &free);
            iterations += rep.iterations;
            if rep.converged && !rep.jammed {
                self.finish_unjammed_fire(target);
            }
        }
        iterations
    }

    /// FIRE found the bed unjammed (every overlap below its tolerance): any
    /// overlap-free arrangement is then the equilibrium, and the overlap
    /// projection reaches one from there (~1000 sweeps from 1e-6 R and
    /// from 1e-4 R alike on the bed2077 peer's 16% increment, ~60 ms),
    /// where the trust region took 111 factorised iterations to press 1e-6
    /// R to its 1e-10 R through the floppy modes. Kept, and true returned,
    /// when it converges or stalls with every overlap within what the
    /// increment counts as unjammed (`UNJAMMED_CONSISTENT` times the trust
    /// region's tolerance, 1e-6 R: `Bed::loaded`), the trust region then
    /// finishing the tail; else FIRE's state stays. A bed on the verge of
    /// jamming can fit to ~1e-8 R and no closer by the projection (seed 8
    /// of the bed2077 peer scene, 10% -> 12%: 1e-4 -> 1.3e-8 R in 2200
    /// sweeps, then 4.9e-9 R after 3000), and going back to FIRE to 1e-6 R
    /// cost 3329 iterations and the trust region 73 more from there.
    fn finish_unjammed_fire(&mut self, target: &[WallLoad]) -> bool {
        let Some(opts) = self.projection else { return false };
        let fits = UNJAMMED_CONSISTENT * self.trust_region.overlap_tolerance;
        let done = |r: &ProjectionReport| r.converged || r.max_overlap_rel <= fits;
        let rep = self.project_and_keep(target, &opts, done);
        log::debug!("projection after an unjammed FIRE: {rep:?}");
        self.fire_finish = Some(rep);
        done(&rep)
    }

    /// Commits a relaxation's move of the particles from absolute `start` to
    /// `end` positions (FIRE, the projection) as an increment of the
    /// relative geometry, on candidate pairs rebuilt at `start`.
    fn commit_move(&mut self, start: &[Vector<D>], end: &[Vector<D>], target: &[WallLoad]) {
        let du: Vec<Vector<D>> = end.iter().zip(start).map(|(a, b)| a - b).collect();
        let zeros = vec![0.0; du.len()];
        self.rebuild(None);
        self.state
            .geometry
            .commit(&self.system, crate::geometry::Increment { du: &du, dtheta: &zeros }, target);
    }

    /// Relaxes the mechanics and, on the coupled path of a jammed bed,
    /// alternates heat solves (contacts fixed) and relaxations
    /// (temperatures fixed) until the radii change by less than 1e-3 of the
    /// largest overlap: thermal expansion of a first-loaded network moves
    /// the radii by more than its overlaps, which a coupled Newton cannot
    /// bridge. The heat solves are on one temperature per particle
    /// (`HeatOnly`). An unjammed bed does no heat solve (its contacts carry no
    /// load, so by Hertz their contact radii are zero and they conduct
    /// nothing): the relaxation is the whole of its increment. A sweep whose
    /// heat moved the radii by more than `sweep_fire_change` of the largest
    /// overlap is relaxed FIRE first, a load the bed must rearrange under;
    /// on a heated bed's jamming increment the relaxation before the first
    /// sweep is a rough FIRE only (`rough_first_relaxation`), and the first
    /// sweep's relaxation is then FIRE first and full whatever the heat moved.
    /// `jump`: the relaxation only (a jump's increment ends there unless unjammed).
    /// `loaded`: the predictor's state is expected to carry load (`relax`).
    fn settle(
        &mut self,
        target: &[WallLoad],
        path: SolvePath,
        tighten: i32,
        jump: bool,
        loaded: bool,
    ) -> (FireReport, Option<TrustRegionReport>, usize) {
        let n = self.n_particles();
        let b = D + 1;
        // a heated bed's jamming increment: the heat has not flowed yet
        let first_heat = path == SolvePath::Coupled && !jump && loaded && !self.jammed;
        let rough = match self.rough_first_relaxation {
            Some(factor) if first_heat => self.relax_rough(target, factor),
            _ => None,
        };
        let (mut fire, mut tr, mut pending) = match rough {
            Some(rep) if rep.converged && rep.jammed => (rep, None, true),
            // not applicable, or FIRE ended unjammed or over its budget:
            // the full relaxation from where it is
            other => {
                let (f, t) = self.relax(target, tighten, None, loaded);
                (other.map_or(f, |r| r.followed_by(f)), t, false)
            }
        };
        let mut sweeps = 0;
        while !jump && path == SolvePath::Coupled && self.loaded(&fire) && sweeps < self.max_coupling_sweeps {
            self.rebuild(None);
            let records = assembly::contacts(&self.system, &self.state.geometry, &self.state.temperatures_k, target);
            let anchored = heat_anchored(&self.system, &records, &vec![false; n], &self.driven);
            let heat: Vec<bool> = (0..n * b)
                .map(|r| r % b == D && anchored[r / b] && !self.driven.is(r / b))
                .collect();
            if !heat.iter().any(|&h| h) {
                break;
            }
            let before = self.radii();
            let r = self.heat_at_fixed_contacts(target, &heat);
            sweeps += 1;
            log::debug!("settle sweep {sweeps}: relax {fire:?}; heat at fixed contacts {r:?}");
            if !r.converged {
                break;
            }
            let change = self.radii().iter().zip(&before).map(|(a, c)| (a - c).abs()).fold(0.0, f64::max);
            let r_min = before.iter().copied().fold(f64::INFINITY, f64::min);
            let largest_overlap = fire.max_overlap_rel * r_min;
            log::debug!(
                "settle sweep {sweeps}: the radii moved {:.3e} of the largest overlap",
                change / largest_overlap
            );
            if change <= 1e-3 * largest_overlap {
                break;
            }
            let far = change > self.sweep_fire_change * largest_overlap;
            self.fire_sweeps += usize::from(far && self.jammed_fire.is_some());
            let (f2, t2) = self.relax(target, tighten, None, far || pending);
            pending = false;
            fire = fire.followed_by(f2);
            tr = match (tr, t2) {
                (Some(a), Some(c)) => Some(a.then(&c)),
                (_, c) => c,
            };
        }
        if pending {
            let (f2, t2) = self.relax(target, tighten, None, true);
            fire = fire.followed_by(f2);
            tr = t2;
        }
        (fire, tr, sweeps)
    }

    /// Whether a relaxation left the bed load-bearing: converged jammed, or
    /// stopped unconverged (at round-off: a cooled teflon checkerboard
    /// stalled at a force residual of 3e-10) with overlaps left, which the
    /// heat sweeps and Newton then finish (or fail, and the increment is cut).
    fn loaded(&self, fire: &FireReport) -> bool {
        fire.jammed || (!fire.converged && fire.max_overlap_rel > UNJAMMED_CONSISTENT * self.trust_region.overlap_tolerance)
    }

    /// One increment to `target` (see the module comment). `jump`: a jump
    /// through the unjammed phase (`advance`), `None` when its relaxation
    /// does not end unjammed (loaded, or over its iterations).
    fn increment(&mut self, target: &[WallLoad], jump: bool) -> Result<Option<IncrementReport>> {
        let n = self.n_particles();
        let affine = self.affine_prediction(target);
        let wall_step: Vec<f64> = target
            .iter()
            .zip(&self.loads)
            .map(|(a, b)| a.displacement_m - b.displacement_m)
            .collect();
        let mut du = match (self.predictor, &self.history) {
            // only after an unjammed increment: a jammed bed's increments are
            // Newton's from the affine predictor (1-3 iterations when rigid),
            // and a cooled teflon/conductor checkerboard (eps 0.1, -200 K) then
            // stalled at a force residual of 1.3e-10
            (Predictor::Extrapolated, Some(h)) if !self.jammed => {
                let r_min = self.system.particles.iter().map(|p| p.radius_ref).fold(f64::INFINITY, f64::min);
                h.extrapolate(&affine, &wall_step, EXTRAPOLATION_CAP_REL * r_min)
            }
            _ => affine.clone(),
        };
        self.driven.predict(&self.system, &self.loads, target, &mut du);
        let start = self.state.geometry.displacement.clone();
        self.loads = target.to_vec();
        let zeros = vec![0.0; n];
        self.state
            .geometry
            .commit(&self.system, crate::geometry::Increment { du: &du, dtheta: &zeros }, target);
        let (path, uniform) = choose_path(&self.system, target);
        if let Some(t) = uniform {
            self.set_temperatures(&vec![t; n]);
        }
        self.set_temperatures(&self.driven.temperatures(&self.state.temperatures_k, target));
        let radii = self.radii();
        self.fire_finish = None;
        self.fire_harmonic = None;
        self.fire_sweeps = 0;
        self.fire_rough = None;
        // a bed whose last increment's projection stalled is on the verge
        // of jamming: this one's would stall too, and be undone
        let skip = self.verge_skips_projection && self.on_the_verge && !self.jammed && self.projection.is_some();
        let projection = if skip { None } else { self.project_unjammed(target) };
        let stalled = skip || projection.is_some_and(|p| !p.converged);
        // loaded: jammed before, or jamming now (the projection stalled)
        let loaded = self.jammed || stalled;
        let (mut fire, mut tr, mut sweeps) = self.settle(target, path, 0, jump, loaded);
        if jump && (fire.jammed || !fire.converged) {
            return Ok(None);
        }
        let mut retries = 0;
        loop {
            // rattlers from the load-bearing contacts of the relaxed state
            self.rebuild(None);
            let records = assembly::contacts(&self.system, &self.state.geometry, &self.state.temperatures_k, target);
            let (pairs_on, mut walls_on) = load_bearing(&records, n);
            // load-bearing: a pair contact, or a particle held between walls
            let jammed = self.loaded(&fire) && (!pairs_on.is_empty() || walls_on.iter().any(|&w| w >= 2));
            self.driven.add_support(&mut walls_on, D);
            let no_rattler = vec![false; n];
            let rattler = if !jammed {
                vec![true; n]
            } else if self.remove_rattlers {
                rattlers::find(n, D, &pairs_on, &walls_on)
            } else {
                vec![false; n]
            };
            // the solve system without rattlers (an unjammed bed keeps every
            // touching contact for the heat)
            if jammed {
                self.rebuild(Some(&rattler));
            }
            let b = D + 1;
            let heat_free = path != SolvePath::MechanicsOnly;
            let mech: Vec<bool> = (0..n * b)
                .map(|r| r % b < D && !rattler[r / b] && !self.driven.holds(r / b, r % b))
                .collect();
            // rattlers (jammed) and floating clusters keep their temperature
            let anchored = heat_anchored(&self.system, &records, if jammed { &rattler } else { &no_rattler }, &self.driven);
            let heat: Vec<bool> = (0..n * b)
                .map(|r| r % b == D && heat_free && anchored[r / b] && !self.driven.is(r / b))
                .collect();
            let mut report = IncrementReport {
                fire,
                jammed,
                rattlers: rattler.iter().filter(|&&r| r).count(),
                newton_iterations: 0,
                force_residual: 0.0,
                heat_residual: 0.0,
                path: Some(path),
                retries,
                trust_region: tr,
                projection,
                fire_finish: self.fire_finish,
                fire_harmonic: self.fire_harmonic,
                coupling_sweeps: sweeps,
                fire_sweeps: self.fire_sweeps,
                fire_rough: self.fire_rough,
                // an unjammed increment solves no heat: its temperatures are
                // not a steady solution (the reports skip the heat balance)
                heat_converged: jammed,
                fraction: 0.0,
            };
            let mut failure = None;
            let both: Vec<bool> = (0..n * b).map(|r| mech[r] || heat[r]).collect();
            let stages: Vec<&[bool]> = match (jammed, path) {
                (true, SolvePath::Coupled) => vec![&both],
                (true, _) => vec![&mech, &heat],
                // no load: no conduction, no heat solve (module comment)
                (false, _) => vec![],
            };
            let saved = self.state.clone();
            for free in stages {
                if !free.iter().any(|&f| f) {
                    continue;
                }
                let heat_only = free.iter().enumerate().all(|(r, &f)| !f || r % b == D);
                self.newton_pattern();
                let r = if heat_only {
                    let mut lu = crate::linear::HeatOnly::<_, D> { inner: &mut self.heat_lu };
                    let r = newton::solve(&self.system, &mut self.state, target, free, &self.newton, &mut lu, &mut self.ws);
                    self.heat_lu.release_factor();
                    r
                } else {
                    self.jac.set_free(free);
                    // where the trust region's steps are by IC-preconditioned CG, the coupled step's mechanics too
                    let ic = self.trust_region.preconditioner == trust_region::CgPreconditioner::IncompleteCholesky
                        && self.trust_region.iterative_for(D, self.n_particles() * D);
                    self.jac.set_incomplete_mechanics(ic);
                    let r = newton::solve(
                        &self.system,
                        &mut self.state,
                        target,
                        free,
                        &self.newton,
                        &mut self.jac,
                        &mut self.ws,
                    );
                    self.jac.release_factors();
                    r
                };
                report.newton_iterations += r.iterations;
                log::debug!(
                    "stage (jammed {jammed}, rattlers {}, {path:?}, retry {retries}): {r:?}",
                    report.rattlers
                );
                if free.iter().enumerate().any(|(i, &f)| f && i % b < D) {
                    report.force_residual = r.force_residual;
                }
                if free.iter().enumerate().any(|(i, &f)| f && i % b == D) {
                    report.heat_residual = r.heat_residual;
                }
                if !r.converged {
                    failure = Some((r.iterations, r.force_residual, r.heat_residual, r.worst_particle));
                    break;
                }
            }
            let Some((iterations, force_residual, heat_residual, worst_particle)) = failure else {
                if !jammed {
                    report.force_residual = 0.0;
                }
                self.rattler = rattler;
                let positions = self.positions();
                let neigh = candidate_pairs(&positions, &self.radii(), 0.4 * radii.iter().copied().fold(f64::INFINITY, f64::min));
                let mut temps = self.state.temperatures_k.clone();
                self.rattlers_without_neighbours = rattlers::assign_temperatures(&self.rattler, &neigh, &mut temps);
                self.set_temperatures(&temps);
                self.jammed = jammed;
                self.on_the_verge = stalled;
                self.history = Some(History::new(&start, &self.state.geometry.displacement, &affine, wall_step));
                return Ok(Some(report));
            };
            if retries >= 2 {
                // step, fraction and reached are filled in by `advance`
                return Err(Error::NoConvergence {
                    step: 0,
                    fraction: 0.0,
                    reached: 0.0,
                    iterations,
                    force_residual,
                    heat_residual,
                    tolerance: self.newton.tolerance,
                    worst_particle,
                });
            }
            // Newton failed: back to the relaxed state, relax further and try again
            retries += 1;
            self.state = saved;
            (fire, tr, sweeps) = self.settle(target, path, retries as i32, false, false);
        }
    }

    /// Every candidate contact of the current state.
    pub fn contacts(&self) -> Vec<ContactRecord> {
        assembly::contacts(&self.system, &self.state.geometry, &self.state.temperatures_k, &self.loads)
    }
}

fn empty_geometry<const D: usize>() -> Geometry<D> {
    Geometry {
        pair_vector: Vec::new(),
        pair_length: Vec::new(),
        pair_gap: Vec::new(),
        wall_gap: Vec::new(),
        wall_displacement: Vec::new(),
        displacement: Vec::new(),
        pair_dt: Vec::new(),
        wall_dt: Vec::new(),
        wall_temperature: Vec::new(),
    }
}

/// Which particles the heat solve may move: those joined to a held wall by
/// overlapping contacts (see `rattlers::thermally_anchored`), rattlers
/// excluded; driven particles are held, like walls.
fn heat_anchored<const D: usize>(
    sys: &ParticleSystem<D>,
    records: &[ContactRecord],
    rattler: &[bool],
    driven: &driven::Driven,
) -> Vec<bool> {
    let n = sys.n_particles();
    let mut seeds = driven.mask(n);
    let mut pairs = Vec::new();
    for r in records.iter().filter(|r| r.overlap_m > 0.0) {
        match r.kind {
            ContactKind::Pair { m, n } if !rattler[m] && !rattler[n] => pairs.push((m, n)),
            ContactKind::Wall { wall, particle } if !rattler[particle] && sys.walls[wall].thermal.h_w() > 0.0 => seeds[particle] = true,
            _ => {}
        }
    }
    rattlers::thermally_anchored(n, &pairs, &seeds)
}

/// Load-bearing (overlapping) pair contacts and the count of wall contacts per particle.
pub fn load_bearing(records: &[ContactRecord], n: usize) -> (Vec<(usize, usize)>, Vec<usize>) {
    let mut pairs = Vec::new();
    let mut walls = vec![0usize; n];
    for r in records {
        if r.force_n <= 0.0 {
            continue;
        }
        match r.kind {
            ContactKind::Pair { m, n } => pairs.push((m, n)),
            ContactKind::Wall { particle, .. } => walls[particle] += 1,
        }
    }
    (pairs, walls)
}
