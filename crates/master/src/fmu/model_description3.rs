//! The modelDescription.xml of an FMI 3.0 FMU (FMI 3.0 §2.4), read with quick-xml +
//! serde and the same defences as 2.0 ([`crate::xml::from_str`]: no entities, no DTD, the
//! caller caps the size), into the [`ModelDescription`] shape the rest of the master
//! knows. That one shape is the design: parameters, connections, units, `info`,
//! `validate` and the schedule read one description, whichever standard it came from;
//! what only 3.0 has is kept beside it:
//!
//! - `instantiationToken` becomes [`ModelDescription::guid`] (the token the binary
//!   checks at instantiation, as the 2.0 GUID is);
//! - each typed variable element (`Float64`, `Float32`, `Int8` ... `UInt64`, `Boolean`,
//!   `String`, `Binary`, `Enumeration`) becomes a [`ScalarVariable`] whose 2.0 type
//!   element is the nearest one (Float* → Real, the sized integers → Integer, Binary its
//!   own [`VariableType::Binary`]), with its exact type in [`ScalarVariable::fmi3_type`],
//!   which picks the `fmi3Get*`/`fmi3Set*` function; FMI 3.0's defaults are applied
//!   (variability continuous for floats, discrete otherwise);
//! - `ModelStructure` by value reference (`Output`, `ContinuousStateDerivative`,
//!   `InitialUnknown`) becomes 2.0's index-based lists, and `derivative` (a value
//!   reference in 3.0) the index of the state;
//! - the CoSimulation attributes are read by the same struct as 2.0's (3.0's spellings
//!   as aliases), with `hasEventMode` and the early-return ones added.
//!
//! Refused with a message, not ignored: arrays (`<Dimension>`), Clock variables and
//! clocked variables (scheduled execution and clocked co-simulation are not imported),
//! a value reference used twice (3.0 makes them unique across all types), a
//! ModelStructure entry naming an unknown value reference.

use std::collections::HashMap;

use serde::Deserialize;

use super::model_description::*;
use crate::xml::Problem;

use super::fmi3_type::{float, integer};
pub use super::fmi3_type::{hex_bytes, Fmi3Type};

#[derive(Deserialize)]
#[serde(rename = "fmiModelDescription")]
struct Description3 {
    #[serde(rename = "@fmiVersion")]
    fmi_version: String,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@instantiationToken")]
    instantiation_token: String,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@author")]
    author: Option<String>,
    #[serde(rename = "@version")]
    version: Option<String>,
    #[serde(rename = "@generationTool")]
    generation_tool: Option<String>,
    #[serde(rename = "@generationDateAndTime")]
    generation_date_and_time: Option<String>,
    #[serde(rename = "@variableNamingConvention")]
    variable_naming_convention: Option<String>,
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<CoSimulation>,
    #[serde(rename = "ModelExchange")]
    model_exchange: Option<ModelExchange>,
    #[serde(rename = "UnitDefinitions", default)]
    unit_definitions: UnitDefinitions,
    #[serde(rename = "TypeDefinitions", default)]
    type_definitions: Children<TypeDefinition>,
    #[serde(rename = "LogCategories", default)]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables", default)]
    model_variables: Children<Variable>,
    #[serde(rename = "ModelStructure", default)]
    model_structure: Children<Structure>,
}

/// An element whose children are of several kinds in any order.
#[derive(Deserialize)]
struct Children<T> {
    #[serde(rename = "$value", default = "Vec::new")]
    items: Vec<T>,
}

impl<T> Default for Children<T> {
    fn default() -> Self {
        Children { items: Vec::new() }
    }
}

