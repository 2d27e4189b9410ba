<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="probe" instantiationToken="{0b5e7a52-probe-4c1d-9e0a-000000000001}"
  variableNamingConvention="structured">
  <ModelExchange modelIdentifier="probe"/>
  <CoSimulation modelIdentifier="probe" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
  </UnitDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="100" causality="independent" variability="continuous"/>
    <Float64 name="k" valueReference="1" causality="parameter" variability="fixed" start="2"/>
    <Float64 name="a" valueReference="2" causality="parameter" variability="fixed" start="1"/>
    <Float64 name="threshold" valueReference="3" causality="parameter" variability="fixed" start="1e30"/>
    <Float64 name="reset" valueReference="4" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="t_event" valueReference="5" causality="parameter" variability="fixed" start="-1"/>
    <Float64 name="fail_at" valueReference="6" causality="parameter" variability="fixed" start="-1"/>
    <Int32 name="fail_status" valueReference="12" causality="parameter" variability="fixed" start="3"/>
    <Int32 name="init_fail" valueReference="18" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="u" valueReference="7" causality="input" start="0" unit="m/s"/>
    <Float64 name="y" valueReference="8" causality="output" unit="m"/>
    <Float64 name="x" valueReference="9" causality="local" variability="continuous" initial="exact" start="0" unit="m"/>
    <Float64 name="der(x)" valueReference="10" causality="local" variability="continuous" derivative="9" unit="m/s"/>
    <Float64 name="step_out" valueReference="11" causality="output" variability="discrete"/>
    <Int32 name="n_in" valueReference="13" causality="input" start="0"/>
    <Int32 name="n_out" valueReference="14" causality="output"/>
    <Int32 name="events" valueReference="15" causality="output"/>
    <Boolean name="flag_in" valueReference="16" causality="input" start="false"/>
    <Boolean name="flag_out" valueReference="17" causality="output"/>
    <Float64 name="z" valueReference="19" causality="local" variability="continuous"/>
    <Float64 name="stop_at" valueReference="20" causality="parameter" variability="fixed" start="-1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="8" dependencies="7 9"/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="14" dependencies="13"/>
    <Output valueReference="15" dependencies=""/>
    <Output valueReference="17" dependencies="16"/>
    <ContinuousStateDerivative valueReference="10" dependencies="7 9"/>
    <InitialUnknown valueReference="8"/><InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/><InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/><InitialUnknown valueReference="17"/>
    <EventIndicator valueReference="19"/>
  </ModelStructure>
</fmiModelDescription>
