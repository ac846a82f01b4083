<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/proportions.xml: group proportions summing to 1.1 -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <group name="sex">
      <category name="male" proportion="0.5"/>
      <category name="female" proportion="0.6"/>
    </group>
  </cohort>
</musclesim-study>
