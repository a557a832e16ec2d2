//! modelDescription.xml, generated from a model's declarations.
//!
//! The GUID is a name-based UUID (v5) of the description itself with a placeholder GUID,
//! so it changes exactly when the interface changes and the binary can compute the same
//! value to check `fmi2Instantiate`'s `fmuGUID` without a build step. No generation date is
//! written, so the committed files are reproducible.

use serde::Serialize;

use crate::model::Model;
use crate::units;
use crate::variable::{Causality, EnumType, Initial, Kind, Start, Variable};

/// Log categories every FMU of ours declares, in [`crate::logger::Category`]'s order and
/// then `logAll`; `fmi2SetDebugLogging` and `fmi3SetDebugLogging` accept these names.
pub const LOG_CATEGORIES: &[&str] = &[
    "logEvents",
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
    "logAll",
];

/// The LogCategories of model `M`'s modelDescription.xml. `fmi` ("fmi2", "fmi3") names
/// the statuses; logEvents says what is logged there: the layer's events and the model's
/// own ([`Model::EVENTS`]). Warnings, clamped inputs among them, are logStatusWarning.
pub(crate) fn log_categories<M: Model>(fmi: &str) -> LogCategories {
    let own = match M::EVENTS {
        "" => String::new(),
        events => format!("; from {}: {events}", M::INFO.identifier),
    };
    let description = |name: &str| {
        match name {
        "logEvents" => format!("Events, logged with debug logging on: initialization done, a step no longer than the rounding of the master's clock (the time moves, the model does not step){own}"),
        "logAll" => "Every message".to_owned(),
        status => format!(
            "Calls that returned {fmi}{}",
            status.trim_start_matches("logStatus")
        ),
    }
    };
    LogCategories {
        categories: LOG_CATEGORIES
            .iter()
            .map(|&name| CategoryXml {
                name,
                description: description(name),
            })
            .collect(),
    }
}

const GUID_PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";
const GUID_NAMESPACE: uuid::Uuid = uuid::Uuid::from_u128(0x6d1f_55b2_8a57_4c6e_9b0e_5f3a_c1d2_7e40);

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct Fmd {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'static str,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(
        rename = "UnitDefinitions",
        skip_serializing_if = "UnitDefinitions::is_empty"
    )]
    unit_definitions: UnitDefinitions,
    #[serde(
        rename = "TypeDefinitions",
        skip_serializing_if = "TypeDefinitions::is_empty"
    )]
    type_definitions: TypeDefinitions,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(
        rename = "VendorAnnotations",
        skip_serializing_if = "VendorAnnotations::is_empty"
    )]
    vendor_annotations: VendorAnnotations,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    asynchronous: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_management: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
pub(crate) struct UnitDefinitions {
    #[serde(rename = "Unit")]
    pub(crate) units: Vec<UnitXml>,
}

impl UnitDefinitions {
    fn is_empty(&self) -> bool {
        self.units.is_empty()
    }
}

#[derive(Serialize)]
pub(crate) struct UnitXml {
    #[serde(rename = "@name")]
    pub(crate) name: &'static str,
    #[serde(rename = "BaseUnit")]
    pub(crate) base: BaseUnit,
}

#[derive(Serialize)]
pub(crate) struct BaseUnit {
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    pub(crate) m: i32,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    pub(crate) s: i32,
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    pub(crate) kg: i32,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    pub(crate) rad: i32,
}

fn is_zero(x: &i32) -> bool {
    *x == 0
}

#[derive(Serialize)]
struct TypeDefinitions {
    #[serde(rename = "SimpleType")]
    types: Vec<SimpleType>,
}

impl TypeDefinitions {
    fn is_empty(&self) -> bool {
        self.types.is_empty()
    }
}

#[derive(Serialize)]
pub(crate) struct SimpleType {
    #[serde(rename = "@name")]
    pub(crate) name: &'static str,
    #[serde(rename = "@description")]
    pub(crate) description: &'static str,
    #[serde(rename = "Enumeration")]
    pub(crate) enumeration: EnumerationXml,
}

#[derive(Serialize)]
pub(crate) struct EnumerationXml {
    #[serde(rename = "Item")]
    pub(crate) items: Vec<ItemXml>,
}

