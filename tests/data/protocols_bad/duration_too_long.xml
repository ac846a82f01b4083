<?xml version="1.0" encoding="UTF-8"?>
<!-- protocols_bad/duration_too_long.xml: a twitch of 1e9 s at the default 1 ms output interval: 1e12 rows (derived from models/thelen2003/protocols.xml) -->
<musclesim-protocols format="1" muscles="muscles.xml">
  <hold joint="knee_r" angle_deg="-20"/>
  <direction name="df" label="dorsiflexion" joint="ankle_r" sign="1"/>
  <direction name="pf" label="plantarflexion" joint="ankle_r" sign="-1"/>
  <protocol name="twitch" kind="twitch" duration="1e9" torque="raw">
    <test direction="df" angle_deg="-10"/>
    <test direction="pf" angle_deg="5"/>
    <agonists><pulse start="0" width="0.005" amplitude="1" lag="0"/></agonists>
    <antagonists><constant value="0"/></antagonists>
  </protocol>
</musclesim-protocols>
