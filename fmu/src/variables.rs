//! The variable table of a model: the one description of every variable from
//! which both the glue (set/get by value reference, allowed states, ranges)
//! and modelDescription.xml are made, so the two cannot drift apart.

/// The type of a variable, named by what it holds; each FMI version maps it
/// to its own type name (see `model_description`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// fmi2Real / fmi3Float64.
    Real,
    /// fmi2Integer / fmi3Int32.
    Integer,
    /// A size (structural parameter): fmi2Integer / fmi3UInt64.
    Count,
    /// fmi2Boolean / fmi3Boolean.
    Boolean,
    /// fmi2String / fmi3String.
    String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// A parameter that fixes array sizes (FMI 3 `structuralParameter`, FMI 2 `parameter`).
    Structural,
    Parameter,
    Input,
    Output,
    Local,
    /// The independent variable, time (FMI 3 only).
    Independent,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// Which FMI versions expose a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Versions {
    Both,
    Fmi2Only,
    Fmi3Only,
}

/// A start value.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    None,
    Real(f64),
    Int(i64),
    Bool(bool),
    Str(&'static str),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub start: Start,
    pub unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub description: &'static str,
    /// FMI 3 arrays: the value reference of the structural parameter giving their length.
    pub dimension: Option<u32>,
    pub versions: Versions,
    /// Inputs an output depends on (value references), for ModelStructure.
    pub depends_on: &'static [u32],
}

impl Variable {
    /// A scalar with no unit, range or dependencies; the builders below fill the rest.
    pub const fn new(name: &'static str, vr: u32, ty: VarType, causality: Causality, variability: Variability) -> Self {
        Variable {
            name,
            vr,
            ty,
            causality,
            variability,
            start: Start::None,
            unit: None,
            min: None,
            max: None,
            description: "",
            dimension: None,
            versions: Versions::Both,
            depends_on: &[],
        }
    }
    pub const fn start(mut self, s: Start) -> Self {
        self.start = s;
        self
    }
    pub const fn unit(mut self, u: &'static str) -> Self {
        self.unit = Some(u);
        self
    }
    pub const fn range(mut self, min: Option<f64>, max: Option<f64>) -> Self {
        self.min = min;
        self.max = max;
        self
    }
    pub const fn describe(mut self, d: &'static str) -> Self {
        self.description = d;
        self
    }
    pub const fn array(mut self, size_vr: u32) -> Self {
        self.dimension = Some(size_vr);
        self.versions = Versions::Fmi3Only;
        self
    }
    pub const fn only(mut self, v: Versions) -> Self {
        self.versions = v;
        self
    }
    pub const fn depends(mut self, on: &'static [u32]) -> Self {
        self.depends_on = on;
        self
    }

    pub fn in_version(&self, fmi: u32) -> bool {
        match self.versions {
            Versions::Both => true,
            Versions::Fmi2Only => fmi == 2,
            Versions::Fmi3Only => fmi == 3,
        }
    }

    /// The host sets it (parameters and inputs); everything else is computed.
    pub fn settable(&self) -> bool {
        matches!(self.causality, Causality::Structural | Causality::Parameter | Causality::Input)
    }
}

/// A current value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Int(i64),
    Bool(bool),
    Str(String),
    Reals(Vec<f64>),
}

/// The current value of every variable of a table, indexed like the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    vars: &'static [Variable],
    values: Vec<Value>,
    /// Table position by value reference (u32::MAX where none): O(1) set/get.
    by_vr: Vec<u32>,
}

impl Values {
    /// Every variable at its start value (computed ones at zero / false / empty).
    pub fn new(vars: &'static [Variable]) -> Self {
        let values = vars
            .iter()
            .map(|v| match (&v.start, v.ty, v.dimension) {
                (_, VarType::Real, Some(_)) => Value::Reals(Vec::new()),
                (Start::Real(x), _, _) => Value::Real(*x),
                (Start::Int(x), _, _) => Value::Int(*x),
                (Start::Bool(x), _, _) => Value::Bool(*x),
                (Start::Str(s), _, _) => Value::Str((*s).to_string()),
                (Start::None, VarType::Real, _) => Value::Real(0.0),
                (Start::None, VarType::Integer | VarType::Count, _) => Value::Int(0),
                (Start::None, VarType::Boolean, _) => Value::Bool(false),
                (Start::None, VarType::String, _) => Value::Str(String::new()),
            })
            .collect();
        let max_vr = vars.iter().map(|v| v.vr as usize).max().unwrap_or(0);
        let mut by_vr = vec![u32::MAX; max_vr + 1];
        for (i, v) in vars.iter().enumerate() {
            by_vr[v.vr as usize] = i as u32;
        }
        Values { vars, values, by_vr }
    }

    pub fn table(&self) -> &'static [Variable] {
        self.vars
    }

    /// Position of a value reference in the table.
    pub fn index(&self, vr: u32) -> Option<usize> {
        match self.by_vr.get(vr as usize) {
            Some(&i) if i != u32::MAX => Some(i as usize),
            _ => None,
        }
    }

    pub fn variable(&self, vr: u32) -> Option<&'static Variable> {
        self.index(vr).map(|i| &self.vars[i])
    }

    pub fn get(&self, vr: u32) -> Option<&Value> {
        self.index(vr).map(|i| &self.values[i])
    }

    /// Stores a value; the caller has checked type and range.
    pub fn put(&mut self, vr: u32, value: Value) {
        if let Some(i) = self.index(vr) {
            self.values[i] = value;
        }
    }

    pub fn reals_mut(&mut self, vr: u32) -> Option<&mut Vec<f64>> {
        let i = self.index(vr)?;
        match &mut self.values[i] {
            Value::Reals(v) => Some(v),
            _ => None,
        }
    }

    pub fn real(&self, vr: u32) -> f64 {
        match self.get(vr) {
            Some(Value::Real(x)) => *x,
            _ => f64::NAN,
        }
    }

    pub fn int(&self, vr: u32) -> i64 {
        match self.get(vr) {
            Some(Value::Int(x)) => *x,
            _ => 0,
        }
    }

    pub fn bool(&self, vr: u32) -> bool {
        matches!(self.get(vr), Some(Value::Bool(true)))
    }

    pub fn string(&self, vr: u32) -> &str {
        match self.get(vr) {
            Some(Value::Str(s)) => s,
            _ => "",
        }
    }

    pub fn all(&self) -> impl Iterator<Item = (&'static Variable, &Value)> {
        self.vars.iter().zip(&self.values)
    }

    /// Replaces every value from a list in table order (deserialization).
    pub fn replace_all(&mut self, values: Vec<Value>) -> Result<(), String> {
        if values.len() != self.values.len() {
            return Err(format!("{} values for a table of {}", values.len(), self.values.len()));
        }
        self.values = values;
        Ok(())
    }

    /// Checks a value the host wants to set against the variable's declared range.
    pub fn check_range(var: &Variable, x: f64) -> Result<(), String> {
        if !x.is_finite() {
            return Err(format!("{} = {x} is not finite", var.name));
        }
        let lo_ok = var.min.is_none_or(|m| x >= m);
        let hi_ok = var.max.is_none_or(|m| x <= m);
        if lo_ok && hi_ok {
            Ok(())
        } else {
            let fmt = |b: Option<f64>, inf: &str| b.map_or(inf.to_string(), |v| format!("{v:e}"));
            Err(format!(
                "{} = {x:e} is outside its range [{}, {}]{}",
                var.name,
                fmt(var.min, "-inf"),
                fmt(var.max, "inf"),
                var.unit.map_or(String::new(), |u| format!(" {u}"))
            ))
        }
    }
}
