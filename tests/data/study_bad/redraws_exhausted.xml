<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/redraws_exhausted.xml: a height distribution almost wholly above the valid 2.8 m: refused after 100 redraws at the parameter -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <parameter name="height" distribution="normal" mean="3.5" sd="0.05"/>
  </cohort>
</musclesim-study>
