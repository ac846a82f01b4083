<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/missing_stage.xml: a muscle parameter without its stage -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <parameter name="vmax" distribution="normal" mean="10" sd="1"/>
  </cohort>
</musclesim-study>
