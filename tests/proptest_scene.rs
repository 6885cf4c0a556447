//! Hostile scene and material files (issue 8): valid TOML files mutated at
//! random (a key deleted, a value of another type, numbers out of range,
//! NaN and infinities, huge arrays, unknown keys, garbage bytes) go through
//! everything a run does before it solves: parsing, the materials, the
//! packing and the bed at its reference state. Every failure must be an
//! error that names the key (or, for text that is not TOML, the file and the
//! line), never a panic; NaN is never accepted.

use hotpress::scene::Scene;
use hotpress::Material;
use proptest::prelude::*;
use toml::Value;

/// Valid scenes: a 2D lattice, a small 2D deposition with two inline
/// materials, a 3D lattice.
const SCENES: [&str; 3] = [
    r#"
dimension = 2
materials = ["ss304"]
remove_rattlers = false
[laws]
expansion = "linear"
t_ref_k = 293.0
[particles]
kind = "lattice"
lattice = "square"
counts = [3, 4]
radius_m = 0.004
[walls.bottom]
thermal = "temperature"
[walls.top]
thermal = "temperature"
h_w = 1e7
[[load]]
increments = 4
top = { strain = 0.01, temperature_k = 393.0 }
"#,
    r#"
dimension = 2
[[materials]]
name = "steel"
youngs_modulus_pa = 193e9
poisson_ratio = 0.29
conductivity_w_per_mk = 15.0
expansion_per_k = 17.3e-6
[[materials]]
name = "soft"
youngs_modulus_pa = 2.25e9
poisson_ratio = 0.33
conductivity_w_per_mk = 0.5
expansion_per_k = 250e-6
max_temperature_k = 600.0
[particles]
kind = "deposition"
count = 30
width_m = [0.05]
seed = 7
material_fractions = [0.5, 0.5]
sizes = { kind = "uniform", min_radius_m = 0.003, max_radius_m = 0.005 }
[walls.top]
thermal = "temperature"
h_w = 1e7
[[load]]
increments = 2
top = { displacement_m = 1e-4, temperature_k = 493.0 }
"#,
    r#"
dimension = 3
materials = ["teflon", "aluminium"]
[particles]
kind = "lattice"
lattice = "simple-cubic"
counts = [2, 2, 2]
radius_m = 0.002
[walls.left]
thermal = "insulated"
[walls.top]
thermal = "temperature"
h_w = 1e12
"#,
];

const MATERIAL: &str = r#"
name = "custom"
youngs_modulus_pa = 70e9
poisson_ratio = 0.3
conductivity_w_per_mk = 200.0
expansion_per_k = 2.3e-5
max_temperature_k = 900.0
"#;

/// Keys whose value may legitimately be +inf.
const INF_ALLOWED: [&str; 2] = ["h_w", "max_temperature_k"];

#[derive(Debug, Clone)]
enum Mutation {
    Delete,
    /// Replace by a value of another kind (string, bool, table, array, integer).
    Retype(u8),
    /// A number out of any sensible range.
    Number(f64),
    /// A huge array of numbers.
    HugeArray(usize),
    /// An extra, unknown key beside the chosen one.
    UnknownKey,
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        Just(Mutation::Delete),
        (0u8..5).prop_map(Mutation::Retype),
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(0.0),
            Just(-1.0),
            Just(1e300),
            Just(-1e300),
            Just(1e-300),
            Just(9.3e18),
            Just(-9.3e18),
            Just(0.5),
        ]
        .prop_map(Mutation::Number),
        (1000usize..100_000).prop_map(Mutation::HugeArray),
        Just(Mutation::UnknownKey),
    ]
}

