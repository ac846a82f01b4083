<?xml version="1.0" encoding="UTF-8"?>
<!-- protocols_bad/conflicting_joint_label.xml: two directions of one joint give it different joint labels (derived from models/thelen2003/protocols.xml) -->
<musclesim-protocols format="2" muscles="muscles.xml">
  <integrator method="dopri5" rtol="1e-7" atol="1e-9" output_interval="0.001"/>
  <hold joint="knee_r" angle_deg="-20"/>
  <direction name="df" label="dorsiflexion" joint="ankle_r" joint_label="ankle" sign="1"/>
  <direction name="pf" label="plantarflexion" joint="ankle_r" joint_label="talocrural" sign="-1"/>
  <protocol name="twitch" kind="twitch" duration="0.6" torque="raw">
    <test direction="df" angle_deg="-10"/>
    <test direction="pf" angle_deg="5"/>
    <agonists><pulse start="0" width="0.005" amplitude="1" lag="0"/></agonists>
    <antagonists><constant value="0"/></antagonists>
  </protocol>
  <protocol name="isokinetic" kind="isokinetic" from_deg="15" to_deg="-45"
            speeds_deg_s="30 60 120 180 240" modes="shortening lengthening" torque="raw">
    <test direction="df"/>
    <test direction="pf"/>
    <agonists><filtered_step start="0" tau="0.040" amplitude="1"/></agonists>
    <antagonists><filtered_step start="0" tau="0.040" amplitude="0.05"/></antagonists>
    <power speed_deg_s="120" mode="shortening" from_deg="5" to_deg="-25"/>
  </protocol>
</musclesim-protocols>
