<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="gear" guid="{7d2f4a90-gear-4b1c-a3e5-000000000001}"
  variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="gear">
    <SourceFiles><File name="gear.c"/><File name="fmi2_wrapper.c"/></SourceFiles>
  </ModelExchange>
  <CoSimulation modelIdentifier="gear" canHandleVariableCommunicationStepSize="true">
    <SourceFiles><File name="gear.c"/><File name="fmi2_wrapper.c"/></SourceFiles>
  </CoSimulation>
  <TypeDefinitions>
    <SimpleType name="Gear">
      <Enumeration>
        <Item name="low" value="1"/>
        <Item name="high" value="3"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="gear" valueReference="1" causality="input" variability="discrete"><Enumeration declaredType="Gear" start="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="i8" valueReference="2" causality="input" variability="discrete"><Integer start="0" min="-100" max="100"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="u8" valueReference="3" causality="input" variability="discrete"><Integer start="0" min="0" max="255"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="w" valueReference="4" causality="input" variability="continuous"><Real start="0" min="0" max="10"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="k" valueReference="5" causality="parameter" variability="fixed"><Real start="1" min="0" max="5"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="y" valueReference="6" causality="output" variability="continuous"><Real/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="gear0" valueReference="7" causality="output" variability="discrete"><Integer/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies="1 2 3 4"/>
      <Unknown index="7" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="6"/><Unknown index="7"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
