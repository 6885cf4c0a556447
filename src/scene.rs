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
use serde::de::{self, Deserializer, MapAccess, Visitor};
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
    #[serde(default, deserialize_with = "walls")]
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

/// A preset by name, or a material table. Read without serde's `untagged`
/// (which buffers the table and loses the field's name and line): a string
/// is a preset, a table is a [`Material`] read in place and validated.
#[derive(Debug, Clone)]
pub enum MaterialEntry {
    Preset(String),
    Inline(Material),
}

impl<'de> Deserialize<'de> for MaterialEntry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = MaterialEntry;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a preset name ({}) or a material table", crate::material::PRESETS.join(", "))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<MaterialEntry, E> {
                Ok(MaterialEntry::Preset(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> std::result::Result<MaterialEntry, A::Error> {
                let m = Material::deserialize(de::value::MapAccessDeserializer::new(map))?;
                m.validate().map_err(de::Error::custom)?;
                Ok(MaterialEntry::Inline(m))
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LawsEntry {
    #[serde(default)]
    pub conductance: ConductanceModel,
    #[serde(default)]
    pub expansion: ExpansionLaw,
    #[serde(default = "t_ref", deserialize_with = "temperature")]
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

/// How the particles are made, chosen by `kind`. Read through [`RawParticles`]
/// (every key of every kind, then the kind's own checked), not serde's
/// internally tagged enums, which buffer the table and lose the key's line.
#[derive(Debug, Clone)]
pub enum ParticlesEntry {
    Deposition {
        count: usize,
        width_m: Vec<f64>,
        sizes: SizeDistribution,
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

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum ParticlesKind {
    Deposition,
    Lattice,
    Csv,
}

/// The `[particles]` table with the keys of every kind.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParticles {
    kind: ParticlesKind,
    count: Option<usize>,
    width_m: Option<Vec<f64>>,
    #[serde(default, deserialize_with = "sizes")]
    sizes: Option<SizeDistribution>,
    material_fractions: Option<Vec<f64>>,
    seed: Option<u64>,
    lattice: Option<LatticeKind>,
    counts: Option<Vec<usize>>,
    radius_m: Option<f64>,
    path: Option<PathBuf>,
    box_m: Option<Vec<f64>>,
}

/// The value of key `key` of a table of kind `kind`, which that kind requires
/// (toml adds the table's path and line to the error).
fn required<T, E: de::Error>(kind: &str, key: &'static str, v: Option<T>) -> std::result::Result<T, E> {
    v.ok_or_else(|| E::custom(format!("missing key `{key}` (kind = \"{kind}\" needs it)")))
}

/// Refuses the keys (given as (name, present)) that kind `kind` does not take.
fn foreign<E: de::Error>(kind: &str, own: &[&str], present: &[(&str, bool)]) -> std::result::Result<(), E> {
    match present.iter().find(|(k, p)| *p && !own.contains(k)) {
        Some((k, _)) => Err(E::custom(format!(
            "key `{k}` does not belong to kind = \"{kind}\" (its keys: kind, {})",
            own.join(", ")
        ))),
        None => Ok(()),
    }
}

impl<'de> Deserialize<'de> for ParticlesEntry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let r = RawParticles::deserialize(d)?;
        let present = [
            ("count", r.count.is_some()),
            ("width_m", r.width_m.is_some()),
            ("sizes", r.sizes.is_some()),
            ("material_fractions", r.material_fractions.is_some()),
            ("seed", r.seed.is_some()),
            ("lattice", r.lattice.is_some()),
            ("counts", r.counts.is_some()),
            ("radius_m", r.radius_m.is_some()),
            ("path", r.path.is_some()),
            ("box_m", r.box_m.is_some()),
        ];
        Ok(match r.kind {
            ParticlesKind::Deposition => {
                let k = "deposition";
                foreign(k, &["count", "width_m", "sizes", "material_fractions", "seed"], &present)?;
                let width_m: Vec<f64> = required(k, "width_m", r.width_m)?;
                let sizes = required(k, "sizes", r.sizes)?;
                let (largest, r_max) = largest_radius(&sizes);
                if let Some(w) = width_m.iter().find(|w| !(w.is_finite() && **w >= 2.0 * r_max)) {
                    return Err(de::Error::custom(format!(
                        "invalid particles.width_m: {w} m (allowed: finite, at least one particle diameter, 2 sizes.{largest} = {:e} m)",
                        2.0 * r_max
                    )));
                }
                let material_fractions = r.material_fractions.unwrap_or_default();
                let ok = |f: &f64| f.is_finite() && *f >= 0.0;
                if !material_fractions.iter().all(ok) || (!material_fractions.is_empty() && material_fractions.iter().sum::<f64>() <= 0.0) {
                    return Err(de::Error::custom(format!(
                        "invalid particles.material_fractions: {material_fractions:?} (allowed: finite, >= 0, not all zero)"
                    )));
                }
                ParticlesEntry::Deposition {
                    count: required(k, "count", r.count)?,
                    width_m,
                    sizes,
                    material_fractions,
                    seed: required(k, "seed", r.seed)?,
                }
            }
            ParticlesKind::Lattice => {
                let k = "lattice";
                foreign(k, &["lattice", "counts", "radius_m"], &present)?;
                ParticlesEntry::Lattice {
                    lattice: required(k, "lattice", r.lattice)?,
                    counts: required(k, "counts", r.counts)?,
                    radius_m: required(k, "radius_m", r.radius_m)?,
                }
            }
            ParticlesKind::Csv => {
                let k = "csv";
                foreign(k, &["path", "box_m"], &present)?;
                ParticlesEntry::Csv {
                    path: required(k, "path", r.path)?,
                    box_m: required(k, "box_m", r.box_m)?,
                }
            }
        })
    }
}

/// The key of `s` that sets its largest radius, and that radius.
fn largest_radius(s: &SizeDistribution) -> (&'static str, f64) {
    match s {
        SizeDistribution::Monodisperse { radius_m } => ("radius_m", *radius_m),
        SizeDistribution::Bidisperse {
            small_radius_m,
            large_radius_m,
            ..
        } if small_radius_m > large_radius_m => ("small_radius_m", *small_radius_m),
        SizeDistribution::Bidisperse { large_radius_m, .. } => ("large_radius_m", *large_radius_m),
        SizeDistribution::Discrete { radii_m, .. } => ("radii_m", radii_m.iter().copied().fold(0.0, f64::max)),
        SizeDistribution::Uniform { max_radius_m, .. } => ("max_radius_m", *max_radius_m),
    }
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum SizesKind {
    Monodisperse,
    Bidisperse,
    Discrete,
    Uniform,
}

/// The `sizes` table with the keys of every kind (see [`RawParticles`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSizes {
    kind: SizesKind,
    radius_m: Option<f64>,
    small_radius_m: Option<f64>,
    small_count: Option<usize>,
    large_radius_m: Option<f64>,
    radii_m: Option<Vec<f64>>,
    weights: Option<Vec<f64>>,
    min_radius_m: Option<f64>,
    max_radius_m: Option<f64>,
}

fn sizes<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Option<SizeDistribution>, D::Error> {
    let r = RawSizes::deserialize(d)?;
    let present = [
        ("radius_m", r.radius_m.is_some()),
        ("small_radius_m", r.small_radius_m.is_some()),
        ("small_count", r.small_count.is_some()),
        ("large_radius_m", r.large_radius_m.is_some()),
        ("radii_m", r.radii_m.is_some()),
        ("weights", r.weights.is_some()),
        ("min_radius_m", r.min_radius_m.is_some()),
        ("max_radius_m", r.max_radius_m.is_some()),
    ];
    let s = match r.kind {
        SizesKind::Monodisperse => {
            let k = "monodisperse";
            foreign(k, &["radius_m"], &present)?;
            SizeDistribution::Monodisperse {
                radius_m: required(k, "radius_m", r.radius_m)?,
            }
        }
        SizesKind::Bidisperse => {
            let k = "bidisperse";
            foreign(k, &["small_radius_m", "small_count", "large_radius_m"], &present)?;
            SizeDistribution::Bidisperse {
                small_radius_m: required(k, "small_radius_m", r.small_radius_m)?,
                small_count: required(k, "small_count", r.small_count)?,
                large_radius_m: required(k, "large_radius_m", r.large_radius_m)?,
            }
        }
        SizesKind::Discrete => {
            let k = "discrete";
            foreign(k, &["radii_m", "weights"], &present)?;
            SizeDistribution::Discrete {
                radii_m: required(k, "radii_m", r.radii_m)?,
                weights: required(k, "weights", r.weights)?,
            }
        }
        SizesKind::Uniform => {
            let k = "uniform";
            foreign(k, &["min_radius_m", "max_radius_m"], &present)?;
            SizeDistribution::Uniform {
                min_radius_m: required(k, "min_radius_m", r.min_radius_m)?,
                max_radius_m: required(k, "max_radius_m", r.max_radius_m)?,
            }
        }
    };
    s.validate().map_err(de::Error::custom)?;
    Ok(Some(s))
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallEntry {
    pub thermal: ThermalKind,
    #[serde(default = "h_w", deserialize_with = "conductance")]
    pub h_w: f64,
}

fn h_w() -> f64 {
    1e7
}

/// Largest finite wall conductance (W/m2K); +inf means a perfect wall.
const H_W_MAX: f64 = 1e12;

fn conductance<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    let h = f64::deserialize(d)?;
    if h > 0.0 && (h <= H_W_MAX || h == f64::INFINITY) {
        Ok(h)
    } else {
        Err(de::Error::custom(format!(
            "invalid h_w: {h} (allowed: (0, {H_W_MAX:e}] W/m2K or inf)"
        )))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThermalKind {
    Temperature,
    Insulated,
}

/// The `[walls]` table, its names checked as they are read (so an unknown
/// one is refused at its line; the dimension's own names in `Scene::check`).
fn walls<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<BTreeMap<String, WallEntry>, D::Error> {
    struct V;
    impl<'de> Visitor<'de> for V {
        type Value = BTreeMap<String, WallEntry>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a table of walls")
        }
        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some(k) = map.next_key_seed(WallName(&[]))? {
                out.insert(k, map.next_value()?);
            }
            Ok(out)
        }
    }
    d.deserialize_map(V)
}

/// A key that must be a wall name (of a 2D or 3D box) or one of `others`.
struct WallName(&'static [&'static str]);

impl<'de> de::DeserializeSeed<'de> for WallName {
    type Value = String;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> std::result::Result<String, D::Error> {
        let k = String::deserialize(d)?;
        if ALL_WALLS.contains(&k.as_str()) || self.0.contains(&k.as_str()) {
            Ok(k)
        } else {
            let known: Vec<&str> = self.0.iter().chain(ALL_WALLS.iter()).copied().collect();
            Err(de::Error::custom(format!("unknown key `{k}`, expected {}", known.join(", "))))
        }
    }
}

/// Target of one wall at the end of a load step. Each value is checked as it
/// is read (finite; a temperature > 0 K), so a bad target is refused with its
/// key and line before anything is solved.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallTarget {
    /// Motion into the bed (m); or give `strain`, a fraction of the box extent.
    #[serde(default, deserialize_with = "finite_displacement")]
    pub displacement_m: Option<f64>,
    #[serde(default, deserialize_with = "finite_strain")]
    pub strain: Option<f64>,
    #[serde(default, deserialize_with = "some_temperature")]
    pub temperature_k: Option<f64>,
}

fn finite<'de, D: Deserializer<'de>>(d: D, key: &str, unit: &str) -> std::result::Result<f64, D::Error> {
    let x = f64::deserialize(d)?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(de::Error::custom(format!("invalid {key}: {x} (allowed: finite{unit})")))
    }
}

