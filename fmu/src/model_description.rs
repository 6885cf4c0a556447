//! modelDescription.xml for FMI 2.0 and 3.0, written from the model's
//! variable table (the same one the glue serves values from), with the
//! schemas' element order. The GUID (FMI 2) / instantiation token (FMI 3) is
//! a hash of what the document is written from (the table, the model's
//! header, the FMI version, this writer's revision and the crate version),
//! so any change of the interface changes it and an old binary refuses a
//! new description (and the reverse). It is made from the table, not from
//! the text, because every instantiation checks it: writing the document
//! to hash it was ~0.2 ms per library, a sixth of `hotpress couple`'s
//! coupled run (docs/multiscale.md, "Where the time goes").

use crate::logging::CATEGORIES;
use crate::model::ModelInfo;
use crate::state_bytes::fnv1a;
use crate::variables::{Causality, Start, VarType, Variability, Variable};
use std::fmt::Write;

const PLACEHOLDER: &str = "@TOKEN@";

/// Base units (kg, m, s, K exponents) of the units the tables use.
fn base_units(unit: &str) -> &'static [(&'static str, i32)] {
    match unit {
        "s" => &[("s", 1)],
        "m" => &[("m", 1)],
        "K" => &[("K", 1)],
        "N" => &[("kg", 1), ("m", 1), ("s", -2)],
        "W" => &[("kg", 1), ("m", 2), ("s", -3)],
        "Pa" => &[("kg", 1), ("m", -1), ("s", -2)],
        "W/(m2.K)" => &[("kg", 1), ("s", -3), ("K", -1)],
        "W/(m.K)" => &[("kg", 1), ("m", 1), ("s", -3), ("K", -1)],
        "1/K" => &[("K", -1)],
        _ => &[],
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The variables of one FMI version, in document order.
pub fn variables(info: &ModelInfo, fmi: u32) -> Vec<&'static Variable> {
    info.variables.iter().filter(|v| v.in_version(fmi)).collect()
}

fn causality(v: &Variable, fmi: u32) -> &'static str {
    match v.causality {
        Causality::Structural if fmi == 3 => "structuralParameter",
        Causality::Structural | Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

fn variability(v: &Variable) -> &'static str {
    match v.variability {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn initial(v: &Variable) -> Option<&'static str> {
    match v.causality {
        Causality::Structural | Causality::Parameter => Some("exact"),
        Causality::Output | Causality::Local => Some("calculated"),
        Causality::Input | Causality::Independent => None,
    }
}

fn num(x: f64, ty: VarType) -> String {
    match ty {
        VarType::Integer | VarType::Count => format!("{}", x as i64),
        _ => format!("{x}"),
    }
}

fn start_attr(v: &Variable) -> Option<String> {
    match &v.start {
        Start::None => None,
        Start::Real(x) => Some(format!("{x}")),
        Start::Int(x) => Some(format!("{x}")),
        Start::Bool(b) => Some(b.to_string()),
        Start::Str(s) => Some(esc(s)),
    }
}

fn common_attrs(out: &mut String, v: &Variable, fmi: u32) {
    let _ = write!(out, " name=\"{}\" valueReference=\"{}\"", esc(v.name), v.vr);
    if !v.description.is_empty() {
        let _ = write!(out, " description=\"{}\"", esc(v.description));
    }
    let _ = write!(out, " causality=\"{}\" variability=\"{}\"", causality(v, fmi), variability(v));
    if let Some(i) = initial(v) {
        let _ = write!(out, " initial=\"{i}\"");
    }
}

fn type_attrs(out: &mut String, v: &Variable, with_start: bool) {
    if let Some(u) = v.unit {
        let _ = write!(out, " unit=\"{}\"", esc(u));
    }
    if let Some(m) = v.min {
        let _ = write!(out, " min=\"{}\"", num(m, v.ty));
    }
    if let Some(m) = v.max {
        let _ = write!(out, " max=\"{}\"", num(m, v.ty));
    }
    if with_start {
        if let Some(s) = start_attr(v) {
            let _ = write!(out, " start=\"{s}\"");
        }
    }
}

fn header(out: &mut String, info: &ModelInfo, fmi: u32, vars: &[&Variable]) {
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let id = if fmi == 2 { "guid" } else { "instantiationToken" };
    let version = if fmi == 2 { "2.0" } else { "3.0" };
    let _ = writeln!(
        out,
        "<fmiModelDescription fmiVersion=\"{version}\" modelName=\"{}\" {id}=\"{PLACEHOLDER}\" description=\"{}\" \
         generationTool=\"hotpress-fmu {}\" variableNamingConvention=\"structured\"{}>",
        info.name,
        esc(info.description),
        env!("CARGO_PKG_VERSION"),
        if fmi == 2 { " numberOfEventIndicators=\"0\"" } else { "" }
    );
    if fmi == 2 {
        let _ = writeln!(
            out,
            "  <CoSimulation modelIdentifier=\"{}\" canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
             maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" \
             canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
             providesDirectionalDerivative=\"true\"/>",
            info.name
        );
    } else {
        let _ = writeln!(
            out,
            "  <CoSimulation modelIdentifier=\"{}\" canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" \
             canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"true\" providesAdjointDerivatives=\"false\" \
             canHandleVariableCommunicationStepSize=\"true\" hasEventMode=\"false\" maxOutputDerivativeOrder=\"0\"/>",
            info.name
        );
    }
    let mut units: Vec<&str> = vars.iter().filter_map(|v| v.unit).collect();
    units.sort();
    units.dedup();
    if !units.is_empty() {
        out.push_str("  <UnitDefinitions>\n");
        for u in units {
            let _ = write!(out, "    <Unit name=\"{}\"><BaseUnit", esc(u));
            for (b, e) in base_units(u) {
                let _ = write!(out, " {b}=\"{e}\"");
            }
            out.push_str("/></Unit>\n");
        }
        out.push_str("  </UnitDefinitions>\n");
    }
    out.push_str("  <LogCategories>\n");
    for (n, d) in CATEGORIES {
        let _ = writeln!(out, "    <Category name=\"{n}\" description=\"{}\"/>", esc(d));
    }
    out.push_str("  </LogCategories>\n");
    let (t0, t1, h) = info.default_experiment;
    let _ = writeln!(out, "  <DefaultExperiment startTime=\"{t0}\" stopTime=\"{t1}\" stepSize=\"{h}\"/>");
}

fn fmi2(info: &ModelInfo) -> String {
    let vars = variables(info, 2);
    let mut out = String::new();
    header(&mut out, info, 2, &vars);
    out.push_str("  <ModelVariables>\n");
    for (i, v) in vars.iter().enumerate() {
        let _ = writeln!(out, "    <!-- index {} -->", i + 1);
        out.push_str("    <ScalarVariable");
        common_attrs(&mut out, v, 2);
        out.push_str(">\n      <");
        out.push_str(match v.ty {
            VarType::Real => "Real",
            VarType::Integer | VarType::Count => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        });
        type_attrs(&mut out, v, true);
        out.push_str("/>\n    </ScalarVariable>\n");
    }
    out.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let index = |vr: u32| vars.iter().position(|v| v.vr == vr).map(|i| i + 1);
    let outputs: Vec<(usize, &Variable)> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| (i + 1, *v))
        .collect();
    if !outputs.is_empty() {
        out.push_str("    <Outputs>\n");
        for (i, v) in &outputs {
            let deps: Vec<String> = v.depends_on.iter().filter_map(|d| index(*d)).map(|d| d.to_string()).collect();
            let kinds = vec!["dependent"; deps.len()];
            let _ = writeln!(
                out,
                "      <Unknown index=\"{i}\" dependencies=\"{}\" dependenciesKind=\"{}\"/>",
                deps.join(" "),
                kinds.join(" ")
            );
        }
        out.push_str("    </Outputs>\n    <InitialUnknowns>\n");
        for (i, _) in &outputs {
            let _ = writeln!(out, "      <Unknown index=\"{i}\"/>");
        }
        out.push_str("    </InitialUnknowns>\n");
    }
    out.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

fn fmi3(info: &ModelInfo) -> String {
    let vars = variables(info, 3);
    let mut out = String::new();
    header(&mut out, info, 3, &vars);
    out.push_str("  <ModelVariables>\n");
    for v in &vars {
        let tag = match v.ty {
            VarType::Real => "Float64",
            VarType::Integer => "Int32",
            VarType::Count => "UInt64",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        };
        let _ = write!(out, "    <{tag}");
        common_attrs(&mut out, v, 3);
        // FMI 3 strings carry their start as a child element
        type_attrs(&mut out, v, v.ty != VarType::String);
        match (v.ty, v.dimension, start_attr(v)) {
            (VarType::String, _, Some(s)) => {
                let _ = writeln!(out, ">\n      <Start value=\"{s}\"/>\n    </{tag}>");
            }
            (_, Some(d), _) => {
                let _ = writeln!(out, ">\n      <Dimension valueReference=\"{d}\"/>\n    </{tag}>");
            }
            _ => out.push_str("/>\n"),
        }
    }
    out.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let outputs: Vec<&Variable> = vars.iter().filter(|v| v.causality == Causality::Output).copied().collect();
    for v in &outputs {
        let deps: Vec<String> = v.depends_on.iter().map(|d| d.to_string()).collect();
        let kinds = vec!["dependent"; deps.len()];
        let _ = writeln!(
            out,
            "    <Output valueReference=\"{}\" dependencies=\"{}\" dependenciesKind=\"{}\"/>",
            v.vr,
            deps.join(" "),
            kinds.join(" ")
        );
    }
    for v in &outputs {
        let _ = writeln!(out, "    <InitialUnknown valueReference=\"{}\"/>", v.vr);
    }
    out.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

/// The revision of this writer: bump it when the document written for the
/// same table changes (an attribute, an element, a capability flag), so
/// that the token changes with it (the snapshot test says so).
pub const WRITER_REVISION: u32 = 1;

/// Everything the document of `info` for FMI `fmi` is written from, as
/// bytes: strings length-prefixed, numbers fixed-width, enums by index.
fn fingerprint(info: &ModelInfo, fmi: u32) -> Vec<u8> {
    let mut b = Vec::with_capacity(8192);
    let text = |b: &mut Vec<u8>, s: &str| {
        b.extend_from_slice(&(s.len() as u64).to_le_bytes());
        b.extend_from_slice(s.as_bytes());
    };
    let real = |b: &mut Vec<u8>, x: Option<f64>| match x {
        None => b.push(0),
        Some(x) => {
            b.push(1);
            b.extend_from_slice(&x.to_bits().to_le_bytes());
        }
    };
    b.extend_from_slice(&WRITER_REVISION.to_le_bytes());
    text(&mut b, env!("CARGO_PKG_VERSION"));
    b.extend_from_slice(&fmi.to_le_bytes());
    text(&mut b, info.name);
    text(&mut b, info.description);
    let (t0, t1, dt) = info.default_experiment;
    for x in [t0, t1, dt] {
        real(&mut b, Some(x));
    }
    for c in CATEGORIES {
        text(&mut b, c.0);
        text(&mut b, c.1);
    }
    for v in info.variables {
        text(&mut b, v.name);
        b.extend_from_slice(&v.vr.to_le_bytes());
        b.extend_from_slice(&[v.ty as u8, v.causality as u8, v.variability as u8, v.versions as u8]);
        match v.start {
            Start::None => b.push(0),
            Start::Real(x) => {
                b.push(1);
                real(&mut b, Some(x));
            }
            Start::Int(i) => {
                b.push(2);
                b.extend_from_slice(&i.to_le_bytes());
            }
            Start::Bool(x) => b.extend_from_slice(&[3, x as u8]),
            Start::Str(s) => {
                b.push(4);
                text(&mut b, s);
            }
        }
        text(&mut b, v.unit.unwrap_or("\0"));
        real(&mut b, v.min);
        real(&mut b, v.max);
        text(&mut b, v.description);
        b.extend_from_slice(&v.dimension.map_or(u64::MAX, u64::from).to_le_bytes());
        b.extend_from_slice(&(v.depends_on.len() as u64).to_le_bytes());
        for d in v.depends_on {
            b.extend_from_slice(&d.to_le_bytes());
        }
    }
    b
}

/// The GUID / token of `info`'s document: two FNV-1a hashes (of its
/// fingerprint and of the fingerprint salted) shaped like a GUID.
fn token_of(info: &ModelInfo, fmi: u32) -> String {
    let mut bytes = fingerprint(info, fmi);
    let a = fnv1a(&bytes);
    bytes.extend_from_slice(b"hotpress");
    let b = fnv1a(&bytes);
    let hex = format!("{a:016x}{b:016x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// modelDescription.xml of `info` for FMI `fmi` (2 or 3), and its GUID / token.
pub fn generate(info: &ModelInfo, fmi: u32) -> (String, String) {
    let text = if fmi == 2 { fmi2(info) } else { fmi3(info) };
    let token = token_of(info, fmi);
    (text.replace(PLACEHOLDER, &token), token)
}

/// Just the GUID / token (what Instantiate checks), without writing the document.
pub fn token(info: &ModelInfo, fmi: u32) -> String {
    token_of(info, fmi)
}