#[derive(Serialize)]
pub(crate) struct ItemXml {
    #[serde(rename = "@name")]
    pub(crate) name: &'static str,
    #[serde(rename = "@value")]
    pub(crate) value: i32,
    #[serde(rename = "@description")]
    pub(crate) description: &'static str,
}

#[derive(Serialize)]
pub(crate) struct LogCategories {
    #[serde(rename = "Category")]
    pub(crate) categories: Vec<CategoryXml>,
}

#[derive(Serialize)]
pub(crate) struct CategoryXml {
    #[serde(rename = "@name")]
    pub(crate) name: &'static str,
    #[serde(rename = "@description")]
    pub(crate) description: String,
}

#[derive(Serialize)]
pub(crate) struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    pub(crate) start_time: f64,
    #[serde(rename = "@stopTime")]
    pub(crate) stop_time: f64,
    #[serde(rename = "@stepSize")]
    pub(crate) step_size: f64,
}

/// The tool annotation that names the values of our [`Kind::Choice`] Integers:
/// `<Tool name="org.tunnel-cosim"><IntegerChoices><Variable name="scene"><Item
/// name="single" value="1" description="..."/>...`. Other tools skip it (FMI 2.0 §2.2.6).
pub const CHOICES_TOOL: &str = "org.tunnel-cosim";

#[derive(Serialize)]
struct VendorAnnotations {
    #[serde(rename = "Tool")]
    tools: Vec<ToolXml>,
}

impl VendorAnnotations {
    fn is_empty(&self) -> bool {
        self.tools.is_empty()
    }
}

/// FMI 2.0's schema allows one element in a Tool: `IntegerChoices`, holding a
/// `Variable` per choice.
#[derive(Serialize)]
struct ToolXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "IntegerChoices")]
    choices: IntegerChoicesXml,
}

#[derive(Serialize)]
pub(crate) struct IntegerChoicesXml {
    #[serde(rename = "Variable")]
    pub(crate) variables: Vec<ChoicesXml>,
}

#[derive(Serialize)]
pub(crate) struct ChoicesXml {
    #[serde(rename = "@name")]
    pub(crate) variable: &'static str,
    #[serde(rename = "Item")]
    pub(crate) items: Vec<ItemXml>,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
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
    #[serde(rename = "$value")]
    type_element: TypeElement,
}