/// Every (path, leaf key) of a TOML tree; array elements get their parent's key.
fn paths(v: &Value, prefix: &mut Vec<PathStep>, key: &str, out: &mut Vec<(Vec<PathStep>, String)>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                prefix.push(PathStep::Key(k.clone()));
                out.push((prefix.clone(), k.clone()));
                paths(x, prefix, k, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(PathStep::Index(i));
                out.push((prefix.clone(), key.to_string()));
                paths(x, prefix, key, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

#[derive(Debug, Clone)]
enum PathStep {
    Key(String),
    Index(usize),
}

fn get_mut<'a>(v: &'a mut Value, path: &[PathStep]) -> Option<&'a mut Value> {
    let mut cur = v;
    for p in path {
        cur = match (p, cur) {
            (PathStep::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (PathStep::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn number(x: f64) -> Value {
    // integers where the value is integral (counts, seeds), floats otherwise
    if x.is_finite() && x.fract() == 0.0 && x.abs() < 9.2e18 {
        Value::Integer(x as i64)
    } else {
        Value::Float(x)
    }
}

/// Applies `m` at `path`; returns the key the error must name.
fn mutate(doc: &mut Value, path: &[PathStep], leaf: &str, m: &Mutation) -> String {
    match m {
        Mutation::Delete => {
            let (last, parent) = path.split_last().expect("non-empty path");
            match (last, get_mut(doc, parent)) {
                (PathStep::Key(k), Some(Value::Table(t))) => {
                    t.remove(k);
                }
                (PathStep::Index(i), Some(Value::Array(a))) => {
                    a.remove(*i);
                }
                _ => {}
            }
        }
        Mutation::Retype(k) => {
            if let Some(v) = get_mut(doc, path) {
                let mut t = toml::map::Map::new();
                t.insert("x".into(), Value::Integer(1));
                let new = match k {
                    0 => Value::String("not a number".into()),
                    1 => Value::Boolean(true),
                    2 => Value::Table(t),
                    3 => Value::Array(vec![Value::String("a".into()), Value::Boolean(false)]),
                    _ => Value::Integer(-7),
                };
                *v = new;
            }
        }
        Mutation::Number(x) => {
            if let Some(v) = get_mut(doc, path) {
                *v = number(*x);
            }
        }
        Mutation::HugeArray(n) => {
            if let Some(v) = get_mut(doc, path) {
                *v = Value::Array((0..*n).map(|i| number(1.0 + (i % 7) as f64)).collect());
            }
        }
        Mutation::UnknownKey => {
            let (_, parent) = path.split_last().expect("non-empty path");
            if let Some(Value::Table(t)) = get_mut(doc, parent) {
                t.insert("no_such_key".into(), Value::Integer(3));
                return "no_such_key".into();
            }
        }
    }
    leaf.to_string()
}

/// Everything a run does before it solves. Beds of more than 2000
/// particles (a mutated count) stop after the checks that do not build them.
fn load(text: &str) -> Result<(), String> {
    let scene = Scene::from_toml(text, "mutated.toml").map_err(|e| e.to_string())?;
    scene.materials().map_err(|e| e.to_string())?;
    let big = match &scene.particles {
        hotpress::scene::ParticlesEntry::Deposition { count, .. } => *count > 2000,
        hotpress::scene::ParticlesEntry::Lattice { counts, .. } => counts.iter().product::<usize>() > 2000,
        _ => false,
    };
    if big {
        return Ok(());
    }
    match scene.dimension {
        2 => bed_and_loads::<2>(&scene),
        _ => bed_and_loads::<3>(&scene),
    }
}

/// The bed at its reference state, and the load path's targets: every
/// target is checked when the scene is read, so none that reaches the path
/// may be non-finite (or a temperature <= 0 K); valid targets are not solved
/// here (too slow).
fn bed_and_loads<const D: usize>(scene: &Scene) -> Result<(), String> {
    scene.bed::<D>().map_err(|e| e.to_string())?;
    let p = scene.packing::<D>().map_err(|e| e.to_string())?;
    for (loads, _) in scene.load_path::<D>(&p.box_size) {
        let bad = loads
            .iter()
            .any(|l| !(l.displacement_m.is_finite() && l.temperature_k.is_finite() && l.temperature_k > 0.0));
        if bad {
            return Err(format!("a non-finite load target passed the scene's checks: {loads:?}"));
        }
    }
    Ok(())
}

fn check(original: &str, text: &str, key: &str, m: &Mutation, run: impl Fn(&str) -> Result<(), String>) -> Result<(), TestCaseError> {
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(text)));
    let r = r.map_err(|_| TestCaseError::fail(format!("panic on {m:?} of `{key}`:\n{text}")))?;
    match r {
        Err(e) => {
            // (an array's element may be named in the singular: "particle 0 material")
            // (a value replaced by the table {x = 1} may be refused at its inner key x)
            let inner = matches!(m, Mutation::Retype(2)) && e.contains("x = 1");
            prop_assert!(
                e.contains(key) || e.contains(key.trim_end_matches('s')) || inner,
                "the error does not name `{key}` ({m:?}):\n{e}\n--- mutated file ---\n{text}"
            );
        }
        Ok(()) => {
            // NaN is never a valid value; +-inf only where allowed
            if let Mutation::Number(x) = m {
                let inf_ok = INF_ALLOWED.contains(&key) && *x == f64::INFINITY;
                prop_assert!(
                    x.is_finite() || inf_ok,
                    "`{key}` = {x} accepted:\n{text}\n--- original ---\n{original}"
                );
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenes_are_refused_with_the_key_named(which in 0usize..3, pick in any::<usize>(), m in mutation()) {
        let original = SCENES[which];
        let mut doc: Value = toml::from_str(original).unwrap();
        let mut all = Vec::new();
        paths(&doc, &mut Vec::new(), "", &mut all);
        let (path, leaf) = all[pick % all.len()].clone();
        let key = mutate(&mut doc, &path, &leaf, &m);
        let text = toml::to_string(&doc).unwrap();
        check(original, &text, &key, &m, load)?;
    }

    #[test]
    fn mutated_materials_are_refused_with_the_key_named(pick in any::<usize>(), m in mutation()) {
        let mut doc: Value = toml::from_str(MATERIAL).unwrap();
        let mut all = Vec::new();
        paths(&doc, &mut Vec::new(), "", &mut all);
        let (path, leaf) = all[pick % all.len()].clone();
        let key = mutate(&mut doc, &path, &leaf, &m);
        let text = toml::to_string(&doc).unwrap();
        check(MATERIAL, &text, &key, &m, |t| Material::from_toml(t).map(|_| ()).map_err(|e| e.to_string()))?;
    }

    #[test]
    fn garbage_bytes_are_a_parse_error_naming_the_file(which in 0usize..3, at in any::<usize>(), junk in proptest::collection::vec(any::<u8>(), 1..64)) {
        let original = SCENES[which].as_bytes();
        let at = at % original.len();
        let mut bytes = original[..at].to_vec();
        bytes.extend_from_slice(&junk);
        bytes.extend_from_slice(&original[at..]);
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let r = std::panic::catch_unwind(|| load(&text));
        prop_assert!(r.is_ok(), "panic on garbage at byte {at}");
        if let Ok(Err(e)) = r {
            // a parse error names the file and where; a value error names its key
            prop_assert!(e.contains("mutated.toml") || e.contains('`') || e.contains("invalid") || e.contains("unknown"), "{e}");
        }
    }
}

/// Every mutation kind (the huge array at its smallest and largest size) at
/// every key of every scene, deterministically: the properties above sample
/// this space; this covers it (about 2 000 cases, well under a second).
#[test]
fn every_mutation_of_every_key_is_refused_with_the_key_named() {
    let mut all_mutations = vec![
        Mutation::Delete,
        Mutation::UnknownKey,
        Mutation::HugeArray(1000),
        Mutation::HugeArray(100_000),
    ];
    all_mutations.extend((0..5).map(Mutation::Retype));
    for x in [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.0,
        -1.0,
        1e300,
        -1e300,
        1e-300,
        9.3e18,
        -9.3e18,
        0.5,
    ] {
        all_mutations.push(Mutation::Number(x));
    }
    let mut failures = Vec::new();
    for original in SCENES {
        let doc: Value = toml::from_str(original).unwrap();
        let mut all = Vec::new();
        paths(&doc, &mut Vec::new(), "", &mut all);
        for (path, leaf) in &all {
            for m in &all_mutations {
                let mut doc = doc.clone();
                let key = mutate(&mut doc, path, leaf, m);
                let text = toml::to_string(&doc).unwrap();
                if let Err(e) = check(original, &text, &key, m, load) {
                    failures.push(format!("{m:?} at {path:?}: {}", e.to_string().lines().next().unwrap_or_default()));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn the_unmutated_files_load() {
    for s in SCENES {
        load(s).unwrap();
    }
    Material::from_toml(MATERIAL).unwrap();
}

#[test]
fn an_unknown_key_in_a_load_step_is_named() {
    let text = SCENES[0].replace("increments = 4", "increments = 4\nno_such_key = 3");
    let e = load(&text).unwrap_err();
    assert!(e.contains("no_such_key"), "{e}");
}

#[test]
fn a_missing_field_of_an_inline_material_is_named() {
    let text = SCENES[1].replacen("conductivity_w_per_mk = 15.0\n", "", 1);
    let e = load(&text).unwrap_err();
    assert!(e.contains("conductivity_w_per_mk"), "{e}");
}

#[test]
fn a_mistyped_particles_key_is_named() {
    let text = SCENES[1].replace("material_fractions = [0.5, 0.5]", "material_fractions = \"half\"");
    let e = load(&text).unwrap_err();
    assert!(e.contains("material_fractions"), "{e}");
}

/// A wall of the other dimension (`front` in a 2D box) is a valid name for
/// the reader, so it is refused by the scene's check, which once gave no
/// line. Now both places a wall is named give the key's line and column:
/// `[walls.front]` (line 13 of SCENES[0] with the wall added before
/// `[walls.bottom]`, the key `front` at column 8 of its header) and a load
/// step's `front = {...}` (its key at column 1).
#[test]
fn a_wall_of_the_other_dimension_is_refused_at_its_line_and_column() {
    let text = SCENES[0].replace("[walls.bottom]", "[walls.front]\nthermal = \"insulated\"\n[walls.bottom]");
    assert_eq!(text.lines().nth(12), Some("[walls.front]"), "line 13 of:\n{text}");
    let e = load(&text).unwrap_err();
    assert!(
        e.contains("line 13, column 8, in `walls.front`: unknown wall `front` of a 2D box (its walls: left, right, bottom, top)"),
        "{e}"
    );

    let text = SCENES[0].replace("increments = 4\n", "increments = 4\nfront = { strain = 0.01 }\n");
    let line = 1 + text.lines().position(|l| l.starts_with("front =")).unwrap();
    let e = load(&text).unwrap_err();
    assert!(
        e.contains(&format!(
            "line {line}, column 1, in `load[0].front`: unknown wall `front` of a 2D box"
        )),
        "{e}"
    );

    // the same for a wall given by a dotted key (`front` at column 7)
    let text = SCENES[0].replace(
        "remove_rattlers = false\n",
        "remove_rattlers = false\nwalls.front.thermal = \"insulated\"\n",
    );
    let e = load(&text).unwrap_err();
    assert!(e.contains("line 5, column 7, in `walls.front`: unknown wall `front`"), "{e}");
}