/// The element names of FMI 3.0's TypeDefinitions, which all end in `Type`.
#[derive(Deserialize)]
#[allow(clippy::enum_variant_names)]
enum TypeDefinition {
    Float32Type(TypeAttributes),
    Float64Type(TypeAttributes),
    Int8Type(TypeAttributes),
    UInt8Type(TypeAttributes),
    Int16Type(TypeAttributes),
    UInt16Type(TypeAttributes),
    Int32Type(TypeAttributes),
    UInt32Type(TypeAttributes),
    Int64Type(TypeAttributes),
    UInt64Type(TypeAttributes),
    BooleanType(TypeAttributes),
    StringType(TypeAttributes),
    BinaryType(TypeAttributes),
    EnumerationType(EnumerationType3),
    ClockType(TypeAttributes),
}

#[derive(Deserialize)]
struct TypeAttributes {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@quantity")]
    quantity: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
}

#[derive(Deserialize)]
struct EnumerationType3 {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "Item", default)]
    items: Vec<Item3>,
}

#[derive(Deserialize)]
struct Item3 {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@value")]
    value: i64,
    #[serde(rename = "@description")]
    description: Option<String>,
}

#[derive(Deserialize)]
enum Variable {
    Float32(Attributes),
    Float64(Attributes),
    Int8(Attributes),
    UInt8(Attributes),
    Int16(Attributes),
    UInt16(Attributes),
    Int32(Attributes),
    UInt32(Attributes),
    Int64(Attributes),
    UInt64(Attributes),
    Boolean(Attributes),
    String(Attributes),
    Binary(Attributes),
    Enumeration(Attributes),
    Clock(Attributes),
}

/// Every attribute of every variable element; numbers are kept as text and read in the
/// variable's own type.
#[derive(Deserialize)]
struct Attributes {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: Option<String>,
    #[serde(rename = "@causality")]
    causality: Option<String>,
    #[serde(
        rename = "@variability",
        default,
        deserialize_with = "optional_attribute"
    )]
    variability: Option<Variability>,
    #[serde(rename = "@initial", default, deserialize_with = "optional_attribute")]
    initial: Option<Initial>,
    #[serde(rename = "@canHandleMultipleSetPerTimeInstant")]
    can_handle_multiple_set_per_time_instant: Option<bool>,
    #[serde(rename = "@clocks")]
    clocks: Option<String>,
    #[serde(rename = "@declaredType")]
    declared_type: Option<String>,
    #[serde(rename = "@quantity")]
    quantity: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
    #[serde(rename = "@displayUnit")]
    display_unit: Option<String>,
    #[serde(rename = "@relativeQuantity", default)]
    relative_quantity: bool,
    #[serde(rename = "@unbounded", default)]
    unbounded: bool,
    #[serde(rename = "@min")]
    min: Option<String>,
    #[serde(rename = "@max")]
    max: Option<String>,
    #[serde(rename = "@nominal")]
    nominal: Option<f64>,
    #[serde(rename = "@start")]
    start: Option<String>,
    #[serde(rename = "@derivative")]
    derivative: Option<u32>,
    #[serde(rename = "@reinit", default)]
    reinit: bool,
    #[serde(rename = "@mimeType")]
    mime_type: Option<String>,
    #[serde(rename = "@maxSize")]
    max_size: Option<u64>,
    #[serde(rename = "Dimension", default)]
    dimensions: Vec<Ignored>,
    #[serde(rename = "Start", default)]
    starts: Vec<StartValue>,
}

#[derive(Deserialize)]
struct Ignored {}

#[derive(Deserialize)]
struct StartValue {
    #[serde(rename = "@value")]
    value: String,
}

#[derive(Deserialize)]
enum Structure {
    Output(Unknown3),
    ContinuousStateDerivative(Unknown3),
    ClockedState(Ignored),
    InitialUnknown(Unknown3),
    EventIndicator(Ignored),
}

#[derive(Deserialize)]
struct Unknown3 {
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@dependencies")]
    dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind")]
    dependencies_kind: Option<String>,
}

fn problem(reason: String) -> Problem {
    Problem { at: None, reason }
}

