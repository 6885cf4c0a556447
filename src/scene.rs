//! Scene files (TOML): the box and its walls, materials, particles
//! (deposited, a lattice, or read from CSV), laws and the load path.
//! Unknown keys and wrong types are errors naming the key and the line
//! (the toml crate's spans); values out of range name the field and range.
//!
//! ```toml
//! dimension = 2
//! materials = ["ss304"]            # presets by name, or inline tables
//! [laws]                           # optional
//! expansion = "linear"             # linear | volumetric | none
//! [particles]
//! kind = "deposition"              # deposition | lattice | csv
//! count = 2077
//! width_m = [0.4]
//! seed = 1
//! sizes = { kind = "monodisperse", radius_m = 0.004 }
//! [walls.top]
//! thermal = "temperature"          # temperature | insulated
//! h_w = 1e7
//! [[load]]                         # each step: targets for named walls
//! increments = 8
//! top = { strain = 0.08, temperature_k = 493.0 }
//! ```

use crate::bed::{wall_names, Bed, BedSetup};
use crate::error::{Error, Result};
use crate::laws::{ConductanceModel, ExpansionLaw};
use crate::material::Material;
use crate::packing::ballistic_deposition::{deposit, DepositionSpec};
use crate::packing::lattice::{lattice, LatticeKind};
use crate::packing::{Packing, SizeDistribution};
use crate::system::{Laws, Vector, WallLoad, WallThermal};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub dimension: usize,
    pub materials: Vec<MaterialEntry>,
    #[serde(default)]
    pub laws: LawsEntry,
    pub particles: ParticlesEntry,
    #[serde(default)]
    pub walls: BTreeMap<String, WallEntry>,
    #[serde(default)]
    pub load: Vec<LoadStep>,
    /// Take rattlers out of the solve (default true).
    #[serde(default = "yes")]
    pub remove_rattlers: bool,
    /// Directory the scene was read from (for relative CSV paths).
    #[serde(skip)]
    pub base_dir: PathBuf,
}

