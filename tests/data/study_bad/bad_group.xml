<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/bad_group.xml: a group variable other than age or sex -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="4" seed="1">
    <group name="height">
      <category name="tall" proportion="1"/>
    </group>
  </cohort>
</musclesim-study>