/// Parses an FMI 3.0 description into the common shape (see the module doc).
pub fn parse(xml: &str) -> Result<ModelDescription, Problem> {
    let d: Description3 = crate::xml::from_str(xml)?;
    let mut by_reference: HashMap<u32, usize> = HashMap::new();
    for (i, v) in d.model_variables.items.iter().enumerate() {
        let a = v.attributes();
        if let Some(first) = by_reference.insert(a.value_reference, i) {
            let first = d.model_variables.items[first].attributes();
            return Err(problem(format!("variables {:?} and {:?} share value reference {}: FMI 3.0 value references are unique across all variables", first.name, a.name, a.value_reference)));
        }
    }
    let index_of = |vr: u32, what: &str| {
        by_reference.get(&vr).map(|i| i + 1).ok_or_else(|| {
            problem(format!(
                "{what} names value reference {vr}, which no variable has"
            ))
        })
    };
    let variables = d
        .model_variables
        .items
        .iter()
        .map(|v| variable(v, &index_of))
        .collect::<Result<Vec<_>, _>>()?;
    let model_structure = structure(&d.model_structure.items, &index_of)?;
    Ok(ModelDescription {
        fmi_version: d.fmi_version,
        model_name: d.model_name,
        guid: d.instantiation_token,
        description: d.description,
        author: d.author,
        version: d.version,
        generation_tool: d.generation_tool,
        generation_date_and_time: d.generation_date_and_time,
        variable_naming_convention: d.variable_naming_convention,
        number_of_event_indicators: None,
        co_simulation: d.co_simulation,
        model_exchange: d.model_exchange,
        unit_definitions: d.unit_definitions,
        type_definitions: type_definitions(d.type_definitions.items),
        log_categories: d.log_categories,
        default_experiment: d.default_experiment,
        vendor_annotations: VendorAnnotations::default(),
        model_variables: ModelVariables { variables },
        model_structure,
    })
}

impl Variable {
    fn attributes(&self) -> &Attributes {
        self.typed().1
    }

    /// The exact type (`None` for a Clock) and the attributes.
    fn typed(&self) -> (Option<Fmi3Type>, &Attributes) {
        use Fmi3Type as T;
        match self {
            Variable::Float32(a) => (Some(T::Float32), a),
            Variable::Float64(a) => (Some(T::Float64), a),
            Variable::Int8(a) => (Some(T::Int8), a),
            Variable::UInt8(a) => (Some(T::UInt8), a),
            Variable::Int16(a) => (Some(T::Int16), a),
            Variable::UInt16(a) => (Some(T::UInt16), a),
            Variable::Int32(a) => (Some(T::Int32), a),
            Variable::UInt32(a) => (Some(T::UInt32), a),
            Variable::Int64(a) => (Some(T::Int64), a),
            Variable::UInt64(a) => (Some(T::UInt64), a),
            Variable::Boolean(a) => (Some(T::Boolean), a),
            Variable::String(a) => (Some(T::String), a),
            Variable::Binary(a) => (Some(T::Binary), a),
            Variable::Enumeration(a) => (Some(T::Enumeration), a),
            Variable::Clock(a) => (None, a),
        }
    }
}

/// A variable's causality; FMI 3.0's structuralParameter is read as a parameter.
fn causality(text: Option<&str>, name: &str) -> Result<Causality, Problem> {
    match text.unwrap_or("local") {
        "structuralParameter" => Ok(Causality::Parameter),
        other => other
            .parse()
            .map_err(|e| problem(format!("variable {name:?}: {e}"))),
    }
}

