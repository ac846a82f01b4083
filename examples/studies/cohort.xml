<?xml version="1.0" encoding="UTF-8"?>
<!-- A small virtual cohort of the shipped ankle model (models/thelen2003): age group and sex in
     equal proportions, body height normal and truncated, strength (F0) a log-normal factor on
     the subject's value, Vmax uncertain around each subject's value; the twitch and
     rapid-isometric outcomes and the power of both directions. -->
<musclesim-study format="1"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="../../schemas/study.xsd">
  <model muscles="../../models/thelen2003/muscles.xml"
         protocols="../../models/thelen2003/protocols.xml"/>
  <outcome key="twitch.df.contraction_time"/>
  <outcome key="twitch.df.half_relaxation_time"/>
  <outcome key="twitch.pf.contraction_time"/>
  <outcome key="rapid_isometric.pf.t50"/>
  <outcome key="isokinetic.pf.power"/>
  <outcome key="isokinetic.df.power"/>
  <cohort subjects="40" seed="2003">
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
    <parameter name="vmax" stage="after" factor="true" distribution="uniform" low="0.9" high="1.1"/>
    <correlation between="height f0" value="0.3"/>
  </cohort>
</musclesim-study>
