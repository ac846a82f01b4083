<?xml version="1.0" encoding="UTF-8"?>
<!-- Elbow dynamometer protocols for the arm26 subset a user imports (issue 15):
       musclesim import tests/data/opensim_models/arm26.osim (out DIR, muscles
       BICshort,BRA,TRIlat,TRImed: see the README, "Importing OpenSim models")
     then copies this file to DIR/protocols.xml and runs `musclesim reproduce` on the folder (model DIR).
     r_elbow_flex > 0 is flexion (OpenSim's arm26: range 0 to 130 deg). The shoulder is neither
     held nor tested. The agonists are named: the brachialis's moment arm changes sign over the
     range without its wrap surface, and the sign rule would make it an extensor. -->
<musclesim-protocols format="2" muscles="muscles.xml">
  <integrator method="dopri5" rtol="1e-7" atol="1e-9" output_interval="0.001"/>
  <direction name="flex" label="elbow flexion" joint="r_elbow_flex" joint_label="elbow" sign="1"
             agonists="BICshort BRA"/>
  <direction name="ext" label="elbow extension" joint="r_elbow_flex" joint_label="elbow" sign="-1"
             agonists="TRIlat TRImed"/>
  <protocol name="twitch" kind="twitch" duration="0.4">
    <test direction="flex" angle_deg="90"/>
    <test direction="ext" angle_deg="90"/>
    <agonists><pulse start="0" width="0.005" amplitude="1"/></agonists>
    <antagonists><constant value="0"/></antagonists>
  </protocol>
  <protocol name="rapid_isometric" kind="rapid_isometric" duration="1.0">
    <test direction="flex" angle_deg="90"/>
    <test direction="ext" angle_deg="90"/>
    <agonists><filtered_step start="0" tau="0.040" amplitude="1"/></agonists>
    <antagonists><constant value="0"/></antagonists>
  </protocol>
  <protocol name="torque_angle" kind="torque_angle" from_deg="0" to_deg="130" step_deg="2">
    <test direction="flex"/>
    <test direction="ext"/>
    <agonists><constant value="1"/></agonists>
    <antagonists><constant value="0"/></antagonists>
  </protocol>
  <protocol name="isokinetic" kind="isokinetic" from_deg="10" to_deg="120"
            speeds_deg_s="60 120 180" modes="shortening lengthening">
    <test direction="flex"/>
    <test direction="ext"/>
    <agonists><filtered_step start="0" tau="0.040" amplitude="1"/></agonists>
    <antagonists><constant value="0"/></antagonists>
    <power speed_deg_s="120" mode="shortening" from_deg="40" to_deg="90"/>
  </protocol>
</musclesim-protocols>
