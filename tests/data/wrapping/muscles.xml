<?xml version="1.0" encoding="UTF-8"?>
<!-- Synthetic format-2 muscles for the wrapping tests (tests/it/wrapping.rs): a cylinder behind
     the elbow, a sphere in front of it, a tilted cylinder with a quadrant, a moving point, and
     a wrap across the prismatic slide. The parameters are plausible, not any muscle's. -->
<musclesim-model format="2" name="wrap_arm" urdf="arm.urdf">
  <defaults tau_act="0.015" tau_deact="0.050" vmax="10" eps0_muscle="0.6" flen="1.4"
            k_pe="5" gamma="0.45" a_f="0.25" eps0_tendon="0.04" f_toe="0.33" k_toe="3" pennation_deg="5"/>

  <wrap_cylinder name="elbow_cyl" link="upper" xyz="0 0 -0.3" rpy="1.5707963267948966 0 0"
                 radius="0.02" length="0.1"/>
  <wrap_sphere name="elbow_ball" link="lower" xyz="0.004 0.003 0.002" radius="0.018"/>
  <wrap_cylinder name="tilted" link="lower" xyz="0.0 0.002 -0.05" rpy="1.4 0.2 0.3"
                 radius="0.015" length="0.06" quadrant="-x"/>
  <wrap_sphere name="wrist_ball" link="lower" xyz="0.015 0.005 -0.25" radius="0.016" quadrant="x"/>

  <muscle name="extensor" f0="800" l0="0.12" tendon_slack_ratio="1.5">
    <point link="upper" xyz="-0.025 0.001 -0.1"/>
    <point link="lower" xyz="-0.03 0.0 0.025"/>
    <wrap surface="elbow_cyl"/>
  </muscle>
  <muscle name="flexor" f0="700" l0="0.1" tendon_slack_ratio="1.6">
    <point link="upper" xyz="0.03 -0.002 -0.12"/>
    <point link="lower" xyz="0.025 0.004 -0.06"/>
    <wrap surface="elbow_ball"/>
  </muscle>
  <muscle name="moving" f0="600" l0="0.1" tendon_slack_ratio="1.4">
    <point link="upper" xyz="0.01 0.01 -0.08"/>
    <moving_point link="lower">
      <x coordinate="elbow"><simm_spline x="-2.5 -1 0 1 2.5" y="0.02 0.025 0.03 0.028 0.02"/></x>
      <y><constant value="0.004"/></y>
      <z coordinate="elbow"><linear slope="0.005" intercept="-0.02"/></z>
    </moving_point>
    <point link="lower" xyz="0.012 0.0 -0.12"/>
    <wrap surface="tilted" range="2 3"/>
  </muscle>
  <muscle name="slider" f0="300" l0="0.08" tendon_slack_ratio="1.5">
    <point link="lower" xyz="0.02 0.0 -0.15"/>
    <point link="hand" xyz="0.03 0.01 -0.04"/>
    <wrap surface="wrist_ball"/>
  </muscle>
</musclesim-model>
