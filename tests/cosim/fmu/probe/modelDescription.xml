<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="probe" guid="{0b5e7a52-probe-4c1d-9e0a-000000000001}"
  variableNamingConvention="structured" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="probe">
    <SourceFiles><File name="probe.c"/><File name="fmi2_wrapper.c"/></SourceFiles>
  </ModelExchange>
  <CoSimulation modelIdentifier="probe" canHandleVariableCommunicationStepSize="true">
    <SourceFiles><File name="probe.c"/><File name="fmi2_wrapper.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Length"><Real unit="m"/></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="k" valueReference="1" causality="parameter" variability="fixed"><Real start="2"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="a" valueReference="2" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="threshold" valueReference="3" causality="parameter" variability="fixed"><Real start="1e30"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="reset" valueReference="4" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="t_event" valueReference="5" causality="parameter" variability="fixed"><Real start="-1"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="fail_at" valueReference="6" causality="parameter" variability="fixed"><Real start="-1"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="fail_status" valueReference="12" causality="parameter" variability="fixed"><Integer start="3"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="init_fail" valueReference="18" causality="parameter" variability="fixed"><Integer start="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="u" valueReference="7" causality="input"><Real start="0" unit="m/s"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="y" valueReference="8" causality="output"><Real declaredType="Length"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="x" valueReference="9" causality="local" variability="continuous" initial="exact"><Real start="0" unit="m"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="der(x)" valueReference="10" causality="local" variability="continuous"><Real derivative="11" unit="m/s"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="step_out" valueReference="11" causality="output" variability="discrete"><Real/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="n_in" valueReference="13" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="n_out" valueReference="14" causality="output" variability="discrete"><Integer/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="events" valueReference="15" causality="output" variability="discrete"><Integer/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="flag_in" valueReference="16" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="flag_out" valueReference="17" causality="output" variability="discrete"><Boolean/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="stop_at" valueReference="20" causality="parameter" variability="fixed"><Real start="-1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10" dependencies="9 11"/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="15" dependencies="14"/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="18" dependencies="17"/>
    </Outputs>
    <Derivatives><Unknown index="12" dependencies="9 11"/></Derivatives>
    <InitialUnknowns>
      <Unknown index="10"/><Unknown index="12"/><Unknown index="13"/><Unknown index="15"/>
      <Unknown index="16"/><Unknown index="18"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
