<?xml version="1.0" encoding="UTF-8"?>
<!-- The FMI 3.0 continuous-state C test FMU (model.c): x and v are states with start
     values (initial exact), their derivatives initial="calculated" and so
     InitialUnknowns; ModelStructure by value reference. x_f32 is x as a Float32. -->
<fmiModelDescription fmiVersion="3.0" modelName="Oscillator" instantiationToken="{0a3c1f52-7e64-4b18-9d2f-3c5e8a1b6d41}"
    description="Damped oscillator, RK4 on a fixed 1 ms grid (tunnel-cosim FMI 3.0 C test FMU)"
    generationTool="tunnel-cosim tests/c-fmus/fmi3" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Oscillator" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="false" canSerializeFMUState="false"
      providesDirectionalDerivatives="false" hasEventMode="false"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusError"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="simulation time"/>
    <Float64 name="x" valueReference="1" causality="output" variability="continuous" initial="exact" start="1" unit="m" description="position"/>
    <Float64 name="der(x)" valueReference="2" causality="local" variability="continuous" initial="calculated" derivative="1"/>
    <Float64 name="v" valueReference="3" causality="output" variability="continuous" initial="exact" start="0" unit="m/s" description="velocity"/>
    <Float64 name="der(v)" valueReference="4" causality="local" variability="continuous" initial="calculated" derivative="3"/>
    <Float64 name="k" valueReference="5" causality="parameter" variability="fixed" start="4" description="stiffness"/>
    <Float64 name="c" valueReference="6" causality="parameter" variability="fixed" start="0.3" description="damping"/>
    <Float64 name="m" valueReference="7" causality="parameter" variability="fixed" start="1" description="mass"/>
    <Float64 name="F" valueReference="8" causality="input" variability="continuous" start="0" unit="N" description="force"/>
    <Float32 name="x_f32" valueReference="9" causality="output" variability="continuous" initial="calculated" unit="m" description="x as a Float32"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies="1"/>
    <Output valueReference="3" dependencies="3"/>
    <Output valueReference="9" dependencies="1"/>
    <ContinuousStateDerivative valueReference="2" dependencies="3"/>
    <ContinuousStateDerivative valueReference="4" dependencies="1 3 8"/>
    <InitialUnknown valueReference="2" dependencies="3"/>
    <InitialUnknown valueReference="4" dependencies="1 3 5 6 7 8"/>
    <InitialUnknown valueReference="9" dependencies="1"/>
  </ModelStructure>
</fmiModelDescription>
