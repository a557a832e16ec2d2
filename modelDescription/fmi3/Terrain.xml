<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Terrain" instantiationToken="{338fd955-4944-5391-a572-82ed69f340f1}" description="Roadway terrain and interference for the tracked robot: slip, side slip, ICR expansion, load and slope" generationTool="fmi2-export 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Terrain" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" hasEventMode="false"/>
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
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events, logged with debug logging on: initialization done, a step no longer than the rounding of the master's clock (the time moves, the model does not step)"/>
    <Category name="logStatusWarning" description="Calls that returned fmi3Warning"/>
    <Category name="logStatusDiscard" description="Calls that returned fmi3Discard"/>
    <Category name="logStatusError" description="Calls that returned fmi3Error"/>
    <Category name="logStatusFatal" description="Calls that returned fmi3Fatal"/>
    <Category name="logAll" description="Every message"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="x" valueReference="1000" description="Robot position x" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="y" valueReference="1001" description="Robot position y" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="v" valueReference="1002" description="Robot longitudinal speed" causality="input" variability="continuous" unit="m/s" start="0"/>
    <Float64 name="slip_left" valueReference="1003" description="Longitudinal slip ratio of the left track" causality="output" variability="continuous" initial="calculated" unit="1" min="0" max="1"/>
    <Float64 name="slip_right" valueReference="1004" description="Longitudinal slip ratio of the right track" causality="output" variability="continuous" initial="calculated" unit="1" min="0" max="1"/>
    <Float64 name="side_slip" valueReference="1005" description="Side-slip angle" causality="output" variability="continuous" initial="calculated" unit="rad" min="-0.5" max="0.5"/>
    <Float64 name="icr_expansion" valueReference="1006" description="ICR expansion factor chi" causality="output" variability="continuous" initial="calculated" unit="1" min="1" max="5"/>
    <Float64 name="load_left" valueReference="1007" description="Rolling resistance of the left track" causality="output" variability="continuous" initial="calculated" unit="1" min="0" max="1"/>
    <Float64 name="load_right" valueReference="1008" description="Rolling resistance of the right track" causality="output" variability="continuous" initial="calculated" unit="1" min="0" max="1"/>
    <Float64 name="slope" valueReference="1009" description="Ground slope along the heading, positive uphill" causality="output" variability="continuous" initial="calculated" unit="rad" min="-0.8" max="0.8"/>
    <Float64 name="amplitude" valueReference="1010" description="Scale of every interference term" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="10" start="1"/>
    <Int32 name="interference" valueReference="2000" description="Disturbance condition (1 none, 2 intermittent, 3 continuous)" causality="parameter" variability="fixed" initial="exact" min="1" max="3" start="1"/>
    <Int32 name="scene" valueReference="2001" description="Inspection scene (1 single, 2 complex)" causality="parameter" variability="fixed" initial="exact" min="1" max="2" start="1"/>
    <Int32 name="seed" valueReference="2002" description="Seed of the disturbance sequence" causality="parameter" variability="fixed" initial="exact" start="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1003" dependencies=""/>
    <Output valueReference="1004" dependencies=""/>
    <Output valueReference="1005" dependencies=""/>
    <Output valueReference="1006" dependencies=""/>
    <Output valueReference="1007" dependencies=""/>
    <Output valueReference="1008" dependencies=""/>
    <Output valueReference="1009" dependencies=""/>
    <InitialUnknown valueReference="1003" dependencies="2001"/>
    <InitialUnknown valueReference="1004" dependencies="2001"/>
    <InitialUnknown valueReference="1005" dependencies="2001"/>
    <InitialUnknown valueReference="1006" dependencies="2001"/>
    <InitialUnknown valueReference="1007" dependencies="2001"/>
    <InitialUnknown valueReference="1008" dependencies="2001"/>
    <InitialUnknown valueReference="1009" dependencies="2001"/>
  </ModelStructure>
  <Annotations>
    <Annotation type="org.tunnel-cosim">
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
    </Annotation>
  </Annotations>
</fmiModelDescription>
