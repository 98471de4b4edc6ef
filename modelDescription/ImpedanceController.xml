<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ImpedanceController" guid="{7d7738ff-184a-8ed5-859b-250a3f0aa73e}" description="Ankle impedance controller with continuously varying stance stiffness and damping and multiple equilibria (Anil Kumar, Hong, Hur), time-based phase reset by heel strike; options: state-based (thigh phase portrait) phase, smooth equilibrium transitions" author="legsim contributors" version="0.2.1" copyright="legsim contributors" license="MIT OR Apache-2.0" generationTool="legsim-fmi2 0.1.0" generationDateAndTime="2026-12-14T00:00:00Z" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ImpedanceController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events: heel strikes, mode changes, state transitions of the FMU"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal"/>
    <Category name="logAll" description="Every message, including those of undeclared categories"/>
    <Category name="logConditions" description="Expected, documented conditions of the law, reported with fmi2OK: stiffness or damping clamped to 0 (clamping_active), ankle_torque limited to torque_limit (torque_saturated), a stride without heel strike (missed_strikes); once per stride and condition"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="13.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="ankle_angle" valueReference="0" description="measured ankle angle, dorsiflexion positive" causality="input" variability="continuous">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ankle_velocity" valueReference="1" description="measured ankle velocity, dorsiflexion positive" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="heel_force" valueReference="2" description="heel load-cell force; a new sample reaching heel_strike_threshold after re-arming is a heel strike" causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ankle_torque" valueReference="3" description="commanded ankle torque K (theta - theta_eq) + D theta_dot after clamping and the torque limit; positive = plantarflexor moment; 0 while an input is not finite" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="phase" valueReference="4" description="gait phase s: 0 at heel strike, rising linearly over stride_period, held at 1 while the next heel strike is late" causality="output" variability="continuous" initial="calculated">
      <Real min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="stiffness" valueReference="5" description="K applied now: max(alpha P_k(s) + gamma, 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m/rad" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="damping" valueReference="6" description="D applied now: max(beta P_d(s), 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m.s/rad" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_eq" valueReference="7" description="equilibrium angle applied now (theta_eq[j] of the section containing s)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="missed_strikes" valueReference="8" description="strides that ended without a heel strike (raw phase passed n + missed_strike_margin), counted since the start" causality="output" variability="discrete" initial="calculated">
      <Integer min="0"/>
    </ScalarVariable>
    <ScalarVariable name="clamping_active" valueReference="9" description="true while the tuned stiffness or damping polynomial is negative and clamped to 0" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="torque_saturated" valueReference="10" description="true while |K (theta - theta_eq) + D theta_dot| exceeds torque_limit" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="k[0]" valueReference="11" description="stance stiffness polynomial coefficient of s^0 (used for s &lt; stance_end; k[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="0.32" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k[1]" valueReference="12" description="stance stiffness polynomial coefficient of s^1 (used for s &lt; stance_end; k[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="199.97" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k[2]" valueReference="13" description="stance stiffness polynomial coefficient of s^2 (used for s &lt; stance_end; k[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="-3424.51" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k[3]" valueReference="14" description="stance stiffness polynomial coefficient of s^3 (used for s &lt; stance_end; k[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="17340.71" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k[4]" valueReference="15" description="stance stiffness polynomial coefficient of s^4 (used for s &lt; stance_end; k[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="-19977.92" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k[5]" valueReference="16" description="stance stiffness polynomial coefficient of s^5 (used for s &lt; stance_end; k[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="0.0" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k[6]" valueReference="17" description="stance stiffness polynomial coefficient of s^6 (used for s &lt; stance_end; k[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="0.0" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k[7]" valueReference="18" description="stance stiffness polynomial coefficient of s^7 (used for s &lt; stance_end; k[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="0.0" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k[8]" valueReference="19" description="stance stiffness polynomial coefficient of s^8 (used for s &lt; stance_end; k[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="0.0" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="d[0]" valueReference="20" description="stance damping polynomial coefficient of s^0 (used for s &lt; stance_end; d[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="0.12" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="d[1]" valueReference="21" description="stance damping polynomial coefficient of s^1 (used for s &lt; stance_end; d[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="31.21" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="d[2]" valueReference="22" description="stance damping polynomial coefficient of s^2 (used for s &lt; stance_end; d[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="-158.46" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="d[3]" valueReference="23" description="stance damping polynomial coefficient of s^3 (used for s &lt; stance_end; d[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="261.35" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="d[4]" valueReference="24" description="stance damping polynomial coefficient of s^4 (used for s &lt; stance_end; d[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="-140.21" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="d[5]" valueReference="25" description="stance damping polynomial coefficient of s^5 (used for s &lt; stance_end; d[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="0.0" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="d[6]" valueReference="26" description="stance damping polynomial coefficient of s^6 (used for s &lt; stance_end; d[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="0.0" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="d[7]" valueReference="27" description="stance damping polynomial coefficient of s^7 (used for s &lt; stance_end; d[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="0.0" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="d[8]" valueReference="28" description="stance damping polynomial coefficient of s^8 (used for s &lt; stance_end; d[0] is also the swing value)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" start="0.0" min="-10000000.0" max="10000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="stance_end" valueReference="29" description="end of stance as a gait fraction, in (0, 1]: the polynomials apply for s &lt; stance_end, k[0] and d[0] after" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.63" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha" valueReference="30" description="stiffness scale: K = max(alpha P_k + gamma, 0), &gt;= 0" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.5" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="beta" valueReference="31" description="damping scale: D = max(beta P_d, 0), &gt;= 0" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.166" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="gamma" valueReference="32" description="constant stiffness offset: K = max(alpha P_k + gamma, 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" start="20.0" min="-100000.0" max="100000.0"/>
    </ScalarVariable>
    <ScalarVariable name="torque_limit" valueReference="33" description="symmetric saturation of ankle_torque, &gt; 0" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m" start="150.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="n_sections" valueReference="34" description="number of equilibrium sections, 1..4; section j ends at section_end[j], the last one at 1" causality="parameter" variability="tunable" initial="exact">
      <Integer start="3" min="1" max="4"/>
    </ScalarVariable>
    <ScalarVariable name="section_end[0]" valueReference="35" description="end of equilibrium section 0 as a gait fraction, in (0, 1]; used only if 0 &lt; n_sections - 1, then &lt; 1 and increasing" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.4" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="section_end[1]" valueReference="36" description="end of equilibrium section 1 as a gait fraction, in (0, 1]; used only if 1 &lt; n_sections - 1, then &lt; 1 and increasing" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.63" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="section_end[2]" valueReference="37" description="end of equilibrium section 2 as a gait fraction, in (0, 1]; used only if 2 &lt; n_sections - 1, then &lt; 1 and increasing" causality="parameter" variability="tunable" initial="exact">
      <Real start="1.0" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_eq[0]" valueReference="38" description="equilibrium angle of section 0 (dorsiflexion positive); used only if 0 &lt; n_sections" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" start="-0.1745" min="-1.5707963267948966" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="theta_eq[1]" valueReference="39" description="equilibrium angle of section 1 (dorsiflexion positive); used only if 1 &lt; n_sections" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" start="-0.2617" min="-1.5707963267948966" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="theta_eq[2]" valueReference="40" description="equilibrium angle of section 2 (dorsiflexion positive); used only if 2 &lt; n_sections" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" start="0.0" min="-1.5707963267948966" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="theta_eq[3]" valueReference="41" description="equilibrium angle of section 3 (dorsiflexion positive); used only if 3 &lt; n_sections" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" start="0.0" min="-1.5707963267948966" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="stride_period" valueReference="42" description="duration of one stride for the time-based phase, &gt; 0" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="1.3" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="heel_strike_threshold" valueReference="43" description="heel force that marks heel strike, &gt; 0" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N" start="50.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="heel_strike_hysteresis" valueReference="44" description="the detector re-arms only below heel_strike_threshold - heel_strike_hysteresis; &gt;= 0 and &lt; heel_strike_threshold" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N" start="20.0" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="refractory_time" valueReference="45" description="the detector re-arms no earlier than this after a heel strike (contact bounces); &gt;= 0 and &lt; stride_period" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0.3" min="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="missed_strike_margin" valueReference="46" description="a stride counts as missed when the raw phase passes n + missed_strike_margin without a heel strike; in [0, 1]" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="eq_blend" valueReference="47" description="width (gait fraction) of a smooth (C1, smoothstep) transition of theta_eq centred on each interior section end, limited to half of each adjoining section; 0 = the paper&apos;s jump" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.0" min="0.0" max="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="phase_mode" valueReference="48" description="0: the paper&apos;s time-based phase (t - t_strike) / stride_period; 1: state-based phase, the polar angle of the thigh angle&apos;s phase portrait (thigh_angle vs its integral), normalised per stride and anchored at heel strike" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="thigh_angle" valueReference="49" description="thigh segment angle, counter-clockwise from the walking direction (pi/2 vertical), as the plant&apos;s thigh_angle; used only with phase_mode = 1" causality="input" variability="continuous">
      <Real unit="rad" start="1.912881"/>
    </ScalarVariable>
    <ScalarVariable name="thigh_center" valueReference="50" description="mid-range of thigh_angle over a stride for the first stride of phase_mode = 1 (then measured every stride); default Winter&apos;s stride" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="1.6473835" min="0.0" max="3.141592653589793"/>
    </ScalarVariable>
    <ScalarVariable name="thigh_amplitude" valueReference="51" description="half-range of thigh_angle over a stride for the first stride of phase_mode = 1 (then measured), &gt; 0; default Winter&apos;s stride" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.372317" min="0.0" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="thigh_mean" valueReference="52" description="mean of thigh_angle over a stride (the integrand&apos;s offset) for the first stride of phase_mode = 1 (then measured); default Winter&apos;s stride" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="1.6843945" min="0.0" max="3.141592653589793"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="1 2 3 50"/>
      <Unknown index="5" dependencies="3 50"/>
      <Unknown index="6" dependencies="3 50"/>
      <Unknown index="7" dependencies="3 50"/>
      <Unknown index="8" dependencies="3 50"/>
      <Unknown index="9" dependencies="3"/>
      <Unknown index="10" dependencies="3 50"/>
      <Unknown index="11" dependencies="1 2 3 50"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4" dependencies="1 2 3 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="5" dependencies="3 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="6" dependencies="3 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="7" dependencies="3 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="8" dependencies="3 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="9" dependencies="3 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 51 52 53"/>
      <Unknown index="10" dependencies="3 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
      <Unknown index="11" dependencies="1 2 3 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
