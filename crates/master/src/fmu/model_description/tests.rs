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
