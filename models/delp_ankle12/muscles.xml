<?xml version="1.0" encoding="UTF-8"?>
<!--
  The 12 individual muscles of Delp et al. (1990) that cross the ankle, with OpenSim gait2392's
  parameters, on the lower leg of ../thelen2003/ankle.urdf (the same skeleton as the four-muscle
  model of Thelen (2003), "Adjustment of Muscle Mechanics Model Parameters to Simulate Dynamic
  Contractions in Older Adults", J Biomech Eng 125:70-77, DOI 10.1115/1.1531112). The muscle
  model (Thelen 2003 Appendix, Eqs. 1-7), settings, age groups and sexes are those of
  ../thelen2003/muscles.xml; only the muscles (and their default constants) differ.

  Units: SI (N, m, s) and radians; attributes whose names end in _deg are degrees.
  Sources (copies under /work/shared/reference/, extracted with OpenSim 4.6 from
  opensim-models Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim, sha256 3af1ca20...0f3c0f;
  see that folder's README.md):
    muscle parameters ........ delp1990_muscle_params.csv: max_isometric_force -> f0,
                               optimal_fiber_length -> l0, tendon_slack_length -> tendon_slack
                               (an absolute length in m), pennation_angle -> pennation_deg.
                               These are gait2392's values, which differ in places from the
                               1990 paper, and are not Thelen (2003) Table 2.
    Thelen2003Muscle constants delp1990_muscle_params.csv, columns gait2392_*: identical for all
                               12 muscles, so they are written once, in <defaults>.
    path points .............. delp1990_muscle_paths.csv (all 58 points, in path order, in the
                               frame of their body), including the toes_r points of ext_dig,
                               ext_hal, flex_dig, flex_hal (mtp_r is fixed at 0 in the URDF) and
                               the conditional points med_gas_r-P2 and lat_gas_r-P2 (gait2392's
                               coordinate knee_angle_r is the URDF joint knee_r, same sign:
                               negative = flexion).
    subject rules ............ as ../thelen2003/muscles.xml: Thelen (2003) Methods and Tables 1-2.
  Muscle names are gait2392's, with the _r suffix kept, so that they match the rows of
  delp1990_ankle_moment_arms.csv (the Delp moment-arm table that `musclesim inspect` compares against).
  The geometry is used unscaled for the 1.75 m young male, as in the four-muscle model (gait2392
  describes a subject of about 1.8 m; see the reference README).
-->
<musclesim-model format="1" name="delp_ankle12" urdf="../thelen2003/ankle.urdf"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="../../schemas/muscles.xsd">

  <!-- Subjects lay supine (Thelen 2003, Methods, "Experimental Data"): the femur horizontal with
       its anterior axis (+x of femur_r) up, so gravity points along -x of femur_r. -->
  <gravity xyz="-9.81 0 0"/>

  <!-- Modelling choices the paper leaves open: the same as ../thelen2003/muscles.xml. -->
  <settings minimum_activation="0"
            pennation_model="constant_thickness"
            tendon_model="compliant"
            fv_extrapolation_threshold="0.95"
            fv_activation_floor="0.001"
            minimum_fiber_length_ratio="0.01"
            maximum_pennation_deg="84.26082952273"
            passive_force_below_optimal="zero"/>

  <!-- gait2392's Thelen2003Muscle properties (the same for all 12 muscles), NOT the Appendix
       constants and Table 1 values of Thelen (2003):
         max_contraction_velocity 10 L0/s -> vmax          (Thelen 2003 young: 10)
         FmaxTendonStrain 0.033          -> eps0_tendon    (Thelen 2003: 0.04)
         FmaxMuscleStrain 0.6            -> eps0_muscle    (Thelen 2003 young: 0.6)
         KshapeActive 0.5                -> gamma          (Thelen 2003: 0.45)
         KshapePassive 4                 -> k_pe           (Thelen 2003: 5)
         Af 0.3                          -> a_f            (Thelen 2003: 0.25)
         Flen 1.8                        -> flen           (Thelen 2003 young: 1.4)
         activation_time_constant 0.01 s -> tau_act        (Thelen 2003: 0.015)
         deactivation_time_constant 0.04 s -> tau_deact    (Thelen 2003 young: 0.050)
       gait2392 has no properties for the toe region of the tendon curve; f_toe 0.33 and k_toe 3
       are the values of Thelen (2003) Eq. 5, which OpenSim's Thelen2003Muscle also fixes.
       NOTE: the age rules below (Thelen 2003 Table 1) set tau_deact, vmax, eps0_muscle and flen
       for every age group, so in every simulated subject those four come from Table 1, not from
       these defaults; gait2392's tau_act, eps0_tendon, gamma, k_pe and a_f stay in effect. -->
  <defaults tau_act="0.01" tau_deact="0.04" vmax="10" eps0_muscle="0.6" flen="1.8"
            k_pe="4" gamma="0.5" a_f="0.3" eps0_tendon="0.033" f_toe="0.33" k_toe="3"/>

  <!-- Thelen (2003) group "dorsiflexors" -->
  <!-- tib_ant_r: gait2392 pennation_angle 0.08726646 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="tib_ant_r" f0="905" l0="0.098" tendon_slack="0.223" pennation_deg="5">
    <point link="tibia_r" xyz="0.0179 -0.1624 0.0115"/>  <!-- tib_ant_r-P1 -->
    <point link="tibia_r" xyz="0.0329 -0.3951 -0.0177"/>  <!-- tib_ant_r-P2 -->
    <point link="calcn_r" xyz="0.1166 0.0178 -0.0305"/>  <!-- tib_ant_r-P3 -->
  </muscle>
  <!-- ext_dig_r: gait2392 pennation_angle 0.13962634 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="ext_dig_r" f0="512" l0="0.102" tendon_slack="0.345" pennation_deg="8">
    <point link="tibia_r" xyz="0.0032 -0.1381 0.0276"/>  <!-- ext_dig_r-P1 -->
    <point link="tibia_r" xyz="0.0289 -0.4007 0.0072"/>  <!-- ext_dig_r-P2 -->
    <point link="calcn_r" xyz="0.0922 0.0388 -0.0001"/>  <!-- ext_dig_r-P3 -->
    <point link="calcn_r" xyz="0.1616 0.0055 0.013"/>  <!-- ext_dig_r-P4 -->
    <point link="toes_r" xyz="0.0003 0.0047 0.0153"/>  <!-- ext_dig_r-P5 -->
    <point link="toes_r" xyz="0.0443 -0.0004 0.025"/>  <!-- ext_dig_r-P6 -->
  </muscle>
  <!-- ext_hal_r: gait2392 pennation_angle 0.10471976 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="ext_hal_r" f0="162" l0="0.111" tendon_slack="0.305" pennation_deg="6">
    <point link="tibia_r" xyz="0.0012 -0.1767 0.0228"/>  <!-- ext_hal_r-P1 -->
    <point link="tibia_r" xyz="0.0326 -0.3985 -0.0085"/>  <!-- ext_hal_r-P2 -->
    <point link="calcn_r" xyz="0.097 0.0389 -0.0211"/>  <!-- ext_hal_r-P3 -->
    <point link="calcn_r" xyz="0.1293 0.0309 -0.0257"/>  <!-- ext_hal_r-P4 -->
    <point link="calcn_r" xyz="0.1734 0.0139 -0.028"/>  <!-- ext_hal_r-P5 -->
    <point link="toes_r" xyz="0.0298 0.0041 -0.0245"/>  <!-- ext_hal_r-P6 -->
    <point link="toes_r" xyz="0.0563 0.0034 -0.0186"/>  <!-- ext_hal_r-P7 -->
  </muscle>
  <!-- per_tert_r: gait2392 pennation_angle 0.2268928 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="per_tert_r" f0="180" l0="0.079" tendon_slack="0.1" pennation_deg="13">
    <point link="tibia_r" xyz="0.001 -0.2804 0.0231"/>  <!-- per_tert_r-P1 -->
    <point link="tibia_r" xyz="0.0229 -0.4069 0.0159"/>  <!-- per_tert_r-P2 -->
    <point link="calcn_r" xyz="0.0857 0.0228 0.0299"/>  <!-- per_tert_r-P3 -->
  </muscle>

  <!-- Thelen (2003) group "soleus" -->
  <!-- soleus_r: gait2392 pennation_angle 0.43633231 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="soleus_r" f0="3549" l0="0.05" tendon_slack="0.25" pennation_deg="25">
    <point link="tibia_r" xyz="-0.0024 -0.1533 0.0071"/>  <!-- soleus_r-P1 -->
    <point link="calcn_r" xyz="0.0 0.031 -0.0053"/>  <!-- soleus_r-P2 -->
  </muscle>

  <!-- Thelen (2003) group "gastrocnemius" -->
  <!-- med_gas_r: gait2392 pennation_angle 0.29670597 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="med_gas_r" f0="1558" l0="0.06" tendon_slack="0.39" pennation_deg="17">
    <point link="femur_r" xyz="-0.019 -0.3929 -0.0235"/>  <!-- med_gas_r-P1 -->
    <!-- med_gas_r-P2 (conditional): part of the path while -0.785398 <= knee_angle_r <= 0.174533 rad (knee_r here) -->
    <point link="femur_r" xyz="-0.03 -0.4022 -0.0258" joint="knee_r" min="-0.785398" max="0.174533"/>
    <point link="calcn_r" xyz="0.0 0.031 -0.0053"/>  <!-- med_gas_r-P3 -->
  </muscle>
  <!-- lat_gas_r: gait2392 pennation_angle 0.13962634 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="lat_gas_r" f0="683" l0="0.064" tendon_slack="0.38" pennation_deg="8">
    <point link="femur_r" xyz="-0.022 -0.3946 0.0272"/>  <!-- lat_gas_r-P1 -->
    <!-- lat_gas_r-P2 (conditional): part of the path while -0.785398 <= knee_angle_r <= 0.174533 rad (knee_r here) -->
    <point link="femur_r" xyz="-0.03 -0.4018 0.0274" joint="knee_r" min="-0.785398" max="0.174533"/>
    <point link="calcn_r" xyz="0.0 0.031 -0.0053"/>  <!-- lat_gas_r-P3 -->
  </muscle>

  <!-- Thelen (2003) group "other_plantarflexors" -->
  <!-- tib_post_r: gait2392 pennation_angle 0.20943951 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="tib_post_r" f0="1588" l0="0.031" tendon_slack="0.31" pennation_deg="12">
    <point link="tibia_r" xyz="-0.0094 -0.1348 0.0019"/>  <!-- tib_post_r-P1 -->
    <point link="tibia_r" xyz="-0.0144 -0.4051 -0.0229"/>  <!-- tib_post_r-P2 -->
    <point link="calcn_r" xyz="0.0417 0.0334 -0.0286"/>  <!-- tib_post_r-P3 -->
    <point link="calcn_r" xyz="0.0772 0.0159 -0.0281"/>  <!-- tib_post_r-P4 -->
  </muscle>
  <!-- flex_dig_r: gait2392 pennation_angle 0.12217305 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="flex_dig_r" f0="310" l0="0.034" tendon_slack="0.4" pennation_deg="7">
    <point link="tibia_r" xyz="-0.0083 -0.2046 -0.0018"/>  <!-- flex_dig_r-P1 -->
    <point link="tibia_r" xyz="-0.0154 -0.4051 -0.0196"/>  <!-- flex_dig_r-P2 -->
    <point link="calcn_r" xyz="0.0436 0.0315 -0.028"/>  <!-- flex_dig_r-P3 -->
    <point link="calcn_r" xyz="0.0708 0.0176 -0.0263"/>  <!-- flex_dig_r-P4 -->
    <point link="calcn_r" xyz="0.1658 -0.0081 0.0116"/>  <!-- flex_dig_r-P5 -->
    <point link="toes_r" xyz="-0.0019 -0.0078 0.0147"/>  <!-- flex_dig_r-P6 -->
    <point link="toes_r" xyz="0.0285 -0.0071 0.0215"/>  <!-- flex_dig_r-P7 -->
    <point link="toes_r" xyz="0.0441 -0.006 0.0242"/>  <!-- flex_dig_r-P8 -->
  </muscle>
  <!-- flex_hal_r: gait2392 pennation_angle 0.17453293 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="flex_hal_r" f0="322" l0="0.043" tendon_slack="0.38" pennation_deg="10">
    <point link="tibia_r" xyz="-0.0079 -0.2334 0.0244"/>  <!-- flex_hal_r-P1 -->
    <point link="tibia_r" xyz="-0.0186 -0.4079 -0.0174"/>  <!-- flex_hal_r-P2 -->
    <point link="calcn_r" xyz="0.0374 0.0276 -0.0241"/>  <!-- flex_hal_r-P3 -->
    <point link="calcn_r" xyz="0.1038 0.0068 -0.0256"/>  <!-- flex_hal_r-P4 -->
    <point link="calcn_r" xyz="0.1726 -0.0053 -0.0269"/>  <!-- flex_hal_r-P5 -->
    <point link="toes_r" xyz="0.0155 -0.0064 -0.0265"/>  <!-- flex_hal_r-P6 -->
    <point link="toes_r" xyz="0.0562 -0.0102 -0.0181"/>  <!-- flex_hal_r-P7 -->
  </muscle>
  <!-- per_brev_r: gait2392 pennation_angle 0.08726646 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="per_brev_r" f0="435" l0="0.05" tendon_slack="0.161" pennation_deg="5">
    <point link="tibia_r" xyz="-0.007 -0.2646 0.0325"/>  <!-- per_brev_r-P1 -->
    <point link="tibia_r" xyz="-0.0198 -0.4184 0.0283"/>  <!-- per_brev_r-P2 -->
    <point link="tibia_r" xyz="-0.0144 -0.4295 0.0289"/>  <!-- per_brev_r-P3 -->
    <point link="calcn_r" xyz="0.0471 0.027 0.0233"/>  <!-- per_brev_r-P4 -->
    <point link="calcn_r" xyz="0.0677 0.0219 0.0343"/>  <!-- per_brev_r-P5 -->
  </muscle>
  <!-- per_long_r: gait2392 pennation_angle 0.17453293 rad (written in whole degrees, exact to 3e-7 deg) -->
  <muscle name="per_long_r" f0="943" l0="0.049" tendon_slack="0.345" pennation_deg="10">
    <point link="tibia_r" xyz="0.0005 -0.1568 0.0362"/>  <!-- per_long_r-P1 -->
    <point link="tibia_r" xyz="-0.0207 -0.4205 0.0286"/>  <!-- per_long_r-P2 -->
    <point link="tibia_r" xyz="-0.0162 -0.4319 0.0289"/>  <!-- per_long_r-P3 -->
    <point link="calcn_r" xyz="0.0438 0.023 0.0221"/>  <!-- per_long_r-P4 -->
    <point link="calcn_r" xyz="0.0681 0.0106 0.0284"/>  <!-- per_long_r-P5 -->
    <point link="calcn_r" xyz="0.0852 0.0069 0.0118"/>  <!-- per_long_r-P6 -->
    <point link="calcn_r" xyz="0.1203 0.0085 -0.0184"/>  <!-- per_long_r-P7 -->
  </muscle>

  <!-- Subject rules: exactly those of ../thelen2003/muscles.xml, so that the same four groups
       (young/old, male/female) can be simulated and compared with the four-muscle model.
       Thelen (2003) derived Table 1 for its lumped muscles; applying it to gait2392's muscles is
       a choice of this model, not something either source states. The reference subject is the
       geometry as written: 1.75 m, and gait2392's 75.16 kg body mass from which the segment
       masses come. Every length (path points, l0, tendon_slack) scales with
       k = height / reference_height; masses with k^mass_exponent unless a body mass is given;
       inertias with the mass ratio times k^2. Rules apply in order: age, then sex. -->
  <subjects reference_height="1.75" reference_mass="75.16" mass_exponent="3"
            default_age="young" default_sex="male">
    <!-- Thelen (2003) Table 1 (replaces gait2392's tau_deact 0.04 and flen 1.8 for the young) -->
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
    <!-- Thelen (2003) Table 2 caption and Methods: females 1.62 m and F0 x 0.75. -->
    <sex name="male" height="1.75"/>
    <sex name="female" height="1.62">
      <scale param="f0" factor="0.75"/>
    </sex>
  </subjects>

  <!-- Named sets of overrides, each `set` in the syntax of the `set` option of `musclesim run`.
       The four-muscle model's `best-fit` (a gastrocnemius slack fitted to the paper's Table 5) has
       no counterpart here: nothing in this model is fitted, so the default is the file as written. -->
  <variants default="as-written">
    <variant name="as-written" description="gait2392's parameters and paths as written, with the settings of the four-muscle model (constant fiber thickness); no overrides"/>
    <variant name="literal" description="a fixed pennation angle (the Appendix's L_T = L_MT - L_M cos(alpha) read literally), as the four-muscle model's `literal`">
      <set name="pennation_model" value="fixed_angle"/>
    </variant>
    <variant name="opensim" description="the choices of OpenSim 4.6's Thelen2003Muscle: minimum activation 0.01, constant thickness, force-velocity extrapolation above 0.95 F_len">
      <set name="minimum_activation" value="0.01"/>
    </variant>
  </variants>
</musclesim-model>
