<?xml version="1.0" encoding="UTF-8"?>
<!-- A small sensitivity study for the tests: the dorsiflexor twitch only (fast), the young-old
     attribution, one elasticity and a Sobol design of 8 base rows over two parameters. -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml"
         protocols="../../../models/thelen2003/protocols.xml"/>
  <subject sex="male"/>
  <outcome key="twitch.df.contraction_time"/>
  <outcome key="twitch.df.half_relaxation_time"/>
  <attribution baseline="young" other="old">
    <claim largest="vmax tau_deact" outcomes="twitch.df.contraction_time twitch.df.half_relaxation_time" source="Thelen (2003), Discussion"/>
  </attribution>
  <elasticity step="0.05" tolerance="0.01">
    <parameter name="tau_deact" stage="after"/>
  </elasticity>
  <sobol base="8" seed="3" resamples="50">
    <parameter name="vmax" stage="after" distribution="uniform" low="8" high="10"/>
    <parameter name="tau_deact" stage="after" distribution="uniform" low="0.05" high="0.06"/>
  </sobol>
</musclesim-study>
