<?xml version="1.0" encoding="UTF-8"?>
<!-- An elbow twitch at 90 deg on the generic arm; the shoulder is neither held nor tested. -->
<musclesim-protocols format="2" muscles="muscles.xml">
  <integrator method="dopri5" rtol="1e-7" atol="1e-9" output_interval="0.001"/>
  <direction name="flex" label="flexion" joint="elbow" joint_label="elbow" sign="1"/>
  <protocol name="twitch" kind="twitch" duration="0.4">
    <test direction="flex" angle_deg="90"/>
    <agonists><pulse start="0" width="0.01" amplitude="1"/></agonists>
    <antagonists><constant value="0"/></antagonists>
  </protocol>
</musclesim-protocols>
