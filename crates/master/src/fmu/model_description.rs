//! The modelDescription.xml of any FMI 2.0 FMU, parsed into typed structs (quick-xml +
//! serde). Attribute defaults are the standard's (FMI 2.0 §2.2), so code that reads a
//! variable never has to know which attributes the exporting tool chose to write.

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

fn default_causality() -> Causality {
    Causality::Local
}

fn default_variability() -> Variability {
    Variability::Continuous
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
    pub fmi3_type: Option<super::model_description3::Fmi3Type>,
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
    /// [`super::validate`] reports.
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

#[derive(Clone, Debug, Default, Deserialize)]
pub struct ModelStructure {
    #[serde(rename = "Outputs", default)]
    pub outputs: UnknownList,
    #[serde(rename = "Derivatives", default)]
    pub derivatives: UnknownList,
    #[serde(rename = "InitialUnknowns", default)]
    pub initial_unknowns: UnknownList,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct UnknownList {
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

#[derive(Clone, Debug, Deserialize)]
pub struct Unknown {
    /// 1-based index into ModelVariables.
    #[serde(rename = "@index")]
    pub index: usize,
    /// Space-separated 1-based indices; absent means "depends on every known".
    #[serde(rename = "@dependencies")]
    pub dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind")]
    pub dependencies_kind: Option<String>,
}

impl Unknown {
    /// `None` when the attribute is absent (depends on all knowns); `Err` names a token
    /// that is not an index.
    pub fn dependency_indices(&self) -> Result<Option<Vec<usize>>, String> {
        match &self.dependencies {
            None => Ok(None),
            Some(text) => text
                .split_whitespace()
                .map(|t| {
                    t.parse::<usize>().map_err(|_| {
                        format!("dependency {t:?} of Unknown {} is not an index", self.index)
                    })
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Some),
        }
    }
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

    /// Names of the inputs an output depends on directly (feedthrough), from
    /// ModelStructure/Outputs. An output the structure omits or whose `dependencies` is
    /// absent depends on every input, as the standard says.
    /// Every output with the inputs it depends on directly, as
    /// [`ModelDescription::output_input_dependencies`] gives them for one output, in one
    /// pass over the model structure (per output lookups are quadratic in outputs).
    pub fn direct_feedthrough(&self) -> Vec<(&str, Vec<&str>)> {
        let vars = self.variables();
        let inputs: Vec<&str> = vars
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .map(|v| v.name.as_str())
            .collect();
        let unknowns: std::collections::HashMap<usize, &Unknown> = self
            .model_structure
            .outputs
            .unknowns
            .iter()
            .map(|u| (u.index, u))
            .collect();
        vars.iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(i, v)| {
                let depends = match unknowns.get(&(i + 1)).map(|u| u.dependency_indices()) {
                    Some(Ok(Some(indices))) => indices
                        .iter()
                        .filter_map(|&d| vars.get(d.wrapping_sub(1)))
                        .filter(|d| d.causality == Causality::Input)
                        .map(|d| d.name.as_str())
                        .collect(),
                    _ => inputs.clone(),
                };
                (v.name.as_str(), depends)
            })
            .collect()
    }

    pub fn output_input_dependencies(&self, output: &str) -> Vec<&str> {
        let vars = self.variables();
        let inputs = || {
            vars.iter()
                .filter(|v| v.causality == Causality::Input)
                .map(|v| v.name.as_str())
                .collect::<Vec<_>>()
        };
        let Some(position) = vars.iter().position(|v| v.name == output) else {
            return Vec::new();
        };
        let Some(unknown) = self
            .model_structure
            .outputs
            .unknowns
            .iter()
            .find(|u| u.index == position + 1)
        else {
            return inputs();
        };
        match unknown.dependency_indices() {
            Ok(Some(indices)) => indices
                .iter()
                .filter_map(|&i| vars.get(i.wrapping_sub(1)))
                .filter(|v| v.causality == Causality::Input)
                .map(|v| v.name.as_str())
                .collect(),
            _ => inputs(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}">
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="1"/>
  <UnitDefinitions>
    <Unit name="km/h"><BaseUnit m="1" s="-1" factor="0.2777777777777778"/><DisplayUnit name="mph" factor="0.621"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Mode"><Enumeration><Item name="off" value="1"/><Item name="on" value="2"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <DefaultExperiment stopTime="3" tolerance="1e-6"/>
  <ModelVariables>
    <ScalarVariable name="speed" valueReference="0" causality="input"><Real unit="km/h" start="0" min="-10" relativeQuantity="true"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="0" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="2"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" canHandleMultipleSetPerTimeInstant="false"><Real/></ScalarVariable>
    <ScalarVariable name="state" valueReference="2"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies="1"/></Outputs>
    <InitialUnknowns><Unknown index="3"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn attributes_and_standard_defaults() {
        let md = ModelDescription::parse(XML).unwrap();
        let cs = md.co_simulation.as_ref().unwrap();
        assert!(
            cs.can_handle_variable_communication_step_size
                && cs.can_get_and_set_fmu_state
                && !cs.can_serialize_fmu_state
        );
        let unit = &md.unit_definitions.units[0];
        let base = unit.base_unit.as_ref().unwrap();
        assert_eq!(
            (base.m, base.s, base.kg, base.factor),
            (1, -1, 0, Some(0.2777777777777778))
        );
        assert_eq!(unit.display_units[0].name, "mph");
        assert_eq!(
            md.simple_type("Mode")
                .unwrap()
                .enumeration
                .as_ref()
                .unwrap()
                .items[1]
                .value,
            2
        );
        assert_eq!(md.default_experiment.unwrap().tolerance, Some(1e-6));
        let speed = md.variable("speed").unwrap();
        assert_eq!(
            (
                speed.variable_type(),
                speed.unit(),
                speed.effective_initial()
            ),
            (Some(VariableType::Real), Some("km/h"), None)
        );
        assert!(speed.real.as_ref().unwrap().relative_quantity);
        let mode = md.variable("mode").unwrap();
        assert_eq!(
            (mode.variable_type(), mode.start(), mode.declared_type()),
            (
                Some(VariableType::Enumeration),
                Some(Value::Integer(2)),
                Some("Mode")
            )
        );
        let state = md.variable("state").unwrap();
        // Defaults of FMI 2.0 §2.2.7: causality local, variability continuous, initial calculated.
        assert_eq!(
            (
                state.causality,
                state.variability,
                state.effective_initial()
            ),
            (
                Causality::Local,
                Variability::Continuous,
                Some(Initial::Calculated)
            )
        );
        assert_eq!(
            md.variable("y")
                .unwrap()
                .can_handle_multiple_set_per_time_instant,
            Some(false)
        );
        assert_eq!(md.output_input_dependencies("y"), vec!["speed"]);
        assert!(
            crate::fmu::check_description(&md).is_empty(),
            "{:?}",
            crate::fmu::check_description(&md)
        );
    }

    #[test]
    fn an_output_without_dependencies_depends_on_every_input() {
        let xml = XML.replace(
            r#"<Unknown index="3" dependencies="1"/>"#,
            r#"<Unknown index="3"/>"#,
        );
        let md = ModelDescription::parse(&xml).unwrap();
        assert_eq!(md.output_input_dependencies("y"), vec!["speed"]);
        let xml = XML.replace(r#"dependencies="1""#, r#"dependencies="""#);
        assert!(ModelDescription::parse(&xml)
            .unwrap()
            .output_input_dependencies("y")
            .is_empty());
    }

    #[test]
    fn other_fmi_versions_are_named_not_misparsed() {
        // FMI 3.0 is read (model_description3), into the same shape.
        let fmi3 = r#"<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{t}"><ModelVariables/></fmiModelDescription>"#;
        let md = ModelDescription::parse(fmi3).unwrap();
        assert_eq!((md.fmi_version.as_str(), md.guid.as_str()), ("3.0", "{t}"));
        let fmi4 = fmi3.replace(r#"fmiVersion="3.0""#, r#"fmiVersion="4.0""#);
        let e = ModelDescription::parse(&fmi4).unwrap_err().reason;
        assert!(e.contains("FMI 2.0 and 3.0 co-simulation"), "{e}");
        let fmi1 = XML.replace(r#"fmiVersion="2.0""#, r#"fmiVersion="1.0""#);
        assert!(ModelDescription::parse(&fmi1)
            .unwrap_err()
            .reason
            .starts_with("FMI 1.0 FMUs are not supported"));
        let none = XML.replace(r#"fmiVersion="2.0" "#, "");
        assert!(ModelDescription::parse(&none)
            .unwrap_err()
            .reason
            .contains("no fmiVersion"));
    }

    #[test]
    fn a_broken_variable_is_named_with_its_line_and_column() {
        let line = XML
            .lines()
            .position(|l| l.contains("causality=\"output\""))
            .unwrap()
            + 1;
        let xml = XML.replacen("causality=\"output\"", "causality=\"ouput\"", 1);
        let e = ModelDescription::parse(&xml).unwrap_err();
        let at = e.at.expect("a position");
        assert_eq!(at.line, line, "{e:?}");
        assert!(e.reason.starts_with("<ScalarVariable>: "), "{e:?}");
        assert!(e.reason.contains("ouput"), "{e:?}");
    }

    /// A description of `outputs` outputs, each depending on one of 10 inputs.
    fn wide(outputs: usize) -> ModelDescription {
        let mut vars = String::new();
        for i in 0..10 {
            vars += &format!(
                r#"<ScalarVariable name="u{i}" valueReference="{i}" causality="input"><Real start="0"/></ScalarVariable>"#
            );
        }
        let mut unknowns = String::new();
        for k in 0..outputs {
            vars += &format!(
                r#"<ScalarVariable name="y{k}" valueReference="{}" causality="output"><Real/></ScalarVariable>"#,
                10 + k
            );
            unknowns += &format!(
                r#"<Unknown index="{}" dependencies="{}"/>"#,
                11 + k,
                1 + k % 10
            );
        }
        let xml = format!(
            r#"<fmiModelDescription fmiVersion="2.0" modelName="W" guid="g"><CoSimulation modelIdentifier="W"/><ModelVariables>{vars}</ModelVariables><ModelStructure><Outputs>{unknowns}</Outputs></ModelStructure></fmiModelDescription>"#
        );
        ModelDescription::parse(&xml).unwrap()
    }

    /// Scaling, not speed: sixteen times the outputs may cost at most 100 times as long
    /// (caches make large inputs dearer per item; the per-output lookups were quadratic,
    /// 256x: 30,000 outputs took 6.4 s).
    #[test]
    fn direct_feedthrough_scales_near_linearly() {
        let (small, large) = (wide(8000), wide(128000));
        let time = |md: &ModelDescription| {
            let started = crate::thread_cpu_seconds();
            assert_eq!(md.direct_feedthrough().len(), md.variables().len() - 10);
            crate::thread_cpu_seconds() - started
        };
        let (a, b) = (0..5).fold((f64::INFINITY, f64::INFINITY), |(a, b), _| {
            (a.min(time(&small)), b.min(time(&large)))
        });
        assert!(
            b / a < 100.0,
            "8,000 outputs: {a:.5} s, 128,000: {b:.5} s ({:.1}x)",
            b / a
        );
        let md = wide(30);
        assert_eq!(md.direct_feedthrough()[13], ("y13", vec!["u3"]));
        for (output, inputs) in md.direct_feedthrough() {
            assert_eq!(inputs, md.output_input_dependencies(output));
        }
    }
}
