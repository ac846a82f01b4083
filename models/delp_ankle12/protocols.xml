<?xml version="1.0" encoding="UTF-8"?>
<!--
  The ankle dynamometer experiments of Thelen (2003), Methods, "Ankle Simulations", run on the
  12-muscle model of muscles.xml (gait2392's individual Delp 1990 ankle muscles). The protocols
  are those of ../thelen2003/protocols.xml unchanged (same angles, excitations, measures; see
  tests/data/modelling_choices.md, "Measures used for every figure"), so that the outcomes of
  the two models can be compared cell by cell.
  Angles are signed coordinate values in degrees (ankle_r > 0 = dorsiflexion, knee_r < 0 =
  flexion); times in s; speeds in deg/s.
-->
<musclesim-protocols format="2" muscles="muscles.xml"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="../../schemas/protocols.xsd">

  <!-- Error control on normalised states (activation, fiber length / L0, radians). -->
  <integrator method="dopri5" rtol="1e-8" atol="1e-10" output_interval="0.001"/>

  <!-- "In all simulations, the knee was kept at 20 degrees of flexion." -->
  <hold joint="knee_r" angle_deg="-20"/>

  <!-- Tested directions (format 2: `joint_label` is the joint's name in reports). Agonists are the muscles whose moment arm about the joint has the
       direction's sign at the test angle; the others are antagonists. -->
  <direction name="df" label="dorsiflexion" joint="ankle_r" joint_label="ankle" sign="1"/>
  <direction name="pf" label="plantarflexion" joint="ankle_r" joint_label="ankle" sign="-1"/>

  <!-- Table 3, Fig. 3: 5 ms unit pulse; contraction time = onset to peak torque,
       half-relaxation = peak to the first fall to half the peak. -->
  <protocol name="twitch" kind="twitch" duration="0.6" torque="raw">
    <test direction="df" angle_deg="-10"/>
    <test direction="pf" angle_deg="5"/>
    <agonists><pulse start="0" width="0.005" amplitude="1" lag="0"/></agonists>
    <antagonists><constant value="0"/></antagonists>
  </protocol>

  <!-- Table 4, Fig. 2: unit step through a 40 ms first-order low-pass filter, antagonists at 5 %;
       peak torque, and T50 = onset to 50 % of the peak. -->
  <protocol name="rapid_isometric" kind="rapid_isometric" duration="1.0" torque="raw" t50_fraction="0.5">
    <test direction="df" angle_deg="-10"/>
    <test direction="pf" angle_deg="5"/>
    <agonists><filtered_step start="0" tau="0.040" amplitude="1"/></agonists>
    <antagonists><filtered_step start="0" tau="0.040" amplitude="0.05"/></antagonists>
  </protocol>

  <!-- Fig. 4: peak isometric torque at each angle, by a steady-state solve (activation equal to
       the steady excitation, fibers in static equilibrium). -->
  <protocol name="isometric_torque_angle" kind="torque_angle" from_deg="15" to_deg="-45" step_deg="1">
    <test direction="df"/>
    <test direction="pf"/>
    <agonists><constant value="1"/></agonists>
    <antagonists><constant value="0.05"/></antagonists>
  </protocol>

  <!-- Figs. 4-5, Results text, Table 5: constant-velocity exertions across 15 DF .. 45 PF, excitation
       onset at the start. A shortening exertion starts where the agonists are longest. -->
  <protocol name="isokinetic" kind="isokinetic" from_deg="15" to_deg="-45"
            speeds_deg_s="30 60 120 180 240" modes="shortening lengthening" torque="raw">
    <test direction="df"/>
    <test direction="pf"/>
    <!-- Peak torques and mean power are well conditioned: see ../thelen2003/protocols.xml. -->
    <integrator rtol="1e-7" atol="1e-9"/>
    <agonists><filtered_step start="0" tau="0.040" amplitude="1"/></agonists>
    <antagonists><filtered_step start="0" tau="0.040" amplitude="0.05"/></antagonists>
    <!-- Table 5: mean power between 5 deg DF and 25 deg PF of the 120 deg/s shortening runs. -->
    <power speed_deg_s="120" mode="shortening" from_deg="5" to_deg="-25"/>
  </protocol>

  <!-- Beyond the paper: net passive torque with no excitation (Table 1's eps0M change). -->
  <protocol name="passive_torque_angle" kind="torque_angle" from_deg="15" to_deg="-45" step_deg="1">
    <test direction="df"/>
    <agonists><constant value="0"/></agonists>
    <antagonists><constant value="0"/></antagonists>
  </protocol>
</musclesim-protocols>