#[derive(Serialize)]
enum TypeElement {
    Real {
        #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
        unit: Option<&'static str>,
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<f64>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<f64>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<f64>,
    },
    Integer {
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<i32>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<i32>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
    Boolean {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<bool>,
    },
    String {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<&'static str>,
    },
    Enumeration {
        #[serde(rename = "@declaredType")]
        declared_type: &'static str,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs", skip_serializing_if = "Unknowns::is_empty")]
    outputs: Unknowns,
    #[serde(rename = "InitialUnknowns", skip_serializing_if = "Unknowns::is_empty")]
    initial_unknowns: Unknowns,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

impl Unknowns {
    fn is_empty(&self) -> bool {
        self.unknowns.is_empty()
    }
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
}

fn type_element(v: &Variable) -> TypeElement {
    let int_bound = |b: Option<f64>| b.map(|x| x as i32);
    match (v.kind, v.start) {
        (Kind::Real, s) => TypeElement::Real {
            unit: v.unit,
            min: v.min,
            max: v.max,
            start: if let Start::Real(x) = s {
                Some(x)
            } else {
                None
            },
        },
        (Kind::Integer | Kind::Choice(_), s) => TypeElement::Integer {
            min: int_bound(v.min),
            max: int_bound(v.max),
            start: if let Start::Integer(x) = s {
                Some(x)
            } else {
                None
            },
        },
        (Kind::Boolean, s) => TypeElement::Boolean {
            start: if let Start::Boolean(x) = s {
                Some(x)
            } else {
                None
            },
        },
        (Kind::String, s) => TypeElement::String {
            start: if let Start::String(x) = s {
                Some(x)
            } else {
                None
            },
        },
        (Kind::Enumeration(t), s) => TypeElement::Enumeration {
            declared_type: t,
            start: if let Start::Integer(x) = s {
                Some(x)
            } else {
                None
            },
        },
    }
}

/// The items of an enumeration type or a choice, valued from 1.
pub(crate) fn items_xml(e: &EnumType) -> Vec<ItemXml> {
    (1..)
        .zip(e.items)
        .map(|(value, (name, description))| ItemXml {
            name,
            value,
            description,
        })
        .collect()
}

/// A variable's description; a choice's lists its values (`... (1 none, 2 complex)`).
pub(crate) fn described(v: &Variable) -> String {
    match v.kind {
        Kind::Choice(e) => format!("{} ({})", v.description, e.listing()),
        _ => v.description.to_owned(),
    }
}

fn vendor_annotations(vars: &[Variable]) -> VendorAnnotations {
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
    let tools = if choices.is_empty() {
        Vec::new()
    } else {
        vec![ToolXml {
            name: CHOICES_TOOL,
            choices: IntegerChoicesXml { variables: choices },
        }]
    };
    VendorAnnotations { tools }
}

/// UnitDefinitions of the named units, sorted and each once.
pub(crate) fn unit_definitions(mut unit_names: Vec<&'static str>) -> UnitDefinitions {
    unit_names.sort_unstable();
    unit_names.dedup();
    let units = unit_names
        .iter()
        .map(|n| {
            let u = units::lookup(n).unwrap_or_else(|| panic!("unit {n} has no definition"));
            UnitXml {
                name: u.name,
                base: BaseUnit {
                    m: u.m,
                    s: u.s,
                    kg: u.kg,
                    rad: u.rad,
                },
            }
        })
        .collect();
    UnitDefinitions { units }
}

fn build<M: Model>(guid: String) -> Fmd {
    let vars = M::VARIABLES;
    let units = unit_definitions(vars.iter().filter_map(|v| v.unit).collect());
    // An output changes only in fmi2DoStep / initialization (dependencies="") unless it
    // declares direct feedthrough (`Variable::feedthrough`): then it lists those inputs.
    // InitialUnknowns lists every calculated output with the knowns its declaration names
    // (`Variable::initial_dependencies`, checked against the model by a perturbation
    // test), so an importer sees no loop at initialization where there is none.
    let index_of = |name: &str| vars.iter().position(|k| k.name == name).map(|i| i + 1);
    let indices = |names: &[&str]| {
        let mut indices: Vec<usize> = names
            .iter()
            .map(|n| index_of(n).unwrap_or_else(|| panic!("unknown dependency {n}")))
            .collect();
        indices.sort_unstable();
        indices.dedup();
        let indices: Vec<String> = indices.iter().map(usize::to_string).collect();
        indices.join(" ")
    };
    let outputs: Vec<Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| Unknown {
            index: i + 1,
            dependencies: Some(v.feedthrough.map_or_else(String::new, indices)),
        })
        .collect();
    let initial_unknowns = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output && v.initial != Some(Initial::Exact))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(i, v)| {
            let dependencies = v.initial_dependencies.map(indices);
            Unknown {
                index: i + 1,
                dependencies,
            }
        })
        .collect();
    Fmd {
        fmi_version: "2.0",
        model_name: M::INFO.identifier,
        guid,
        description: M::INFO.description,
        generation_tool: concat!("fmi2-export ", env!("CARGO_PKG_VERSION")),
        naming: "flat",
        event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: M::INFO.identifier,
            needs_execution_tool: false,
            variable_step: true,
            interpolate_inputs: false,
            max_output_derivative_order: 0,
            asynchronous: false,
            once_per_process: false,
            no_memory_management: true,
            get_set_state: true,
            serialize_state: true,
            directional_derivative: false,
        },
        unit_definitions: units,
        type_definitions: TypeDefinitions {
            types: M::ENUMERATIONS
                .iter()
                .map(|e| SimpleType {
                    name: e.name,
                    description: e.description,
                    enumeration: EnumerationXml {
                        items: items_xml(e),
                    },
                })
                .collect(),
        },
        log_categories: log_categories::<M>("fmi2"),
        default_experiment: DefaultExperiment {
            start_time: M::INFO.start_time,
            stop_time: M::INFO.stop_time,
            step_size: M::INFO.step_size,
        },
        vendor_annotations: vendor_annotations(vars),
        model_variables: ModelVariables {
            variables: vars
                .iter()
                .map(|v| ScalarVariable {
                    name: v.name,
                    value_reference: v.vr,
                    description: described(v),
                    causality: v.causality.as_str(),
                    variability: v.variability.as_str(),
                    initial: v
                        .initial
                        .filter(|_| v.causality != Causality::Input)
                        .map(Initial::as_str),
                    type_element: type_element(v),
                })
                .collect(),
        },
        model_structure: ModelStructure {
            outputs: Unknowns { unknowns: outputs },
            initial_unknowns: Unknowns {
                unknowns: initial_unknowns,
            },
        },
    }
}

