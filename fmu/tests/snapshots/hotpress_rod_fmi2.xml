<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="hotpress_rod" guid="{54260d74-620f-a46b-280d-45d742c210c1}" description="1D thermoelastic continuum rod standing for a chain of spheres (effective properties of chapters 4-5)" generationTool="hotpress-fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="hotpress_rod" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1/K"><BaseUnit K="-1"/></Unit>
    <Unit name="K"><BaseUnit K="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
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
    <!-- index 1 -->
    <ScalarVariable name="n_particles" valueReference="1" description="Number of spheres the rod stands for: L0 = 2 N R_ref" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="100000000" start="10"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="material" valueReference="2" description="Particle material preset: ss304, aluminium or teflon (table 3.1)" causality="parameter" variability="fixed" initial="exact">
      <String start="ss304"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="radius" valueReference="3" description="Reference particle radius R_ref: cross-section (2 R_ref)^2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.000000001" max="10" start="0.003175"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="cells" valueReference="4" description="Number of cells of the numerical rod" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="10000000" start="50"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="T_ref" valueReference="5" description="Reference temperature" causality="parameter" variability="fixed" initial="exact">
      <Real unit="K" min="0.001" max="10000" start="293"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="left.displacement" valueReference="6" description="Motion of the left end into the rod" causality="input" variability="continuous">
      <Real unit="m" min="-1000" max="1000" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="right.displacement" valueReference="7" description="Motion of the right end into the rod" causality="input" variability="continuous">
      <Real unit="m" min="-1000" max="1000" start="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="left.temperature" valueReference="8" description="Temperature of the left end" causality="input" variability="continuous">
      <Real unit="K" min="0.001" max="100000" start="293"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="right.temperature" valueReference="9" description="Temperature of the right end" causality="input" variability="continuous">
      <Real unit="K" min="0.001" max="100000" start="293"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="left.force" valueReference="10" description="Force on the left end, compressive positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="right.force" valueReference="11" description="Force on the right end, compressive positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="left.heat_flow" valueReference="12" description="Heat flow from the rod out through the left end" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="right.heat_flow" valueReference="13" description="Heat flow from the rod out through the right end" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="stress" valueReference="14" description="Compressive stress, uniform along the rod" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="converged" valueReference="15" description="The last step converged" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="newton_iterations" valueReference="16" description="Newton iterations of the last step" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="model" valueReference="17" description="Thermal expansion of the continuum: conventional, improved (alpha~ 5.26), improved-full (5.25), first-order (3/5 alpha), fitted" causality="parameter" variability="fixed" initial="exact">
      <String start="improved"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="alpha" valueReference="18" description="Expansion coefficient for model = fitted" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/K" min="-0.01" max="0.01" start="0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="contact" valueReference="19" description="False when the rod would be in tension (the bed lost contact)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="probe_0.temperature" valueReference="20" description="Temperature at the left end" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="probe_0.displacement" valueReference="21" description="Displacement at the left end (along x)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="probe_25.temperature" valueReference="22" description="Temperature at a quarter of the rod" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="probe_25.displacement" valueReference="23" description="Displacement at a quarter of the rod" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="probe_50.temperature" valueReference="24" description="Temperature at the middle" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="probe_50.displacement" valueReference="25" description="Displacement at the middle" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="probe_75.temperature" valueReference="26" description="Temperature at three quarters of the rod" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="probe_75.displacement" valueReference="27" description="Displacement at three quarters of the rod" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="probe_100.temperature" valueReference="28" description="Temperature at the right end" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="left.force_given" valueReference="50" description="The left end takes left.applied_force instead of left.displacement" causality="parameter" variability="tunable" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="right.force_given" valueReference="51" description="The right end takes right.applied_force instead of right.displacement" causality="parameter" variability="tunable" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="left.heat_flow_given" valueReference="52" description="The left end takes left.applied_heat_flow instead of left.temperature" causality="parameter" variability="tunable" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="right.heat_flow_given" valueReference="53" description="The right end takes right.applied_heat_flow instead of right.temperature" causality="parameter" variability="tunable" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="left.applied_force" valueReference="54" description="Force on the left end, compressive positive (with left.force_given)" causality="input" variability="continuous">
      <Real unit="N" min="-1000000000000" max="1000000000000" start="0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="right.applied_force" valueReference="55" description="Force on the right end, compressive positive (with right.force_given)" causality="input" variability="continuous">
      <Real unit="N" min="-1000000000000" max="1000000000000" start="0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="left.applied_heat_flow" valueReference="56" description="Heat flow out of the rod through the left end (with left.heat_flow_given)" causality="input" variability="continuous">
      <Real unit="W" min="-1000000000000" max="1000000000000" start="0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="right.applied_heat_flow" valueReference="57" description="Heat flow out of the rod through the right end (with right.heat_flow_given)" causality="input" variability="continuous">
      <Real unit="W" min="-1000000000000" max="1000000000000" start="0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="left.end_displacement" valueReference="58" description="Motion of the left end into the rod, as solved" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="right.end_displacement" valueReference="59" description="Motion of the right end into the rod, as solved" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="left.end_temperature" valueReference="60" description="Temperature of the left end, as solved" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="right.end_temperature" valueReference="61" description="Temperature of the right end, as solved" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="11" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="14" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="15" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="16" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="19" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="20" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="21" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="22" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="23" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="24" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="25" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="26" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="27" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="28" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="37" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="38" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="39" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="40" dependencies="6 7 8 9 33 34 35 36" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
