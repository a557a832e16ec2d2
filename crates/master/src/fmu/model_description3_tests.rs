use super::*;

const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{tok}">
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true"
      hasEventMode="true" mightReturnEarlyFromDoStep="true" providesDirectionalDerivatives="true"/>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/></Unit></UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Length" unit="m"/>
    <EnumerationType name="Mode"><Item name="off" value="1"/><Item name="on" value="2"/></EnumerationType>
  </TypeDefinitions>
  <DefaultExperiment stopTime="2" stepSize="0.5"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="7" causality="output" initial="exact" start="1.5" unit="m"/>
    <Float64 name="der(x)" valueReference="8" causality="local" initial="calculated" derivative="7"/>
    <Float32 name="f" valueReference="3" causality="input" start="0.1"/>
    <UInt8 name="n" valueReference="4" causality="parameter" variability="fixed" start="200" max="250"/>
    <Int64 name="big" valueReference="5" causality="parameter" variability="fixed" start="-9000000000" min="-9000000000"/>
    <Boolean name="b" valueReference="6" causality="input" start="true"/>
    <String name="s" valueReference="9" causality="parameter" variability="fixed"><Start value="hi"/></String>
    <Binary name="blob" valueReference="10" causality="parameter" variability="fixed"><Start value="00ff10"/></Binary>
    <Enumeration name="mode" valueReference="11" causality="input" declaredType="Mode" start="2"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7" dependencies="3 11"/>
    <ContinuousStateDerivative valueReference="8" dependencies="7"/>
    <InitialUnknown valueReference="8" dependencies="7"/>
    <EventIndicator valueReference="7"/>
  </ModelStructure>
</fmiModelDescription>"#;

#[test]
fn typed_elements_map_onto_the_masters_types_with_fmi3_defaults() {
    let md = ModelDescription::parse(XML).unwrap();
    assert_eq!(
        (md.fmi_version.as_str(), md.guid.as_str()),
        ("3.0", "{tok}")
    );
    let cs = md.co_simulation.as_ref().unwrap();
    assert!(
        cs.has_event_mode && cs.might_return_early_from_do_step && cs.can_get_and_set_fmu_state
    );
    assert!(cs.provides_directional_derivative && !cs.can_return_early_after_intermediate_update);
    let kind = |n: &str| {
        let v = md.variable(n).unwrap();
        (v.variable_type(), v.fmi3_type, v.variability)
    };
    use Fmi3Type as T;
    assert_eq!(
        kind("x"),
        (
            Some(VariableType::Real),
            Some(T::Float64),
            Variability::Continuous
        )
    );
    assert_eq!(
        kind("f"),
        (
            Some(VariableType::Real),
            Some(T::Float32),
            Variability::Continuous
        )
    );
    // FMI 3.0: everything but floats is discrete by default.
    assert_eq!(
        kind("n"),
        (
            Some(VariableType::Integer),
            Some(T::UInt8),
            Variability::Fixed
        )
    );
    assert_eq!(
        kind("b"),
        (
            Some(VariableType::Boolean),
            Some(T::Boolean),
            Variability::Discrete
        )
    );
    assert_eq!(
        kind("mode"),
        (
            Some(VariableType::Enumeration),
            Some(T::Enumeration),
            Variability::Discrete
        )
    );
    assert_eq!(kind("blob").0, Some(VariableType::Binary));
    // A Float32 start is the f32 the FMU holds, widened.
    assert_eq!(
        md.variable("f").unwrap().start(),
        Some(Value::Real(f64::from(0.1f32)))
    );
    assert_eq!(md.variable("n").unwrap().start(), Some(Value::Integer(200)));
    assert_eq!(
        md.variable("s").unwrap().start(),
        Some(Value::String("hi".into()))
    );
    assert_eq!(
        md.variable("blob").unwrap().start(),
        Some(Value::Binary(vec![0, 255, 16]))
    );
    assert_eq!(
        md.variable("mode").unwrap().start(),
        Some(Value::Integer(2))
    );
    // An Int64 beyond the master's 32-bit Integer: no start or bound it could carry.
    let big = md.variable("big").unwrap().integer.as_ref().unwrap();
    assert_eq!((big.start, big.min), (None, None));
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
    assert_eq!(
        md.simple_type("Length")
            .unwrap()
            .real
            .as_ref()
            .unwrap()
            .unit
            .as_deref(),
        Some("m")
    );
}

#[test]
fn model_structure_by_value_reference_becomes_indices() {
    let md = ModelDescription::parse(XML).unwrap();
    let s = &md.model_structure;
    assert_eq!(s.outputs.unknowns.len(), 1);
    assert_eq!(s.outputs.unknowns[0].index, 2);
    assert_eq!(s.outputs.unknowns[0].dependencies.as_deref(), Some("4 10"));
    assert_eq!(s.derivatives.unknowns[0].index, 3);
    assert_eq!(
        md.variable("der(x)")
            .unwrap()
            .real
            .as_ref()
            .unwrap()
            .derivative,
        Some(2)
    );
    assert_eq!(md.output_input_dependencies("x"), vec!["f", "mode"]);
    let problems = crate::fmu::check_description(&md);
    assert!(problems.is_empty(), "{problems:?}");
}

#[test]
fn what_the_master_cannot_import_is_refused_by_name() {
    let refused = |from: &str, to: &str| {
        assert!(XML.contains(from), "{from}");
        ModelDescription::parse(&XML.replace(from, to))
            .unwrap_err()
            .reason
    };
    let array = refused(
        r#"<Float32 name="f" valueReference="3" causality="input" start="0.1"/>"#,
        r#"<Float32 name="f" valueReference="3" causality="input" start="0.1 0.2"><Dimension start="2"/></Float32>"#,
    );
    assert!(
        array.contains("\"f\" is an array") && array.contains("not supported"),
        "{array}"
    );
    let clock = refused(
        r#"<Boolean name="b" valueReference="6" causality="input" start="true"/>"#,
        r#"<Clock name="b" valueReference="6" causality="input"/>"#,
    );
    assert!(clock.contains("\"b\" is a Clock"), "{clock}");
    let twice = refused(
        r#"name="b" valueReference="6""#,
        r#"name="b" valueReference="7""#,
    );
    assert!(twice.contains("share value reference 7"), "{twice}");
    let unknown = refused(
        r#"<Output valueReference="7" dependencies="3 11"/>"#,
        r#"<Output valueReference="7" dependencies="3 99"/>"#,
    );
    assert!(unknown.contains("value reference 99"), "{unknown}");
    let wide = refused(r#"start="200" max="250""#, r#"start="300""#);
    assert!(wide.contains("\"300\" is not a UInt8"), "{wide}");
}
