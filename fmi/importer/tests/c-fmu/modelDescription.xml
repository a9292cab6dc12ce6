<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Dahlquist" guid="{5b3e1c9a-7d2f-4e8b-9a61-0c4d2e7f8a10}"
    description="x' = -k x + u, one explicit Euler step per fmi2DoStep (importer test FMU)"
    generationTool="hand-written" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="dahlquist" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <LogCategories>
    <Category name="logStatusError" description="errors"/>
    <Category name="logAll" description="everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="k" valueReference="1" causality="parameter" variability="fixed" initial="exact"><Real start="1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="x0" valueReference="2" causality="parameter" variability="fixed" initial="exact"><Real start="1"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="u" valueReference="3" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="y" valueReference="4" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="steps" valueReference="0" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="offset" valueReference="1" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="resource_ok" valueReference="2" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="frozen" valueReference="0" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="positive" valueReference="1" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed" initial="exact"><String start="dahlquist"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="5" dependencies="4"/>
      <Unknown index="6" dependencies="7"/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="10" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1" dependencies="3"/>
      <Unknown index="5" dependencies="3 4"/>
      <Unknown index="6" dependencies="7"/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="10" dependencies="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
