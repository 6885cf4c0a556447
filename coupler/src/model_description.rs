//! modelDescription.xml (FMI 2.0 and 3.0) read into plain typed data.
//!
//! Strict on what the standard requires (the root's version, name and
//! GUID / instantiation token, a variable's name and value reference, a
//! CoSimulation element's modelIdentifier), lenient on what it allows:
//! unknown elements and attributes (vendor annotations, misspelt optional
//! flags such as `canRunAsynchronuously`) are skipped. A DOCTYPE is refused
//! outright, so no entity can be defined or expanded (billion laughs);
//! references to undefined entities fail in quick-xml's unescaping.

use std::borrow::Cow;
use std::collections::{HashMap, HashSet};

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// Largest modelDescription.xml accepted. Big Modelica models reach tens of
/// MB; anything past this is treated as hostile rather than parsed.
pub const MAX_XML_BYTES: usize = 128 << 20;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    V2,
    V3,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarType {
    // FMI 2.0
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
    // FMI 3.0 (Boolean, String, Enumeration shared)
    Float64,
    Float32,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Binary,
    Clock,
}

impl VarType {
    fn from_fmi2(tag: &str) -> Option<VarType> {
        Some(match tag {
            "Real" => VarType::Real,
            "Integer" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            "Enumeration" => VarType::Enumeration,
            _ => return None,
        })
    }

    fn from_fmi3(tag: &str) -> Option<VarType> {
        Some(match tag {
            "Float64" => VarType::Float64,
            "Float32" => VarType::Float32,
            "Int8" => VarType::Int8,
            "UInt8" => VarType::UInt8,
            "Int16" => VarType::Int16,
            "UInt16" => VarType::UInt16,
            "Int32" => VarType::Int32,
            "UInt32" => VarType::UInt32,
            "Int64" => VarType::Int64,
            "UInt64" => VarType::UInt64,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            "Binary" => VarType::Binary,
            "Enumeration" => VarType::Enumeration,
            "Clock" => VarType::Clock,
            _ => return None,
        })
    }

    /// True for the floating-point types (continuous in the fmpy sense).
    pub fn is_float(self) -> bool {
        matches!(self, VarType::Real | VarType::Float64 | VarType::Float32)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    StructuralParameter,
    Input,
    Output,
    Local,
    Independent,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub var_type: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    /// The start attribute as written (FMI 3.0 arrays: space-separated).
    pub start: Option<String>,
    /// The unit, from the variable or from its declared type.
    pub unit: Option<String>,
    pub declared_type: Option<String>,
    pub description: Option<String>,
    /// Number of `<Dimension>` children (FMI 3.0 arrays); 0 for scalars.
    pub dimensions: usize,
    /// Line of the variable's element in modelDescription.xml.
    pub line: usize,
}

/// Capability flags of the CoSimulation element (both versions; flags a
/// version lacks stay false).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
    pub has_event_mode: bool,
    pub can_return_early_after_intermediate_update: bool,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: FmiVersion,
    /// The fmiVersion attribute as written ("2.0", "3.0", "3.0-beta.2", ...).
    pub fmi_version_text: String,
    pub model_name: String,
    /// FMI 2.0 `guid`, FMI 3.0 `instantiationToken`.
    pub guid: String,
    pub description: Option<String>,
    pub generation_tool: Option<String>,
    pub co_simulation: Option<CoSimulation>,
    pub has_model_exchange: bool,
    pub default_experiment: Option<DefaultExperiment>,
    pub unit_names: Vec<String>,
    pub variables: Vec<Variable>,
    /// Indices into `variables` of ModelStructure's outputs, in file order.
    pub outputs: Vec<usize>,
}

