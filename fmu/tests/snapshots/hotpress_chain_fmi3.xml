<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="hotpress_chain" instantiationToken="{a43f2388-1053-0f37-f8d0-d0dc78879a95}" description="1D chain of spheres pressed and heated between two walls (Hertz contacts, contact conductance, thermal expansion)" generationTool="hotpress-fmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="hotpress_chain" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" hasEventMode="false" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="K"><BaseUnit K="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="W/(m2.K)"><BaseUnit kg="1" s="-3" K="-1"/></Unit>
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
    <UInt64 name="n_particles" valueReference="1" description="Number of spheres in the chain (sizes the particle arrays in FMI 3)" causality="structuralParameter" variability="fixed" initial="exact" min="1" max="1000000" start="10"/>
    <String name="material" valueReference="2" description="Particle material preset: ss304, aluminium or teflon (table 3.1)" causality="parameter" variability="fixed" initial="exact">
      <Start value="ss304"/>
    </String>
    <Float64 name="radius" valueReference="3" description="Reference particle radius R_ref" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.000000001" max="10" start="0.003175"/>
    <Float64 name="h_wall" valueReference="4" description="Surface conductance of both walls (0 insulates), unless left.h_wall / right.h_wall say otherwise" causality="parameter" variability="fixed" initial="exact" unit="W/(m2.K)" min="0" max="1000000000000" start="10000000"/>
    <Float64 name="T_ref" valueReference="5" description="Reference temperature at which the radius is R_ref" causality="parameter" variability="fixed" initial="exact" unit="K" min="0.001" max="10000" start="293"/>
    <Float64 name="left.displacement" valueReference="6" description="Motion of the left wall into the bed" causality="input" variability="continuous" unit="m" min="-1000" max="1000" start="0"/>
    <Float64 name="right.displacement" valueReference="7" description="Motion of the right wall into the bed" causality="input" variability="continuous" unit="m" min="-1000" max="1000" start="0"/>
    <Float64 name="left.temperature" valueReference="8" description="Temperature of the left wall" causality="input" variability="continuous" unit="K" min="0.001" max="100000" start="293"/>
    <Float64 name="right.temperature" valueReference="9" description="Temperature of the right wall" causality="input" variability="continuous" unit="K" min="0.001" max="100000" start="293"/>
    <Float64 name="left.force" valueReference="10" description="Contact force on the left wall, compressive positive" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="right.force" valueReference="11" description="Contact force on the right wall, compressive positive" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="left.heat_flow" valueReference="12" description="Heat flow from the bed into the left wall" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="right.heat_flow" valueReference="13" description="Heat flow from the bed into the right wall" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="stress" valueReference="14" description="Right-wall force over the cell area (2 R_ref)^2" causality="output" variability="continuous" initial="calculated" unit="Pa"/>
    <Boolean name="converged" valueReference="15" description="The last step's equilibrium converged" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="newton_iterations" valueReference="16" description="Newton iterations of the last step (all increments)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="probe_0.temperature" valueReference="20" description="Temperature of the first particle" causality="output" variability="continuous" initial="calculated" unit="K"/>
    <Float64 name="probe_0.displacement" valueReference="21" description="Displacement of the first particle" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe_0.force" valueReference="22" description="Force of the contact right of the first particle" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="probe_25.temperature" valueReference="23" description="Temperature of particle round(N/4)" causality="output" variability="continuous" initial="calculated" unit="K"/>
    <Float64 name="probe_25.displacement" valueReference="24" description="Displacement of particle round(N/4)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe_25.force" valueReference="25" description="Force of the contact right of particle round(N/4)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="probe_50.temperature" valueReference="26" description="Temperature of the middle particle" causality="output" variability="continuous" initial="calculated" unit="K"/>
    <Float64 name="probe_50.displacement" valueReference="27" description="Displacement of the middle particle" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe_50.force" valueReference="28" description="Force of the contact right of the middle particle" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="probe_75.temperature" valueReference="29" description="Temperature of particle round(3N/4)" causality="output" variability="continuous" initial="calculated" unit="K"/>
    <Float64 name="probe_75.displacement" valueReference="30" description="Displacement of particle round(3N/4)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe_75.force" valueReference="31" description="Force of the contact right of particle round(3N/4)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="probe_100.temperature" valueReference="32" description="Temperature of the last particle" causality="output" variability="continuous" initial="calculated" unit="K"/>
    <Float64 name="probe_100.displacement" valueReference="33" description="Displacement of the last particle" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="probe_100.force" valueReference="34" description="Force on the right wall (contact right of the last particle)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="particle.position" valueReference="40" description="Centre of every particle, left to right" causality="local" variability="continuous" initial="calculated" unit="m">
      <Dimension valueReference="1"/>
    </Float64>
    <Float64 name="particle.temperature" valueReference="41" description="Temperature of every particle, left to right" causality="local" variability="continuous" initial="calculated" unit="K">
      <Dimension valueReference="1"/>
    </Float64>
    <Float64 name="contact.force" valueReference="42" description="Force of the contact right of every particle (the last is the right wall)" causality="local" variability="continuous" initial="calculated" unit="N">
      <Dimension valueReference="1"/>
    </Float64>
    <Float64 name="left.h_wall" valueReference="43" description="Surface conductance of the left wall (0 insulates); negative (the start): h_wall" causality="parameter" variability="fixed" initial="exact" unit="W/(m2.K)" min="-1" max="1000000000000" start="-1"/>
    <Float64 name="right.h_wall" valueReference="44" description="Surface conductance of the right wall (0 insulates); negative (the start): h_wall" causality="parameter" variability="fixed" initial="exact" unit="W/(m2.K)" min="-1" max="1000000000000" start="-1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="11" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="12" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="13" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="14" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="15" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="16" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="20" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="21" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="22" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="23" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="24" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="25" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="26" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="27" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="28" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="29" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="30" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="31" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="32" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="33" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="34" dependencies="6 7 8 9" dependenciesKind="dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="21"/>
    <InitialUnknown valueReference="22"/>
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="25"/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="32"/>
    <InitialUnknown valueReference="33"/>
    <InitialUnknown valueReference="34"/>
  </ModelStructure>
</fmiModelDescription>
