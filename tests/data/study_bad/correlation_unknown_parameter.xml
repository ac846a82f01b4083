<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/correlation_unknown_parameter.xml: a correlation naming a parameter the cohort does not vary -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <parameter name="height" distribution="normal" mean="1.7" sd="0.1"/>
    <parameter name="mass" distribution="normal" mean="70" sd="10"/>
    <correlation between="height mas" value="0.5"/>
  </cohort>
</musclesim-study>
