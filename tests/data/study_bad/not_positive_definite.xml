<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/not_positive_definite.xml: three correlations that no positive-definite matrix has -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <parameter name="height" distribution="normal" mean="1.7" sd="0.1"/>
    <parameter name="mass" distribution="normal" mean="70" sd="10"/>
    <parameter name="f0" stage="after" factor="true" distribution="lognormal" mu="0" sigma="0.1"/>
    <correlation between="height mass" value="0.9"/>
    <correlation between="height f0" value="0.9"/>
    <correlation between="mass f0" value="-0.9"/>
  </cohort>
</musclesim-study>
