//! The FMI 3.0 modelDescription.xml, generated from the same declarations as the 2.0 one
//! ([`crate::description`]).
//!
//! What differs from 2.0: `instantiationToken` instead of `guid` (the same scheme: a UUID
//! v5 of the description with a placeholder token, so it changes exactly when the 3.0
//! interface does); typed variable elements (`Float64`, `Int32`, `Boolean`, `String`
//! with a `<Start value>` child) in place of ScalarVariable; the independent variable
//! `time`; value references unique across types ([`crate::vr3`]); ModelStructure by value
//! reference (`<Output valueReference=".." dependencies=""/>`, `<InitialUnknown>` with the
//! same precise dependencies as 2.0); and the choices' vendor annotation in the
//! top-level `<Annotations>` element that replaces VendorAnnotations, with the same
//! content: `<Annotation type="org.tunnel-cosim"><IntegerChoices><Variable name=..>
//! <Item name value description/>...`.

use serde::Serialize;

use crate::description::{
    cached_uuid, described, items_xml, log_categories, render, unit_definitions, ChoicesXml,
    DefaultExperiment, IntegerChoicesXml, LogCategories, UnitDefinitions, UuidCache, CHOICES_TOOL,
};
use crate::model::Model;
use crate::variable::{Causality, Initial, Kind, Start, Variability, Variable};
use crate::vr3;

const TOKEN_PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";
const TOKEN_NAMESPACE: uuid::Uuid =
    uuid::Uuid::from_u128(0x3f6c_0a51_9d24_4b7e_8e61_2c4b_d0a9_13f3);

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct Fmd3 {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@instantiationToken")]
    token: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'static str,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation3,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: UnitDefinitions,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables3,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure3,
    #[serde(rename = "Annotations", skip_serializing_if = "Option::is_none")]
    annotations: Option<Annotations>,
}

#[derive(Serialize)]
struct CoSimulation3 {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canGetAndSetFMUState")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUState")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivatives")]
    directional_derivatives: bool,
    #[serde(rename = "@providesAdjointDerivatives")]
    adjoint_derivatives: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@providesIntermediateUpdate")]
    intermediate_update: bool,
    #[serde(rename = "@mightReturnEarlyFromDoStep")]
    early_return: bool,
    #[serde(rename = "@hasEventMode")]
    has_event_mode: bool,
}

#[derive(Serialize)]
struct ModelVariables3 {
    #[serde(rename = "$value")]
    variables: Vec<Var3>,
}

/// One variable element; the variant names the element (`<Float64 .../>`).
#[derive(Serialize)]
enum Var3 {
    Float64(VarXml),
    Int32(VarXml),
    Boolean(VarXml),
    String(VarXml),
}

/// The attributes of every typed variable element; those a type lacks stay None.
#[derive(Serialize, Default)]
struct VarXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: String,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    unit: Option<&'static str>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<Number>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<Number>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<Number>,
    /// A String's start value (FMI 3.0: a child element, one per array element).
    #[serde(rename = "Start", skip_serializing_if = "Option::is_none")]
    string_start: Option<StringStart>,
}

/// A numeric or Boolean attribute value, written as 2.0 writes it.
#[derive(Serialize)]
#[serde(untagged)]
enum Number {
    Float(f64),
    Int(i32),
    Bool(bool),
}

#[derive(Serialize)]
struct StringStart {
    #[serde(rename = "@value")]
    value: &'static str,
}

#[derive(Serialize)]
struct ModelStructure3 {
    #[serde(rename = "Output")]
    outputs: Vec<Unknown3>,
    #[serde(rename = "InitialUnknown")]
    initial_unknowns: Vec<Unknown3>,
}

#[derive(Serialize)]
struct Unknown3 {
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
}

#[derive(Serialize)]
struct Annotations {
    #[serde(rename = "Annotation")]
    annotations: Vec<AnnotationXml>,
}

#[derive(Serialize)]
struct AnnotationXml {
    #[serde(rename = "@type")]
    kind: &'static str,
    #[serde(rename = "IntegerChoices")]
    choices: IntegerChoicesXml,
}

/// The FMI 3.0 value reference of a declared variable.
pub fn value_reference(v: &Variable) -> u32 {
    vr3::encode(v.kind.store(), v.vr)
}

fn time_variable() -> Var3 {
    Var3::Float64(VarXml {
        name: "time",
        value_reference: vr3::TIME,
        description: "Simulation time".to_owned(),
        causality: Causality::Independent.as_str(),
        variability: Variability::Continuous.as_str(),
        unit: Some("s"),
        ..VarXml::default()
    })
}

