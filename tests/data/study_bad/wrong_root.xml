<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/wrong_root.xml: the root element is not <musclesim-study> -->
<musclesim-studies format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
  </cohort>
</musclesim-studies>