fn finite_displacement<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Option<f64>, D::Error> {
    finite(d, "displacement_m", " m").map(Some)
}

fn finite_strain<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Option<f64>, D::Error> {
    let s = finite(d, "strain", "")?;
    // one wall at strain 1 reaches the opposite wall's reference position
    if s < 1.0 {
        Ok(Some(s))
    } else {
        Err(de::Error::custom(format!("invalid strain: {s} (allowed: finite, < 1)")))
    }
}

fn temperature<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    let t = f64::deserialize(d)?;
    if t.is_finite() && t > 0.0 {
        Ok(t)
    } else {
        Err(de::Error::custom(format!("invalid temperature: {t} (allowed: finite, > 0 K)")))
    }
}

fn some_temperature<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Option<f64>, D::Error> {
    temperature(d).map(Some)
}

/// One step of the load path: `increments` and targets for named walls.
/// Read by hand rather than through `serde(flatten)` (which buffers the table
/// and loses every key's line): a key is `increments` or a wall name of some
/// dimension, refused at its own line otherwise; the dimension's own names are
/// checked in `Scene::check`, with the line kept here.
#[derive(Debug, Clone)]
pub struct LoadStep {
    pub increments: usize,
    pub walls: BTreeMap<String, WallTarget>,
    /// Where each wall's key is in the scene file, for the errors of checks
    /// that need the whole path (its byte offset until `Scene::from_toml`
    /// sets the line and column).
    key_at: BTreeMap<String, Position>,
}

