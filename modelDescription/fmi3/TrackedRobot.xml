<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="TrackedRobot" instantiationToken="{9fb9477a-244f-5d49-b003-09acd5612d6a}" description="Tracked tunnel-inspection robot: differential-drive kinematics (paper eq. 1-3) with drive lag, slip, side slip, ICR expansion and terrain load" generationTool="fmi2-export 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="TrackedRobot" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" hasEventMode="false"/>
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
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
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
    <Float64 name="u_left" valueReference="1000" description="Left drive command, fraction of full speed (clamped to [-1, 1])" causality="input" variability="continuous" unit="1" min="-1" max="1" start="0"/>
    <Float64 name="u_right" valueReference="1001" description="Right drive command, fraction of full speed (clamped to [-1, 1])" causality="input" variability="continuous" unit="1" min="-1" max="1" start="0"/>
    <Float64 name="slip_left" valueReference="1002" description="Longitudinal slip ratio of the left track" causality="input" variability="continuous" unit="1" min="0" max="1" start="0"/>
    <Float64 name="slip_right" valueReference="1003" description="Longitudinal slip ratio of the right track" causality="input" variability="continuous" unit="1" min="0" max="1" start="0"/>
    <Float64 name="side_slip" valueReference="1004" description="Side-slip angle alpha: lateral velocity is v*tan(alpha)" causality="input" variability="continuous" unit="rad" min="-0.5" max="0.5" start="0"/>
    <Float64 name="icr_expansion" valueReference="1005" description="ICR expansion factor chi &gt;= 1: yaw rate is (v_right - v_left)/(chi*L)" causality="input" variability="continuous" unit="1" min="1" max="5" start="1"/>
    <Float64 name="load_left" valueReference="1006" description="Rolling resistance of the left track, as a fraction of top sprocket speed lost" causality="input" variability="continuous" unit="1" min="0" max="1" start="0"/>
    <Float64 name="load_right" valueReference="1007" description="Rolling resistance of the right track, as a fraction of top sprocket speed lost" causality="input" variability="continuous" unit="1" min="0" max="1" start="0"/>
    <Float64 name="slope" valueReference="1008" description="Ground slope along the heading, positive uphill" causality="input" variability="continuous" unit="rad" min="-0.8" max="0.8" start="0"/>
    <Float64 name="x" valueReference="1009" description="Position x of the body centre" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="y" valueReference="1010" description="Position y of the body centre" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="theta" valueReference="1011" description="Heading, counter-clockwise from +x, unwrapped" causality="output" variability="continuous" initial="calculated" unit="rad"/>
    <Float64 name="v_left" valueReference="1012" description="Ground speed of the left track" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="v_right" valueReference="1013" description="Ground speed of the right track" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="v" valueReference="1014" description="Longitudinal body speed" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="yaw_rate" valueReference="1015" description="Yaw rate, counter-clockwise positive" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="omega_left" valueReference="1016" description="Left sprocket angular speed" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="omega_right" valueReference="1017" description="Right sprocket angular speed" causality="output" variability="continuous" initial="calculated" unit="rad/s"/>
    <Float64 name="distance" valueReference="1018" description="Path length travelled by the body centre" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="track_gauge" valueReference="1019" description="Distance L between the track centres" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.1" max="5" start="0.55"/>
    <Float64 name="sprocket_diameter" valueReference="1020" description="Diameter D of the track drive wheel; changed during the run (wear), the motors keep their top speed, so the tracks' top ground speed scales with D" causality="parameter" variability="tunable" initial="exact" unit="m" min="0.01" max="2" start="0.17"/>
    <Float64 name="max_speed" valueReference="1021" description="Track speed at full command (Table 1: 1.5 m/s)" causality="parameter" variability="fixed" initial="exact" unit="m/s" min="0.01" max="20" start="1.5"/>
    <Float64 name="motor_time_constant" valueReference="1022" description="First-order lag T_m of each drive (a payload makes it longer)" causality="parameter" variability="tunable" initial="exact" unit="s" min="0.0001" max="10" start="0.1"/>
    <Float64 name="x0" valueReference="1023" description="Initial position x" causality="parameter" variability="fixed" initial="exact" unit="m" start="0"/>
    <Float64 name="y0" valueReference="1024" description="Initial position y" causality="parameter" variability="fixed" initial="exact" unit="m" start="0"/>
    <Float64 name="theta0" valueReference="1025" description="Initial heading" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0"/>
    <Float64 name="max_substep" valueReference="1026" description="Largest internal substep of integrator = rk4" causality="parameter" variability="fixed" initial="exact" unit="s" min="0.000001" max="1" start="0.001"/>
    <Float64 name="grade_sensitivity" valueReference="1027" description="Fraction of top sprocket speed lost per unit sin(slope)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="10" start="1"/>
    <Float64 name="drive_asymmetry" valueReference="1028" description="Right drive gain minus left drive gain, relative: the right track's top speed is (1 + a/2) and the left's (1 - a/2) of max_speed" causality="parameter" variability="tunable" initial="exact" unit="1" min="-0.5" max="0.5" start="0"/>
    <Float64 name="integration_tolerance" valueReference="1029" description="Largest local error per internal step of integrator = dormand_prince, absolute in each state's unit (m, rad, rad/s)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.00000000000001" max="0.01" start="0.0000001"/>
    <Float64 name="drive_gain_left" valueReference="1030" description="Gain of the left drive: its top sprocket speed is this fraction of the rated one (a weak motor, a worn gearbox)" causality="parameter" variability="tunable" initial="exact" unit="1" min="0" max="2" start="1"/>
    <Float64 name="drive_gain_right" valueReference="1031" description="Gain of the right drive: its top sprocket speed is this fraction of the rated one" causality="parameter" variability="tunable" initial="exact" unit="1" min="0" max="2" start="1"/>
    <Float64 name="slip_scale_left" valueReference="1032" description="Factor on the left track's slip input (a wet floor: 2 doubles it); the product is held to [0, 1]" causality="parameter" variability="tunable" initial="exact" unit="1" min="0" max="10" start="1"/>
    <Float64 name="slip_scale_right" valueReference="1033" description="Factor on the right track's slip input; the product is held to [0, 1]" causality="parameter" variability="tunable" initial="exact" unit="1" min="0" max="10" start="1"/>
    <Int32 name="integrator" valueReference="2000" description="How the ODE is integrated over a communication step (1 dormand_prince, 2 rk4)" causality="parameter" variability="fixed" initial="exact" min="1" max="2" start="1"/>
  </ModelVariables>
  <ModelStructure>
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
    <InitialUnknown valueReference="1009" dependencies="1023"/>
    <InitialUnknown valueReference="1010" dependencies="1024"/>
    <InitialUnknown valueReference="1011" dependencies="1025"/>
    <InitialUnknown valueReference="1012" dependencies=""/>
    <InitialUnknown valueReference="1013" dependencies=""/>
    <InitialUnknown valueReference="1014" dependencies=""/>
    <InitialUnknown valueReference="1015" dependencies=""/>
    <InitialUnknown valueReference="1016" dependencies=""/>
    <InitialUnknown valueReference="1017" dependencies=""/>
    <InitialUnknown valueReference="1018" dependencies=""/>
  </ModelStructure>
  <Annotations>
    <Annotation type="org.tunnel-cosim">
      <IntegerChoices>
        <Variable name="integrator">
          <Item name="dormand_prince" value="1" description="Dormand-Prince 5(4), error-controlled (integration_tolerance)"/>
          <Item name="rk4" value="2" description="Classic RK4 in equal substeps of at most max_substep"/>
        </Variable>
      </IntegerChoices>
    </Annotation>
  </Annotations>
</fmiModelDescription>
