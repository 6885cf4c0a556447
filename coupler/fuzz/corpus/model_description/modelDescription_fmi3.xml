<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="{tok}">
  <CoSimulation modelIdentifier="m" canGetAndSetFMUState="true" providesDirectionalDerivatives="true"/>
  <TypeDefinitions><Float64Type name="Force" unit="N"/></TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="f" valueReference="1" causality="output" declaredType="Force"/>
    <Int32 name="n" valueReference="2" causality="parameter" variability="fixed" start="4"/>
    <String name="s" valueReference="3"><Start value="a"/></String>
  </ModelVariables>
  <ModelStructure><Output valueReference="1"/></ModelStructure>
</fmiModelDescription>