impl ModelDescription {
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParseError {
    #[error("modelDescription.xml line {line}: malformed XML: {message}")]
    Xml { line: usize, message: String },
    #[error("modelDescription.xml line {line}: a DOCTYPE is not allowed (no DTDs or entity definitions)")]
    Doctype { line: usize },
    #[error("modelDescription.xml is {size} bytes, over the limit of {limit}")]
    TooLarge { size: usize, limit: usize },
    #[error("modelDescription.xml line {line}: <{element}> is missing required attribute `{attribute}`")]
    MissingAttribute {
        line: usize,
        element: String,
        attribute: &'static str,
    },
    #[error("modelDescription.xml line {line}: <{element}> attribute `{attribute}` = {value:?}: expected {expected}")]
    InvalidAttribute {
        line: usize,
        element: String,
        attribute: String,
        value: String,
        expected: &'static str,
    },
    #[error("modelDescription.xml line {line}: <{element}>: {message}")]
    Invalid { line: usize, element: String, message: String },
    #[error("modelDescription.xml: the root element must be <fmiModelDescription>, found {found}")]
    BadRoot { found: String },
}

/// An element's attributes, unescaped, with the element name and line kept
/// for error messages. Names and values borrow the text where they can
/// (every name, and every value without an entity): the allocations per
/// attribute were most of a parse (two FMUs' parses were ~1/4 of a coupled
/// run's instructions, docs/multiscale.md "Where the time goes").
struct Attrs<'a> {
    element: Cow<'a, str>,
    line: usize,
    list: Vec<(Cow<'a, str>, Cow<'a, str>)>,
}

/// `bytes` re-borrowed from `text` when they are a slice of it (quick-xml's
/// events over a `&str` borrow the input, but only for the event's life),
/// else copied. The identity check keeps it exact: a borrowed result is
/// the very bytes given.
fn within<'a>(text: &'a str, bytes: &[u8]) -> Cow<'a, str> {
    let start = (bytes.as_ptr() as usize).wrapping_sub(text.as_ptr() as usize);
    match text.get(start..start.wrapping_add(bytes.len())) {
        Some(s) if s.as_ptr() == bytes.as_ptr() => Cow::Borrowed(s),
        _ => Cow::Owned(String::from_utf8_lossy(bytes).into_owned()),
    }
}

impl<'a> Attrs<'a> {
    fn read(text: &'a str, e: &BytesStart<'_>, line: usize) -> Result<Attrs<'a>, ParseError> {
        let element = within(text, e.local_name().as_ref());
        let mut list = Vec::new();
        for attr in e.attributes() {
            let attr = attr.map_err(|err| ParseError::Xml {
                line,
                message: format!("in <{element}>: {err}"),
            })?;
            let key = within(text, attr.key.local_name().as_ref());
            // without an entity reference unescaping is the identity (and a
            // slice of `text` is UTF-8 already): skip its decode and scan
            if let Cow::Borrowed(v) = attr.value {
                if !v.contains(&b'&') {
                    if let Cow::Borrowed(v) = within(text, v) {
                        list.push((key, Cow::Borrowed(v)));
                        continue;
                    }
                }
            }
            let value = match attr.unescape_value().map_err(|err| ParseError::Xml {
                line,
                message: format!("in <{element}> attribute `{key}`: {err}"),
            })? {
                Cow::Borrowed(v) => within(text, v.as_bytes()),
                Cow::Owned(v) => Cow::Owned(v),
            };
            list.push((key, value));
        }
        Ok(Attrs { element, line, list })
    }

    fn get(&self, key: &str) -> Option<&str> {
        self.list.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_ref())
    }

    fn string(&self, key: &str) -> Option<String> {
        self.get(key).map(str::to_string)
    }

    fn required(&self, key: &'static str) -> Result<&str, ParseError> {
        self.get(key).ok_or_else(|| ParseError::MissingAttribute {
            line: self.line,
            element: self.element.to_string(),
            attribute: key,
        })
    }

    fn invalid(&self, key: &str, value: &str, expected: &'static str) -> ParseError {
        ParseError::InvalidAttribute {
            line: self.line,
            element: self.element.to_string(),
            attribute: key.to_string(),
            value: value.to_string(),
            expected,
        }
    }

    fn bool(&self, key: &str) -> Result<bool, ParseError> {
        match self.get(key) {
            None => Ok(false),
            Some("true") | Some("1") => Ok(true),
            Some("false") | Some("0") => Ok(false),
            Some(v) => Err(self.invalid(key, v, "true or false")),
        }
    }

    fn f64(&self, key: &str) -> Result<Option<f64>, ParseError> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => v.trim().parse::<f64>().map(Some).map_err(|_| self.invalid(key, v, "a real number")),
        }
    }

    fn u32(&self, key: &str) -> Result<Option<u32>, ParseError> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse::<u32>()
                .map(Some)
                .map_err(|_| self.invalid(key, v, "an unsigned 32-bit integer")),
        }
    }
}

