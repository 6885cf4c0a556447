//! modelDescription.xml for FMI 2.0 and 3.0, written from the model's
//! variable table (the same one the glue serves values from), with the
//! schemas' element order. The GUID (FMI 2) / instantiation token (FMI 3) is
//! derived from the document itself, so any change of the interface changes
//! it and an old binary refuses a new description (and the reverse).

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

/// The GUID / token of a document written with the placeholder: two FNV-1a
/// hashes (of the text and of the text salted) shaped like a GUID.
fn token_of(text: &str) -> String {
    let a = fnv1a(text.as_bytes());
    let b = fnv1a(format!("hotpress{text}").as_bytes());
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
    let token = token_of(&text);
    (text.replace(PLACEHOLDER, &token), token)
}

/// Just the GUID / token (what Instantiate checks).
pub fn token(info: &ModelInfo, fmi: u32) -> String {
    generate(info, fmi).1
}
