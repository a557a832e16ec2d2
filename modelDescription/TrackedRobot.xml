<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="TrackedRobot" guid="{a197be6b-a9cc-5d19-aec4-42b5c64f2edd}" description="Tracked tunnel-inspection robot: differential-drive kinematics (paper eq. 1-3) with drive lag, slip, side slip, ICR expansion and terrain load" generationTool="fmi2-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="TrackedRobot" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
        <Variable name="integrator">
          <Item name="dormand_prince" value="1" description="Dormand-Prince 5(4), error-controlled (integration_tolerance)"/>
          <Item name="rk4" value="2" description="Classic RK4 in equal substeps of at most max_substep"/>
        </Variable>
      </IntegerChoices>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="u_left" valueReference="0" description="Left drive command, fraction of full speed (clamped to [-1, 1])" causality="input" variability="continuous">
      <Real unit="1" min="-1" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="u_right" valueReference="1" description="Right drive command, fraction of full speed (clamped to [-1, 1])" causality="input" variability="continuous">
      <Real unit="1" min="-1" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="slip_left" valueReference="2" description="Longitudinal slip ratio of the left track" causality="input" variability="continuous">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="slip_right" valueReference="3" description="Longitudinal slip ratio of the right track" causality="input" variability="continuous">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="side_slip" valueReference="4" description="Side-slip angle alpha: lateral velocity is v*tan(alpha)" causality="input" variability="continuous">
      <Real unit="rad" min="-0.5" max="0.5" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="icr_expansion" valueReference="5" description="ICR expansion factor chi &gt;= 1: yaw rate is (v_right - v_left)/(chi*L)" causality="input" variability="continuous">
      <Real unit="1" min="1" max="5" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="load_left" valueReference="6" description="Rolling resistance of the left track, as a fraction of top sprocket speed lost" causality="input" variability="continuous">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="load_right" valueReference="7" description="Rolling resistance of the right track, as a fraction of top sprocket speed lost" causality="input" variability="continuous">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="slope" valueReference="8" description="Ground slope along the heading, positive uphill" causality="input" variability="continuous">
      <Real unit="rad" min="-0.8" max="0.8" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="9" description="Position x of the body centre" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="10" description="Position y of the body centre" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="11" description="Heading, counter-clockwise from +x, unwrapped" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="v_left" valueReference="12" description="Ground speed of the left track" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v_right" valueReference="13" description="Ground speed of the right track" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="14" description="Longitudinal body speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="yaw_rate" valueReference="15" description="Yaw rate, counter-clockwise positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="omega_left" valueReference="16" description="Left sprocket angular speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="omega_right" valueReference="17" description="Right sprocket angular speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="distance" valueReference="18" description="Path length travelled by the body centre" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="track_gauge" valueReference="19" description="Distance L between the track centres" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.1" max="5" start="0.55"/>
    </ScalarVariable>
    <ScalarVariable name="sprocket_diameter" valueReference="20" description="Diameter D of the track drive wheel; changed during the run (wear), the motors keep their top speed, so the tracks' top ground speed scales with D" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m" min="0.01" max="2" start="0.17"/>
    </ScalarVariable>
    <ScalarVariable name="max_speed" valueReference="21" description="Track speed at full command (Table 1: 1.5 m/s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.01" max="20" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="motor_time_constant" valueReference="22" description="First-order lag T_m of each drive (a payload makes it longer)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" min="0.0001" max="10" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="x0" valueReference="23" description="Initial position x" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y0" valueReference="24" description="Initial position y" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta0" valueReference="25" description="Initial heading" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="max_substep" valueReference="26" description="Largest internal substep of integrator = rk4" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.000001" max="1" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="grade_sensitivity" valueReference="27" description="Fraction of top sprocket speed lost per unit sin(slope)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="drive_asymmetry" valueReference="28" description="Right drive gain minus left drive gain, relative: the right track's top speed is (1 + a/2) and the left's (1 - a/2) of max_speed" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="-0.5" max="0.5" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="integration_tolerance" valueReference="29" description="Largest local error per internal step of integrator = dormand_prince, absolute in each state's unit (m, rad, rad/s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.00000000000001" max="0.01" start="0.0000001"/>
    </ScalarVariable>
    <ScalarVariable name="drive_gain_left" valueReference="30" description="Gain of the left drive: its top sprocket speed is this fraction of the rated one (a weak motor, a worn gearbox)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" max="2" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="drive_gain_right" valueReference="31" description="Gain of the right drive: its top sprocket speed is this fraction of the rated one" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" max="2" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="slip_scale_left" valueReference="32" description="Factor on the left track's slip input (a wet floor: 2 doubles it); the product is held to [0, 1]" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" max="10" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="slip_scale_right" valueReference="33" description="Factor on the right track's slip input; the product is held to [0, 1]" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1" min="0" max="10" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="integrator" valueReference="0" description="How the ODE is integrated over a communication step (1 dormand_prince, 2 rk4)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10" dependencies="24"/>
      <Unknown index="11" dependencies="25"/>
      <Unknown index="12" dependencies="26"/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