fn yes() -> bool {
    true
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum MaterialEntry {
    Preset(String),
    Inline(Material),
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LawsEntry {
    #[serde(default)]
    pub conductance: ConductanceModel,
    #[serde(default)]
    pub expansion: ExpansionLaw,
    #[serde(default = "t_ref")]
    pub t_ref_k: f64,
}

fn t_ref() -> f64 {
    293.0
}

impl Default for LawsEntry {
    fn default() -> Self {
        LawsEntry {
            conductance: ConductanceModel::default(),
            expansion: ExpansionLaw::default(),
            t_ref_k: 293.0,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ParticlesEntry {
    Deposition {
        count: usize,
        width_m: Vec<f64>,
        sizes: SizeDistribution,
        #[serde(default)]
        material_fractions: Vec<f64>,
        seed: u64,
    },
    Lattice {
        lattice: LatticeKind,
        counts: Vec<usize>,
        radius_m: f64,
    },
    /// CSV with a header: x_m, y_m[, z_m], radius_m[, material] (material index).
    Csv { path: PathBuf, box_m: Vec<f64> },
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallEntry {
    pub thermal: ThermalKind,
    #[serde(default = "h_w")]
    pub h_w: f64,
}

fn h_w() -> f64 {
    1e7
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThermalKind {
    Temperature,
    Insulated,
}

/// Target of one wall at the end of a load step.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallTarget {
    /// Motion into the bed (m); or give `strain`, a fraction of the box extent.
    pub displacement_m: Option<f64>,
    pub strain: Option<f64>,
    pub temperature_k: Option<f64>,
}

/// Keys other than `increments` are wall names (checked in `Scene::check`;
/// serde cannot deny unknown fields through `flatten`).
#[derive(Debug, Clone, Deserialize)]
pub struct LoadStep {
    #[serde(default = "one")]
    pub increments: usize,
    #[serde(flatten)]
    pub walls: BTreeMap<String, WallTarget>,
}

fn one() -> usize {
    1
}

impl Scene {
    pub fn from_toml(text: &str, file: &str) -> Result<Scene> {
        let mut s: Scene = toml::from_str(text).map_err(|e| Error::Parse {
            file: file.to_string(),
            message: e.to_string().trim_end().replace('\n', " "),
        })?;
        s.base_dir = Path::new(file).parent().map(|p| p.to_path_buf()).unwrap_or_default();
        s.check()?;
        Ok(s)
    }

    pub fn from_file(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Parse {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        Scene::from_toml(&text, &path.display().to_string())
    }

    fn check(&self) -> Result<()> {
        if !(self.dimension == 2 || self.dimension == 3) {
            return Err(Error::invalid("dimension", self.dimension, "2 or 3"));
        }
        let names = wall_names(self.dimension);
        for k in self.walls.keys() {
            if !names.contains(k) {
                return Err(Error::Unknown {
                    what: "wall".into(),
                    name: k.clone(),
                    known: names.join(", "),
                });
            }
        }
        for (i, step) in self.load.iter().enumerate() {
            if step.increments == 0 || step.increments > 100_000 {
                return Err(Error::invalid(&format!("load[{i}].increments"), step.increments, "1 to 1e5"));
            }
            for (k, t) in &step.walls {
                if !names.contains(k) {
                    return Err(Error::Unknown {
                        what: format!("wall in load[{i}]"),
                        name: k.clone(),
                        known: names.join(", "),
                    });
                }
                if t.displacement_m.is_some() && t.strain.is_some() {
                    return Err(Error::invalid(
                        &format!("load[{i}].{k}"),
                        "displacement_m and strain",
                        "one of them",
                    ));
                }
            }
        }
        if self.materials.is_empty() {
            return Err(Error::invalid("materials", "[]", "at least one material"));
        }
        Ok(())
    }

    pub fn materials(&self) -> Result<Vec<Material>> {
        self.materials
            .iter()
            .map(|m| match m {
                MaterialEntry::Preset(name) => Material::preset(name),
                MaterialEntry::Inline(m) => {
                    m.validate()?;
                    Ok(m.clone())
                }
            })
            .collect()
    }

    pub fn packing<const D: usize>(&self) -> Result<Packing<D>> {
        if D != self.dimension {
            return Err(Error::invalid("dimension", self.dimension, &format!("{D}")));
        }
        // before the packing: a wrong count of fractions would show as a particle's material out of range
        let n_mat = self.materials.len();
        if let ParticlesEntry::Deposition { material_fractions, .. } = &self.particles {
            if !material_fractions.is_empty() && material_fractions.len() != n_mat {
                return Err(Error::invalid(
                    "particles.material_fractions",
                    material_fractions.len(),
                    &format!("one per material ({n_mat})"),
                ));
            }
        }
        let p = match &self.particles {
            ParticlesEntry::Deposition {
                count,
                width_m,
                sizes,
                material_fractions,
                seed,
            } => deposit::<D>(&DepositionSpec {
                count: *count,
                width_m: width_m.clone(),
                sizes: sizes.clone(),
                material_fractions: material_fractions.clone(),
                seed: *seed,
            })?,
            ParticlesEntry::Lattice {
                lattice: kind,
                counts,
                radius_m,
            } => {
                if counts.len() != D {
                    return Err(Error::invalid("particles.counts", format!("{counts:?}"), &format!("{D} counts")));
                }
                let mut c = [0usize; D];
                c.copy_from_slice(counts);
                lattice::<D>(*kind, c, *radius_m)?
            }
            ParticlesEntry::Csv { path, box_m } => read_csv::<D>(&self.base_dir.join(path), box_m)?,
        };
        if let Some((i, m)) = p.materials.iter().enumerate().find(|(_, &m)| m >= n_mat) {
            return Err(Error::invalid(&format!("particle {i} material"), m, &format!("0 to {}", n_mat - 1)));
        }
        p.validate()?;
        Ok(p)
    }

    /// The bed at its reference state.
    pub fn bed<const D: usize>(&self) -> Result<Bed<D>> {
        let packing = self.packing::<D>()?;
        let names = wall_names(D);
        let mut thermal = vec![WallThermal::Insulated; 2 * D];
        for (k, w) in &self.walls {
            let i = names.iter().position(|n| n == k).expect("checked");
            thermal[i] = match w.thermal {
                ThermalKind::Insulated => WallThermal::Insulated,
                ThermalKind::Temperature => {
                    if !(w.h_w > 0.0 && (w.h_w <= 1e12 || w.h_w == f64::INFINITY)) {
                        return Err(Error::invalid(&format!("walls.{k}.h_w"), w.h_w, "(0, 1e12] W/m2K or inf"));
                    }
                    WallThermal::Temperature { h_w: w.h_w }
                }
            };
        }
        let laws = Laws {
            conductance: self.laws.conductance,
            expansion: self.laws.expansion,
            t_ref_k: self.laws.t_ref_k,
        };
        let mut bed = Bed::new(BedSetup {
            packing,
            materials: self.materials()?,
            wall_names: names,
            wall_thermal: thermal,
            laws,
        })?;
        bed.remove_rattlers = self.remove_rattlers;
        Ok(bed)
    }

    /// The load path as absolute wall targets per step (walls not named keep
    /// their previous target), with the increments of each step.
    pub fn load_path<const D: usize>(&self, box_size: &Vector<D>) -> Vec<(Vec<WallLoad>, usize)> {
        let names = wall_names(D);
        let mut cur = vec![
            WallLoad {
                displacement_m: 0.0,
                temperature_k: self.laws.t_ref_k
            };
            2 * D
        ];
        let mut out = Vec::new();
        for step in &self.load {
            for (k, t) in &step.walls {
                let i = names.iter().position(|n| n == k).expect("checked");
                if let Some(d) = t.displacement_m {
                    cur[i].displacement_m = d;
                }
                if let Some(s) = t.strain {
                    cur[i].displacement_m = s * box_size[i / 2];
                }
                if let Some(tk) = t.temperature_k {
                    cur[i].temperature_k = tk;
                }
            }
            out.push((cur.clone(), step.increments));
        }
        out
    }
}

fn read_csv<const D: usize>(path: &Path, box_m: &[f64]) -> Result<Packing<D>> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| Error::Parse {
        file: file.clone(),
        message: e.to_string(),
    })?;
    if box_m.len() != D {
        return Err(Error::invalid("particles.box_m", format!("{box_m:?}"), &format!("{D} extents")));
    }
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .map(|(_, l)| l.split(',').map(|s| s.trim().to_string()).collect())
        .unwrap_or_default();
    let axes = ["x_m", "y_m", "z_m"];
    let col = |name: &str| header.iter().position(|h| h == name);
    let mut idx = Vec::new();
    for a in axes.iter().take(D) {
        idx.push(col(a).ok_or_else(|| Error::Parse {
            file: file.clone(),
            message: format!("missing column {a} (header: {})", header.join(",")),
        })?);
    }
    let r_col = col("radius_m").ok_or_else(|| Error::Parse {
        file: file.clone(),
        message: "missing column radius_m".into(),
    })?;
    let m_col = col("material");
    let mut p = Packing {
        positions: Vec::new(),
        radii: Vec::new(),
        materials: Vec::new(),
        box_size: Vector::<D>::from_column_slice(box_m),
    };
    for (ln, line) in lines {
        let f: Vec<&str> = line.split(',').map(|s| s.trim()).collect();
        let num = |c: usize| -> Result<f64> {
            f.get(c).and_then(|s| s.parse::<f64>().ok()).ok_or_else(|| Error::Parse {
                file: file.clone(),
                message: format!("line {}: column {} is not a number", ln + 1, header[c]),
            })
        };
        let mut x = Vector::<D>::zeros();
        for (c, &k) in idx.iter().enumerate() {
            x[c] = num(k)?;
        }
        p.positions.push(x);
        p.radii.push(num(r_col)?);
        p.materials.push(match m_col {
            Some(c) => num(c)? as usize,
            None => 0,
        });
    }
    Ok(p)
}
