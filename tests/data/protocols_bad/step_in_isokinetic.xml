<?xml version="1.0" encoding="UTF-8"?>
<!-- protocols_bad/step_in_isokinetic.xml: `step_deg` (a torque-angle attribute) on an isokinetic protocol, whose runs are ramps (derived from models/thelen2003/protocols.xml) -->
<musclesim-protocols format="2" muscles="muscles.xml">
  <integrator method="dopri5" rtol="1e-7" atol="1e-9" output_interval="0.001"/>
  <hold joint="knee_r" angle_deg="-20"/>
  <direction name="df" label="dorsiflexion" joint="ankle_r" sign="1"/>
  <direction name="pf" label="plantarflexion" joint="ankle_r" sign="-1"/>
  <protocol name="isokinetic" kind="isokinetic" from_deg="15" to_deg="-45" step_deg="1"
            speeds_deg_s="30 60 120 180 240" modes="shortening lengthening" torque="raw">
    <test direction="df"/>
    <test direction="pf"/>
    <agonists><filtered_step start="0" tau="0.040" amplitude="1"/></agonists>
    <antagonists><filtered_step start="0" tau="0.040" amplitude="0.05"/></antagonists>
  </protocol>
</musclesim-protocols>
