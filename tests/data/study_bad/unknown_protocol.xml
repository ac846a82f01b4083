<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/unknown_protocol.xml: an outcome of a protocol the file does not have -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <outcome key="twich.df.contraction_time"/>
  <cohort subjects="4" seed="1">
  </cohort>
</musclesim-study>
