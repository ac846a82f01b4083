<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/empty_truncation.xml: a truncation far outside the distribution -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <parameter name="height" distribution="normal" mean="1.7" sd="0.01" min="3" max="4"/>
  </cohort>
</musclesim-study>
