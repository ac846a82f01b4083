<?xml version="1.0" encoding="UTF-8"?>
<!-- The paper's sensitivity statement on the shipped ankle model (models/thelen2003): each
     Table 1 change (the `old` age rules of the muscle file) applied alone to the young male
     and removed alone from the old male, as shares of the twitch, T50 and power differences;
     and the local elasticities of the same outcomes to the five Table 1 parameters of the
     young male, each a factor on the subject's value. -->
<musclesim-study format="1"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="../../schemas/study.xsd">
  <model muscles="../../models/thelen2003/muscles.xml"
         protocols="../../models/thelen2003/protocols.xml"/>
  <subject sex="male"/>
  <outcome key="twitch.df.contraction_time"/>
  <outcome key="twitch.df.half_relaxation_time"/>
  <outcome key="twitch.pf.contraction_time"/>
  <outcome key="twitch.pf.half_relaxation_time"/>
  <outcome key="rapid_isometric.df.t50"/>
  <outcome key="rapid_isometric.pf.t50"/>
  <outcome key="rapid_isometric.df.peak_torque"/>
  <outcome key="rapid_isometric.pf.peak_torque"/>
  <outcome key="isokinetic.df.power"/>
  <outcome key="isokinetic.pf.power"/>
  <attribution baseline="young" other="old">
    <claim largest="vmax tau_deact"
           outcomes="twitch.df.contraction_time twitch.df.half_relaxation_time twitch.pf.contraction_time twitch.pf.half_relaxation_time"
           source="Thelen (2003), Discussion: the prolonged contractions predicted by the model were primarily a result of the assumed decrease in maximum contraction velocity and increase in the deactivation time constant."/>
  </attribution>
  <elasticity step="0.05" tolerance="0.01">
    <parameter name="vmax" stage="after"/>
    <parameter name="tau_deact" stage="after"/>
    <parameter name="eps0_muscle" stage="after"/>
    <parameter name="flen" stage="after"/>
    <parameter name="f0" stage="after"/>
  </elasticity>
</musclesim-study>
