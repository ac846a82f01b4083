<?xml version="1.0" encoding="UTF-8"?>
<!-- Variance-based sensitivity of the young male's twitch and power outcomes (models/thelen2003)
     to the five Table 1 parameters, each uniform between its young and old value of Table 1
     (F0 as a factor between 0.7 and 1, Table 1's 30 % loss), after the subject rules. A
     Saltelli design of N = 64 base rows (448 model runs); N = 1024 is the issue's size. -->
<musclesim-study format="1"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="../../schemas/study.xsd">
  <model muscles="../../models/thelen2003/muscles.xml"
         protocols="../../models/thelen2003/protocols.xml"/>
  <subject age="young" sex="male"/>
  <outcome key="twitch.df.contraction_time"/>
  <outcome key="twitch.df.half_relaxation_time"/>
  <outcome key="isokinetic.pf.power"/>
  <sobol base="64" seed="17" resamples="500">
    <parameter name="vmax" stage="after" distribution="uniform" low="8" high="10"/>
    <parameter name="tau_deact" stage="after" distribution="uniform" low="0.05" high="0.06"/>
    <parameter name="eps0_muscle" stage="after" distribution="uniform" low="0.5" high="0.6"/>
    <parameter name="flen" stage="after" distribution="uniform" low="1.4" high="1.8"/>
    <parameter name="f0" stage="after" factor="true" distribution="uniform" low="0.7" high="1.0"/>
  </sobol>
</musclesim-study>