fn line_of(text: &str, pos: u64) -> usize {
    let pos = (pos as usize).min(text.len());
    text.as_bytes()[..pos].iter().filter(|&&b| b == b'\n').count() + 1
}

/// Line numbers for increasing byte positions in linear total time
/// (counting from the start for every element would be quadratic).
struct LineCounter<'a> {
    text: &'a [u8],
    pos: usize,
    line: usize,
}

impl LineCounter<'_> {
    fn at(&mut self, pos: u64) -> usize {
        let pos = (pos as usize).min(self.text.len());
        if pos < self.pos {
            self.pos = 0;
            self.line = 1;
        }
        self.line += self.text[self.pos..pos].iter().filter(|&&b| b == b'\n').count();
        self.pos = pos;
        self.line
    }
}

fn causality(a: &Attrs<'_>, version: FmiVersion) -> Result<Causality, ParseError> {
    Ok(match a.get("causality") {
        None | Some("local") => Causality::Local,
        Some("parameter") => Causality::Parameter,
        Some("calculatedParameter") => Causality::CalculatedParameter,
        Some("structuralParameter") if version == FmiVersion::V3 => Causality::StructuralParameter,
        Some("input") => Causality::Input,
        Some("output") => Causality::Output,
        Some("independent") => Causality::Independent,
        Some(v) => {
            return Err(a.invalid(
                "causality",
                v,
                "parameter, calculatedParameter, input, output, local or independent",
            ))
        }
    })
}

fn variability(a: &Attrs<'_>, default: Variability) -> Result<Variability, ParseError> {
    Ok(match a.get("variability") {
        None => default,
        Some("constant") => Variability::Constant,
        Some("fixed") => Variability::Fixed,
        Some("tunable") => Variability::Tunable,
        Some("discrete") => Variability::Discrete,
        Some("continuous") => Variability::Continuous,
        Some(v) => return Err(a.invalid("variability", v, "constant, fixed, tunable, discrete or continuous")),
    })
}

fn initial(a: &Attrs<'_>) -> Result<Option<Initial>, ParseError> {
    Ok(match a.get("initial") {
        None => None,
        Some("exact") => Some(Initial::Exact),
        Some("approx") => Some(Initial::Approx),
        Some("calculated") => Some(Initial::Calculated),
        Some(v) => return Err(a.invalid("initial", v, "exact, approx or calculated")),
    })
}

fn co_simulation(a: &Attrs<'_>) -> Result<CoSimulation, ParseError> {
    let model_identifier = a.required("modelIdentifier")?.to_string();
    if model_identifier.is_empty() || !model_identifier.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        // The identifier becomes a file name (binaries/<platform>/<id>.so):
        // the standard demands a C identifier, and anything else could name
        // a path outside the FMU.
        return Err(a.invalid("modelIdentifier", &model_identifier, "a C identifier"));
    }
    Ok(CoSimulation {
        model_identifier,
        needs_execution_tool: a.bool("needsExecutionTool")?,
        can_handle_variable_communication_step_size: a.bool("canHandleVariableCommunicationStepSize")?,
        can_interpolate_inputs: a.bool("canInterpolateInputs")?,
        max_output_derivative_order: a.u32("maxOutputDerivativeOrder")?.unwrap_or(0),
        can_be_instantiated_only_once_per_process: a.bool("canBeInstantiatedOnlyOncePerProcess")?,
        can_not_use_memory_management_functions: a.bool("canNotUseMemoryManagementFunctions")?,
        can_get_and_set_fmu_state: a.bool("canGetAndSetFMUstate")? || a.bool("canGetAndSetFMUState")?,
        can_serialize_fmu_state: a.bool("canSerializeFMUstate")? || a.bool("canSerializeFMUState")?,
        provides_directional_derivative: a.bool("providesDirectionalDerivative")? || a.bool("providesDirectionalDerivatives")?,
        has_event_mode: a.bool("hasEventMode")?,
        can_return_early_after_intermediate_update: a.bool("canReturnEarlyAfterIntermediateUpdate")?,
    })
}

