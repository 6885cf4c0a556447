<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="hotpress_chain" guid="{08228b8d-4db0-1708-bc9a-036f17d4fa52}" description="1D chain of spheres pressed and heated between two walls (Hertz contacts, contact conductance, thermal expansion)" generationTool="hotpress-fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="hotpress_chain" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="K"><BaseUnit K="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="W/(m2.K)"><BaseUnit kg="1" s="-3" K="-1"/></Unit>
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
    <ScalarVariable name="n_particles" valueReference="1" description="Number of spheres in the chain (sizes the particle arrays in FMI 3)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="1000000" start="10"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="material" valueReference="2" description="Particle material preset: ss304, aluminium or teflon (table 3.1)" causality="parameter" variability="fixed" initial="exact">
      <String start="ss304"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="radius" valueReference="3" description="Reference particle radius R_ref" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.000000001" max="10" start="0.003175"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="h_wall" valueReference="4" description="Surface conductance of both walls (0 insulates), unless left.h_wall / right.h_wall say otherwise" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W/(m2.K)" min="0" max="1000000000000" start="10000000"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="T_ref" valueReference="5" description="Reference temperature at which the radius is R_ref" causality="parameter" variability="fixed" initial="exact">
      <Real unit="K" min="0.001" max="10000" start="293"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="left.displacement" valueReference="6" description="Motion of the left wall into the bed" causality="input" variability="continuous">
      <Real unit="m" min="-1000" max="1000" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="right.displacement" valueReference="7" description="Motion of the right wall into the bed" causality="input" variability="continuous">
      <Real unit="m" min="-1000" max="1000" start="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="left.temperature" valueReference="8" description="Temperature of the left wall" causality="input" variability="continuous">
      <Real unit="K" min="0.001" max="100000" start="293"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="right.temperature" valueReference="9" description="Temperature of the right wall" causality="input" variability="continuous">
      <Real unit="K" min="0.001" max="100000" start="293"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="left.force" valueReference="10" description="Contact force on the left wall, compressive positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="right.force" valueReference="11" description="Contact force on the right wall, compressive positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="left.heat_flow" valueReference="12" description="Heat flow from the bed into the left wall" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="right.heat_flow" valueReference="13" description="Heat flow from the bed into the right wall" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="stress" valueReference="14" description="Right-wall force over the cell area (2 R_ref)^2" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="converged" valueReference="15" description="The last step's equilibrium converged" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="newton_iterations" valueReference="16" description="Newton iterations of the last step (all increments)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="probe_0.temperature" valueReference="20" description="Temperature of the first particle" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="probe_0.displacement" valueReference="21" description="Displacement of the first particle" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="probe_0.force" valueReference="22" description="Force of the contact right of the first particle" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="probe_25.temperature" valueReference="23" description="Temperature of particle round(N/4)" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="probe_25.displacement" valueReference="24" description="Displacement of particle round(N/4)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="probe_25.force" valueReference="25" description="Force of the contact right of particle round(N/4)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="probe_50.temperature" valueReference="26" description="Temperature of the middle particle" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="probe_50.displacement" valueReference="27" description="Displacement of the middle particle" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="probe_50.force" valueReference="28" description="Force of the contact right of the middle particle" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="probe_75.temperature" valueReference="29" description="Temperature of particle round(3N/4)" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="probe_75.displacement" valueReference="30" description="Displacement of particle round(3N/4)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="probe_75.force" valueReference="31" description="Force of the contact right of particle round(3N/4)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="probe_100.temperature" valueReference="32" description="Temperature of the last particle" causality="output" variability="continuous" initial="calculated">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="probe_100.displacement" valueReference="33" description="Displacement of the last particle" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="probe_100.force" valueReference="34" description="Force on the right wall (contact right of the last particle)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="left.h_wall" valueReference="43" description="Surface conductance of the left wall (0 insulates); negative (the start): h_wall" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W/(m2.K)" min="-1" max="1000000000000" start="-1"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="right.h_wall" valueReference="44" description="Surface conductance of the right wall (0 insulates); negative (the start): h_wall" causality="parameter" variability="fixed" initial="exact">
      <Real unit="W/(m2.K)" min="-1" max="1000000000000" start="-1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="11" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="14" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="15" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="16" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="17" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="18" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="19" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="20" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="21" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="22" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="23" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="24" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="25" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="26" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="27" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="28" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="29" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="30" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="31" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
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
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
