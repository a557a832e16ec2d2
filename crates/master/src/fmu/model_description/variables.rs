//! The ModelVariables of a model description: each ScalarVariable with its causality,
//! variability and `initial` (the standard's defaults when absent) and its type element,
//! and the typed values read from them.

use serde::Deserialize;

use super::{attribute, optional_attribute, Causality, Initial, Variability};

fn default_causality() -> Causality {
    Causality::Local
}

fn default_variability() -> Variability {
    Variability::Continuous
}
#[derive(Clone, Debug, Default, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

#[derive(Clone, Debug, Deserialize)]
pub struct ScalarVariable {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(rename = "@description")]
    pub description: Option<String>,
    #[serde(
        rename = "@causality",
        default = "default_causality",
        deserialize_with = "attribute"
    )]
    pub causality: Causality,
    #[serde(
        rename = "@variability",
        default = "default_variability",
        deserialize_with = "attribute"
    )]
    pub variability: Variability,
    #[serde(rename = "@initial", default, deserialize_with = "optional_attribute")]
    pub initial: Option<Initial>,
    #[serde(rename = "@canHandleMultipleSetPerTimeInstant")]
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    #[serde(rename = "Real")]
    pub real: Option<RealAttributes>,
    #[serde(rename = "Integer")]
    pub integer: Option<IntegerAttributes>,
    #[serde(rename = "Boolean")]
    pub boolean: Option<BooleanAttributes>,
    #[serde(rename = "String")]
    pub string: Option<StringAttributes>,
    #[serde(rename = "Enumeration")]
    pub enumeration: Option<IntegerAttributes>,
    /// FMI 3.0: a Binary variable (FMI 2.0 has none).
    #[serde(skip)]
    pub binary: Option<BinaryAttributes>,
    /// FMI 3.0: the variable's own type (Float32, Int8, ...), which picks its
    /// `fmi3Get*`/`fmi3Set*`; `None` in an FMI 2.0 description.
    #[serde(skip)]
    pub fmi3_type: Option<crate::fmu::model_description3::Fmi3Type>,
    /// FMI 3.0: the start of a 64-bit (or UInt32) integer beyond the master's 32-bit
    /// Integer, as written (the variable has a start, which [`ScalarVariable::start`]
    /// cannot carry).
    #[serde(skip)]
    pub wide_start: Option<String>,
}

/// FMI 3.0 Binary: the start value's bytes (from its hexadecimal form).
#[derive(Clone, Debug, Default)]
pub struct BinaryAttributes {
    pub declared_type: Option<String>,
    pub mime_type: Option<String>,
    pub max_size: Option<u64>,
    pub start: Option<Vec<u8>>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct RealAttributes {
    #[serde(rename = "@declaredType")]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity")]
    pub quantity: Option<String>,
    #[serde(rename = "@unit")]
    pub unit: Option<String>,
    #[serde(rename = "@displayUnit")]
    pub display_unit: Option<String>,
    #[serde(rename = "@relativeQuantity", default)]
    pub relative_quantity: bool,
    #[serde(rename = "@min")]
    pub min: Option<f64>,
    #[serde(rename = "@max")]
    pub max: Option<f64>,
    #[serde(rename = "@nominal")]
    pub nominal: Option<f64>,
    #[serde(rename = "@start")]
    pub start: Option<f64>,
    #[serde(rename = "@unbounded", default)]
    pub unbounded: bool,
    #[serde(rename = "@derivative")]
    pub derivative: Option<u32>,
    #[serde(rename = "@reinit", default)]
    pub reinit: bool,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct IntegerAttributes {
    #[serde(rename = "@declaredType")]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity")]
    pub quantity: Option<String>,
    #[serde(rename = "@min")]
    pub min: Option<i32>,
    #[serde(rename = "@max")]
    pub max: Option<i32>,
    #[serde(rename = "@start")]
    pub start: Option<i32>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct BooleanAttributes {
    #[serde(rename = "@declaredType")]
    pub declared_type: Option<String>,
    #[serde(rename = "@start")]
    pub start: Option<bool>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct StringAttributes {
    #[serde(rename = "@declaredType")]
    pub declared_type: Option<String>,
    #[serde(rename = "@start")]
    pub start: Option<String>,
}

/// The base type of a variable: which `fmi2Get*`/`fmi2Set*` family reaches it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VariableType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
    /// FMI 3.0 only.
    Binary,
}

impl VariableType {
    pub fn name(self) -> &'static str {
        match self {
            VariableType::Real => "Real",
            VariableType::Integer => "Integer",
            VariableType::Boolean => "Boolean",
            VariableType::String => "String",
            VariableType::Enumeration => "Enumeration",
            VariableType::Binary => "Binary",
        }
    }

    /// Integer and Enumeration share `fmi2GetInteger`/`fmi2SetInteger`.
    pub fn is_integer_like(self) -> bool {
        matches!(self, VariableType::Integer | VariableType::Enumeration)
    }
}

/// A start value in its own type.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
    /// FMI 3.0 Binary.
    Binary(Vec<u8>),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Boolean(b) => write!(f, "{b}"),
            Value::String(s) => write!(f, "{s:?}"),
            Value::Binary(b) => b.iter().try_for_each(|x| write!(f, "{x:02x}")),
        }
    }
}