fn default_experiment(a: &Attrs<'_>) -> Result<DefaultExperiment, ParseError> {
    Ok(DefaultExperiment {
        start_time: a.f64("startTime")?,
        stop_time: a.f64("stopTime")?,
        tolerance: a.f64("tolerance")?,
        step_size: a.f64("stepSize")?,
    })
}

/// A variable being read: FMI 2.0 spreads it over `<ScalarVariable>` and a
/// type child, so it is completed when the type child arrives.
struct PendingFmi2<'a> {
    attrs: Attrs<'a>,
    typed: Option<Variable>,
}

fn variable_from(outer: &Attrs<'_>, typed: &Attrs<'_>, var_type: VarType, version: FmiVersion) -> Result<Variable, ParseError> {
    let name = outer.required("name")?.to_string();
    if name.is_empty() {
        return Err(outer.invalid("name", "", "a non-empty name"));
    }
    let vr_text = outer.required("valueReference")?;
    let value_reference = vr_text
        .trim()
        .parse::<u32>()
        .map_err(|_| outer.invalid("valueReference", vr_text, "an unsigned 32-bit integer"))?;
    // FMI 3.0: non-float types default to discrete; FMI 2.0: Real defaults to
    // continuous and the others must not be continuous, fmpy reads the same.
    let default_variability = if var_type.is_float() {
        Variability::Continuous
    } else {
        Variability::Discrete
    };
    Ok(Variable {
        name,
        value_reference,
        var_type,
        causality: causality(outer, version)?,
        variability: variability(outer, default_variability)?,
        initial: initial(outer)?,
        start: typed.string("start"),
        unit: typed.string("unit"),
        declared_type: typed.string("declaredType"),
        description: outer.string("description"),
        dimensions: 0,
        line: outer.line,
    })
}

