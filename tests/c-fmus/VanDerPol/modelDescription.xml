<?xml version="1.0" encoding="UTF-8"?>
<!-- The continuous-state C test FMU (model.c). x0 and x1 are continuous states with
     start values (initial exact), so they are knowns at initialization; their
     derivatives are initial="calculated" and therefore InitialUnknowns (FMI 2.0 §2.2.8),
     with the knowns they are computed from as dependencies. The outputs are the states
     themselves: each depends on its own state and on no input. -->
<fmiModelDescription fmiVersion="2.0" modelName="VanDerPol" guid="{c7f3a1d2-5b4e-4f60-9a8b-7d2e1c0f3a01}"
    description="Van der Pol oscillator, RK4 on a fixed 1 ms grid (tunnel-cosim C test FMU)"
    generationTool="tunnel-cosim tests/c-fmus" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="VanDerPol" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"
      canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"
      canInterpolateInputs="false" maxOutputDerivativeOrder="0"/>
  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusWarning"/>
    <Category name="logStatusError"/>
    <Category name="logCalls"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="x0" valueReference="1" causality="output" variability="continuous" initial="exact" description="first state">
      <Real start="2"/>
    </ScalarVariable>
    <!-- 2 --><ScalarVariable name="der(x0)" valueReference="2" causality="local" variability="continuous" initial="calculated">
      <Real derivative="1"/>
    </ScalarVariable>
    <!-- 3 --><ScalarVariable name="x1" valueReference="3" causality="output" variability="continuous" initial="exact" description="second state">
      <Real start="0"/>
    </ScalarVariable>
    <!-- 4 --><ScalarVariable name="der(x1)" valueReference="4" causality="local" variability="continuous" initial="calculated">
      <Real derivative="3"/>
    </ScalarVariable>
    <!-- 5 --><ScalarVariable name="mu" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="damping">
      <Real start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies="1"/>
      <Unknown index="3" dependencies="3"/>
    </Outputs>
    <Derivatives>
      <Unknown index="2" dependencies="3"/>
      <Unknown index="4" dependencies="1 3"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2" dependencies="3"/>
      <Unknown index="4" dependencies="1 3 5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
