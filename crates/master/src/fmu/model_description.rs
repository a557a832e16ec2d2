//! The modelDescription.xml of any FMI 2.0 FMU, parsed into typed structs (quick-xml +
//! serde). Attribute defaults are the standard's (FMI 2.0 §2.2), so code that reads a
//! variable never has to know which attributes the exporting tool chose to write.
//!
//! This file holds the document and its header elements (co-simulation capabilities,
//! units, types, log categories, the default experiment, our tool's vendor annotation)
//! and the lookups by name; [`variables`] the ModelVariables and their typed values,
//! [`dependencies`] the ModelStructure and the direct feedthrough read from it.

mod dependencies;
mod variables;

pub use dependencies::{ModelStructure, Unknown, UnknownList};
pub use variables::{
    BinaryAttributes, BooleanAttributes, IntegerAttributes, ModelVariables, RealAttributes,
    ScalarVariable, StringAttributes, Value, VariableType,
};

use serde::{Deserialize, Deserializer};

// The attribute values, shared with the export layer, which writes what this reads.
pub use fmi2_types::{Causality, Initial, Variability};

/// An attribute read by its type's `FromStr` (the shared attribute values of
/// fmi2-types, which carry no serde): an unknown value is an error quoting it.
pub(crate) fn attribute<'de, D, T>(d: D) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: std::str::FromStr<Err = String>,
{
    let text = String::deserialize(d)?;
    text.parse().map_err(serde::de::Error::custom)
}

/// [`attribute`] of an optional attribute (with `#[serde(default)]`: absent is `None`).
pub(crate) fn optional_attribute<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: Deserializer<'de>,
    T: std::str::FromStr<Err = String>,
{
    attribute(d).map(Some)
}

#[derive(Clone, Debug, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    #[serde(rename = "@guid")]
    pub guid: String,
    #[serde(rename = "@description")]
    pub description: Option<String>,
    #[serde(rename = "@author")]
    pub author: Option<String>,
    #[serde(rename = "@version")]
    pub version: Option<String>,
    #[serde(rename = "@generationTool")]
    pub generation_tool: Option<String>,
    #[serde(rename = "@generationDateAndTime")]
    pub generation_date_and_time: Option<String>,
    #[serde(rename = "@variableNamingConvention")]
    pub variable_naming_convention: Option<String>,
    #[serde(rename = "@numberOfEventIndicators")]
    pub number_of_event_indicators: Option<u32>,
    #[serde(rename = "CoSimulation")]
    pub co_simulation: Option<CoSimulation>,
    #[serde(rename = "ModelExchange")]
    pub model_exchange: Option<ModelExchange>,
    #[serde(rename = "UnitDefinitions", default)]
    pub unit_definitions: UnitDefinitions,
    #[serde(rename = "TypeDefinitions", default)]
    pub type_definitions: TypeDefinitions,
    #[serde(rename = "LogCategories", default)]
    pub log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    pub default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "VendorAnnotations", default)]
    pub vendor_annotations: VendorAnnotations,
    #[serde(rename = "ModelVariables", default)]
    pub model_variables: ModelVariables,
    #[serde(rename = "ModelStructure", default)]
    pub model_structure: ModelStructure,
}

/// FMI 2.0 §2.2.6: any tool's data. Only the `IntegerChoices` of our own tool
/// ([`CHOICES_TOOL`]) are read, the names of the values of an Integer selector such as
/// Terrain's `interference` (its exporter writes them, fmi2-export's `Kind::Choice`);
/// every attribute is optional so that another tool's content cannot make an FMU fail
/// to load.
#[derive(Clone, Debug, Default, Deserialize)]
pub struct VendorAnnotations {
    #[serde(rename = "Tool", default)]
    pub tools: Vec<Tool>,
}

/// The tool whose vendor annotations name Integer choices.
pub const CHOICES_TOOL: &str = "org.tunnel-cosim";

#[derive(Clone, Debug, Default, Deserialize)]
pub struct Tool {
    #[serde(rename = "@name", default)]
    pub name: String,
    #[serde(rename = "IntegerChoices", default)]
    pub choices: IntegerChoices,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct IntegerChoices {
    #[serde(rename = "Variable", default)]
    pub variables: Vec<ChoiceVariable>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct ChoiceVariable {
    #[serde(rename = "@name", default)]
    pub name: String,
    #[serde(rename = "Item", default)]
    pub items: Vec<ChoiceItem>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct ChoiceItem {
    #[serde(rename = "@name", default)]
    pub name: String,
    #[serde(rename = "@value", default)]
    pub value: Option<i32>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@needsExecutionTool", default)]
    pub needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    pub can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canInterpolateInputs", default)]
    pub can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder", default)]
    pub max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously", default)]
    pub can_run_asynchronuously: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    pub can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions", default)]
    pub can_not_use_memory_management_functions: bool,
    #[serde(
        rename = "@canGetAndSetFMUstate",
        alias = "@canGetAndSetFMUState",
        default
    )]
    pub can_get_and_set_fmu_state: bool,
    #[serde(
        rename = "@canSerializeFMUstate",
        alias = "@canSerializeFMUState",
        default
    )]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative", default)]
    #[serde(alias = "@providesDirectionalDerivatives")]
    pub provides_directional_derivative: bool,
    // FMI 3.0 only (§4.3.1); absent, and so false, in a 2.0 description.
    #[serde(rename = "@hasEventMode", default)]
    pub has_event_mode: bool,
    #[serde(rename = "@providesIntermediateUpdate", default)]
    pub provides_intermediate_update: bool,
    #[serde(rename = "@mightReturnEarlyFromDoStep", default)]
    pub might_return_early_from_do_step: bool,
    #[serde(rename = "@canReturnEarlyAfterIntermediateUpdate", default)]
    pub can_return_early_after_intermediate_update: bool,
    #[serde(rename = "@fixedInternalStepSize")]
    pub fixed_internal_step_size: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct ModelExchange {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

#[derive(Clone, Debug, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit")]
    pub base_unit: Option<BaseUnit>,
    #[serde(rename = "DisplayUnit", default)]
    pub display_units: Vec<DisplayUnit>,
}

