<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/unsupported_format.xml: format version 2 -->
<musclesim-study format="2">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
  </cohort>
</musclesim-study>
