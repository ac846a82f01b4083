<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/unknown_muscle.xml: a misspelt muscle name -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <parameter name="solues.f0" stage="after" factor="true" distribution="lognormal" mu="0" sigma="0.1"/>
  </cohort>
</musclesim-study>
