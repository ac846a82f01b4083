<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/unknown_element.xml: a misspelt element in the root -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
  </cohort>
  <sobel base="8"/>
</musclesim-study>