/// Parses modelDescription.xml text.
pub fn parse(text: &str) -> Result<ModelDescription, ParseError> {
    if text.len() > MAX_XML_BYTES {
        return Err(ParseError::TooLarge {
            size: text.len(),
            limit: MAX_XML_BYTES,
        });
    }
    let mut reader = Reader::from_str(text);
    reader.config_mut().trim_text(true);

    let mut stack: Vec<Cow<'_, str>> = Vec::new();
    let mut md: Option<ModelDescription> = None;
    let mut version = FmiVersion::V2;
    let mut pending2: Option<PendingFmi2> = None;
    let mut pending3: Option<Variable> = None;
    // Declared types: name -> unit (FMI 2.0 SimpleType/Real, FMI 3.0 Float64Type).
    let mut type_units: HashMap<String, String> = HashMap::new();
    let mut simple_type_name: Option<String> = None;
    // ModelStructure outputs, resolved after all variables are known.
    let mut output_indices: Vec<(usize, usize)> = Vec::new(); // (1-based index, line)
    let mut output_vrs: Vec<(u32, usize)> = Vec::new(); // (value reference, line)

    let mut lines = LineCounter {
        text: text.as_bytes(),
        pos: 0,
        line: 1,
    };
    loop {
        let pos = reader.buffer_position();
        let event = reader.read_event().map_err(|err| ParseError::Xml {
            line: line_of(text, reader.error_position()),
            message: err.to_string(),
        })?;
        // `pos` is the end of the previous event; the tag starts after the
        // whitespace that trim_text dropped.
        let start = pos as usize
            + text.as_bytes()[(pos as usize).min(text.len())..]
                .iter()
                .take_while(|b| b.is_ascii_whitespace())
                .count();
        let line = lines.at(start as u64);
        let (e, empty) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                let closed = stack.pop().unwrap_or_default();
                let depth = stack.len();
                finish_element(&closed, depth, &stack, &mut md, &mut pending2, &mut pending3, &mut simple_type_name)?;
                continue;
            }
            Event::DocType(_) => return Err(ParseError::Doctype { line }),
            Event::Eof => break,
            _ => continue,
        };
        let a = Attrs::read(text, e, line)?;
        let name = a.element.clone();
        let depth = stack.len();
        let parent = stack.last().map(|p| p.as_ref());

        if depth == 0 {
            if md.is_some() {
                return Err(ParseError::Xml {
                    line,
                    message: "more than one root element".into(),
                });
            }
            if name != "fmiModelDescription" {
                return Err(ParseError::BadRoot { found: name.into_owned() });
            }
            let v = a.required("fmiVersion")?;
            version = if v.starts_with("2.") {
                FmiVersion::V2
            } else if v.starts_with("3.") {
                FmiVersion::V3
            } else {
                return Err(a.invalid("fmiVersion", v, "2.x or 3.x"));
            };
            let guid_attr = if version == FmiVersion::V2 { "guid" } else { "instantiationToken" };
            md = Some(ModelDescription {
                fmi_version: version,
                fmi_version_text: v.to_string(),
                model_name: a.required("modelName")?.to_string(),
                guid: a.required(guid_attr)?.to_string(),
                description: a.string("description"),
                generation_tool: a.string("generationTool"),
                co_simulation: None,
                has_model_exchange: false,
                default_experiment: None,
                unit_names: Vec::new(),
                variables: Vec::new(),
                outputs: Vec::new(),
            });
        } else if let Some(m) = md.as_mut() {
            let in_root = depth == 1;
            match (parent, name.as_ref()) {
                (_, "CoSimulation") if in_root => m.co_simulation = Some(co_simulation(&a)?),
                (_, "ModelExchange") if in_root => m.has_model_exchange = true,
                (_, "DefaultExperiment") if in_root => m.default_experiment = Some(default_experiment(&a)?),
                (Some("UnitDefinitions"), "Unit") if depth == 2 => m.unit_names.push(a.required("name")?.to_string()),
                (Some("TypeDefinitions"), "SimpleType") if depth == 2 => simple_type_name = Some(a.required("name")?.to_string()),
                (Some("SimpleType"), _) if depth == 3 => {
                    if let (Some(t), Some(u)) = (&simple_type_name, a.get("unit")) {
                        type_units.insert(t.clone(), u.to_string());
                    }
                }
                (Some("TypeDefinitions"), _) if depth == 2 && version == FmiVersion::V3 => {
                    if let Some(u) = a.get("unit") {
                        type_units.insert(a.required("name")?.to_string(), u.to_string());
                    }
                }
                (Some("ModelVariables"), "ScalarVariable") if depth == 2 && version == FmiVersion::V2 => {
                    pending2 = Some(PendingFmi2 { attrs: a, typed: None });
                    if empty {
                        finish_element(
                            "ScalarVariable",
                            2,
                            &stack,
                            &mut md,
                            &mut pending2,
                            &mut pending3,
                            &mut simple_type_name,
                        )?;
                    }
                    if !empty {
                        stack.push(name);
                    }
                    continue;
                }
                (Some("ScalarVariable"), tag) if depth == 3 => {
                    if let (Some(p), Some(t)) = (pending2.as_mut(), VarType::from_fmi2(tag)) {
                        if p.typed.is_some() {
                            return Err(ParseError::Invalid {
                                line,
                                element: "ScalarVariable".into(),
                                message: "more than one type element".into(),
                            });
                        }
                        p.typed = Some(variable_from(&p.attrs, &a, t, version)?);
                    }
                }
                (Some("ModelVariables"), tag) if depth == 2 && version == FmiVersion::V3 => {
                    if let Some(t) = VarType::from_fmi3(tag) {
                        pending3 = Some(variable_from(&a, &a, t, version)?);
                        if empty {
                            finish_element(tag, 2, &stack, &mut md, &mut pending2, &mut pending3, &mut simple_type_name)?;
                        }
                    }
                }
                (Some(p), "Dimension") if depth == 3 && VarType::from_fmi3(p).is_some() => {
                    if let Some(v) = pending3.as_mut() {
                        v.dimensions += 1;
                    }
                }
                (Some(p), "Start") if depth == 3 && VarType::from_fmi3(p).is_some() => {
                    // FMI 3.0 String/Binary start values are child elements.
                    if let (Some(v), Some(value)) = (pending3.as_mut(), a.get("value")) {
                        v.start = Some(match v.start.take() {
                            None => value.to_string(),
                            Some(s) => format!("{s} {value}"),
                        });
                    }
                }
                (Some("Outputs"), "Unknown") if depth == 3 && version == FmiVersion::V2 => {
                    let idx = a.required("index")?;
                    let i = idx
                        .trim()
                        .parse::<usize>()
                        .map_err(|_| a.invalid("index", idx, "a 1-based variable index"))?;
                    output_indices.push((i, line));
                }
                (Some("ModelStructure"), "Output") if depth == 2 && version == FmiVersion::V3 => {
                    let vr = a.u32("valueReference")?.ok_or(ParseError::MissingAttribute {
                        line,
                        element: "Output".into(),
                        attribute: "valueReference",
                    })?;
                    output_vrs.push((vr, line));
                }
                _ => {} // unknown or irrelevant elements are allowed
            }
        }
        if !empty {
            stack.push(name);
        }
    }

    let mut m = md.ok_or(ParseError::BadRoot {
        found: "no element".into(),
    })?;
    if !stack.is_empty() {
        return Err(ParseError::Xml {
            line: line_of(text, text.len() as u64),
            message: format!("unexpected end of file inside <{}>", stack.join("><")),
        });
    }
    let mut seen = HashSet::new();
    for v in &mut m.variables {
        if !seen.insert(v.name.clone()) {
            return Err(ParseError::Invalid {
                line: v.line,
                element: "ModelVariables".into(),
                message: format!("variable name {:?} is used twice", v.name),
            });
        }
        if v.unit.is_none() {
            if let Some(u) = v.declared_type.as_ref().and_then(|t| type_units.get(t)) {
                v.unit = Some(u.clone());
            }
        }
    }
    for (i, line) in output_indices {
        if i == 0 || i > m.variables.len() {
            return Err(ParseError::InvalidAttribute {
                line,
                element: "Unknown".into(),
                attribute: "index".into(),
                value: i.to_string(),
                expected: "an index between 1 and the number of ScalarVariables",
            });
        }
        m.outputs.push(i - 1);
    }
    for (vr, line) in output_vrs {
        let i = m
            .variables
            .iter()
            .position(|v| v.value_reference == vr)
            .ok_or_else(|| ParseError::InvalidAttribute {
                line,
                element: "Output".into(),
                attribute: "valueReference".into(),
                value: vr.to_string(),
                expected: "the value reference of a variable",
            })?;
        m.outputs.push(i);
    }
    Ok(m)
}

