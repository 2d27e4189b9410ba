<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="gear" instantiationToken="{7d2f4a90-gear-4b1c-a3e5-000000000001}"
  variableNamingConvention="structured">
  <ModelExchange modelIdentifier="gear"/>
  <CoSimulation modelIdentifier="gear" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <EnumerationType name="Gear">
      <Item name="low" value="1"/>
      <Item name="high" value="3"/>
    </EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="100" causality="independent" variability="continuous"/>
    <Enumeration name="gear" valueReference="1" declaredType="Gear" causality="input" variability="discrete" start="1"/>
    <Int8 name="i8" valueReference="2" causality="input" variability="discrete" start="0" min="-100" max="100"/>
    <UInt8 name="u8" valueReference="3" causality="input" variability="discrete" start="0"/>
    <Float64 name="w" valueReference="4" causality="input" start="0" min="0" max="10"/>
    <Float64 name="k" valueReference="5" causality="parameter" variability="fixed" start="1" min="0" max="5"/>
    <Float64 name="y" valueReference="6" causality="output"/>
    <Int32 name="gear0" valueReference="7" causality="output" variability="discrete"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="6" dependencies="1 2 3 4"/>
    <Output valueReference="7" dependencies=""/>
    <InitialUnknown valueReference="6"/><InitialUnknown valueReference="7"/>
  </ModelStructure>
</fmiModelDescription>
