//! The ModelStructure of a model description (FMI 2.0 §2.2.8) and the direct
//! feedthrough it declares: which inputs each output depends on.

use serde::Deserialize;

use super::{Causality, ModelDescription};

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

    /// Names of the inputs an output depends on directly (feedthrough), from
    /// ModelStructure/Outputs. An output the structure omits or whose `dependencies` is
    /// absent depends on every input, as the standard says.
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