fn variable(
    v: &Variable,
    index_of: &dyn Fn(u32, &str) -> Result<usize, Problem>,
) -> Result<ScalarVariable, Problem> {
    let (t, a) = v.typed();
    let name = &a.name;
    let Some(t) = t else {
        return Err(problem(format!("variable {name:?} is a Clock: FMI 3.0 clocks (clocked co-simulation, scheduled execution) are not supported by this master")));
    };
    if !a.dimensions.is_empty() {
        return Err(problem(format!(
            "variable {name:?} is an array (<Dimension>): FMI 3.0 arrays are not supported by this master"
        )));
    }
    if a.clocks.is_some() {
        return Err(problem(format!("variable {name:?} is clocked (clocks=...): FMI 3.0 clocks are not supported by this master")));
    }
    let what = format!("variable {name:?}");
    let start_text = a
        .start
        .clone()
        .or_else(|| a.starts.first().map(|s| s.value.clone()));
    if a.starts.len() > 1
        || start_text
            .as_deref()
            .is_some_and(|s| s.split_whitespace().count() > 1 && t != Fmi3Type::String)
    {
        return Err(problem(format!(
            "{what} has several start values: FMI 3.0 arrays are not supported by this master"
        )));
    }
    let mut sv = ScalarVariable {
        name: name.clone(),
        value_reference: a.value_reference,
        description: a.description.clone(),
        causality: causality(a.causality.as_deref(), name)?,
        variability: a.variability.unwrap_or(match t.base() {
            VariableType::Real => Variability::Continuous,
            _ => Variability::Discrete,
        }),
        initial: a.initial,
        can_handle_multiple_set_per_time_instant: a.can_handle_multiple_set_per_time_instant,
        real: None,
        integer: None,
        boolean: None,
        string: None,
        enumeration: None,
        binary: None,
        fmi3_type: Some(t),
        wide_start: None,
    };
    if a.causality.as_deref() == Some("structuralParameter") && a.variability.is_none() {
        sv.variability = Variability::Fixed;
    }
    typed_attributes(&mut sv, t, a, start_text, &what, index_of)?;
    Ok(sv)
}

/// The type element of `sv` (2.0's Real, Integer, ... attributes) from `a`, read in the
/// variable's own type `t`.
fn typed_attributes(
    sv: &mut ScalarVariable,
    t: Fmi3Type,
    a: &Attributes,
    start_text: Option<String>,
    what: &str,
    index_of: &dyn Fn(u32, &str) -> Result<usize, Problem>,
) -> Result<(), Problem> {
    match t.base() {
        VariableType::Real => {
            sv.real = Some(RealAttributes {
                declared_type: a.declared_type.clone(),
                quantity: a.quantity.clone(),
                unit: a.unit.clone(),
                display_unit: a.display_unit.clone(),
                relative_quantity: a.relative_quantity,
                min: float(&a.min, t, what)?,
                max: float(&a.max, t, what)?,
                nominal: a.nominal,
                start: float(&start_text, t, what)?,
                unbounded: a.unbounded,
                derivative: a
                    .derivative
                    .map(|vr| index_of(vr, &format!("{what}'s derivative")).map(|i| i as u32))
                    .transpose()?,
                reinit: a.reinit,
            })
        }
        VariableType::Integer | VariableType::Enumeration => {
            let attributes = IntegerAttributes {
                declared_type: a.declared_type.clone(),
                quantity: a.quantity.clone(),
                min: integer(&a.min, t, what)?,
                max: integer(&a.max, t, what)?,
                start: integer(&start_text, t, what)?,
            };
            if attributes.start.is_none() {
                sv.wide_start = start_text.clone();
            }
            if t == Fmi3Type::Enumeration {
                sv.enumeration = Some(attributes);
            } else {
                sv.integer = Some(attributes);
            }
        }
        VariableType::Boolean => {
            let start = match start_text.as_deref().map(str::trim) {
                None => None,
                Some("true" | "1") => Some(true),
                Some("false" | "0") => Some(false),
                Some(other) => return Err(problem(format!("{what}: {other:?} is not a Boolean"))),
            };
            sv.boolean = Some(BooleanAttributes {
                declared_type: a.declared_type.clone(),
                start,
            })
        }
        VariableType::String => {
            sv.string = Some(StringAttributes {
                declared_type: a.declared_type.clone(),
                start: start_text,
            })
        }
        VariableType::Binary => {
            sv.binary = Some(BinaryAttributes {
                declared_type: a.declared_type.clone(),
                mime_type: a.mime_type.clone(),
                max_size: a.max_size,
                start: start_text
                    .map(|s| {
                        hex_bytes(&s)
                            .ok_or_else(|| problem(format!("{what}: {s:?} is no hexBinary")))
                    })
                    .transpose()?,
            })
        }
    }
    Ok(())
}

