<?xml version="1.0" encoding="UTF-8"?>
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="gear">
    <SourceFileSet language="C99">
      <SourceFile name="gear.c"/>
      <SourceFile name="fmi3_wrapper.c"/>
    </SourceFileSet>
  </BuildConfiguration>
</fmiBuildDescription>
