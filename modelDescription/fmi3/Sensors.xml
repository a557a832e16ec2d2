<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Sensors" instantiationToken="{52f4ec10-2d6b-523f-8f2d-221bcdf8fb26}" description="Pose and track-speed sensors of the tracked robot: white noise, heading bias and latency on the true values" generationTool="fmi2-export 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Sensors" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" hasEventMode="false"/>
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
    <Float64 name="x" valueReference="1000" description="True position x of the robot" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="y" valueReference="1001" description="True position y of the robot" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="theta" valueReference="1002" description="True heading of the robot" causality="input" variability="continuous" unit="rad" start="0"/>
    <Float64 name="v_left" valueReference="1003" description="True ground speed of the left track" causality="input" variability="continuous" unit="m/s" start="0"/>
    <Float64 name="v_right" valueReference="1004" description="True ground speed of the right track" causality="input" variability="continuous" unit="m/s" start="0"/>
    <Float64 name="x_measured" valueReference="1005" description="Measured position x" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="y_measured" valueReference="1006" description="Measured position y" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="theta_measured" valueReference="1007" description="Measured heading" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="v_left_measured" valueReference="1008" description="Measured ground speed of the left track" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="v_right_measured" valueReference="1009" description="Measured ground speed of the right track" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="position_noise" valueReference="1010" description="Standard deviation of the x and y measurement noise" causality="parameter" variability="fixed" initial="exact" unit="m" min="0" max="10" start="0.003"/>
    <Float64 name="heading_noise" valueReference="1011" description="Standard deviation of the heading measurement noise" causality="parameter" variability="fixed" initial="exact" unit="rad" min="0" max="1" start="0.002"/>
    <Float64 name="speed_noise" valueReference="1012" description="Standard deviation of the track speed noise, as a fraction of the speed" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="1" start="0.01"/>
    <Float64 name="heading_bias" valueReference="1013" description="Constant error added to the measured heading" causality="parameter" variability="fixed" initial="exact" unit="rad" min="-1" max="1" start="0"/>
    <Float64 name="latency" valueReference="1014" description="Age of every measurement when delivered, a whole number of steps; 0 passes the current inputs through (direct feedthrough)" causality="parameter" variability="fixed" initial="exact" unit="s" min="0" max="10" start="0.01"/>
    <Int32 name="seed" valueReference="2000" description="Seed of the measurement noise" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <Int32 name="fault_signal" valueReference="2001" description="The measured output(s) the faults act on (1 all, 2 x, 3 y, 4 theta, 5 v_left, 6 v_right)" causality="parameter" variability="tunable" initial="exact" min="1" max="6" start="1"/>
    <Boolean name="fault_stuck" valueReference="3000" description="Fault: the output sticks at its value when this comes on" causality="parameter" variability="tunable" initial="exact" start="false"/>
    <Float64 name="fault_dropout" valueReference="1016" description="Fault: probability per step that a sample is lost, the output holding the last value delivered" causality="parameter" variability="tunable" initial="exact" unit="1" min="0" max="1" start="0"/>
    <Float64 name="fault_bias" valueReference="1015" description="Fault: added to the output, in its unit (a bias step when set during a run)" causality="parameter" variability="tunable" initial="exact" min="-100" max="100" start="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1005" dependencies="1000"/>
    <Output valueReference="1006" dependencies="1001"/>
    <Output valueReference="1007" dependencies="1002"/>
    <Output valueReference="1008" dependencies="1003"/>
    <Output valueReference="1009" dependencies="1004"/>
    <InitialUnknown valueReference="1005" dependencies="1000 1010 1015 2000 2001"/>
    <InitialUnknown valueReference="1006" dependencies="1001 1010 1015 2000 2001"/>
    <InitialUnknown valueReference="1007" dependencies="1002 1011 1013 1015 2000 2001"/>
    <InitialUnknown valueReference="1008" dependencies="1003 1012 1015 2000 2001"/>
    <InitialUnknown valueReference="1009" dependencies="1004 1012 1015 2000 2001"/>
  </ModelStructure>
  <Annotations>
    <Annotation type="org.tunnel-cosim">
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
    </Annotation>
  </Annotations>
</fmiModelDescription>
