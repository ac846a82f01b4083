<?xml version="1.0" encoding="UTF-8"?>
<!-- Three straight muscles on arm.urdf, no <subjects>: one subject of unknown height (issue 15).
     Written for musclesim; the parameters are plausible, not any muscle's. -->
<musclesim-model format="1" name="generic_arm" urdf="arm.urdf">
  <gravity xyz="0 -9.81 0"/>
  <defaults tau_act="0.015" tau_deact="0.050" vmax="10" eps0_muscle="0.6" flen="1.4"
            k_pe="5" gamma="0.45" a_f="0.25" eps0_tendon="0.04" f_toe="0.33" k_toe="3"
            pennation_deg="5"/>
  <muscle name="flexor" f0="600" l0="0.14" tendon_slack="0.07">
    <point link="upper" xyz="0.02 -0.1 0"/>
    <point link="lower" xyz="0.02 -0.05 0"/>
  </muscle>
  <muscle name="extensor" f0="700" l0="0.09" tendon_slack="0.05">
    <point link="upper" xyz="-0.02 -0.15 0"/>
    <point link="lower" xyz="-0.02 0.02 0"/>
  </muscle>
  <muscle name="deltoid" f0="800" l0="0.1" tendon_slack="0.05">
    <point link="base" xyz="0.05 0.05 0"/>
    <point link="upper" xyz="0.02 -0.1 0"/>
  </muscle>
</musclesim-model>
