<?xml version="1.0" encoding="UTF-8"?>
<!-- The FMI 3.0 type C test FMU (model.c): an input and an output of every scalar type,
     each output a direct feedthrough of its input. -->
<fmiModelDescription fmiVersion="3.0" modelName="Feedthrough" instantiationToken="{8f41d2c7-0b95-4e3a-b6d8-1c7a9e5f2b63}"
    description="Feedthrough of every FMI 3.0 scalar type (tunnel-cosim FMI 3.0 C test FMU)"
    generationTool="tunnel-cosim tests/c-fmus/fmi3" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Feedthrough" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="false" canSerializeFMUState="false"
      hasEventMode="false"/>
  <TypeDefinitions>
    <EnumerationType name="Mode">
      <Item name="off" value="1"/>
      <Item name="on" value="2"/>
      <Item name="auto" value="3"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusError"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="simulation time"/>
    <Float32 name="u_f32" valueReference="1" causality="input" variability="continuous" start="0.5"/>
    <Float32 name="y_f32" valueReference="2" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="u_f64" valueReference="3" causality="input" variability="continuous" start="0.25"/>
    <Float64 name="y_f64" valueReference="4" causality="output" variability="continuous" initial="calculated"/>
    <Int8 name="u_i8" valueReference="5" causality="input" variability="discrete" start="-8"/>
    <Int8 name="y_i8" valueReference="6" causality="output" variability="discrete" initial="calculated"/>
    <UInt8 name="u_u8" valueReference="7" causality="input" variability="discrete" start="200"/>
    <UInt8 name="y_u8" valueReference="8" causality="output" variability="discrete" initial="calculated"/>
    <Int16 name="u_i16" valueReference="9" causality="input" variability="discrete" start="-16000"/>
    <Int16 name="y_i16" valueReference="10" causality="output" variability="discrete" initial="calculated"/>
    <UInt16 name="u_u16" valueReference="11" causality="input" variability="discrete" start="60000"/>
    <UInt16 name="y_u16" valueReference="12" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="u_i32" valueReference="13" causality="input" variability="discrete" start="-2000000000"/>
    <Int32 name="y_i32" valueReference="14" causality="output" variability="discrete" initial="calculated"/>
    <UInt32 name="u_u32" valueReference="15" causality="input" variability="discrete" start="4000000"/>
    <UInt32 name="y_u32" valueReference="16" causality="output" variability="discrete" initial="calculated"/>
    <Int64 name="u_i64" valueReference="17" causality="input" variability="discrete" start="-5000000000"/>
    <Int64 name="y_i64" valueReference="18" causality="output" variability="discrete" initial="calculated"/>
    <UInt64 name="u_u64" valueReference="19" causality="input" variability="discrete" start="7"/>
    <UInt64 name="y_u64" valueReference="20" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="u_bool" valueReference="21" causality="input" variability="discrete" start="true"/>
    <Boolean name="y_bool" valueReference="22" causality="output" variability="discrete" initial="calculated"/>
    <Enumeration name="u_enum" valueReference="23" causality="input" variability="discrete" declaredType="Mode" start="2"/>
    <Enumeration name="y_enum" valueReference="24" causality="output" variability="discrete" declaredType="Mode" initial="calculated"/>
    <String name="u_string" valueReference="25" causality="input" variability="discrete"><Start value="hello"/></String>
    <String name="y_string" valueReference="26" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="string_length" valueReference="27" causality="output" variability="discrete" initial="calculated"/>
    <Binary name="u_binary" valueReference="28" causality="input" variability="discrete"><Start value="0102ff"/></Binary>
    <Binary name="y_binary" valueReference="29" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="binary_size" valueReference="30" causality="output" variability="discrete" initial="calculated"/>
    <UInt32 name="binary_sum" valueReference="31" causality="output" variability="discrete" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="1"/>
    <Output valueReference="4" dependencies="3"/>
    <Output valueReference="6" dependencies="5"/>
    <Output valueReference="8" dependencies="7"/>
    <Output valueReference="10" dependencies="9"/>
    <Output valueReference="12" dependencies="11"/>
    <Output valueReference="14" dependencies="13"/>
    <Output valueReference="16" dependencies="15"/>
    <Output valueReference="18" dependencies="17"/>
    <Output valueReference="20" dependencies="19"/>
    <Output valueReference="22" dependencies="21"/>
    <Output valueReference="24" dependencies="23"/>
    <Output valueReference="26" dependencies="25"/>
    <Output valueReference="27" dependencies="25"/>
    <Output valueReference="29" dependencies="28"/>
    <Output valueReference="30" dependencies="28"/>
    <Output valueReference="31" dependencies="28"/>
    <InitialUnknown valueReference="2" dependencies="1"/>
    <InitialUnknown valueReference="4" dependencies="3"/>
    <InitialUnknown valueReference="6" dependencies="5"/>
    <InitialUnknown valueReference="8" dependencies="7"/>
    <InitialUnknown valueReference="10" dependencies="9"/>
    <InitialUnknown valueReference="12" dependencies="11"/>
    <InitialUnknown valueReference="14" dependencies="13"/>
    <InitialUnknown valueReference="16" dependencies="15"/>
    <InitialUnknown valueReference="18" dependencies="17"/>
    <InitialUnknown valueReference="20" dependencies="19"/>
    <InitialUnknown valueReference="22" dependencies="21"/>
    <InitialUnknown valueReference="24" dependencies="23"/>
    <InitialUnknown valueReference="26" dependencies="25"/>
    <InitialUnknown valueReference="27" dependencies="25"/>
    <InitialUnknown valueReference="29" dependencies="28"/>
    <InitialUnknown valueReference="30" dependencies="28"/>
    <InitialUnknown valueReference="31" dependencies="28"/>
  </ModelStructure>
</fmiModelDescription>
