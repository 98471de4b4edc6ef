<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ProsthesisPlant" guid="{02d8b86d-8fd1-89a3-9b83-db54279f6031}" description="Planar powered transfemoral prosthesis (Open-Source Leg ankle drive with its speed-torque envelope and range-of-motion stops, PD-controlled knee) on a treadmill, residual limb prescribed from a normative stride or walking under the subject&apos;s hip impedance (residual_limb), gait2d foot contact, seeded human variability" author="legsim contributors" version="0.7.0" copyright="legsim contributors" license="MIT OR Apache-2.0" generationTool="legsim-fmi2 0.1.0" generationDateAndTime="2026-12-14T00:00:00Z" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ProsthesisPlant" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m/A">
      <BaseUnit kg="1" m="2" s="-2" A="-1"/>
    </Unit>
    <Unit name="Ohm">
      <BaseUnit kg="1" m="2" s="-3" A="-2"/>
    </Unit>
    <Unit name="V">
      <BaseUnit kg="1" m="2" s="-3" A="-1"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events: heel strikes, mode changes, state transitions of the FMU"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal"/>
    <Category name="logAll" description="Every message, including those of undeclared categories"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="13.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="ankle_torque" valueReference="0" description="commanded ankle torque, plantarflexor positive" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ankle_angle" valueReference="1" description="prosthetic ankle angle, dorsiflexion positive (0: sole perpendicular to the shank)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="ankle_velocity" valueReference="2" description="prosthetic ankle angular velocity, dorsiflexion positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="heel_force" valueReference="3" description="normal (vertical) contact force at the heel point, as a heel load cell reads it" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="toe_force" valueReference="4" description="normal (vertical) contact force at the toe point" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="grf_x" valueReference="5" description="ground reaction force on the foot along the walking direction" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="grf_y" valueReference="6" description="vertical ground reaction force on the foot, up positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="ankle_power" valueReference="7" description="-applied_torque * ankle_velocity, positive = generation" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="applied_torque" valueReference="8" description="torque reaching the joint after lag, saturation and friction, plantarflexor positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="foot_clearance" valueReference="9" description="height of the lowest foot point above the belt (negative: contact compression)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gait_phase" valueReference="10" description="phase of the prescribed gait in [0, 1), 0 at its heel strike" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="knee_angle" valueReference="11" description="knee angle, flexion positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="knee_velocity" valueReference="12" description="knee angular velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="knee_torque" valueReference="13" description="knee controller torque on the shank, flexion positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="knee_reference" valueReference="14" description="reference knee angle the knee controller tracks" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="hip_height" valueReference="15" description="hip joint height above the belt" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="hip_velocity" valueReference="16" description="hip vertical velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="hip_reference" valueReference="17" description="reference hip height; the intact leg&apos;s rest length is this plus its extension" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="thigh_angle" valueReference="18" description="thigh segment angle (simulated with residual_limb = 1, prescribed with 0), counter-clockwise from the walking direction (pi/2 vertical)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="thigh_velocity" valueReference="19" description="thigh angular velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="intact_force" valueReference="20" description="vertical force of the intact leg on the body" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="foot_angle" valueReference="21" description="sole angle to the belt, toe up positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="foot_velocity_x" valueReference="22" description="horizontal velocity of the sole&apos;s midpoint in the lab frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="socket_force" valueReference="23" description="compressive force in the socket/pylon compliance (0 with a rigid socket)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="socket_compression" valueReference="24" description="how far the body has sunk into the socket/pylon compliance" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="belt_speed" valueReference="25" description="treadmill speed (the belt runs at -belt_speed under the hip); tunable: the gait&apos;s scaling follows a change within about one stride" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s" start="0.7" min="0.0" max="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="body_mass" valueReference="26" description="subject body mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="68.0" min="20.0" max="250.0"/>
    </ScalarVariable>
    <ScalarVariable name="body_height" valueReference="27" description="subject body height" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1.7" min="1.0" max="2.3"/>
    </ScalarVariable>
    <ScalarVariable name="stride_period" valueReference="28" description="period of the prescribed gait; tunable: the phase integrates dt/stride_period, so it stays continuous when this changes during a run" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="1.3" min="0.5" max="4.0"/>
    </ScalarVariable>
    <ScalarVariable name="limb_length_offset" valueReference="29" description="prosthetic shank lengthening (+) or shortening (-)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0" min="-0.2" max="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="rig" valueReference="30" description="test rig: 0 treadmill walking, 1 quiet standing (belt stopped), 2 foot hanging free" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="initial_ankle_angle" valueReference="31" description="ankle angle at the start (rig 2: deflection from the hanging equilibrium)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0" min="-1.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="shank_mass" valueReference="32" description="prosthetic shank mass; 0 = Winter&apos;s 0.0465 body_mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.0" min="0.0" max="30.0"/>
    </ScalarVariable>
    <ScalarVariable name="shank_inertia" valueReference="33" description="shank inertia about its COM; 0 = Winter (radius of gyration 0.302 L)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0" min="0.0" max="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="foot_mass" valueReference="34" description="prosthetic foot mass; 0 = Winter&apos;s 0.0145 body_mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.0" min="0.0" max="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="foot_inertia" valueReference="35" description="foot inertia about its COM; 0 = Winter (radius of gyration 0.475 foot length)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0" min="0.0" max="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_time_constant" valueReference="36" description="first-order torque lag, 1/(2 pi 18 Hz)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.008841941282883075" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_torque_limit" valueReference="37" description="actuator peak torque (command saturation)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" start="150.0" min="0.1" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_viscous_friction" valueReference="38" description="viscous friction at the joint" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" start="0.5" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_coulomb_friction" valueReference="39" description="Coulomb friction at the joint (tanh-regularised)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" start="2.6" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_friction_velocity" valueReference="40" description="regularisation speed of the Coulomb friction" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.05" min="0.0001" max="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="reflected_inertia" valueReference="41" description="motor and transmission inertia at the joint; 0 = rotor_inertia * transmission_ratio^2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0" min="0.0" max="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="contact_stiffness" valueReference="42" description="contact stiffness kc of gait2d&apos;s cubic law (N/m^3); default: a prosthetic hindfoot, 47.5 N/mm secant at body weight" causality="parameter" variability="fixed" initial="exact">
      <Real start="240000000.0" min="10000.0" max="10000000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="contact_damping" valueReference="43" description="contact damping cc of gait2d&apos;s law (s/m)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.85" min="0.0" max="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="friction_coefficient" valueReference="44" description="foot-belt friction coefficient mu" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" min="0.0" max="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="friction_velocity" valueReference="45" description="gait2d friction regularisation speed vs" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.01" min="0.0001" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="knee_stiffness" valueReference="46" description="knee controller proportional gain" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" start="1000.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="knee_damping" valueReference="47" description="knee controller derivative gain" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" start="15.0" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="knee_torque_limit" valueReference="48" description="knee controller torque limit" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" start="150.0" min="0.1" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="intact_stiffness" valueReference="49" description="intact leg spring stiffness (N/m), Geyer et al. 2006 range 10-20 kN/m" causality="parameter" variability="fixed" initial="exact">
      <Real start="19000.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="intact_damping" valueReference="50" description="intact leg spring damping (N.s/m)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1100.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="intact_standing_share" valueReference="51" description="share of body weight on the intact leg in quiet standing (rig 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="socket_stiffness" valueReference="52" description="series socket/pylon stiffness along the limb (N/m); 0 = rigid" causality="parameter" variability="fixed" initial="exact">
      <Real start="100000.0" min="0.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="socket_damping" valueReference="53" description="series socket/pylon damping (N.s/m)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1000.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="max_substep" valueReference="54" description="largest internal integration step" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0002" min="1e-6" max="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="residual_limb" valueReference="55" description="residual limb: 0 prescribed (thigh angle imposed, hip fixed horizontally), 1 walker (thigh and hip x driven by the subject&apos;s hip impedance and the handrail)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="gait_pattern" valueReference="56" description="normative stride of the residual limb: 0 Winter 2009 (1.43 m/s adult, stance 0.609), 1 Schwartz 2008 VerySlow (stance 0.68), 2 Schwartz 2008 Slow (stance 0.62, the group matching 0.7 m/s at 1.70 m)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="hip_stiffness" valueReference="57" description="subject&apos;s hip impedance stiffness about the reference thigh angle (van der Kooij et al. 2022: 34-66 in swing)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" start="1000.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="hip_damping" valueReference="58" description="subject&apos;s hip impedance damping (van der Kooij et al. 2022: 1.9-4.6 in swing)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" start="40.0" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="handrail_stiffness" valueReference="59" description="horizontal stiffness of the handrail hold on the hip (N/m), an assumption" causality="parameter" variability="fixed" initial="exact">
      <Real start="2000.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="handrail_damping" valueReference="60" description="horizontal damping of the handrail hold on the hip (N.s/m), an assumption" causality="parameter" variability="fixed" initial="exact">
      <Real start="700.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="thigh_reference" valueReference="61" description="reference thigh angle of the subject&apos;s hip drive (the prescribed angle with residual_limb = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="hip_torque" valueReference="62" description="subject&apos;s hip torque on the thigh, counter-clockwise (flexion) positive: learned feedforward plus hip impedance with residual_limb = 1, the residual thigh&apos;s muscles and soft limit with subject = 2 (0 with residual_limb = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="hip_x" valueReference="63" description="hip position along the walking direction (0 with residual_limb = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="handrail_force" valueReference="64" description="horizontal force of the handrail hold on the hip (0 with residual_limb = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="variability" valueReference="65" description="1: seeded human variability (stride times with stride_time_cv, heel load-cell noise heel_force_noise); 0: every stride nominal, the heel read exactly" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="66" description="seed of the human variability: the same seed gives the same run bit for bit" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="0" max="2147483647"/>
    </ScalarVariable>
    <ScalarVariable name="stride_time_cv" valueReference="67" description="coefficient of variation of the stride time with variability on (young adults: below 0.03, higher when walking slowly; Beauchet et al. 2009)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.03" min="0.0" max="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="heel_force_noise" valueReference="68" description="standard deviation of the heel load cell&apos;s noise with variability on" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="2.0" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="motor_torque_constant" valueReference="69" description="motor torque constant kt (= back-EMF constant); default: the Open-Source Leg&apos;s" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/A" start="0.14" min="0.001" max="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="motor_resistance" valueReference="70" description="motor winding resistance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Ohm" start="0.376" min="0.001" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="bus_voltage" valueReference="71" description="supply voltage available to the motor: bounds the speed-torque envelope" causality="parameter" variability="fixed" initial="exact">
      <Real unit="V" start="33.3" min="1.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="motor_current_limit" valueReference="72" description="largest motor current the drive lets through" causality="parameter" variability="fixed" initial="exact">
      <Real unit="A" start="25.0" min="0.01" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="transmission_ratio" valueReference="73" description="motor speed over joint speed" causality="parameter" variability="fixed" initial="exact">
      <Real start="41.5" min="1.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="rotor_inertia" valueReference="74" description="rotor inertia about the motor axis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="2.903178980984178e-5" min="0.0" max="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="ankle_plantarflexion_limit" valueReference="75" description="most plantarflexed ankle angle before the hard stop (negative)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="-0.5235987755982988" min="-1.5" max="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ankle_dorsiflexion_limit" valueReference="76" description="most dorsiflexed ankle angle before the hard stop" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.5235987755982988" min="0.0" max="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="stop_stiffness" valueReference="77" description="hard-stop stiffness past the range of motion" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" start="10000.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="stop_damping" valueReference="78" description="hard-stop Hunt-Crossley damping (s/rad): relative torque increase per rad/s of penetration" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="stop_torque" valueReference="79" description="torque of the ankle&apos;s range-of-motion stops on the foot, plantarflexor positive (0 inside the range)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="motor_current" valueReference="80" description="motor current for the torque the drive delivers" causality="output" variability="continuous" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <ScalarVariable name="motor_voltage" valueReference="81" description="motor terminal voltage: winding drop plus back-EMF" causality="output" variability="continuous" initial="calculated">
      <Real unit="V"/>
    </ScalarVariable>
    <ScalarVariable name="drive_limited" valueReference="82" description="1 if the drive&apos;s voltage or current envelope cut the torque during the last step, else 0" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="electrical_energy" valueReference="83" description="energy drawn from the bus since the start (negative: regenerated)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="motor_work" valueReference="84" description="work of the delivered motor torque on the joint since the start" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="copper_loss" valueReference="85" description="energy lost in the motor winding since the start" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="friction_loss" valueReference="86" description="energy dissipated by the joint friction since the start" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="stop_work" valueReference="87" description="work of the range-of-motion stops on the foot since the start (negative: absorbed)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="knee_extension_limit" valueReference="88" description="knee angle at full extension: the knee&apos;s extension stop (flexion positive); its stops use stop_stiffness and stop_damping" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0" min="-0.5" max="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="knee_flexion_limit" valueReference="89" description="knee angle of the knee&apos;s flexion stop" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="2.0943951023931953" min="0.5" max="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="knee_stop_torque" valueReference="90" description="torque of the knee&apos;s range-of-motion stops on the shank, extension positive (0 inside the range)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="subject" valueReference="91" description="who wears the prosthesis: 0 the prescribed residual limb (as residual_limb = 0), 1 the held walker (as residual_limb = 1), 2 the neuromuscular amputee (Geyer and Herr 2010&apos;s body, muscles and reflexes, amputated as in Thatte and Geyer 2016; balances itself on the belt)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="trunk_pitch" valueReference="92" description="trunk (head-arms-trunk) pitch, forward lean positive (subject = 2; 0 otherwise: the trunk is upright)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="hip_angle" valueReference="93" description="prosthetic-side hip flexion, thigh from the trunk (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="intact_hip_angle" valueReference="94" description="intact-side hip flexion, thigh from the trunk (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="intact_knee_angle" valueReference="95" description="intact knee flexion (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="intact_ankle_angle" valueReference="96" description="intact ankle dorsiflexion, 0 with the sole perpendicular to the shank (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="intact_grf_x" valueReference="97" description="ground reaction on the intact foot along the walking direction (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="intact_grf_y" valueReference="98" description="vertical ground reaction on the intact foot (subject = 2; 0 otherwise: see intact_force)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="walking_speed" valueReference="99" description="the hip&apos;s speed over the belt surface (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="activation_sol" valueReference="100" description="activation of the intact soleus, 0.01-1 (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="activation_ta" valueReference="101" description="activation of the intact tibialis anterior, 0.01-1 (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="activation_gas" valueReference="102" description="activation of the intact gastrocnemius, 0.01-1 (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="activation_vas" valueReference="103" description="activation of the intact vasti, 0.01-1 (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="activation_ham" valueReference="104" description="activation of the intact hamstrings, 0.01-1 (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="activation_glu" valueReference="105" description="activation of the intact gluteus maximus, 0.01-1 (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="activation_hfl" valueReference="106" description="activation of the intact hip flexors, 0.01-1 (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="residual_activation_ham" valueReference="107" description="activation of the residual (hip-only) hamstrings, 0.01-1 (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="residual_activation_glu" valueReference="108" description="activation of the residual gluteus maximus, 0.01-1 (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="residual_activation_hfl" valueReference="109" description="activation of the residual hip flexors, 0.01-1 (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="gain_sol_force" valueReference="110" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0512896033973795" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_ta_length" valueReference="111" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="3.6044014712060632" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_sol_ta" valueReference="112" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.2877720641298456" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_gas_force" valueReference="113" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5283373206270673" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_vas_force" valueReference="114" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.5779147538169447" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_vas_prestimulation" valueReference="115" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.15853368266861054" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_knee_overextension" valueReference="116" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.4796247834403886" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_ham_force" valueReference="117" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.9660303337114812" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_glu_force" valueReference="118" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.3206074751508035" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_trunk_position" valueReference="119" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="4.068290552018325" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_trunk_speed" valueReference="120" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.39663255147164306" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_glu_share" valueReference="121" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.203561949522288" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_balance_prestimulation" valueReference="122" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.030755888012395854" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_hfl_length" valueReference="123" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.27542460798870627" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_hfl_length_offset" valueReference="124" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.48013135287661923" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_ham_hfl" valueReference="125" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.9729406007646191" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_ham_length_offset" valueReference="126" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.071532874133422" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_hfl_lean" valueReference="127" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.3863582710766223" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_ham_swing_force" valueReference="128" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.4540635701097535" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_glu_swing_force" valueReference="129" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.3184304458171925" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_placement_position" valueReference="130" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.3655631670391349" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_placement_speed" valueReference="131" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.007818437782892533" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_leg_angle" valueReference="132" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.4126022006090688" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_placement_lead" valueReference="133" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.03167580108447544" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_placement_velocity" valueReference="134" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1145610907810766" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_trunk_lean" valueReference="135" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0831359697695128" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_belt_position" valueReference="136" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1465877700139854" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gain_belt_velocity" valueReference="137" description="a reflex or supraspinal gain of the neuromuscular subject (subject = 2; neuromuscular-subject&apos;s README names each); start: the committed amputee gains, found with an ideal biological ankle" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.041650731935386286" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="intact_heel_force" valueReference="138" description="vertical contact force at the intact foot&apos;s heel point (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="intact_ball_force" valueReference="139" description="vertical contact force at the intact foot&apos;s ball point (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="intact_hip_torque" valueReference="140" description="the intact hip&apos;s muscle and soft-limit torque on the thigh, flexion positive (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="intact_knee_torque" valueReference="141" description="the intact knee&apos;s muscle and soft-limit torque on the shank, flexion positive (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="intact_ankle_torque" valueReference="142" description="the intact ankle&apos;s muscle and soft-limit torque on the foot, plantarflexor positive as applied_torque (subject = 2; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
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
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies=""/>
      <Unknown index="85" dependencies=""/>
      <Unknown index="86" dependencies=""/>
      <Unknown index="87" dependencies=""/>
      <Unknown index="88" dependencies=""/>
      <Unknown index="91" dependencies=""/>
      <Unknown index="93" dependencies=""/>
      <Unknown index="94" dependencies=""/>
      <Unknown index="95" dependencies=""/>
      <Unknown index="96" dependencies=""/>
      <Unknown index="97" dependencies=""/>
      <Unknown index="98" dependencies=""/>
      <Unknown index="99" dependencies=""/>
      <Unknown index="100" dependencies=""/>
      <Unknown index="101" dependencies=""/>
      <Unknown index="102" dependencies=""/>
      <Unknown index="103" dependencies=""/>
      <Unknown index="104" dependencies=""/>
      <Unknown index="105" dependencies=""/>
      <Unknown index="106" dependencies=""/>
      <Unknown index="107" dependencies=""/>
      <Unknown index="108" dependencies=""/>
      <Unknown index="109" dependencies=""/>
      <Unknown index="110" dependencies=""/>
      <Unknown index="139" dependencies=""/>
      <Unknown index="140" dependencies=""/>
      <Unknown index="141" dependencies=""/>
      <Unknown index="142" dependencies=""/>
      <Unknown index="143" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="3" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="4" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="5" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="6" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="7" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="8" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="9" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="10" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="11" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="12" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="13" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="14" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="15" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="16" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="17" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="18" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="19" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="20" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="21" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="22" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="23" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="24" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="25" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="62" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="63" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="64" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="65" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="80" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="81" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="82" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="83" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="84" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="85" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="86" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="87" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="88" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="91" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="93" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="94" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="95" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="96" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="97" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="98" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="99" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="100" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="101" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="102" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="103" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="104" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="105" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="106" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="107" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="108" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="109" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="110" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="139" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="140" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="141" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="142" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
      <Unknown index="143" dependencies="26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 66 67 68 69 70 71 72 73 74 75 76 77 78 79 89 90 92 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
