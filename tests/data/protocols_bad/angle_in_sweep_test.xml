<?xml version="1.0" encoding="UTF-8"?>
<!-- protocols_bad/angle_in_sweep_test.xml: a torque-angle test with `angle_deg`, which the sweep over its range would ignore (derived from models/thelen2003/protocols.xml) -->
<musclesim-protocols format="2" muscles="muscles.xml">
  <integrator method="dopri5" rtol="1e-7" atol="1e-9" output_interval="0.001"/>
  <hold joint="knee_r" angle_deg="-20"/>
  <direction name="df" label="dorsiflexion" joint="ankle_r" sign="1"/>
  <direction name="pf" label="plantarflexion" joint="ankle_r" sign="-1"/>
  <protocol name="isometric_torque_angle" kind="torque_angle" from_deg="15" to_deg="-45" step_deg="1">
    <test direction="df" angle_deg="-10"/>
    <test direction="pf"/>
    <agonists><constant value="1"/></agonists>
    <antagonists><constant value="0.05"/></antagonists>
  </protocol>
</musclesim-protocols>