/// The SI exponents of a unit and its affine map to them: `value_SI = factor·value + offset`.
#[derive(Clone, Debug, Default, Deserialize)]
pub struct BaseUnit {
    #[serde(rename = "@kg", default)]
    pub kg: i32,
    #[serde(rename = "@m", default)]
    pub m: i32,
    #[serde(rename = "@s", default)]
    pub s: i32,
    #[serde(rename = "@A", default)]
    pub a: i32,
    #[serde(rename = "@K", default)]
    pub k: i32,
    #[serde(rename = "@mol", default)]
    pub mol: i32,
    #[serde(rename = "@cd", default)]
    pub cd: i32,
    #[serde(rename = "@rad", default)]
    pub rad: i32,
    #[serde(rename = "@factor")]
    pub factor: Option<f64>,
    #[serde(rename = "@offset")]
    pub offset: Option<f64>,
}

#[derive(Clone, Debug, Deserialize)]
pub struct DisplayUnit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@factor")]
    pub factor: Option<f64>,
    #[serde(rename = "@offset")]
    pub offset: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct TypeDefinitions {
    #[serde(rename = "SimpleType", default)]
    pub simple_types: Vec<SimpleType>,
}

#[derive(Clone, Debug, Deserialize)]
pub struct SimpleType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description")]
    pub description: Option<String>,
    #[serde(rename = "Real")]
    pub real: Option<RealAttributes>,
    #[serde(rename = "Integer")]
    pub integer: Option<IntegerAttributes>,
    #[serde(rename = "Boolean")]
    pub boolean: Option<Empty>,
    #[serde(rename = "String")]
    pub string: Option<Empty>,
    #[serde(rename = "Enumeration")]
    pub enumeration: Option<EnumerationType>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct Empty {}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct EnumerationType {
    #[serde(rename = "Item", default)]
    pub items: Vec<EnumerationItem>,
}

#[derive(Clone, Debug, Deserialize)]
pub struct EnumerationItem {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@value")]
    pub value: i32,
    #[serde(rename = "@description")]
    pub description: Option<String>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct LogCategories {
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

#[derive(Clone, Debug, Deserialize)]
pub struct Category {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description")]
    pub description: Option<String>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize)]
pub struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    pub start_time: Option<f64>,
    #[serde(rename = "@stopTime")]
    pub stop_time: Option<f64>,
    #[serde(rename = "@tolerance")]
    pub tolerance: Option<f64>,
    #[serde(rename = "@stepSize")]
    pub step_size: Option<f64>,
}

impl ModelDescription {
    /// Parses an FMI 2.0 or 3.0 model description. The version is read first: FMI 1.0
    /// descriptions lack fields of 2.0, and "missing field @guid" would not tell a user
    /// that the FMU is of another standard. A 3.0 description is read by
    /// [`super::model_description3`] into this same shape (see there).
    pub fn parse(xml: &str) -> Result<ModelDescription, crate::xml::Problem> {
        #[derive(Deserialize)]
        struct Version {
            #[serde(rename = "@fmiVersion")]
            fmi_version: Option<String>,
        }
        let version: Version = crate::xml::from_str(xml)?;
        let refused = |reason: String| crate::xml::Problem { at: None, reason };
        match version.fmi_version.as_deref() {
            Some("2.0") => crate::xml::from_str(xml),
            Some(v) if v.starts_with("3.") => super::model_description3::parse(xml),
            Some(v) => {
                let standard = if v.starts_with('1') {
                    "FMI 1.0"
                } else {
                    "this FMI version's"
                };
                Err(refused(format!("{standard} FMUs are not supported (fmiVersion=\"{v}\"): this master runs FMI 2.0 and 3.0 co-simulation")))
            }
            None => Err(refused(
                "the root element has no fmiVersion: not an FMI model description".into(),
            )),
        }
    }

    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.model_variables
            .variables
            .iter()
            .find(|v| v.name == name)
    }

    pub fn variables(&self) -> &[ScalarVariable] {
        &self.model_variables.variables
    }

    /// The named values of an Integer variable, from our tool's vendor annotation
    /// (empty for any other variable).
    pub fn choices(&self, variable: &str) -> &[ChoiceItem] {
        self.vendor_annotations
            .tools
            .iter()
            .filter(|t| t.name == CHOICES_TOOL)
            .flat_map(|t| &t.choices.variables)
            .find(|c| c.name == variable)
            .map(|c| c.items.as_slice())
            .unwrap_or(&[])
    }

    pub fn simple_type(&self, name: &str) -> Option<&SimpleType> {
        self.type_definitions
            .simple_types
            .iter()
            .find(|t| t.name == name)
    }
}

#[cfg(test)]
mod tests;
