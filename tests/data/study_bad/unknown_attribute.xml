<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/unknown_attribute.xml: a misspelt attribute of <model> -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml" variantt="literal"/>
  <cohort subjects="4" seed="1">
  </cohort>
</musclesim-study>
