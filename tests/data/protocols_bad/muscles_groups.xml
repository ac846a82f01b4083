<?xml version="1.0" encoding="UTF-8"?>
<!--
  The four lumped muscles of Thelen (2003), "Adjustment of Muscle Mechanics Model Parameters to
  Simulate Dynamic Contractions in Older Adults", J Biomech Eng 125:70-77 (DOI 10.1115/1.1531112),
  on the Delp et al. (1990) lower leg of ankle.urdf.

  Units: SI (N, m, s) and radians; attributes whose names end in _deg are degrees.
  Sources:
    muscle parameters ........ Table 2 (young male); age adjustments Table 1; Appendix constants
    path points .............. Delp (1990) / gait2392 paths (tests/data/delp1990/delp1990_muscle_paths.csv):
                               dorsiflexors = tib_ant_r, soleus = soleus_r,
                               gastrocnemius = med_gas_r, other plantarflexors = tib_post_r
                               (the paths Table 2's slack lengths fit; see tests/data/modelling_choices.md)
    subject rules ............ Methods ("Effects of Age", "Ankle Simulations") and Tables 1-2
-->
<musclesim-model format="2" name="thelen2003" urdf="ankle.urdf"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="../../../schemas/muscles.xsd">

  <!-- Subjects lay supine (Methods, "Experimental Data"): the femur horizontal with its anterior
       axis (+x of femur_r) up, so gravity points along -x of femur_r. -->
  <gravity xyz="-9.81 0 0"/>

  <!-- Modelling choices the paper leaves open (see the README, "Modelling choices"). -->
  <settings minimum_activation="0"
            pennation_model="constant_thickness"
            tendon_model="compliant"
            fv_extrapolation_threshold="0.95"
            fv_activation_floor="0.001"
            minimum_fiber_length_ratio="0.01"
            maximum_pennation_deg="84.26082952273"
            passive_force_below_optimal="zero"/>

  <!-- Appendix constants and the young values of Table 1: defaults of every muscle. -->
  <defaults tau_act="0.015" tau_deact="0.050" vmax="10" eps0_muscle="0.6" flen="1.4"
            k_pe="5" gamma="0.45" a_f="0.25" eps0_tendon="0.04" f_toe="0.33" k_toe="3"/>

  <!-- Table 2: young male (1.75 m). -->
  <muscle name="dorsiflexors" f0="1400" l0="0.090" tendon_slack_ratio="2.4" pennation_deg="7">
    <point link="tibia_r" xyz="0.0179 -0.1624 0.0115"/>   <!-- tib_ant_r-P1 -->
    <point link="tibia_r" xyz="0.0329 -0.3951 -0.0177"/>  <!-- tib_ant_r-P2 -->
    <point link="calcn_r" xyz="0.1166 0.0178 -0.0305"/>   <!-- tib_ant_r-P3 -->
  </muscle>
  <muscle name="soleus" f0="3150" l0="0.030" tendon_slack_ratio="8.8" pennation_deg="25">
    <point link="tibia_r" xyz="-0.0024 -0.1533 0.0071"/>  <!-- soleus_r-P1 -->
    <point link="calcn_r" xyz="0.0 0.031 -0.0053"/>       <!-- soleus_r-P2 -->
  </muscle>
  <muscle name="gastrocnemius" f0="1750" l0="0.050" tendon_slack_ratio="8.3" pennation_deg="14">
    <point link="femur_r" xyz="-0.019 -0.3929 -0.0235"/>  <!-- med_gas_r-P1 -->
    <!-- med_gas_r-P2: part of the path while -0.785398 <= knee_r <= 0.174533 rad -->
    <point link="femur_r" xyz="-0.03 -0.4022 -0.0258" joint="knee_r" min="-0.785398" max="0.174533"/>
    <point link="calcn_r" xyz="0.0 0.031 -0.0053"/>       <!-- med_gas_r-P3 -->
  </muscle>
  <muscle name="other_plantarflexors" f0="3150" l0="0.031" tendon_slack_ratio="10.0" pennation_deg="12">
    <point link="tibia_r" xyz="-0.0094 -0.1348 0.0019"/>  <!-- tib_post_r-P1 -->
    <point link="tibia_r" xyz="-0.0144 -0.4051 -0.0229"/> <!-- tib_post_r-P2 -->
    <point link="calcn_r" xyz="0.0417 0.0334 -0.0286"/>   <!-- tib_post_r-P3 -->
    <point link="calcn_r" xyz="0.0772 0.0159 -0.0281"/>   <!-- tib_post_r-P4 -->
  </muscle>

  <!-- Subject rules. The reference subject is the geometry as written: 1.75 m, and gait2392's
       75.16 kg body mass from which the segment masses come. Every length scales with
       k = height / reference_height; masses with k^mass_exponent unless a body mass is given;
       inertias with the mass ratio times k^2. Rules apply in order: age, then sex. -->
  <subjects reference_height="1.75" reference_mass="75.16" mass_exponent="3"
            default_age="young" default_sex="male">
    <!-- Table 1 -->
    <age name="young" description="healthy young adult (about 30 years)">
      <set param="tau_deact" value="0.050"/>
      <set param="vmax" value="10"/>
      <set param="eps0_muscle" value="0.6"/>
      <set param="flen" value="1.4"/>
    </age>
    <age name="old" description="healthy old adult (about 70 years)">
      <set param="tau_deact" value="0.060"/>
      <set param="vmax" value="8"/>
      <set param="eps0_muscle" value="0.5"/>
      <set param="flen" value="1.8"/>
      <scale param="f0" factor="0.70"/>
    </age>
    <!-- Table 2 caption and Methods: females 1.62 m and F0 x 0.75. -->
    <sex name="male" height="1.75"/>
    <sex name="female" height="1.62">
      <scale param="f0" factor="0.75"/>
    </sex>
  </subjects>

  <!-- Named sets of overrides, each `set` in the syntax of the `set` option of `musclesim run`.
       See tests/data/modelling_choices.md ("Per-cell values"). -->
  <variants default="best-fit">
    <variant name="literal" description="Table 2 as printed with a fixed pennation angle (the Appendix's L_T = L_MT - L_M cos(alpha) read literally)">
      <set name="pennation_model" value="fixed_angle"/>
    </variant>
    <variant name="best-fit" description="constant fiber thickness and a gastrocnemius slack length 3 % shorter (8.3 x 0.97 = 8.051 L0): an interpretation fitted to one muscle, see the README">
      <set name="gastrocnemius.tendon_slack_ratio" value="8.051"/>
    </variant>
    <variant name="opensim" description="the choices of OpenSim 4.6's Thelen2003Muscle: minimum activation 0.01, constant thickness, force-velocity extrapolation above 0.95 F_len">
      <set name="minimum_activation" value="0.01"/>
    </variant>
  </variants>
  <!-- Named sets of muscles for the directions of the protocol corpus (format 2). -->
  <group name="plantarflexors" muscles="soleus gastrocnemius other_plantarflexors"/>
</musclesim-model>
