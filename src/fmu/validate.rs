//! Structural checks of a model description (FMI 2.0 §2.2) and of the binary, the part
//! of `fmpy validate` a master needs before it trusts an FMU with a simulation.

use std::collections::HashSet;

use super::model_description::{Causality as C, Initial as I, ModelDescription, Variability as V, VariableType};
use super::Fmu;

/// The causality/variability combinations FMI 2.0 Table 2.2.7 allows.
fn combination_allowed(c: C, v: V) -> bool {
    match c {
        C::Parameter | C::CalculatedParameter => matches!(v, V::Fixed | V::Tunable),
        C::Input => matches!(v, V::Discrete | V::Continuous),
        C::Output => !matches!(v, V::Fixed | V::Tunable),
        C::Local => true,
        C::Independent => v == V::Continuous,
    }
}

/// Every problem of the model description, each naming the variable or element.
pub fn check_description(md: &ModelDescription) -> Vec<String> {
    let mut problems = Vec::new();
    let vars = md.variables();
    let mut names = HashSet::new();
    let units: HashSet<&str> = md.unit_definitions.units.iter().map(|u| u.name.as_str()).collect();
    for v in vars {
        let name = &v.name;
        if name.is_empty() {
            problems.push(format!("a variable (valueReference {}) has an empty name", v.value_reference));
        }
        if !names.insert(name.as_str()) {
            problems.push(format!("variable name {name:?} is used twice"));
        }
        let Some(kind) = v.variable_type() else {
            problems.push(format!("variable {name:?} needs exactly one of Real, Integer, Boolean, String, Enumeration"));
            continue;
        };
        if !combination_allowed(v.causality, v.variability) {
            problems.push(format!("variable {name:?}: causality {:?} with variability {:?} is not allowed", v.causality, v.variability));
        }
        if kind != VariableType::Real && v.variability == V::Continuous {
            problems.push(format!("variable {name:?}: only Real variables can be continuous"));
        }
        let initial = v.effective_initial();
        let has_start = v.start().is_some();
        match (v.causality, initial) {
            (C::Input, _) | (C::Parameter, _) if !has_start => problems.push(format!("variable {name:?} ({:?}) needs a start value", v.causality)),
            (C::Independent, _) if has_start || v.initial.is_some() => problems.push(format!("variable {name:?}: the independent variable has no start or initial")),
            (C::Parameter, Some(i)) if i != I::Exact => problems.push(format!("variable {name:?}: a parameter must have initial=\"exact\"")),
            (_, Some(I::Calculated)) if has_start => problems.push(format!("variable {name:?}: initial=\"calculated\" must not have a start value")),
            (_, Some(I::Exact | I::Approx)) if !has_start => problems.push(format!("variable {name:?}: initial=\"{:?}\" needs a start value", initial.unwrap())),
            _ => {}
        }
        if let Some(unit) = v.unit() {
            if !units.contains(unit) {
                problems.push(format!("variable {name:?}: unit {unit:?} is not in UnitDefinitions"));
            }
        }
        if let Some(declared) = v.declared_type() {
            match md.simple_type(declared) {
                None => problems.push(format!("variable {name:?}: declaredType {declared:?} is not in TypeDefinitions")),
                Some(t) if kind == VariableType::Enumeration && t.enumeration.is_none() => {
                    problems.push(format!("variable {name:?}: declaredType {declared:?} is not an enumeration"))
                }
                _ => {}
            }
        } else if kind == VariableType::Enumeration {
            problems.push(format!("enumeration variable {name:?} needs a declaredType"));
        }
        if let Some(r) = &v.real {
            if let (Some(lo), Some(hi)) = (r.min, r.max) {
                if lo > hi {
                    problems.push(format!("variable {name:?}: min {lo} > max {hi}"));
                }
                if let Some(s) = r.start {
                    if s < lo || s > hi {
                        problems.push(format!("variable {name:?}: start {s} outside [{lo}, {hi}]"));
                    }
                }
            }
        }
    }

    // InitialUnknowns (FMI 2.0 §2.2.8): in co-simulation, exactly the outputs with
    // initial approx or calculated and the calculated parameters, in ascending order.
    let required: HashSet<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| (v.causality == C::Output && matches!(v.effective_initial(), Some(I::Approx | I::Calculated))) || v.causality == C::CalculatedParameter)
        .map(|(i, _)| i + 1)
        .collect();
    let initial: Vec<usize> = md.model_structure.initial_unknowns.unknowns.iter().map(|u| u.index).collect();
    let initial_set: HashSet<usize> = initial.iter().copied().collect();
    let mut missing: Vec<usize> = required.difference(&initial_set).copied().collect();
    missing.sort_unstable();
    for m in missing {
        problems.push(format!("{:?} (initial approx/calculated) is missing from ModelStructure/InitialUnknowns", vars[m - 1].name));
    }
    for extra in initial_set.difference(&required) {
        if let Some(v) = vars.get(extra.wrapping_sub(1)) {
            problems.push(format!("ModelStructure/InitialUnknowns lists {:?}, which is no calculated output or calculated parameter", v.name));
        }
    }
    for list in [&md.model_structure.outputs, &md.model_structure.initial_unknowns] {
        if list.unknowns.windows(2).any(|w| w[0].index >= w[1].index) {
            problems.push("ModelStructure: Unknown elements must be in ascending index order".into());
        }
    }

    // ModelStructure/Outputs lists exactly the outputs, with valid dependency indices.
    let outputs: HashSet<usize> = vars.iter().enumerate().filter(|(_, v)| v.causality == C::Output).map(|(i, _)| i + 1).collect();
    let listed: HashSet<usize> = md.model_structure.outputs.unknowns.iter().map(|u| u.index).collect();
    for missing in outputs.difference(&listed) {
        problems.push(format!("output {:?} is missing from ModelStructure/Outputs", vars[missing - 1].name));
    }
    for u in md.model_structure.outputs.unknowns.iter().chain(&md.model_structure.initial_unknowns.unknowns).chain(&md.model_structure.derivatives.unknowns) {
        if u.index == 0 || u.index > vars.len() {
            problems.push(format!("ModelStructure refers to variable index {} of {}", u.index, vars.len()));
            continue;
        }
        match u.dependency_indices() {
            Err(e) => problems.push(e),
            Ok(Some(deps)) => {
                for d in deps {
                    if d == 0 || d > vars.len() {
                        problems.push(format!("ModelStructure: {:?} depends on variable index {d} of {}", vars[u.index - 1].name, vars.len()));
                    }
                }
            }
            Ok(None) => {}
        }
    }
    for extra in listed.difference(&outputs) {
        if let Some(v) = vars.get(extra.wrapping_sub(1)) {
            problems.push(format!("ModelStructure/Outputs lists {:?}, which is not an output", v.name));
        }
    }
    if let Some(cs) = &md.co_simulation {
        if cs.model_identifier.is_empty() || !cs.model_identifier.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            problems.push(format!("modelIdentifier {:?} is not a valid C identifier", cs.model_identifier));
        }
    }
    let mut sorted = problems;
    sorted.dedup();
    sorted
}

/// The description's problems plus the binary's: it exists and exports every function.
pub fn validate(fmu: &Fmu) -> Vec<String> {
    let mut problems = check_description(&fmu.description);
    if let Err(e) = fmu.binary() {
        problems.push(e.to_string());
    }
    problems
}
