<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/unknown_distribution.xml: a misspelt distribution -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <parameter name="height" distribution="normall" mean="1.7" sd="0.1"/>
  </cohort>
</musclesim-study>
