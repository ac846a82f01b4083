<?xml version="1.0" encoding="UTF-8"?>
<!-- muscles_bad/unimplemented_torus.xml: a wrap over a torus, not implemented yet (derived from models/thelen2003/muscles.xml) -->
<musclesim-model format="2" name="thelen2003" urdf="ankle.urdf">
  <gravity xyz="-9.81 0 0"/>
  <settings pennation_model="constant_thickness" tendon_model="compliant"/>
  <defaults tau_act="0.015" tau_deact="0.050" vmax="10" eps0_muscle="0.6" flen="1.4"
            k_pe="5" gamma="0.45" a_f="0.25" eps0_tendon="0.04" f_toe="0.33" k_toe="3"/>
  <wrap_cylinder name="ankle_cyl" link="tibia_r" xyz="0 -0.43 0" rpy="0 0 0" radius="0.02" length="0.1"/>
  <wrap_torus name="ell" link="tibia_r" xyz="0 -0.43 0" inner_radius="0.01" outer_radius="0.04"/>
  <muscle name="dorsiflexors" f0="1400" l0="0.090" tendon_slack_ratio="2.4" pennation_deg="7">
    <point link="tibia_r" xyz="0.0179 -0.1624 0.0115"/>
    <point link="tibia_r" xyz="0.0329 -0.3951 -0.0177"/>
    <point link="calcn_r" xyz="0.1166 0.0178 -0.0305"/>
    <wrap surface="ell"/>
  </muscle>
  <muscle name="soleus" f0="3150" l0="0.030" tendon_slack_ratio="8.8" pennation_deg="25">
    <point link="tibia_r" xyz="-0.0024 -0.1533 0.0071"/>
    <moving_point link="tibia_r">
      <x coordinate="knee_r"><simm_spline x="-2 -1 0" y="-0.003 -0.002 -0.001"/></x>
      <y><constant value="-0.3"/></y>
      <z><constant value="0.005"/></z>
    </moving_point>
    <point link="calcn_r" xyz="0.0 0.031 -0.0053"/>
  </muscle>
</musclesim-model>
