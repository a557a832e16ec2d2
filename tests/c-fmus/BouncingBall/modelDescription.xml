<?xml version="1.0" encoding="UTF-8"?>
<!-- The self-terminating event C test FMU (model.c). h and v are continuous states with
     start values; their derivatives, and the outputs computed at initialization
     (bounces, impact_speed, falling), are InitialUnknowns (FMI 2.0 §2.2.8). -->
<fmiModelDescription fmiVersion="2.0" modelName="BouncingBall" guid="{5e0b8c41-2f7a-4d93-b6c5-8a1d3e9f7b02}"
    description="Bouncing ball caught at its max_bounces-th impact: ends itself with fmi2Discard + fmi2Terminated (tunnel-cosim C test FMU)"
    generationTool="tunnel-cosim tests/c-fmus" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"
      canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"
      canInterpolateInputs="false" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusWarning"/>
    <Category name="logStatusError"/>
    <Category name="logCalls"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="h" valueReference="1" causality="output" variability="continuous" initial="exact" description="height">
      <Real unit="m" start="1"/>
    </ScalarVariable>
    <!-- 2 --><ScalarVariable name="der(h)" valueReference="2" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="1"/>
    </ScalarVariable>
    <!-- 3 --><ScalarVariable name="v" valueReference="3" causality="output" variability="continuous" initial="exact" description="vertical speed, up positive">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 4 --><ScalarVariable name="der(v)" valueReference="4" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="3"/>
    </ScalarVariable>
    <!-- 5 --><ScalarVariable name="g" valueReference="5" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- 6 --><ScalarVariable name="e" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="coefficient of restitution">
      <Real start="0.7" min="0" max="1"/>
    </ScalarVariable>
    <!-- 7 --><ScalarVariable name="max_bounces" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="the impact at which the ball is caught and the model ends">
      <Integer start="3" min="1"/>
    </ScalarVariable>
    <!-- 8 --><ScalarVariable name="bounces" valueReference="8" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- 9 --><ScalarVariable name="impact_speed" valueReference="9" causality="output" variability="discrete" initial="calculated" description="speed of the last impact">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 10 --><ScalarVariable name="falling" valueReference="10" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies="1"/>
      <Unknown index="3" dependencies="3"/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies="3"/>
    </Outputs>
    <Derivatives>
      <Unknown index="2" dependencies="3"/>
      <Unknown index="4" dependencies=""/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2" dependencies="3"/>
      <Unknown index="4" dependencies="5"/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
