<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Sensors" guid="{0c46d11f-0feb-5fab-9f93-106b6a1fcb1c}" description="Pose and track-speed sensors of the tracked robot: white noise, heading bias and latency on the true values" generationTool="fmi2-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Sensors" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
        <Variable name="fault_signal">
          <Item name="all" value="1" description="Every measured output"/>
          <Item name="x" value="2" description="x_measured"/>
          <Item name="y" value="3" description="y_measured"/>
          <Item name="theta" value="4" description="theta_measured"/>
          <Item name="v_left" value="5" description="v_left_measured"/>
          <Item name="v_right" value="6" description="v_right_measured"/>
        </Variable>
      </IntegerChoices>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" description="True position x of the robot" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" description="True position y of the robot" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="2" description="True heading of the robot" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="v_left" valueReference="3" description="True ground speed of the left track" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="v_right" valueReference="4" description="True ground speed of the right track" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x_measured" valueReference="5" description="Measured position x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y_measured" valueReference="6" description="Measured position y" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="theta_measured" valueReference="7" description="Measured heading" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="v_left_measured" valueReference="8" description="Measured ground speed of the left track" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v_right_measured" valueReference="9" description="Measured ground speed of the right track" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="position_noise" valueReference="10" description="Standard deviation of the x and y measurement noise" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.003"/>
    </ScalarVariable>
    <ScalarVariable name="heading_noise" valueReference="11" description="Standard deviation of the heading measurement noise" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0" max="1" start="0.002"/>
    </ScalarVariable>
    <ScalarVariable name="speed_noise" valueReference="12" description="Standard deviation of the track speed noise, as a fraction of the speed" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="heading_bias" valueReference="13" description="Constant error added to the measured heading" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-1" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="latency" valueReference="14" description="Age of every measurement when delivered, a whole number of steps; 0 passes the current inputs through (direct feedthrough)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="10" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="0" description="Seed of the measurement noise" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="fault_signal" valueReference="1" description="The measured output(s) the faults act on (1 all, 2 x, 3 y, 4 theta, 5 v_left, 6 v_right)" causality="parameter" variability="tunable" initial="exact">
      <Integer min="1" max="6" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="fault_stuck" valueReference="0" description="Fault: the output sticks at its value when this comes on" causality="parameter" variability="tunable" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="fault_dropout" valueReference="16" description="Fault: probability per step that a sample is lost, the output holding the last value delivered" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="fault_bias" valueReference="15" description="Fault: added to the output, in its unit (a bias step when set during a run)" causality="parameter" variability="tunable" initial="exact">
      <Real min="-100" max="100" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies="1"/>
      <Unknown index="7" dependencies="2"/>
      <Unknown index="8" dependencies="3"/>
      <Unknown index="9" dependencies="4"/>
      <Unknown index="10" dependencies="5"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="6" dependencies="1 11 16 17 20"/>
      <Unknown index="7" dependencies="2 11 16 17 20"/>
      <Unknown index="8" dependencies="3 12 14 16 17 20"/>
      <Unknown index="9" dependencies="4 13 16 17 20"/>
      <Unknown index="10" dependencies="5 13 16 17 20"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
