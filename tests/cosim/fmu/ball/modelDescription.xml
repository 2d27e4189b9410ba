<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ball" guid="{5b0c3d1e-ball-4a7e-8f21-000000000001}"
  variableNamingConvention="structured" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="ball">
    <SourceFiles><File name="ball.c"/><File name="fmi2_wrapper.c"/></SourceFiles>
  </ModelExchange>
  <CoSimulation modelIdentifier="ball" canHandleVariableCommunicationStepSize="true">
    <SourceFiles><File name="ball.c"/><File name="fmi2_wrapper.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="h" valueReference="1" causality="output" variability="continuous" initial="exact"><Real start="1" unit="m"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="der(h)" valueReference="3" causality="local" variability="continuous"><Real derivative="1" unit="m/s"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="v" valueReference="2" causality="output" variability="continuous" initial="exact"><Real start="0" unit="m/s"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="der(v)" valueReference="4" causality="local" variability="continuous"><Real derivative="3" unit="m/s2"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="g" valueReference="5" causality="parameter" variability="fixed"><Real start="9.81" unit="m/s2"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="e" valueReference="6" causality="parameter" variability="tunable"><Real start="0.8"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="bounces" valueReference="7" causality="output" variability="discrete"><Integer/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="7" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="2" dependencies="3"/>
      <Unknown index="4" dependencies=""/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/><Unknown index="4"/><Unknown index="7"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
