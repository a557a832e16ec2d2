<?xml version="1.0" encoding="UTF-8"?>
<!-- The step gain C test FMU (model.c): y = k·u + c + r·t computed only in the step,
     direct feedthrough still declared (Outputs, InitialUnknowns); FMU state offered. -->
<fmiModelDescription fmiVersion="2.0" modelName="StepGain" guid="{0c4e7a92-6b3d-4f15-8e2a-5d9b1c7f3e60}"
    description="y = k*u + c + r*t computed in the step, feedthrough declared (tunnel-cosim C test FMU)"
    generationTool="tunnel-cosim tests/c-fmus" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="StepGain" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"
      canGetAndSetFMUstate="true" canSerializeFMUstate="false" providesDirectionalDerivative="false"
      canInterpolateInputs="false" maxOutputDerivativeOrder="0"/>
  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusWarning"/>
    <Category name="logStatusError"/>
    <Category name="logCalls"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="u" valueReference="1" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <!-- 2 --><ScalarVariable name="y" valueReference="2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- 3 --><ScalarVariable name="k" valueReference="3" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5"/>
    </ScalarVariable>
    <!-- 4 --><ScalarVariable name="c" valueReference="4" causality="parameter" variability="fixed" initial="exact">
      <Real start="1"/>
    </ScalarVariable>
    <!-- 5 --><ScalarVariable name="r" valueReference="5" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="1"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies="1 3 4 5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
