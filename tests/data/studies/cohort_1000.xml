<?xml version="1.0" encoding="UTF-8"?>
<!-- The issue's speed case: 1000 subjects of the shipped ankle model, every outcome of its five
     protocols (no <outcome>: all of them), age and sex groups, height and a strength factor. -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml"
         protocols="../../../models/thelen2003/protocols.xml"/>
  <cohort subjects="1000" seed="1">
    <group name="age">
      <category name="young" proportion="0.5"/>
      <category name="old" proportion="0.5"/>
    </group>
    <group name="sex">
      <category name="male" proportion="0.5"/>
      <category name="female" proportion="0.5"/>
    </group>
    <parameter name="height" distribution="normal" mean="1.70" sd="0.08" min="1.50" max="1.95"/>
    <parameter name="f0" stage="after" factor="true" distribution="lognormal" mu="0" sigma="0.15"/>
  </cohort>
</musclesim-study>
