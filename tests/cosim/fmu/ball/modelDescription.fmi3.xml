<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="ball" instantiationToken="{5b0c3d1e-ball-4a7e-8f21-000000000001}"
  variableNamingConvention="structured">
  <ModelExchange modelIdentifier="ball"/>
  <CoSimulation modelIdentifier="ball" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="100" causality="independent" variability="continuous"/>
    <Float64 name="h" valueReference="1" causality="output" variability="continuous" initial="exact" start="1" unit="m"/>
    <Float64 name="der(h)" valueReference="3" causality="local" variability="continuous" derivative="1" unit="m/s"/>
    <Float64 name="v" valueReference="2" causality="output" variability="continuous" initial="exact" start="0" unit="m/s"/>
    <Float64 name="der(v)" valueReference="4" causality="local" variability="continuous" derivative="2" unit="m/s2"/>
    <Float64 name="g" valueReference="5" causality="parameter" variability="fixed" start="9.81" unit="m/s2"/>
    <Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.8"/>
    <Int32 name="bounces" valueReference="7" causality="output" variability="discrete"/>
    <Float64 name="z" valueReference="8" causality="local" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <ContinuousStateDerivative valueReference="3" dependencies="2"/>
    <ContinuousStateDerivative valueReference="4" dependencies=""/>
    <InitialUnknown valueReference="3"/><InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="7"/>
    <EventIndicator valueReference="8"/>
  </ModelStructure>
</fmiModelDescription>