impl ScalarVariable {
    /// The type element; `None` when the variable has none (or several), which
    /// [`crate::fmu::validate`] reports.
    pub fn variable_type(&self) -> Option<VariableType> {
        let kinds = [
            (self.real.is_some(), VariableType::Real),
            (self.integer.is_some(), VariableType::Integer),
            (self.boolean.is_some(), VariableType::Boolean),
            (self.string.is_some(), VariableType::String),
            (self.enumeration.is_some(), VariableType::Enumeration),
            (self.binary.is_some(), VariableType::Binary),
        ];
        let mut present = kinds.iter().filter(|(p, _)| *p).map(|(_, k)| *k);
        match (present.next(), present.next()) {
            (Some(k), None) => Some(k),
            _ => None,
        }
    }

    pub fn start(&self) -> Option<Value> {
        if let Some(r) = &self.real {
            return r.start.map(Value::Real);
        }
        if let Some(i) = self.integer.as_ref().or(self.enumeration.as_ref()) {
            return i.start.map(Value::Integer);
        }
        if let Some(b) = &self.boolean {
            return b.start.map(Value::Boolean);
        }
        if let Some(b) = &self.binary {
            return b.start.clone().map(Value::Binary);
        }
        self.string
            .as_ref()
            .and_then(|s| s.start.clone().map(Value::String))
    }

    pub fn unit(&self) -> Option<&str> {
        self.real.as_ref().and_then(|r| r.unit.as_deref())
    }

    pub fn declared_type(&self) -> Option<&str> {
        let r = self.real.as_ref().and_then(|r| r.declared_type.as_deref());
        let i = self
            .integer
            .as_ref()
            .or(self.enumeration.as_ref())
            .and_then(|i| i.declared_type.as_deref());
        let b = self
            .boolean
            .as_ref()
            .and_then(|b| b.declared_type.as_deref());
        let s = self
            .string
            .as_ref()
            .and_then(|s| s.declared_type.as_deref());
        let x = self
            .binary
            .as_ref()
            .and_then(|x| x.declared_type.as_deref());
        r.or(i).or(b).or(s).or(x)
    }

    /// `initial` as the standard defaults it from causality and variability (Table of
    /// FMI 2.0 §2.2.7) when the attribute is absent.
    pub fn effective_initial(&self) -> Option<Initial> {
        if self.initial.is_some() {
            return self.initial;
        }
        use Causality::*;
        use Variability::*;
        match (self.causality, self.variability) {
            (Parameter, _) | (_, Constant) => Some(Initial::Exact),
            (CalculatedParameter, _) | (Output, _) | (Local, _) => Some(Initial::Calculated),
            _ => None,
        }
    }
}
