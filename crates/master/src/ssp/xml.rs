//! The SSP 1.0 files as they are written: SystemStructure.ssd and .ssv parameter sets,
//! deserialized with quick-xml + serde. Element names match by local name, so the
//! `ssd:`/`ssc:`/`ssv:` prefixes a tool picks do not matter.

use serde::de::IgnoredAny;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
pub struct SystemStructureDescription {
    #[serde(rename = "@version")]
    pub version: String,
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "System")]
    pub system: System,
    #[serde(rename = "DefaultExperiment")]
    pub default_experiment: Option<DefaultExperiment>,
}

#[derive(Debug, Deserialize)]
pub struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    pub start_time: Option<f64>,
    #[serde(rename = "@stopTime")]
    pub stop_time: Option<f64>,
    #[serde(rename = "Annotations")]
    pub annotations: Option<Annotations>,
}

#[derive(Debug, Default, Deserialize)]
pub struct Annotations {
    #[serde(rename = "Annotation", default)]
    pub annotations: Vec<Annotation>,
}

/// SSP 1.0 has no place for a master's step size; ours travels in an annotation of type
/// [`super::MASTER_ANNOTATION`]: `<FixedStepMaster stepSize="0.01" algorithm="jacobi"/>`.
#[derive(Debug, Deserialize)]
pub struct Annotation {
    #[serde(rename = "@type")]
    pub kind: String,
    #[serde(rename = "FixedStepMaster")]
    pub fixed_step_master: Option<FixedStepMaster>,
}

#[derive(Debug, Deserialize)]
pub struct FixedStepMaster {
    #[serde(rename = "@stepSize")]
    pub step_size: Option<f64>,
    #[serde(rename = "@algorithm")]
    pub algorithm: Option<String>,
}

#[derive(Debug, Deserialize)]
pub struct System {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "Connectors")]
    pub connectors: Option<Connectors>,
    #[serde(rename = "ParameterBindings")]
    pub parameter_bindings: Option<ParameterBindings>,
    #[serde(rename = "Elements")]
    pub elements: Option<Elements>,
    #[serde(rename = "Connections")]
    pub connections: Option<Connections>,
}

#[derive(Debug, Default, Deserialize)]
pub struct Elements {
    #[serde(rename = "$value", default)]
    pub elements: Vec<Element>,
}

#[derive(Debug, Deserialize)]
pub enum Element {
    Component(Component),
    System(System),
    SignalDictionaryReference(IgnoredAny),
}

#[derive(Debug, Deserialize)]
pub struct Component {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@source")]
    pub source: String,
    #[serde(rename = "@type")]
    pub kind: Option<String>,
    #[serde(rename = "Connectors")]
    pub connectors: Option<Connectors>,
    #[serde(rename = "ParameterBindings")]
    pub parameter_bindings: Option<ParameterBindings>,
}

#[derive(Debug, Default, Deserialize)]
pub struct Connectors {
    #[serde(rename = "Connector", default)]
    pub connectors: Vec<Connector>,
}

#[derive(Debug, Deserialize)]
pub struct Connector {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@kind")]
    pub kind: String,
    #[serde(rename = "Real")]
    pub real: Option<IgnoredAny>,
    #[serde(rename = "Integer")]
    pub integer: Option<IgnoredAny>,
    #[serde(rename = "Boolean")]
    pub boolean: Option<IgnoredAny>,
    #[serde(rename = "String")]
    pub string: Option<IgnoredAny>,
    #[serde(rename = "Enumeration")]
    pub enumeration: Option<IgnoredAny>,
}

impl Connector {
    /// The declared type element, if any.
    pub fn declared_type(&self) -> Option<&'static str> {
        [
            (self.real.is_some(), "Real"),
            (self.integer.is_some(), "Integer"),
            (self.boolean.is_some(), "Boolean"),
            (self.string.is_some(), "String"),
            (self.enumeration.is_some(), "Enumeration"),
        ]
        .iter()
        .find(|(present, _)| *present)
        .map(|(_, name)| *name)
    }
}

#[derive(Debug, Default, Deserialize)]
pub struct Connections {
    #[serde(rename = "Connection", default)]
    pub connections: Vec<Connection>,
}

#[derive(Debug, Deserialize)]
pub struct Connection {
    #[serde(rename = "@startElement")]
    pub start_element: Option<String>,
    #[serde(rename = "@startConnector")]
    pub start_connector: String,
    #[serde(rename = "@endElement")]
    pub end_element: Option<String>,
    #[serde(rename = "@endConnector")]
    pub end_connector: String,
    #[serde(rename = "@suppressUnitConversion", default)]
    pub suppress_unit_conversion: bool,
    #[serde(rename = "LinearTransformation")]
    pub linear_transformation: Option<LinearTransformation>,
    #[serde(rename = "BooleanMappingTransformation")]
    pub boolean_mapping: Option<IgnoredAny>,
    #[serde(rename = "IntegerMappingTransformation")]
    pub integer_mapping: Option<IgnoredAny>,
    #[serde(rename = "EnumerationMappingTransformation")]
    pub enumeration_mapping: Option<IgnoredAny>,
}

#[derive(Debug, Deserialize)]
pub struct LinearTransformation {
    #[serde(rename = "@factor")]
    pub factor: Option<f64>,
    #[serde(rename = "@offset")]
    pub offset: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
pub struct ParameterBindings {
    #[serde(rename = "ParameterBinding", default)]
    pub bindings: Vec<ParameterBinding>,
}

#[derive(Debug, Deserialize)]
pub struct ParameterBinding {
    #[serde(rename = "@source")]
    pub source: Option<String>,
    #[serde(rename = "@prefix")]
    pub prefix: Option<String>,
    #[serde(rename = "@sourceBase")]
    pub source_base: Option<String>,
    #[serde(rename = "ParameterValues")]
    pub parameter_values: Option<ParameterValues>,
    #[serde(rename = "ParameterMapping")]
    pub parameter_mapping: Option<IgnoredAny>,
}

#[derive(Debug, Deserialize)]
pub struct ParameterValues {
    #[serde(rename = "ParameterSet")]
    pub parameter_set: ParameterSet,
}

/// An `.ssv` file's root, or the same element inline in a ParameterBinding.
#[derive(Debug, Deserialize)]
pub struct ParameterSet {
    #[serde(rename = "@name")]
    pub name: Option<String>,
    #[serde(rename = "Parameters", default)]
    pub parameters: Parameters,
}

#[derive(Debug, Default, Deserialize)]
pub struct Parameters {
    #[serde(rename = "Parameter", default)]
    pub parameters: Vec<Parameter>,
}

#[derive(Debug, Deserialize)]
pub struct Parameter {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "Real")]
    pub real: Option<Valued<f64>>,
    #[serde(rename = "Integer")]
    pub integer: Option<Valued<i32>>,
    #[serde(rename = "Boolean")]
    pub boolean: Option<Valued<bool>>,
    #[serde(rename = "String")]
    pub string: Option<Valued<String>>,
    #[serde(rename = "Enumeration")]
    pub enumeration: Option<Valued<String>>,
}

#[derive(Debug, Deserialize)]
pub struct Valued<T> {
    #[serde(rename = "@value")]
    pub value: T,
    #[serde(rename = "@unit")]
    pub unit: Option<String>,
}
