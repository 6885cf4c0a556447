<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="hotpress_rod" instantiationToken="{eb0b032e-b796-7954-959e-eea35884c786}" description="1D thermoelastic continuum rod standing for a chain of spheres (effective properties of chapters 4-5)" generationTool="hotpress-fmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="hotpress_rod" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" hasEventMode="false" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="1/K"><BaseUnit K="-1"/></Unit>
    <Unit name="K"><BaseUnit K="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: a call succeeded with a caveat"/>
    <Category name="logStatusDiscard" description="A step was discarded: the solver did not converge, with its diagnosis"/>
    <Category name="logStatusError" description="Errors: wrong call order, bad arguments, invalid values"/>
    <Category name="logStatusFatal" description="Fatal errors"/>
    <Category name="logSolver" description="Per step: load increments, Newton iterations, residuals, retries"/>
    <Category name="logValidity" description="Results computed outside the contact laws' validity"/>
    <Category name="logCalls" description="Every FMI function call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <UInt64 name="n_particles" valueReference="1" description="Number of spheres the rod stands for: L0 = 2 N R_ref" causality="parameter" variability="fixed" initial="exact" min="1" max="100000000" start="10"/>
    <String name="material" valueReference="2" description="Particle material preset: ss304, aluminium or teflon (table 3.1)" causality="parameter" variability="fixed" initial="exact">
      <Start value="ss304"/>
    </String>
    <Float64 name="radius" valueReference="3" description="Reference particle radius R_ref: cross-section (2 R_ref)^2" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.000000001" max="10" start="0.003175"/>
    <Int32 name="cells" valueReference="4" description="Number of cells of the numerical rod" causality="parameter" variability="fixed" initial="exact" min="1" max="10000000" start="50"/>
    <Float64 name="T_ref" valueReference="5" description="Reference temperature" causality="parameter" variability="fixed" initial="exact" unit="K" min="0.001" max="10000" start="293"/>
    <Float64 name="left.displacement" valueReference="6" description="Motion of the left end into the rod" causality="input" variability="continuous" unit="m" min="-1000" max="1000" start="0"/>
    <Float64 name="right.displacement" valueReference="7" description="Motion of the right end into the rod" causality="input" variability="continuous" unit="m" min="-1000" max="1000" start="0"/>
    <Float64 name="left.temperature" valueReference="8" description="Temperature of the left end" causality="input" variability="continuous" unit="K" min="0.001" max="100000" start="293"/>
    <Float64 name="right.temperature" valueReference="9" description="Temperature of the right end" causality="input" variability="continuous" unit="K" min="0.001" max="100000" start="293"/>
    <Float64 name="left.force" valueReference="10" description="Force on the left end, compressive positive" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="right.force" valueReference="11" description="Force on the right end, compressive positive" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="left.heat_flow" valueReference="12" description="Heat flow from the rod out through the left end" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="right.heat_flow" valueReference="13" description="Heat flow from the rod out through the right end" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="stress" valueReference="14" description="Compressive stress, uniform along the rod" causality="output" variability="continuous" initial="calculated" unit="Pa"/>
    <Boolean name="converged" valueReference="15" description="The last step converged" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="newton_iterations" valueReference="16" description="Newton iterations of the last step" causality="output" variability="discrete" initial="calculated"/>
    <String name="model" valueReference="17" description="Thermal expansion of the continuum: conventional, improved (alpha~ 5.26), improved-full (5.25), first-order (3/5 alpha), fitted" causality="parameter" variability="fixed" initial="exact">
      <Start value="improved"/>
    </String>
    <Float64 name="alpha" valueReference="18" description="Expansion coefficient for model = fitted" causality="parameter" variability="fixed" initial="exact" unit="1/K" min="-0.01" max="0.01" start="0"/>
    <Boolean name="contact" valueReference="19" description="False when the rod would be in tension (the bed lost contact)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="probe_0.temperature" valueReference="20" description="Temperature at the left end" causality="output" variability="continuous" initial="calculated" unit="K"/>
    <Float64 name="probe_0.displacement" valueReference="21" description="Displacement at the left end (along x)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe_25.temperature" valueReference="22" description="Temperature at a quarter of the rod" causality="output" variability="continuous" initial="calculated" unit="K"/>
    <Float64 name="probe_25.displacement" valueReference="23" description="Displacement at a quarter of the rod" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe_50.temperature" valueReference="24" description="Temperature at the middle" causality="output" variability="continuous" initial="calculated" unit="K"/>
    <Float64 name="probe_50.displacement" valueReference="25" description="Displacement at the middle" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe_75.temperature" valueReference="26" description="Temperature at three quarters of the rod" causality="output" variability="continuous" initial="calculated" unit="K"/>
    <Float64 name="probe_75.displacement" valueReference="27" description="Displacement at three quarters of the rod" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe_100.temperature" valueReference="28" description="Temperature at the right end" causality="output" variability="continuous" initial="calculated" unit="K"/>
    <Boolean name="left.force_given" valueReference="50" description="The left end takes left.applied_force instead of left.displacement" causality="parameter" variability="tunable" initial="exact" start="false"/>
    <Boolean name="right.force_given" valueReference="51" description="The right end takes right.applied_force instead of right.displacement" causality="parameter" variability="tunable" initial="exact" start="false"/>
    <Boolean name="left.heat_flow_given" valueReference="52" description="The left end takes left.applied_heat_flow instead of left.temperature" causality="parameter" variability="tunable" initial="exact" start="false"/>
    <Boolean name="right.heat_flow_given" valueReference="53" description="The right end takes right.applied_heat_flow instead of right.temperature" causality="parameter" variability="tunable" initial="exact" start="false"/>
    <Float64 name="left.applied_force" valueReference="54" description="Force on the left end, compressive positive (with left.force_given)" causality="input" variability="continuous" unit="N" min="-1000000000000" max="1000000000000" start="0"/>
    <Float64 name="right.applied_force" valueReference="55" description="Force on the right end, compressive positive (with right.force_given)" causality="input" variability="continuous" unit="N" min="-1000000000000" max="1000000000000" start="0"/>
    <Float64 name="left.applied_heat_flow" valueReference="56" description="Heat flow out of the rod through the left end (with left.heat_flow_given)" causality="input" variability="continuous" unit="W" min="-1000000000000" max="1000000000000" start="0"/>
    <Float64 name="right.applied_heat_flow" valueReference="57" description="Heat flow out of the rod through the right end (with right.heat_flow_given)" causality="input" variability="continuous" unit="W" min="-1000000000000" max="1000000000000" start="0"/>
    <Float64 name="left.end_displacement" valueReference="58" description="Motion of the left end into the rod, as solved" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="right.end_displacement" valueReference="59" description="Motion of the right end into the rod, as solved" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="left.end_temperature" valueReference="60" description="Temperature of the left end, as solved" causality="output" variability="continuous" initial="calculated" unit="K"/>
    <Float64 name="right.end_temperature" valueReference="61" description="Temperature of the right end, as solved" causality="output" variability="continuous" initial="calculated" unit="K"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="11" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="12" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="13" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="14" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="15" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="16" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="19" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="20" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="21" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="22" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="23" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="24" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="25" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="26" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="27" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="28" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="58" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="59" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="60" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="61" dependencies="6 7 8 9 54 55 56 57" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="21"/>
    <InitialUnknown valueReference="22"/>
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="25"/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="58"/>
    <InitialUnknown valueReference="59"/>
    <InitialUnknown valueReference="60"/>
    <InitialUnknown valueReference="61"/>
  </ModelStructure>
</fmiModelDescription>
