<?xml version="1.0" encoding="UTF-8"?>
<!-- The misbehaving C test FMU (faulty.c): y = time, y2 = u; its faults come from the
     environment (TEST_FMU_FAULT), see faulty.c. The description below is the
     well-behaved part; `description` may carry control characters in a test. -->
<fmiModelDescription fmiVersion="2.0" modelName="Faulty" guid="{5f1e0c3a-9d2b-4c7e-8a61-0b3d2f4e6a17}"
    description="@DESCRIPTION@" generationTool="tunnel-cosim tests/c-fmus" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Faulty" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="0" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y2" valueReference="2" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1" dependencies=""/><Unknown index="3" dependencies="2"/></Outputs>
    <InitialUnknowns><Unknown index="1" dependencies=""/><Unknown index="3" dependencies="2"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