/// A place in the scene file: a byte offset, then its 1-based line and
/// column (in characters, as toml counts them).
#[derive(Debug, Clone, Copy, Default)]
struct Position {
    offset: usize,
    line: usize,
    column: usize,
}

impl Position {
    fn at(offset: usize) -> Position {
        Position {
            offset,
            ..Default::default()
        }
    }

    /// Sets the line and column of `offset` in `text`.
    fn locate(&mut self, text: &str) {
        let before = &text.as_bytes()[..self.offset.min(text.len())];
        self.line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = before.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        self.column = String::from_utf8_lossy(&before[line_start..]).chars().count() + 1;
    }
}

impl std::fmt::Display for Position {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

/// Every wall name of 2D and 3D boxes.
const ALL_WALLS: [&str; 6] = ["left", "right", "front", "back", "bottom", "top"];

impl<'de> Deserialize<'de> for LoadStep {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        /// A key of a load step, with its offset: checked as it is read, so an error carries its line.
        struct Key;
        impl<'de> de::DeserializeSeed<'de> for Key {
            type Value = toml::Spanned<String>;
            fn deserialize<D: Deserializer<'de>>(self, d: D) -> std::result::Result<Self::Value, D::Error> {
                let k = toml::Spanned::<String>::deserialize(d)?;
                de::DeserializeSeed::deserialize(WallName(&["increments"]), de::value::StrDeserializer::<D::Error>::new(k.get_ref()))?;
                Ok(k)
            }
        }
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = LoadStep;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a load step: `increments` and tables of wall targets")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<LoadStep, A::Error> {
                let mut step = LoadStep {
                    increments: 1,
                    walls: BTreeMap::new(),
                    key_at: BTreeMap::new(),
                };
                while let Some(k) = map.next_key_seed(Key)? {
                    let at = k.span().start;
                    let k = k.into_inner();
                    if k == "increments" {
                        step.increments = map.next_value::<Increments>()?.0;
                    } else {
                        let t = map.next_value::<Target>()?.0;
                        step.key_at.insert(k.clone(), Position::at(at));
                        step.walls.insert(k, t);
                    }
                }
                Ok(step)
            }
        }
        d.deserialize_map(V)
    }
}

