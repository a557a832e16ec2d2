//! Structural checks of a model description (FMI 2.0 §2.2) and of the binary, the part
//! of `fmpy validate` a master needs before it trusts an FMU with a simulation.

use std::collections::HashSet;

use super::model_description::{
    Causality as C, Initial as I, ModelDescription, Variability as V, VariableType,
};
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

/// Set differences in index order, so `validate` lists its findings the same way each run.
fn sorted<'a>(indices: impl Iterator<Item = &'a usize>) -> Vec<usize> {
    let mut v: Vec<usize> = indices.copied().collect();
    v.sort_unstable();
    v
}

/// Every problem of the model description, each naming the variable or element.
pub fn check_description(md: &ModelDescription) -> Vec<String> {
    let mut problems = Vec::new();
    let vars = md.variables();
    let mut names = HashSet::new();
    let units: HashSet<&str> = md
        .unit_definitions
        .units
        .iter()
        .map(|u| u.name.as_str())
        .collect();
    for v in vars {
        let name = &v.name;
        if name.is_empty() {
            problems.push(format!(
                "a variable (valueReference {}) has an empty name",
                v.value_reference
            ));
        }
        if !names.insert(name.as_str()) {
            problems.push(format!("variable name {name:?} is used twice"));
        }
        let Some(kind) = v.variable_type() else {
            problems.push(format!("variable {name:?} needs exactly one of Real, Integer, Boolean, String, Enumeration"));
            continue;
        };
        if !combination_allowed(v.causality, v.variability) {
            problems.push(format!(
                "variable {name:?}: causality {:?} with variability {:?} is not allowed",
                v.causality, v.variability
            ));
        }
        if kind != VariableType::Real && v.variability == V::Continuous {
            problems.push(format!(
                "variable {name:?}: only Real variables can be continuous"
            ));
        }
        let initial = v.effective_initial();
        let has_start = v.start().is_some() || v.wide_start.is_some();
        match (v.causality, initial) {
            (C::Input, _) | (C::Parameter, _) if !has_start => problems.push(format!(
                "variable {name:?} ({:?}) needs a start value",
                v.causality
            )),
            (C::Independent, _) if has_start || v.initial.is_some() => problems.push(format!(
                "variable {name:?}: the independent variable has no start or initial"
            )),
            (C::Parameter, Some(i)) if i != I::Exact => problems.push(format!(
                "variable {name:?}: a parameter must have initial=\"exact\""
            )),
            (_, Some(I::Calculated)) if has_start => problems.push(format!(
                "variable {name:?}: initial=\"calculated\" must not have a start value"
            )),
            (_, Some(I::Exact | I::Approx)) if !has_start => problems.push(format!(
                "variable {name:?}: initial=\"{:?}\" needs a start value",
                initial.unwrap()
            )),
            _ => {}
        }
        if let Some(unit) = v.unit() {
            if !units.contains(unit) {
                problems.push(format!(
                    "variable {name:?}: unit {unit:?} is not in UnitDefinitions"
                ));
            }
        }
        if let Some(declared) = v.declared_type() {
            match md.simple_type(declared) {
                None => problems.push(format!(
                    "variable {name:?}: declaredType {declared:?} is not in TypeDefinitions"
                )),
                Some(t) if kind == VariableType::Enumeration && t.enumeration.is_none() => problems
                    .push(format!(
                        "variable {name:?}: declaredType {declared:?} is not an enumeration"
                    )),
                _ => {}
            }
        } else if kind == VariableType::Enumeration {
            problems.push(format!(
                "enumeration variable {name:?} needs a declaredType"
            ));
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

    // Aliases (FMI 2.0 §2.2.7: one value reference per base type, Enumeration sharing
    // Integer's) are one value: two start values that differ cannot both hold, and the
    // FMU silently takes one of them.
    let mut by_reference: std::collections::BTreeMap<
        (u8, u32),
        Vec<&super::model_description::ScalarVariable>,
    > = Default::default();
    for v in vars {
        let base = match v.variable_type() {
            Some(VariableType::Real) => 0,
            Some(VariableType::Integer | VariableType::Enumeration) => 1,
            Some(VariableType::Boolean) => 2,
            Some(VariableType::String) => 3,
            Some(VariableType::Binary) => 4,
            None => continue,
        };
        by_reference
            .entry((base, v.value_reference))
            .or_default()
            .push(v);
    }
    for aliases in by_reference.values() {
        let with_start: Vec<_> = aliases
            .iter()
            .filter_map(|v| v.start().map(|s| (v, s)))
            .collect();
        if let Some(((first, s1), (second, s2))) = with_start
            .iter()
            .zip(with_start.iter().skip(1))
            .find(|((_, a), (_, b))| a != b)
        {
            problems.push(format!(
                "variables {:?} (start {s1}) and {:?} (start {s2}) alias value reference {} but their start values differ",
                first.name, second.name, first.value_reference
            ));
        }
    }

    // InitialUnknowns (FMI 2.0 §2.2.8): exactly the outputs with initial approx or
    // calculated, the calculated parameters, and every continuous-time state and state
    // derivative (ModelStructure/Derivatives and the states they name) with initial approx
    // or calculated, in ascending order. Co-simulation FMUs exported from Modelica tools
    // (the Reference FMUs' BouncingBall, VanDerPol) declare Derivatives too.
    let approx_or_calculated = |i: usize| {
        vars.get(i.wrapping_sub(1))
            .is_some_and(|v| matches!(v.effective_initial(), Some(I::Approx | I::Calculated)))
    };
    let mut required: HashSet<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == C::Output
                && matches!(v.effective_initial(), Some(I::Approx | I::Calculated)))
                || v.causality == C::CalculatedParameter
        })
        .map(|(i, _)| i + 1)
        .collect();
    for derivative in &md.model_structure.derivatives.unknowns {
        let state = vars
            .get(derivative.index.wrapping_sub(1))
            .and_then(|v| v.real.as_ref())
            .and_then(|r| r.derivative)
            .map(|s| s as usize);
        for index in std::iter::once(derivative.index).chain(state) {
            if approx_or_calculated(index) {
                required.insert(index);
            }
        }
    }
    let initial: Vec<usize> = md
        .model_structure
        .initial_unknowns
        .unknowns
        .iter()
        .map(|u| u.index)
        .collect();
    let initial_set: HashSet<usize> = initial.iter().copied().collect();
    for m in sorted(required.difference(&initial_set)) {
        problems.push(format!(
            "{:?} (initial approx/calculated) is missing from ModelStructure/InitialUnknowns",
            vars[m - 1].name
        ));
    }
    for extra in sorted(initial_set.difference(&required)) {
        if let Some(v) = vars.get(extra.wrapping_sub(1)) {
            problems.push(format!("ModelStructure/InitialUnknowns lists {:?}, which is no calculated output, calculated parameter, state or state derivative", v.name));
        }
    }
    for list in [
        &md.model_structure.outputs,
        &md.model_structure.initial_unknowns,
    ] {
        if list.unknowns.windows(2).any(|w| w[0].index >= w[1].index) {
            problems
                .push("ModelStructure: Unknown elements must be in ascending index order".into());
        }
    }

    // ModelStructure/Outputs lists exactly the outputs, with valid dependency indices.
    let outputs: HashSet<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == C::Output)
        .map(|(i, _)| i + 1)
        .collect();
    let listed: HashSet<usize> = md
        .model_structure
        .outputs
        .unknowns
        .iter()
        .map(|u| u.index)
        .collect();
    for missing in sorted(outputs.difference(&listed)) {
        problems.push(format!(
            "output {:?} is missing from ModelStructure/Outputs",
            vars[missing - 1].name
        ));
    }
    for u in md
        .model_structure
        .outputs
        .unknowns
        .iter()
        .chain(&md.model_structure.initial_unknowns.unknowns)
        .chain(&md.model_structure.derivatives.unknowns)
    {
        if u.index == 0 || u.index > vars.len() {
            problems.push(format!(
                "ModelStructure refers to variable index {} of {}",
                u.index,
                vars.len()
            ));
            continue;
        }
        match u.dependency_indices() {
            Err(e) => problems.push(e),
            Ok(Some(deps)) => {
                for d in deps {
                    if d == 0 || d > vars.len() {
                        problems.push(format!(
                            "ModelStructure: {:?} depends on variable index {d} of {}",
                            vars[u.index - 1].name,
                            vars.len()
                        ));
                    }
                }
            }
            Ok(None) => {}
        }
    }
    for extra in sorted(listed.difference(&outputs)) {
        if let Some(v) = vars.get(extra.wrapping_sub(1)) {
            problems.push(format!(
                "ModelStructure/Outputs lists {:?}, which is not an output",
                v.name
            ));
        }
    }
    if let Some(cs) = &md.co_simulation {
        if cs.model_identifier.is_empty()
            || !cs
                .model_identifier
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            problems.push(format!(
                "modelIdentifier {:?} is not a valid C identifier",
                cs.model_identifier
            ));
        }
    }
    let mut sorted = problems;
    sorted.dedup();
    sorted
}

