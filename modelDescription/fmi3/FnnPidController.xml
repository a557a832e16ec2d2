<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="FnnPidController" instantiationToken="{455eb431-fa36-5a4f-aaa1-1bbbfa27a0ce}" description="Route guidance and PID track/steering control with gains tuned online by a six-layer fuzzy neural network" generationTool="fmi2-export 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="FnnPidController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" hasEventMode="false"/>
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
    <Category name="logEvents" description="Events, logged with debug logging on: initialization done, a step no longer than the rounding of the master's clock (the time moves, the model does not step); from FnnPidController: the route it follows (waypoints, length), each corner reached or a stop missed (then homed on), the end of the route"/>
    <Category name="logStatusWarning" description="Calls that returned fmi3Warning"/>
    <Category name="logStatusDiscard" description="Calls that returned fmi3Discard"/>
    <Category name="logStatusError" description="Calls that returned fmi3Error"/>
    <Category name="logStatusFatal" description="Calls that returned fmi3Fatal"/>
    <Category name="logAll" description="Every message"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="60" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="x" valueReference="1000" description="Measured position x" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="y" valueReference="1001" description="Measured position y" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="theta" valueReference="1002" description="Measured heading (any unwrapping)" causality="input" variability="continuous" unit="rad" start="0"/>
    <Float64 name="v_left" valueReference="1003" description="Measured ground speed of the left track" causality="input" variability="continuous" unit="m/s" start="0"/>
    <Float64 name="v_right" valueReference="1004" description="Measured ground speed of the right track" causality="input" variability="continuous" unit="m/s" start="0"/>
    <Float64 name="u_left" valueReference="1005" description="Left drive command" causality="output" variability="continuous" initial="calculated" unit="1" min="-1" max="1"/>
    <Float64 name="u_right" valueReference="1006" description="Right drive command" causality="output" variability="continuous" initial="calculated" unit="1" min="-1" max="1"/>
    <Float64 name="kp" valueReference="1007" description="Effective proportional gain Kp + dKp" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="ki" valueReference="1008" description="Effective integral gain Ki + dKi" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="kd" valueReference="1009" description="Effective derivative gain Kd + dKd" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="heading_error" valueReference="1010" description="Steering-angle error wrap(theta_ref - theta)" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="speed_error_left" valueReference="1011" description="Left track speed error" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="speed_error_right" valueReference="1012" description="Right track speed error" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="theta_ref" valueReference="1013" description="Reference heading" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="v_ref" valueReference="1014" description="Reference body speed" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="cross_track_error" valueReference="1015" description="Signed distance from the route, positive left" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="progress" valueReference="1016" description="Fraction of the route length completed" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="delta_kp" valueReference="1017" description="FNN correction of Kp" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="delta_ki" valueReference="1018" description="FNN correction of Ki" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="delta_kd" valueReference="1019" description="FNN correction of Kd" causality="output" variability="continuous" initial="calculated" unit="1"/>
    <Float64 name="kp0" valueReference="1020" description="Base proportional gain (Table 2)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="10" start="0.25"/>
    <Float64 name="ki0" valueReference="1021" description="Base integral gain (Table 2)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="10" start="0.65"/>
    <Float64 name="kd0" valueReference="1022" description="Base derivative gain (Table 2)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="10" start="0.55"/>
    <Float64 name="learning_rate" valueReference="1023" description="FNN learning rate" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="100" start="5"/>
    <Float64 name="cruise_speed" valueReference="1024" description="Reference speed on the route" causality="parameter" variability="fixed" initial="exact" unit="m/s" min="0.01" max="1.5" start="0.5"/>
    <Float64 name="straight_length" valueReference="1025" description="Length of the built-in straight route" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.1" max="10000" start="30"/>
    <Float64 name="arc_radius" valueReference="1026" description="Radius of the built-in curve route" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.5" max="1000" start="5"/>
    <Float64 name="corner_threshold" valueReference="1027" description="Corners sharper than this are taken by stopping and turning in place" causality="parameter" variability="fixed" initial="exact" unit="rad" min="0" max="3.2" start="0.35"/>
    <Float64 name="max_speed" valueReference="1028" description="Track speed at full command (speed feed-forward)" causality="parameter" variability="fixed" initial="exact" unit="m/s" min="0.01" max="20" start="1.5"/>
    <Float64 name="track_gauge" valueReference="1029" description="Track gauge L (curvature feed-forward)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.1" max="5" start="0.55"/>
    <Float64 name="momentum" valueReference="1030" description="Momentum of the FNN weight update" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="0.99" start="0.5"/>
    <Float64 name="steering_weight" valueReference="1031" description="Weight lambda of the heading error in the learning cost" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="100" start="1"/>
    <Float64 name="lookahead" valueReference="1032" description="Look-ahead distance of the cross-track correction" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.05" max="10" start="0.6"/>
    <Float64 name="gain_correction_scale" valueReference="1033" description="Bound of |dKp| and |dKi| as a multiple of the base gain" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="10" start="2"/>
    <Float64 name="derivative_correction_scale" valueReference="1034" description="Bound of |dKd| as a multiple of the base Kd" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="10" start="0.7"/>
    <Float64 name="stop_tolerance" valueReference="1035" description="A stop missed by more than this is homed on (turn to face it, creep onto it); a large value leaves stops where line-following ends" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0001" max="1000" start="0.0005"/>
    <Float64 name="position_accuracy" valueReference="1036" description="Standard deviation of the measured x and y (the sensors' datasheet): stops are accepted within 3 of it" causality="parameter" variability="fixed" initial="exact" unit="m" min="0" max="10" start="0.003"/>
    <Float64 name="heading_accuracy" valueReference="1037" description="Standard deviation of the measured heading (the sensors' datasheet): a turn in place ends within 3 of it" causality="parameter" variability="fixed" initial="exact" unit="rad" min="0" max="1" start="0.002"/>
    <Float64 name="effort_weight" valueReference="1038" description="Weight rho of the loops' derivative action in the FNN's learning cost" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="100" start="3"/>
    <Boolean name="fnn_enabled" valueReference="3000" description="FNN gain tuning on; off gives the fixed-gain PID" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Boolean name="finished" valueReference="3001" description="The robot reached the end of the route" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="route" valueReference="2000" description="Built-in route, when route_file is empty (1 straight, 2 curve, 3 keypoints)" causality="parameter" variability="fixed" initial="exact" min="1" max="3" start="1"/>
    <String name="route_file" valueReference="4000" description="A CSV file of x,y waypoints to follow instead of the built-in route (a relative path is tried as given, then in the FMU's resources folder); empty: the built-in route" causality="parameter" variability="fixed" initial="exact">
      <Start value=""/>
    </String>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1005" dependencies=""/>
    <Output valueReference="1006" dependencies=""/>
    <Output valueReference="1007" dependencies=""/>
    <Output valueReference="1008" dependencies=""/>
    <Output valueReference="1009" dependencies=""/>
    <Output valueReference="1010" dependencies=""/>
    <Output valueReference="1011" dependencies=""/>
    <Output valueReference="1012" dependencies=""/>
    <Output valueReference="1013" dependencies=""/>
    <Output valueReference="1014" dependencies=""/>
    <Output valueReference="1015" dependencies=""/>
    <Output valueReference="1016" dependencies=""/>
    <Output valueReference="1017" dependencies=""/>
    <Output valueReference="1018" dependencies=""/>
    <Output valueReference="1019" dependencies=""/>
    <Output valueReference="3001" dependencies=""/>
    <InitialUnknown valueReference="1005" dependencies=""/>
    <InitialUnknown valueReference="1006" dependencies=""/>
    <InitialUnknown valueReference="1007" dependencies="1020"/>
    <InitialUnknown valueReference="1008" dependencies="1021"/>
    <InitialUnknown valueReference="1009" dependencies="1022"/>
    <InitialUnknown valueReference="1010" dependencies=""/>
    <InitialUnknown valueReference="1011" dependencies=""/>
    <InitialUnknown valueReference="1012" dependencies=""/>
    <InitialUnknown valueReference="1013" dependencies="1025 1026 2000 4000"/>
    <InitialUnknown valueReference="1014" dependencies=""/>
    <InitialUnknown valueReference="1015" dependencies="1000 1001 1025 1026 2000 4000"/>
    <InitialUnknown valueReference="1016" dependencies=""/>
    <InitialUnknown valueReference="1017" dependencies=""/>
    <InitialUnknown valueReference="1018" dependencies=""/>
    <InitialUnknown valueReference="1019" dependencies=""/>
    <InitialUnknown valueReference="3001" dependencies=""/>
  </ModelStructure>
  <Annotations>
    <Annotation type="org.tunnel-cosim">
      <IntegerChoices>
        <Variable name="route">
          <Item name="straight" value="1" description="A straight line from the origin along +x, straight_length long"/>
          <Item name="curve" value="2" description="A quarter circle of arc_radius from the origin, turning left"/>
          <Item name="keypoints" value="3" description="Through the 10 key positions of the paper's Table 4, read as metres"/>
        </Variable>
      </IntegerChoices>
    </Annotation>
  </Annotations>
</fmiModelDescription>