/// Increments one load step may ask for.
const MAX_INCREMENTS: usize = 100_000;

/// `increments`, checked as it is read (so the error points at its value).
struct Increments(usize);

impl<'de> Deserialize<'de> for Increments {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let n = usize::deserialize(d)?;
        if n == 0 || n > MAX_INCREMENTS {
            return Err(de::Error::custom(format!(
                "invalid increments: {n} (allowed: 1 to {MAX_INCREMENTS})"
            )));
        }
        Ok(Increments(n))
    }
}

/// A wall's target, checked as it is read.
struct Target(WallTarget);

impl<'de> Deserialize<'de> for Target {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let t = WallTarget::deserialize(d)?;
        if t.displacement_m.is_some() && t.strain.is_some() {
            return Err(de::Error::custom("both displacement_m and strain given (allowed: one of them)"));
        }
        Ok(Target(t))
    }
}

impl Scene {
    pub fn from_toml(text: &str, file: &str) -> Result<Scene> {
        let mut s: Scene = toml::from_str(text).map_err(|e| parse_error(&e, file))?;
        for step in &mut s.load {
            for at in step.key_at.values_mut() {
                at.locate(text);
            }
        }
        s.base_dir = Path::new(file).parent().map(|p| p.to_path_buf()).unwrap_or_default();
        s.check(file, text)?;
        Ok(s)
    }

