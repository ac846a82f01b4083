<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/unknown_group.xml: an age group the muscle file does not define -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <group name="age">
      <category name="young" proportion="0.5"/>
      <category name="elderly" proportion="0.5"/>
    </group>
  </cohort>
</musclesim-study>
