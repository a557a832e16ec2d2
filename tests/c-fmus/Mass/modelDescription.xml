<?xml version="1.0" encoding="UTF-8"?>
<!-- One mass of the two-mass oscillator C test FMU (model.c): inputs the other mass's
     position and speed, outputs its own (states, no direct feedthrough); FMU state
     offered for rollback. -->
<fmiModelDescription fmiVersion="2.0" modelName="Mass" guid="{9b3e2a70-4c1d-4f8e-a5b6-1d7c3e9f0a22}"
    description="One mass of a two-mass oscillator, coupled by position and speed (tunnel-cosim C test FMU)"
    generationTool="tunnel-cosim tests/c-fmus" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Mass" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"
      canGetAndSetFMUstate="true" canSerializeFMUstate="false" providesDirectionalDerivative="false"
      canInterpolateInputs="false" maxOutputDerivativeOrder="0"/>
  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusWarning"/>
    <Category name="logStatusError"/>
    <Category name="logCalls"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="x_other" valueReference="1" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="v_other" valueReference="2" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="x" valueReference="3" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="v" valueReference="4" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="m" valueReference="5" causality="parameter" variability="fixed" initial="exact"><Real start="1"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="c" valueReference="6" causality="parameter" variability="fixed" initial="exact"><Real start="10"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="d" valueReference="7" causality="parameter" variability="fixed" initial="exact"><Real start="0.5"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="c_c" valueReference="8" causality="parameter" variability="fixed" initial="exact"><Real start="100"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="d_c" valueReference="9" causality="parameter" variability="fixed" initial="exact"><Real start="1"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="x0" valueReference="10" causality="parameter" variability="fixed" initial="exact"><Real start="0"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="v0" valueReference="11" causality="parameter" variability="fixed" initial="exact"><Real start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="10"/>
      <Unknown index="4" dependencies="11"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