fn type_definitions(items: Vec<TypeDefinition>) -> TypeDefinitions {
    let simple = |a: TypeAttributes, real: bool| SimpleType {
        name: a.name,
        description: a.description,
        real: real.then(|| RealAttributes {
            quantity: a.quantity.clone(),
            unit: a.unit.clone(),
            ..RealAttributes::default()
        }),
        integer: (!real).then(|| IntegerAttributes {
            quantity: a.quantity,
            ..IntegerAttributes::default()
        }),
        boolean: None,
        string: None,
        enumeration: None,
    };
    let simple_types = items
        .into_iter()
        .map(|t| match t {
            TypeDefinition::Float32Type(a) | TypeDefinition::Float64Type(a) => simple(a, true),
            TypeDefinition::EnumerationType(e) => SimpleType {
                name: e.name,
                description: e.description,
                real: None,
                integer: None,
                boolean: None,
                string: None,
                enumeration: Some(EnumerationType {
                    items: e
                        .items
                        .into_iter()
                        .filter_map(|i| {
                            Some(EnumerationItem {
                                name: i.name,
                                value: i32::try_from(i.value).ok()?,
                                description: i.description,
                            })
                        })
                        .collect(),
                }),
            },
            TypeDefinition::Int8Type(a)
            | TypeDefinition::UInt8Type(a)
            | TypeDefinition::Int16Type(a)
            | TypeDefinition::UInt16Type(a)
            | TypeDefinition::Int32Type(a)
            | TypeDefinition::UInt32Type(a)
            | TypeDefinition::Int64Type(a)
            | TypeDefinition::UInt64Type(a)
            | TypeDefinition::BooleanType(a)
            | TypeDefinition::StringType(a)
            | TypeDefinition::BinaryType(a)
            | TypeDefinition::ClockType(a) => simple(a, false),
        })
        .collect();
    TypeDefinitions { simple_types }
}

fn structure(
    items: &[Structure],
    index_of: &dyn Fn(u32, &str) -> Result<usize, Problem>,
) -> Result<ModelStructure, Problem> {
    let mut s = ModelStructure::default();
    for item in items {
        let (list, u, what) =
            match item {
                Structure::Output(u) => (&mut s.outputs, u, "ModelStructure/Output"),
                Structure::ContinuousStateDerivative(u) => (
                    &mut s.derivatives,
                    u,
                    "ModelStructure/ContinuousStateDerivative",
                ),
                Structure::InitialUnknown(u) => {
                    (&mut s.initial_unknowns, u, "ModelStructure/InitialUnknown")
                }
                Structure::ClockedState(_) => return Err(problem(
                    "ModelStructure/ClockedState: FMI 3.0 clocks are not supported by this master"
                        .into(),
                )),
                Structure::EventIndicator(_) => continue,
            };
        let dependencies = match &u.dependencies {
            None => None,
            Some(text) => Some(
                text.split_whitespace()
                    .map(|t| {
                        let vr = t.parse::<u32>().map_err(|_| {
                            problem(format!("{what}: dependency {t:?} is not a value reference"))
                        })?;
                        index_of(vr, what).map(|i| i.to_string())
                    })
                    .collect::<Result<Vec<_>, _>>()?
                    .join(" "),
            ),
        };
        list.unknowns.push(Unknown {
            index: index_of(u.value_reference, what)?,
            dependencies,
            dependencies_kind: u.dependencies_kind.clone(),
        });
    }
    Ok(s)
}

#[cfg(test)]
#[path = "model_description3_tests.rs"]
mod tests;
