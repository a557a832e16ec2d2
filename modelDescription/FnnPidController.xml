<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FnnPidController" guid="{5cb413af-2659-5167-b886-ce457fbabf6d}" description="Route guidance and PID track/steering control with gains tuned online by a six-layer fuzzy neural network" generationTool="fmi2-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="FnnPidController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Category name="logEvents" description="Events, logged with debug logging on: initialization done, a step no longer than the rounding of the master's clock (the time moves, the model does not step); from FnnPidController: the route it follows (waypoints, length), each corner reached or a stop missed (then homed on), the end of the route"/>
    <Category name="logStatusWarning" description="Calls that returned fmi2Warning"/>
    <Category name="logStatusDiscard" description="Calls that returned fmi2Discard"/>
    <Category name="logStatusError" description="Calls that returned fmi2Error"/>
    <Category name="logStatusFatal" description="Calls that returned fmi2Fatal"/>
    <Category name="logAll" description="Every message"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="60" stepSize="0.01"/>
  <VendorAnnotations>
    <Tool name="org.tunnel-cosim">
      <IntegerChoices>
        <Variable name="route">
          <Item name="straight" value="1" description="A straight line from the origin along +x, straight_length long"/>
          <Item name="curve" value="2" description="A quarter circle of arc_radius from the origin, turning left"/>
          <Item name="keypoints" value="3" description="Through the 10 key positions of the paper's Table 4, read as metres"/>
        </Variable>
      </IntegerChoices>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" description="Measured position x" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" description="Measured position y" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="2" description="Measured heading (any unwrapping)" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="v_left" valueReference="3" description="Measured ground speed of the left track" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="v_right" valueReference="4" description="Measured ground speed of the right track" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="u_left" valueReference="5" description="Left drive command" causality="output" variability="continuous" initial="calculated">
      <Real unit="1" min="-1" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="u_right" valueReference="6" description="Right drive command" causality="output" variability="continuous" initial="calculated">
      <Real unit="1" min="-1" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="kp" valueReference="7" description="Effective proportional gain Kp + dKp" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="ki" valueReference="8" description="Effective integral gain Ki + dKi" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="kd" valueReference="9" description="Effective derivative gain Kd + dKd" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="heading_error" valueReference="10" description="Steering-angle error wrap(theta_ref - theta)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="speed_error_left" valueReference="11" description="Left track speed error" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="speed_error_right" valueReference="12" description="Right track speed error" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="theta_ref" valueReference="13" description="Reference heading" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="v_ref" valueReference="14" description="Reference body speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="cross_track_error" valueReference="15" description="Signed distance from the route, positive left" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="progress" valueReference="16" description="Fraction of the route length completed" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="delta_kp" valueReference="17" description="FNN correction of Kp" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="delta_ki" valueReference="18" description="FNN correction of Ki" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="delta_kd" valueReference="19" description="FNN correction of Kd" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="kp0" valueReference="20" description="Base proportional gain (Table 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="ki0" valueReference="21" description="Base integral gain (Table 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="0.65"/>
    </ScalarVariable>
    <ScalarVariable name="kd0" valueReference="22" description="Base derivative gain (Table 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="0.55"/>
    </ScalarVariable>
    <ScalarVariable name="learning_rate" valueReference="23" description="FNN learning rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="100" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="cruise_speed" valueReference="24" description="Reference speed on the route" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.01" max="1.5" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="straight_length" valueReference="25" description="Length of the built-in straight route" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.1" max="10000" start="30"/>
    </ScalarVariable>
    <ScalarVariable name="arc_radius" valueReference="26" description="Radius of the built-in curve route" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.5" max="1000" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="corner_threshold" valueReference="27" description="Corners sharper than this are taken by stopping and turning in place" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0" max="3.2" start="0.35"/>
    </ScalarVariable>
    <ScalarVariable name="max_speed" valueReference="28" description="Track speed at full command (speed feed-forward)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.01" max="20" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="track_gauge" valueReference="29" description="Track gauge L (curvature feed-forward)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.1" max="5" start="0.55"/>
    </ScalarVariable>
    <ScalarVariable name="momentum" valueReference="30" description="Momentum of the FNN weight update" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="0.99" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="steering_weight" valueReference="31" description="Weight lambda of the heading error in the learning cost" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="100" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="lookahead" valueReference="32" description="Look-ahead distance of the cross-track correction" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.05" max="10" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="gain_correction_scale" valueReference="33" description="Bound of |dKp| and |dKi| as a multiple of the base gain" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="derivative_correction_scale" valueReference="34" description="Bound of |dKd| as a multiple of the base Kd" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="0.7"/>
    </ScalarVariable>
    <ScalarVariable name="stop_tolerance" valueReference="35" description="A stop missed by more than this is homed on (turn to face it, creep onto it); a large value leaves stops where line-following ends" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0001" max="1000" start="0.0005"/>
    </ScalarVariable>
    <ScalarVariable name="position_accuracy" valueReference="36" description="Standard deviation of the measured x and y (the sensors' datasheet): stops are accepted within 3 of it" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="10" start="0.003"/>
    </ScalarVariable>
    <ScalarVariable name="heading_accuracy" valueReference="37" description="Standard deviation of the measured heading (the sensors' datasheet): a turn in place ends within 3 of it" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0" max="1" start="0.002"/>
    </ScalarVariable>
    <ScalarVariable name="effort_weight" valueReference="38" description="Weight rho of the loops' derivative action in the FNN's learning cost" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="100" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="fnn_enabled" valueReference="0" description="FNN gain tuning on; off gives the fixed-gain PID" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="finished" valueReference="1" description="The robot reached the end of the route" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="route" valueReference="0" description="Built-in route, when route_file is empty (1 straight, 2 curve, 3 keypoints)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="route_file" valueReference="0" description="A CSV file of x,y waypoints to follow instead of the built-in route (a relative path is tried as given, then in the FMU's resources folder); empty: the built-in route" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="41" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies="21"/>
      <Unknown index="9" dependencies="22"/>
      <Unknown index="10" dependencies="23"/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies="26 27 42 43"/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies="1 2 26 27 42 43"/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="41" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
