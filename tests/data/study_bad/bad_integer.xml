<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/bad_integer.xml: a negative number of subjects -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="-3" seed="1">
  </cohort>
</musclesim-study>
