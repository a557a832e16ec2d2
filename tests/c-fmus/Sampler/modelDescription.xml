<?xml version="1.0" encoding="UTF-8"?>
<!-- The sampled component C test FMU (model.c): steps only by its period, holds its input
     over each step, y(t + T) = y(t) + T*u(t); counts the steps off its sample grid. -->
<fmiModelDescription fmiVersion="2.0" modelName="Sampler" guid="{3f6c1b2e-8d4a-4e7b-9a15-c0d2e4f6a8b1}"
    description="A sampled integrator that can only step by its own period (tunnel-cosim C test FMU)"
    generationTool="tunnel-cosim tests/c-fmus" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Sampler" canHandleVariableCommunicationStepSize="false"
      canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"
      canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"
      canInterpolateInputs="false" maxOutputDerivativeOrder="0"/>
  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusWarning"/>
    <Category name="logStatusError"/>
    <Category name="logCalls"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.05"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="y" valueReference="2" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="last_point" valueReference="3" causality="output" variability="discrete" initial="calculated"><Real/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="last_step" valueReference="4" causality="output" variability="discrete" initial="calculated"><Real/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="steps" valueReference="5" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="off_grid" valueReference="6" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="period" valueReference="7" causality="parameter" variability="fixed" initial="exact"><Real start="0.05"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
