<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Terrain" guid="{86b81a36-4b2a-54c9-ae05-aa5c190a5936}" description="Roadway terrain and interference for the tracked robot: slip, side slip, ICR expansion, load and slope" generationTool="fmi2-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Terrain" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events, logged with debug logging on: initialization done, a step no longer than the rounding of the master's clock (the time moves, the model does not step)"/>
    <Category name="logStatusWarning" description="Calls that returned fmi2Warning"/>
    <Category name="logStatusDiscard" description="Calls that returned fmi2Discard"/>
    <Category name="logStatusError" description="Calls that returned fmi2Error"/>
    <Category name="logStatusFatal" description="Calls that returned fmi2Fatal"/>
    <Category name="logAll" description="Every message"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <VendorAnnotations>
    <Tool name="org.tunnel-cosim">
      <IntegerChoices>
        <Variable name="interference">
          <Item name="none" value="1" description="No interference"/>
          <Item name="intermittent" value="2" description="Bursts: obstacles, one-sided resistance, slip spikes"/>
          <Item name="continuous" value="3" description="Persistent coloured noise on slip, side slip and load"/>
        </Variable>
        <Variable name="scene">
          <Item name="single" value="1" description="Simple, clean, repetitive roadway"/>
          <Item name="complex" value="2" description="Curved, narrow, cross-roads, slopes, higher slip"/>
        </Variable>
      </IntegerChoices>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" description="Robot position x" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" description="Robot position y" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="2" description="Robot longitudinal speed" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="slip_left" valueReference="3" description="Longitudinal slip ratio of the left track" causality="output" variability="continuous" initial="calculated">
      <Real unit="1" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="slip_right" valueReference="4" description="Longitudinal slip ratio of the right track" causality="output" variability="continuous" initial="calculated">
      <Real unit="1" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="side_slip" valueReference="5" description="Side-slip angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" min="-0.5" max="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="icr_expansion" valueReference="6" description="ICR expansion factor chi" causality="output" variability="continuous" initial="calculated">
      <Real unit="1" min="1" max="5"/>
    </ScalarVariable>
    <ScalarVariable name="load_left" valueReference="7" description="Rolling resistance of the left track" causality="output" variability="continuous" initial="calculated">
      <Real unit="1" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="load_right" valueReference="8" description="Rolling resistance of the right track" causality="output" variability="continuous" initial="calculated">
      <Real unit="1" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="slope" valueReference="9" description="Ground slope along the heading, positive uphill" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" min="-0.8" max="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="amplitude" valueReference="10" description="Scale of every interference term" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="interference" valueReference="0" description="Disturbance condition (1 none, 2 intermittent, 3 continuous)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="scene" valueReference="1" description="Inspection scene (1 single, 2 complex)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="2" description="Seed of the disturbance sequence" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4" dependencies="13"/>
      <Unknown index="5" dependencies="13"/>
      <Unknown index="6" dependencies="13"/>
      <Unknown index="7" dependencies="13"/>
      <Unknown index="8" dependencies="13"/>
      <Unknown index="9" dependencies="13"/>
      <Unknown index="10" dependencies="13"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
