<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/duplicate_parameter.xml: a parameter given twice -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <parameter name="height" distribution="normal" mean="1.7" sd="0.1"/>
    <parameter name="height" distribution="normal" mean="1.7" sd="0.1"/>
  </cohort>
</musclesim-study>