/// Completes a variable when its element closes.
fn finish_element(
    closed: &str,
    depth: usize,
    stack: &[Cow<'_, str>],
    md: &mut Option<ModelDescription>,
    pending2: &mut Option<PendingFmi2<'_>>,
    pending3: &mut Option<Variable>,
    simple_type_name: &mut Option<String>,
) -> Result<(), ParseError> {
    let in_model_variables = depth == 2 && stack.last().map(|p| p.as_ref()) == Some("ModelVariables");
    if !in_model_variables {
        if depth == 2 && closed == "SimpleType" {
            *simple_type_name = None;
        }
        return Ok(());
    }
    let Some(m) = md.as_mut() else {
        return Ok(());
    };
    if closed == "ScalarVariable" {
        if let Some(p) = pending2.take() {
            let v = p.typed.ok_or_else(|| ParseError::Invalid {
                line: p.attrs.line,
                element: "ScalarVariable".into(),
                message: format!(
                    "variable {:?} has no type element (Real, Integer, Boolean, String or Enumeration)",
                    p.attrs.get("name").unwrap_or("")
                ),
            })?;
            m.variables.push(v);
        }
    } else if let Some(v) = pending3.take() {
        m.variables.push(v);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const FMI2: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="lag" guid="{abc}" generationTool="test">
  <CoSimulation modelIdentifier="lag" canGetAndSetFMUstate="true" canRunAsynchronuously="false"
     canHandleVariableCommunicationStepSize="true">
    <SourceFiles><File name="lag.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions><Unit name="K"><BaseUnit K="1"/></Unit></UnitDefinitions>
  <TypeDefinitions><SimpleType name="Temp"><Real unit="K"/></SimpleType></TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="2.5" stepSize="0.1"/>
  <VendorAnnotations><Tool name="x"><Anything a="b"/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="1.5"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" initial="calculated">
      <Real declaredType="Temp"/>
      <Annotations><Tool name="v"/></Annotations>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed"><Integer start="3"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="3" causality="output"><Boolean/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/><Unknown index="4" dependencies=""/></Outputs></ModelStructure>
</fmiModelDescription>"#;

    const FMI3: &str = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="tok">
  <CoSimulation modelIdentifier="m3" canGetAndSetFMUState="true" providesDirectionalDerivatives="true"/>
  <TypeDefinitions><Float64Type name="Force" unit="N"/></TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent"/>
    <Float64 name="f" valueReference="5" causality="output" declaredType="Force"/>
    <Int32 name="n" valueReference="6" causality="parameter" variability="fixed" start="4"/>
    <Float64 name="a" valueReference="7"><Dimension start="3"/></Float64>
    <String name="s" valueReference="8"><Start value="hello"/></String>
    <UInt64 name="big" valueReference="9" causality="input" start="7"/>
  </ModelVariables>
  <ModelStructure><Output valueReference="5"/></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn reads_fmi2() {
        let m = parse(FMI2).unwrap();
        assert_eq!(m.fmi_version, FmiVersion::V2);
        assert_eq!(m.guid, "{abc}");
        let cs = m.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "lag");
        assert!(cs.can_get_and_set_fmu_state);
        assert!(cs.can_handle_variable_communication_step_size);
        assert!(!cs.provides_directional_derivative);
        assert_eq!(m.variables.len(), 4);
        let y = m.variable("y").unwrap();
        assert_eq!(y.var_type, VarType::Real);
        assert_eq!(y.unit.as_deref(), Some("K"), "unit from declared type");
        assert_eq!(y.initial, Some(Initial::Calculated));
        assert_eq!(m.variable("u").unwrap().start.as_deref(), Some("1.5"));
        let k = m.variable("k").unwrap();
        assert_eq!(
            (k.var_type, k.causality, k.variability),
            (VarType::Integer, Causality::Parameter, Variability::Fixed)
        );
        assert_eq!(m.variable("on").unwrap().variability, Variability::Discrete);
        assert_eq!(m.outputs, vec![1, 3]);
        assert_eq!(m.default_experiment.as_ref().unwrap().stop_time, Some(2.5));
        assert_eq!(m.unit_names, vec!["K"]);
    }

    #[test]
    fn reads_fmi3() {
        let m = parse(FMI3).unwrap();
        assert_eq!(m.fmi_version, FmiVersion::V3);
        assert_eq!(m.guid, "tok");
        let cs = m.co_simulation.as_ref().unwrap();
        assert!(cs.can_get_and_set_fmu_state && cs.provides_directional_derivative);
        assert_eq!(m.variables.len(), 6);
        assert_eq!(m.variable("f").unwrap().unit.as_deref(), Some("N"));
        assert_eq!(m.variable("a").unwrap().dimensions, 1);
        assert_eq!(m.variable("s").unwrap().start.as_deref(), Some("hello"));
        assert_eq!(m.variable("big").unwrap().var_type, VarType::UInt64);
        assert_eq!(m.variable("n").unwrap().variability, Variability::Fixed);
        assert_eq!(m.outputs, vec![1]);
    }

    #[test]
    fn missing_value_reference_names_element_attribute_and_line() {
        let bad = FMI2.replace(r#"name="k" valueReference="2""#, r#"name="k""#);
        let err = parse(&bad).unwrap_err();
        assert_eq!(
            err,
            ParseError::MissingAttribute {
                line: 17,
                element: "ScalarVariable".into(),
                attribute: "valueReference"
            }
        );
        let msg = err.to_string();
        assert!(msg.contains("line 17") && msg.contains("valueReference"), "{msg}");
    }

    #[test]
    fn invalid_values_are_reported() {
        let bad = FMI2.replace(r#"causality="input""#, r#"causality="sideways""#);
        assert!(matches!(
            parse(&bad),
            Err(ParseError::InvalidAttribute { ref attribute, line: 12, .. }) if attribute == "causality"
        ));
        let bad = FMI2.replace(r#"valueReference="1""#, r#"valueReference="-1""#);
        assert!(matches!(
            parse(&bad),
            Err(ParseError::InvalidAttribute { ref attribute, .. }) if attribute == "valueReference"
        ));
        let bad = FMI2.replace(r#"modelIdentifier="lag""#, r#"modelIdentifier="../../evil""#);
        assert!(matches!(
            parse(&bad),
            Err(ParseError::InvalidAttribute { ref attribute, .. }) if attribute == "modelIdentifier"
        ));
        let bad = FMI2.replace(r#"<Unknown index="4" dependencies=""/>"#, r#"<Unknown index="9"/>"#);
        assert!(matches!(
            parse(&bad),
            Err(ParseError::InvalidAttribute { ref attribute, .. }) if attribute == "index"
        ));
        let bad = FMI2.replace(r#"<Real start="1.5"/>"#, "");
        assert!(matches!(parse(&bad), Err(ParseError::Invalid { line: 12, .. })));
        let bad = FMI2.replace(r#"name="k""#, r#"name="u""#);
        assert!(parse(&bad).unwrap_err().to_string().contains("used twice"));
        let bad = FMI2.replace(r#"guid="{abc}""#, "");
        assert!(matches!(
            parse(&bad),
            Err(ParseError::MissingAttribute {
                attribute: "guid",
                line: 2,
                ..
            })
        ));
        let bad = FMI2.replace(r#"fmiVersion="2.0""#, r#"fmiVersion="1.0""#);
        assert!(matches!(parse(&bad), Err(ParseError::InvalidAttribute { .. })));
    }

    #[test]
    fn malformed_xml_is_an_error_with_a_line() {
        let bad = FMI2.replace("</ModelVariables>", "</ModelVariablez>");
        match parse(&bad) {
            Err(ParseError::Xml { line, .. }) => assert_eq!(line, 19),
            other => panic!("{other:?}"),
        }
        let truncated = &FMI2[..FMI2.len() / 2];
        assert!(parse(truncated).is_err());
        assert!(matches!(parse(""), Err(ParseError::BadRoot { .. })));
        assert!(matches!(parse("<other/>"), Err(ParseError::BadRoot { .. })));
    }

    #[test]
    fn entity_expansion_is_refused() {
        let laughs = r#"<?xml version="1.0"?>
<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;">]>
<fmiModelDescription fmiVersion="2.0" modelName="&lol2;" guid="x"/>"#;
        assert_eq!(parse(laughs), Err(ParseError::Doctype { line: 2 }));
        // Without a DTD an undefined entity cannot be expanded either.
        let undefined = r#"<fmiModelDescription fmiVersion="2.0" modelName="&lol;" guid="x"/>"#;
        assert!(matches!(parse(undefined), Err(ParseError::Xml { .. })));
        // The predefined ones are fine.
        let ok = r#"<fmiModelDescription fmiVersion="2.0" modelName="a&amp;b" guid="x"/>"#;
        assert_eq!(parse(ok).unwrap().model_name, "a&b");
    }

    #[test]
    fn huge_xml_is_refused_before_parsing() {
        let huge = " ".repeat(MAX_XML_BYTES + 1);
        assert!(matches!(parse(&huge), Err(ParseError::TooLarge { .. })));
    }

    #[test]
    fn many_variables_parse_in_linear_time() {
        // 50k variables: a quadratic pass would take minutes; this must not.
        let mut s = String::from(r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><ModelVariables>"#);
        for i in 0..50_000 {
            s.push_str(&format!(
                r#"<ScalarVariable name="v{i}" valueReference="{i}"><Real/></ScalarVariable>"#
            ));
        }
        s.push_str("</ModelVariables></fmiModelDescription>");
        assert_eq!(parse(&s).unwrap().variables.len(), 50_000);
    }
}