    pub fn from_file(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Parse {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        Scene::from_toml(&text, &path.display().to_string())
    }

    /// What needs more than one key: the dimension's wall names, and the load
    /// path as a whole (strains of opposite walls that would make them meet).
    fn check(&self, file: &str, text: &str) -> Result<()> {
        if !(self.dimension == 2 || self.dimension == 3) {
            return Err(Error::invalid("dimension", self.dimension, "2 or 3"));
        }
        let names = wall_names(self.dimension);
        let unknown = |k: &str, path: &str, at: Option<Position>| Error::Parse {
            file: file.to_string(),
            message: format!(
                "{}in `{path}`: unknown wall `{k}` of a {}D box (its walls: {})",
                at.map(|p| format!("{p}, ")).unwrap_or_default(),
                self.dimension,
                names.join(", ")
            ),
        };
        for k in self.walls.keys() {
            if !names.contains(k) {
                return Err(unknown(k, &format!("walls.{k}"), wall_key_position(text, k)));
            }
        }
        let at = |step: &LoadStep, k: &str, message: String| Error::Parse {
            file: file.to_string(),
            message: format!("{}: {message}", step.key_at.get(k).copied().unwrap_or_default()),
        };
        // the strain of each wall where the path last set it by strain (None: by displacement)
        let mut strain: Vec<Option<f64>> = vec![Some(0.0); names.len()];
        for (i, step) in self.load.iter().enumerate() {
            for (k, t) in &step.walls {
                let Some(w) = names.iter().position(|n| n == k) else {
                    return Err(unknown(k, &format!("load[{i}].{k}"), step.key_at.get(k).copied()));
                };
                if t.displacement_m.is_some() {
                    strain[w] = None;
                }
                if let Some(e) = t.strain {
                    strain[w] = Some(e);
                }
            }
            for (k, _) in step.walls.iter() {
                let w = names.iter().position(|n| n == k).expect("checked above");
                let other = w ^ 1;
                if let (Some(a), Some(b)) = (strain[w], strain[other]) {
                    if a + b >= 1.0 {
                        return Err(at(
                            step,
                            k,
                            format!(
                                "invalid load[{i}].{k}.strain: walls {k} and {} would meet or cross (strains {a} + {b} >= 1; allowed: a sum < 1)",
                                names[other]
                            ),
                        ));
                    }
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
        self.check_box::<D>(&packing.box_size)?;
        let names = wall_names(D);
        let mut thermal = vec![WallThermal::Insulated; 2 * D];
        for (k, w) in &self.walls {
            let i = names.iter().position(|n| n == k).expect("checked");
            thermal[i] = match w.thermal {
                ThermalKind::Insulated => WallThermal::Insulated,
                ThermalKind::Temperature => {
                    if !(w.h_w > 0.0 && (w.h_w <= H_W_MAX || w.h_w == f64::INFINITY)) {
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

    /// Refuses a load path whose walls would meet or cross (targets by
    /// displacement need the box, so this is checked with the packing).
    fn check_box<const D: usize>(&self, box_size: &Vector<D>) -> Result<()> {
        let names = wall_names(D);
        for (i, (loads, _)) in self.load_path::<D>(box_size).iter().enumerate() {
            for c in 0..D {
                let (lo, hi) = (2 * c, 2 * c + 1);
                let extent = box_size[c] - loads[lo].displacement_m - loads[hi].displacement_m;
                if extent.is_nan() || extent <= 0.0 {
                    // the key of this step that moved one of the two walls
                    let step = &self.load[i];
                    let (wall, key, line) = [lo, hi]
                        .iter()
                        .find_map(|&w| {
                            let t = step.walls.get(&names[w])?;
                            let key = if t.displacement_m.is_some() { "displacement_m" } else { "strain" };
                            Some((names[w].as_str(), key, step.key_at.get(&names[w]).copied().unwrap_or_default()))
                        })
                        .unwrap_or((names[hi].as_str(), "displacement_m", Position::default()));
                    return Err(Error::invalid(
                        &format!("load[{i}].{wall}.{key} ({line})"),
                        format!(
                            "walls {} and {} moved {:e} m + {:e} m into a box {:e} m wide",
                            names[lo], names[hi], loads[lo].displacement_m, loads[hi].displacement_m, box_size[c]
                        ),
                        "moves that leave a box extent > 0",
                    ));
                }
            }
        }
        Ok(())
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

/// A TOML or value error with its line, column and key path (toml keeps the
/// path but prints it only without the snippet), and the offending line.
fn parse_error(e: &toml::de::Error, file: &str) -> Error {
    let mut bare = e.clone();
    bare.set_input(None);
    let bare = bare.to_string();
    let key = bare.lines().find_map(|l| l.strip_prefix("in `").and_then(|k| k.strip_suffix('`')));
    let full = e.to_string();
    let mut lines = full.lines();
    let head = lines.next().unwrap_or_default();
    let message = match (head.strip_prefix("TOML parse error at "), key) {
        (Some(at), Some(k)) => format!("{at}, in `{k}`: {} | {}", e.message().trim_end(), snippet(&full)),
        (Some(at), None) => format!("{at}: {} | {}", e.message().trim_end(), snippet(&full)),
        _ => full.trim_end().replace('\n', " "),
    };
    Error::Parse {
        file: file.to_string(),
        message,
    }
}

/// The source line toml quotes under its "TOML parse error" heading.
fn snippet(full: &str) -> String {
    full.lines()
        .find_map(|l| {
            let (n, rest) = l.split_once(" | ")?;
            n.trim().parse::<usize>().ok().map(|_| rest.trim().to_string())
        })
        .unwrap_or_default()
}

/// Where the key `wall` of `[walls]` is in `text`: the `[walls]` map keeps
/// no positions (`Scene::walls` is a plain map, built by hand elsewhere too),
/// so the file is read again for its keys, only for this error.
fn wall_key_position(text: &str, wall: &str) -> Option<Position> {
    struct Keys(Vec<toml::Spanned<String>>);
    impl<'de> Deserialize<'de> for Keys {
        fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
            struct V;
            impl<'de> Visitor<'de> for V {
                type Value = Keys;
                fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                    f.write_str("a table of walls")
                }
                fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<Keys, A::Error> {
                    let mut keys = Vec::new();
                    while let Some(k) = map.next_key::<toml::Spanned<String>>()? {
                        map.next_value::<de::IgnoredAny>()?;
                        keys.push(k);
                    }
                    Ok(Keys(keys))
                }
            }
            d.deserialize_map(V)
        }
    }
    #[derive(Deserialize)]
    struct WallsOnly {
        walls: Keys,
    }
    let keys = toml::from_str::<WallsOnly>(text).ok()?.walls.0;
    let k = keys.into_iter().find(|k| k.get_ref() == wall)?;
    let mut at = Position::at(k.span().start);
    at.locate(text);
    Some(at)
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
