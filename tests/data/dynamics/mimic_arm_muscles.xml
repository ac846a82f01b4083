<?xml version="1.0" encoding="UTF-8"?>
<!-- Two muscles over the mimic joints of mimic_arm.urdf (coupled-coordinate tests, issue 13 §3):
     `long` crosses the dependent `elbow` and `slide_b` and the independent `slide_a` and `wrist`;
     `short` crosses `shoulder` and the dependent `elbow`. Written for musclesim. -->
<musclesim-model format="1" name="mimic_arm" urdf="mimic_arm.urdf">
  <gravity xyz="0 0 -9.81"/>
  <defaults tau_act="0.015" tau_deact="0.050" vmax="10" eps0_muscle="0.6" flen="1.4"
            k_pe="5" gamma="0.45" a_f="0.25" eps0_tendon="0.04" f_toe="0.33" k_toe="3"/>
  <muscle name="long" f0="500" l0="0.2" tendon_slack_ratio="2" pennation_deg="5">
    <point link="upper" xyz="0.03 0.01 -0.2"/>
    <point link="lower" xyz="0.04 0 -0.1"/>
    <point link="hand" xyz="0.01 0.03 -0.04"/>
  </muscle>
  <muscle name="short" f0="300" l0="0.15" tendon_slack_ratio="2" pennation_deg="5">
    <point link="base" xyz="0.05 0 1.4"/>
    <point link="lower" xyz="-0.03 0.02 -0.15"/>
  </muscle>
</musclesim-model>