/// The description's problems plus the binary's: it exists and exports every function.
pub fn validate(fmu: &Fmu) -> Vec<String> {
    validate_with(fmu, None)
}

/// [`validate`], the binary loaded by an isolated host process when `isolation` is given
/// (`validate --isolate`: a library whose constructor crashes at load time is a problem
/// reported, not a crash of the validator). FMI 3.0 binaries are FMI 2.0's host's
/// business only as far as loading: they are refused, as `--isolate` refuses them.
pub fn validate_with(
    fmu: &Fmu,
    isolation: Option<&crate::fmi2::isolated::Isolation>,
) -> Vec<String> {
    let mut problems = check_description(&fmu.description);
    let loaded = match isolation {
        None => fmu.load_binary(),
        Some(_) if fmu.is_fmi3() => Err(crate::Error::Unsupported(
            "--isolate checks FMI 2.0 binaries only; an FMI 3.0 one is not loaded".into(),
        )),
        Some(isolation) => fmu.binary_path().and_then(|path| {
            if path.is_file() {
                crate::fmi2::isolated::binary(&path, isolation).map(drop)
            } else {
                Err(fmu.missing_binary(&path))
            }
        }),
    };
    if let Err(e) = loaded {
        problems.push(e.to_string());
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A co-simulation FMU with a continuous state, as Modelica tools export it (the
    /// Reference FMUs' Dahlquist): `x` and `der(x)` belong in InitialUnknowns (FMI 2.0
    /// §2.2.8), `der(x)` in ModelStructure/Derivatives.
    const STATEFUL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="D" guid="{g}">
  <CoSimulation modelIdentifier="D"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="1" causality="output" variability="continuous" initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="2" causality="local" variability="continuous" initial="calculated"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="3" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1" dependencies=""/></Outputs>
    <Derivatives><Unknown index="2" dependencies="1 3"/></Derivatives>
    <InitialUnknowns><Unknown index="2" dependencies="1 3"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>"#;

    fn problems(xml: &str) -> Vec<String> {
        check_description(&ModelDescription::parse(xml).expect("parses"))
    }

    #[test]
    fn state_derivatives_belong_in_initial_unknowns() {
        assert_eq!(problems(STATEFUL), Vec::<String>::new());
        let without = STATEFUL.replace(
            r#"<InitialUnknowns><Unknown index="2" dependencies="1 3"/></InitialUnknowns>"#,
            "",
        );
        assert_eq!(
            problems(&without),
            [
                r#""der(x)" (initial approx/calculated) is missing from ModelStructure/InitialUnknowns"#
            ]
        );
        // A state with initial="approx" (calculated by the FMU from a guess) is required too.
        let approx = STATEFUL.replace(
            r#"initial="exact"><Real start="1"/>"#,
            r#"initial="approx"><Real start="1"/>"#,
        );
        assert_eq!(
            problems(&approx),
            [r#""x" (initial approx/calculated) is missing from ModelStructure/InitialUnknowns"#]
        );
        // Not a state, not an output: still refused in InitialUnknowns.
        let extra = STATEFUL.replace(
            r#"<Unknown index="2" dependencies="1 3"/></InitialUnknowns>"#,
            r#"<Unknown index="2" dependencies="1 3"/><Unknown index="3"/></InitialUnknowns>"#,
        );
        assert_eq!(problems(&extra).len(), 1, "{:?}", problems(&extra));
    }

    #[test]
    fn findings_come_in_the_same_order_every_run() {
        let broken = STATEFUL.replace(
            r#"<Outputs><Unknown index="1" dependencies=""/></Outputs>"#,
            r#"<Outputs><Unknown index="2"/><Unknown index="3"/></Outputs>"#,
        );
        let first = problems(&broken);
        assert!(first.len() >= 3, "{first:?}");
        for _ in 0..20 {
            assert_eq!(problems(&broken), first);
        }
    }

    #[test]
    fn aliases_with_different_start_values_are_found() {
        let alias = |start: &str| {
            STATEFUL.replace(
                r#"<ScalarVariable name="k" valueReference="3" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>"#,
                &format!(r#"<ScalarVariable name="k" valueReference="3" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable><ScalarVariable name="k2" valueReference="3" causality="parameter" variability="fixed"><Real start="{start}"/></ScalarVariable>"#),
            )
        };
        assert_eq!(
            problems(&alias("1")),
            Vec::<String>::new(),
            "aliases agreeing are fine"
        );
        assert_eq!(
            problems(&alias("2")),
            [
                r#"variables "k" (start 1) and "k2" (start 2) alias value reference 3 but their start values differ"#
            ]
        );
    }
}
