<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/missing_distribution_parameter.xml: a log-normal without sigma -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <parameter name="f0" stage="after" factor="true" distribution="lognormal" mu="0"/>
  </cohort>
</musclesim-study>
