<?xml version="1.0" encoding="UTF-8"?>
<!-- protocols_bad/antagonists_in_format_1.xml: `antagonists` in a format-1 file (derived from models/thelen2003/protocols.xml) -->
<musclesim-protocols format="1" muscles="muscles.xml">
  <integrator method="dopri5" rtol="1e-7" atol="1e-9" output_interval="0.001"/>
  <hold joint="knee_r" angle_deg="-20"/>
  <direction name="df" label="dorsiflexion" joint="ankle_r" sign="1" agonists="dorsiflexors" antagonists="soleus"/>
  <direction name="pf" label="plantarflexion" joint="ankle_r" sign="-1"/>
  <protocol name="twitch" kind="twitch" duration="0.6" torque="raw">
    <test direction="df" angle_deg="-10"/>
    <test direction="pf" angle_deg="5"/>
    <agonists><pulse start="0" width="0.005" amplitude="1" lag="0"/></agonists>
    <antagonists><constant value="0"/></antagonists>
  </protocol>
</musclesim-protocols>
