//! What other SSP masters make of a system (issue 19): the bindings and settings that
//! libcosim, Ecos, OMSimulator or fmpy ignore or refuse, so that `validate` can warn
//! before a user's system runs as a different scenario elsewhere. Measured with
//! libcosimpy 0.0.6, ecospy 0.7.2, OMSimulator 3.0 and fmpy 0.3.32 (README "Tested
//! with"); the warnings are advice, not errors: our master runs all of it.

use std::collections::{BTreeMap, BTreeSet};

use super::{BoundAt, ParameterValue, SystemSpec};
use crate::fmu::{ModelDescription, VariableType};

/// The annotation type whose `osp:FixedStepAlgorithm baseStepSize` libcosim reads.
pub const LIBCOSIM_ANNOTATION: &str = "com.opensimulationplatform";

/// Warnings about the system file alone.
pub fn warnings(spec: &SystemSpec) -> Vec<String> {
    let mut out = Vec::new();
    let mut sets: BTreeMap<&str, BTreeSet<Option<&str>>> = BTreeMap::new();
    for p in &spec.parameters {
        let name = format!("{}.{}", p.component, p.variable);
        match &p.bound_at {
            BoundAt::System => out.push(format!(
                "parameter {name} is bound at system level, which libcosim, Ecos and fmpy's \
                 simulate_ssp ignore without a word: bind it on component {} as {}",
                p.component, p.variable
            )),
            BoundAt::Component { set } => {
                sets.entry(&p.component).or_default().insert(set.as_deref());
            }
            BoundAt::Override => {}
        }
        match &p.value {
            ParameterValue::Enumeration(item) => out.push(format!(
                "parameter {name} is an ssv:Enumeration ({item:?}): OMSimulator does not apply \
                 it, and at component level libcosim aborts and Ecos refuses the file; bind \
                 the item's number as ssv:Integer"
            )),
            ParameterValue::String(_) => out.push(format!(
                "parameter {name} is an ssv:String: OMSimulator does not apply it and \
                 fmpy cannot set Strings; at component level libcosim aborts on it"
            )),
            _ => {}
        }
    }
    for (component, names) in &sets {
        if names.len() > 1 {
            out.push(format!(
                "component {component} binds parameters in {} parameter sets: libcosim \
                 applies only the first, Ecos only the one named in init(parameter_set=...)",
                names.len()
            ));
        }
    }
    let named: BTreeSet<Option<&str>> = sets.values().flatten().copied().collect();
    if named.len() > 1 {
        out.push(format!(
            "the components' parameter sets have different names ({}): Ecos applies one \
             set, by name; give every component's set the same name",
            named
                .iter()
                .map(|n| format!("{:?}", n.unwrap_or("")))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if !spec
        .experiment_annotations
        .iter()
        .any(|a| a == LIBCOSIM_ANNOTATION)
    {
        out.push(format!(
            "no DefaultExperiment annotation of type {LIBCOSIM_ANNOTATION:?} \
             (osp:FixedStepAlgorithm baseStepSize): libcosim takes its step size from \
             nowhere else but its API"
        ));
    }
    out
}

/// Warnings about the bound variables of one component's FMU.
pub fn variable_warnings(
    spec: &SystemSpec,
    component: &str,
    description: &ModelDescription,
) -> Vec<String> {
    let mut out = Vec::new();
    for p in spec.parameters.iter().filter(|p| p.component == component) {
        let kind = description
            .variable(&p.variable)
            .and_then(|v| v.variable_type());
        let name = format!("{}.{}", p.component, p.variable);
        match kind {
            Some(VariableType::Enumeration) => out.push(format!(
                "parameter {name} sets an Enumeration variable: libcosim and Ecos drop \
                 Enumeration variables, so they cannot set it"
            )),
            Some(VariableType::String) => out.push(format!(
                "parameter {name} sets a String variable: OMSimulator and fmpy's \
                 simulate_ssp cannot set it"
            )),
            _ => {}
        }
    }
    out
}
