<?xml version="1.0" encoding="UTF-8"?>
<!-- The feedthrough C test FMU (model.c): each output is its input, declared as direct
     feedthrough (Outputs dependencies on the input, InitialUnknowns too); the
     string_parameter_length output depends on the String parameter at initialization
     only, since a fixed parameter cannot change afterwards. -->
<fmiModelDescription fmiVersion="2.0" modelName="Feedthrough" guid="{a92d4f17-63c8-4e05-8f1b-2c7e6d5a9b03}"
    description="Every output is its input, one of each type (tunnel-cosim C test FMU)"
    generationTool="tunnel-cosim tests/c-fmus" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Feedthrough" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"
      canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"
      canInterpolateInputs="false" maxOutputDerivativeOrder="0"/>
  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusWarning"/>
    <Category name="logStatusError"/>
    <Category name="logCalls"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="real_continuous_in" valueReference="1" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <!-- 2 --><ScalarVariable name="real_discrete_in" valueReference="2" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <!-- 3 --><ScalarVariable name="integer_in" valueReference="3" causality="input" variability="discrete">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- 4 --><ScalarVariable name="boolean_in" valueReference="4" causality="input" variability="discrete">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- 5 --><ScalarVariable name="string_in" valueReference="5" causality="input" variability="discrete">
      <String start=""/>
    </ScalarVariable>
    <!-- 6 --><ScalarVariable name="real_continuous_out" valueReference="6" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- 7 --><ScalarVariable name="real_discrete_out" valueReference="7" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- 8 --><ScalarVariable name="integer_out" valueReference="8" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- 9 --><ScalarVariable name="boolean_out" valueReference="9" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- 10 --><ScalarVariable name="string_out" valueReference="10" causality="output" variability="discrete" initial="calculated">
      <String/>
    </ScalarVariable>
    <!-- 11 --><ScalarVariable name="string_in_length" valueReference="11" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- 12 --><ScalarVariable name="string_parameter_length" valueReference="12" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- 13 --><ScalarVariable name="real_parameter" valueReference="13" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5"/>
    </ScalarVariable>
    <!-- 14 --><ScalarVariable name="integer_parameter" valueReference="14" causality="parameter" variability="fixed" initial="exact">
      <Integer start="7"/>
    </ScalarVariable>
    <!-- 15 --><ScalarVariable name="boolean_parameter" valueReference="15" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 16 --><ScalarVariable name="string_parameter" valueReference="16" causality="parameter" variability="fixed" initial="exact">
      <String start="parameter"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies="1"/>
      <Unknown index="7" dependencies="2"/>
      <Unknown index="8" dependencies="3"/>
      <Unknown index="9" dependencies="4"/>
      <Unknown index="10" dependencies="5"/>
      <Unknown index="11" dependencies="5"/>
      <Unknown index="12" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="6" dependencies="1"/>
      <Unknown index="7" dependencies="2"/>
      <Unknown index="8" dependencies="3"/>
      <Unknown index="9" dependencies="4"/>
      <Unknown index="10" dependencies="5"/>
      <Unknown index="11" dependencies="5"/>
      <Unknown index="12" dependencies="16"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