fn variable(v: &Variable) -> Var3 {
    let mut x = VarXml {
        name: v.name,
        value_reference: value_reference(v),
        description: described(v),
        causality: v.causality.as_str(),
        variability: v.variability.as_str(),
        initial: v
            .initial
            .filter(|_| v.causality != Causality::Input)
            .map(Initial::as_str),
        ..VarXml::default()
    };
    match (v.kind, v.start) {
        (Kind::Real, start) => {
            x.unit = v.unit;
            x.min = v.min.map(Number::Float);
            x.max = v.max.map(Number::Float);
            x.start = match start {
                Start::Real(s) => Some(Number::Float(s)),
                _ => None,
            };
            Var3::Float64(x)
        }
        (Kind::Integer | Kind::Choice(_) | Kind::Enumeration(_), start) => {
            x.min = v.min.map(|m| Number::Int(m as i32));
            x.max = v.max.map(|m| Number::Int(m as i32));
            x.start = match start {
                Start::Integer(s) => Some(Number::Int(s)),
                _ => None,
            };
            Var3::Int32(x)
        }
        (Kind::Boolean, start) => {
            x.start = match start {
                Start::Boolean(s) => Some(Number::Bool(s)),
                _ => None,
            };
            Var3::Boolean(x)
        }
        (Kind::String, start) => {
            x.string_start = match start {
                Start::String(s) => Some(StringStart { value: s }),
                _ => None,
            };
            Var3::String(x)
        }
    }
}

/// Outputs (their direct feedthrough, `dependencies=""` for none, as in 2.0) and
/// InitialUnknowns with each calculated output's declared initial dependencies, by value
/// reference.
fn model_structure(vars: &[Variable]) -> ModelStructure3 {
    let vr_of = |name: &str| {
        vars.iter()
            .find(|k| k.name == name)
            .map(value_reference)
            .unwrap_or_else(|| panic!("unknown dependency {name}"))
    };
    let refs = |names: &[&str]| {
        let mut refs: Vec<u32> = names.iter().map(|n| vr_of(n)).collect();
        refs.sort_unstable();
        refs.dedup();
        let refs: Vec<String> = refs.iter().map(u32::to_string).collect();
        refs.join(" ")
    };
    let outputs = vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| Unknown3 {
            value_reference: value_reference(v),
            dependencies: Some(v.feedthrough.map_or_else(String::new, refs)),
        })
        .collect();
    let initial_unknowns = vars
        .iter()
        .filter(|v| {
            (v.causality == Causality::Output && v.initial != Some(Initial::Exact))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|v| {
            let dependencies = v.initial_dependencies.map(refs);
            Unknown3 {
                value_reference: value_reference(v),
                dependencies,
            }
        })
        .collect();
    ModelStructure3 {
        outputs,
        initial_unknowns,
    }
}

fn annotations(vars: &[Variable]) -> Option<Annotations> {
    let choices: Vec<ChoicesXml> = vars
        .iter()
        .filter_map(|v| match v.kind {
            Kind::Choice(e) => Some(ChoicesXml {
                variable: v.name,
                items: items_xml(e),
            }),
            _ => None,
        })
        .collect();
    (!choices.is_empty()).then(|| Annotations {
        annotations: vec![AnnotationXml {
            kind: CHOICES_TOOL,
            choices: IntegerChoicesXml { variables: choices },
        }],
    })
}

/// FMI 3.0 exports what 2.0 does except enumerations: FMI 3.0 reads and writes them with
/// fmi3GetInt64/fmi3SetInt64, which this layer does not offer (our selectors are
/// [`Kind::Choice`] Integers since issue 19).
pub fn check_fmi3<M: Model>() -> Result<(), String> {
    match M::VARIABLES
        .iter()
        .find(|v| matches!(v.kind, Kind::Enumeration(_)))
    {
        Some(v) => Err(format!(
            "variable {}: enumerations are not exported as FMI 3.0; declare a choice (Kind::Choice)",
            v.name
        )),
        None => Ok(()),
    }
}

fn build<M: Model>(token: String) -> Fmd3 {
    let vars = M::VARIABLES;
    let mut units: Vec<&'static str> = vars.iter().filter_map(|v| v.unit).collect();
    units.push("s");
    let mut variables = vec![time_variable()];
    variables.extend(vars.iter().map(variable));
    Fmd3 {
        fmi_version: "3.0",
        model_name: M::INFO.identifier,
        token,
        description: M::INFO.description,
        generation_tool: concat!("fmi2-export ", env!("CARGO_PKG_VERSION")),
        naming: "flat",
        co_simulation: CoSimulation3 {
            model_identifier: M::INFO.identifier,
            needs_execution_tool: false,
            once_per_process: false,
            get_set_state: true,
            serialize_state: true,
            directional_derivatives: false,
            adjoint_derivatives: false,
            variable_step: true,
            max_output_derivative_order: 0,
            intermediate_update: false,
            early_return: false,
            has_event_mode: false,
        },
        unit_definitions: unit_definitions(units),
        log_categories: log_categories::<M>("fmi3"),
        default_experiment: DefaultExperiment {
            start_time: M::INFO.start_time,
            stop_time: M::INFO.stop_time,
            step_size: M::INFO.step_size,
        },
        model_variables: ModelVariables3 { variables },
        model_structure: model_structure(vars),
        annotations: annotations(vars),
    }
}

/// The instantiationToken of model `M`: UUID v5 of its FMI 3.0 description with a
/// placeholder token, computed once per process and model.
pub fn instantiation_token<M: Model>() -> String {
    static CACHE: UuidCache = UuidCache::new();
    cached_uuid(&CACHE, M::INFO.identifier, &TOKEN_NAMESPACE, || {
        render(&build::<M>(TOKEN_PLACEHOLDER.to_owned()))
    })
}

/// The complete FMI 3.0 modelDescription.xml of model `M`.
pub fn model_description3<M: Model>() -> String {
    render(&build::<M>(instantiation_token::<M>()))
}
