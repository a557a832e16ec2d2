<?xml version="1.0" encoding="UTF-8"?>
<!-- The FMI 3.0 event C test FMU (model.c): impacts are state events, handled in the
     master's event mode after an early return (hasEventMode); the max_bounces-th impact
     ends the simulation (terminateSimulation). -->
<fmiModelDescription fmiVersion="3.0" modelName="BouncingBall" instantiationToken="{3d9b7e20-41c6-4f8a-a5d3-6b2e9c0f4a17}"
    description="Bouncing ball with state events, event mode and early return (tunnel-cosim FMI 3.0 C test FMU)"
    generationTool="tunnel-cosim tests/c-fmus/fmi3" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="false" canSerializeFMUState="false"
      hasEventMode="true" mightReturnEarlyFromDoStep="true" canReturnEarlyAfterIntermediateUpdate="false"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusError"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="simulation time"/>
    <Float64 name="h" valueReference="1" causality="output" variability="continuous" initial="exact" start="1" unit="m" description="height"/>
    <Float64 name="der(h)" valueReference="2" causality="local" variability="continuous" initial="calculated" derivative="1" unit="m/s"/>
    <Float64 name="v" valueReference="3" causality="output" variability="continuous" initial="exact" start="0" unit="m/s" description="velocity"/>
    <Float64 name="der(v)" valueReference="4" causality="local" variability="continuous" initial="calculated" derivative="3" unit="m/s2"/>
    <Float64 name="g" valueReference="5" causality="parameter" variability="fixed" start="9.81" unit="m/s2"/>
    <Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.7" description="coefficient of restitution"/>
    <Int32 name="max_bounces" valueReference="7" causality="parameter" variability="fixed" start="3" min="1"/>
    <Int32 name="bounces" valueReference="8" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="impact_speed" valueReference="9" causality="output" variability="discrete" initial="calculated" unit="m/s"/>
    <Boolean name="falling" valueReference="10" causality="output" variability="discrete" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies="1"/>
    <Output valueReference="3" dependencies="3"/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies="3"/>
    <ContinuousStateDerivative valueReference="2" dependencies="3"/>
    <ContinuousStateDerivative valueReference="4" dependencies=""/>
    <InitialUnknown valueReference="2" dependencies="3"/>
    <InitialUnknown valueReference="4" dependencies="5"/>
    <InitialUnknown valueReference="8" dependencies=""/>
    <InitialUnknown valueReference="9" dependencies=""/>
    <InitialUnknown valueReference="10" dependencies="3"/>
  </ModelStructure>
</fmiModelDescription>