pub(crate) fn render<T: Serialize>(fmd: &T) -> String {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    fmd.serialize(ser).expect("modelDescription serializes");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}

/// One name-based UUID per model, computed once per process.
pub(crate) type UuidCache =
    std::sync::OnceLock<std::sync::Mutex<std::collections::HashMap<&'static str, String>>>;

/// `{UUID v5}` of the text `template` renders, in `namespace`, for the model called
/// `identifier`: from `cache` after the first time (the GUID and the FMI 3.0
/// instantiation token; every instantiation checks one, and rendering a description
/// costs milliseconds).
pub(crate) fn cached_uuid(
    cache: &'static UuidCache,
    identifier: &'static str,
    namespace: &uuid::Uuid,
    template: impl FnOnce() -> String,
) -> String {
    let cache = cache.get_or_init(Default::default);
    if let Some(known) = cache.lock().ok().and_then(|c| c.get(identifier).cloned()) {
        return known;
    }
    let id = format!(
        "{{{}}}",
        uuid::Uuid::new_v5(namespace, template().as_bytes())
    );
    if let Ok(mut c) = cache.lock() {
        c.insert(identifier, id.clone());
    }
    id
}

/// The GUID of model `M`: UUID v5 of its description with a placeholder GUID.
pub fn guid<M: Model>() -> String {
    static CACHE: UuidCache = UuidCache::new();
    cached_uuid(&CACHE, M::INFO.identifier, &GUID_NAMESPACE, || {
        render(&build::<M>(GUID_PLACEHOLDER.to_owned()))
    })
}

/// The complete modelDescription.xml of model `M`.
pub fn model_description<M: Model>() -> String {
    render(&build::<M>(guid::<M>()))
}

/// A Markdown table of the variables, for the FMU's `documentation/` folder (and, all FMUs
/// together, the repository's `docs/VARIABLES.md`). A `|` in a cell is escaped, so a
/// description such as "Bound of |dKp|" stays in its column.
pub fn variable_table<M: Model>() -> String {
    let cell = |text: &str| text.replace('|', "\\|");
    let mut out = format!("# {}\n\n{}\n\n| name | causality | variability | type | unit | start | min | max | description |\n|---|---|---|---|---|---|---|---|---|\n", M::INFO.identifier, M::INFO.description);
    for v in M::VARIABLES {
        let start = match v.start {
            Start::None => String::new(),
            Start::Real(x) => x.to_string(),
            Start::Integer(x) => x.to_string(),
            Start::Boolean(x) => x.to_string(),
            Start::String(x) => format!("\"{x}\""),
        };
        let kind = match v.kind {
            Kind::Enumeration(t) => t,
            k => k.store().name(),
        };
        let opt = |x: Option<f64>| x.map(|x| x.to_string()).unwrap_or_default();
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            v.name,
            v.causality.as_str(),
            v.variability.as_str(),
            kind,
            v.unit.unwrap_or(""),
            cell(&start),
            opt(v.min),
            opt(v.max),
            cell(&described(v))
        ));
    }
    for e in M::ENUMERATIONS {
        out.push_str(&format!("\n{}: ", e.name));
        let items: Vec<String> = e
            .items
            .iter()
            .enumerate()
            .map(|(i, (n, _))| format!("{} = {n}", i + 1))
            .collect();
        out.push_str(&items.join(", "));
        out.push('\n');
    }
    out
}
