<?xml version="1.0" encoding="UTF-8"?>
<!-- arm26.osim (OpenSim 4.6 model, CC BY 3.0: tests/data/opensim_models/README.md) written
     into musclesim's muscle file format 2 by tools/arm26_to_musclesim.py: a translation
     until `musclesim import` exists. Wrap frames: OpenSim's body-fixed xyz_body_rotation
     converted to URDF fixed-axis rpy (same rotation). Parameters from the
     Thelen2003Muscle properties; only the geometry is compared with OpenSim. -->
<!-- This copy leaves out the path wraps over the ellipsoids (TRIlonghh on TRIlong,
     BIClonghh on BIClong), which musclesim does not wrap over yet. -->
<musclesim-model format="2" name="arm26" urdf="arm26.urdf">
  <gravity xyz="0.0 -9.8066 0.0"/>
  <settings tendon_model="compliant"/>
  <defaults f_toe="0.33" k_toe="3"/>
  <wrap_cylinder name="TRIlongglen" link="base" xyz="-0.043905 -0.0039 0.1478" rpy="-1.337814581658942 -0.6350694509350397 2.701745145550126" quadrant="x" radius="0.003" length="0.03"/>
  <wrap_ellipsoid name="TRIlonghh" link="r_humerus" xyz="-0.0078 -0.0041 -0.0014" rpy="2.730996450466217 -0.781361522550767 -2.4668120107226286" quadrant="z" radii="0.035 0.02 0.02"/>
  <wrap_ellipsoid name="BIClonghh" link="r_humerus" xyz="0.0033 0.0073 0.0003" rpy="-2.3798859357444617 1.2526064875351852 0.2614241080079656" quadrant="-y" radii="0.025 0.02 0.02"/>
  <wrap_cylinder name="TRI" link="r_humerus" xyz="0.0028 -0.2919 -0.0069" rpy="-0.13944567174376282 0.01541718022886103 0.15434932210564858" quadrant="all" radius="0.016" length="0.05"/>
  <muscle name="TRIlong" f0="798.52" l0="0.134" tendon_slack="0.143" pennation_deg="11.999999986288" vmax="10.0" tau_act="0.01" tau_deact="0.04" eps0_tendon="0.033" eps0_muscle="0.6" gamma="0.5" k_pe="4.0" a_f="0.3" flen="1.8">
    <point link="base" xyz="-0.05365 -0.01373 0.14723"/>
    <point link="r_humerus" xyz="-0.02714 -0.11441 -0.00664"/>
    <point link="r_humerus" xyz="-0.03184 -0.22637 -0.01217"/>
    <point link="r_humerus" xyz="-0.01743 -0.26757 -0.01208"/>
    <point link="r_ulna_radius_hand" xyz="-0.0219 0.01046 -0.00078"/>
    <wrap surface="TRI"/>
    <wrap surface="TRIlongglen"/>
  </muscle>
  <muscle name="TRIlat" f0="624.3" l0="0.1138" tendon_slack="0.098" pennation_deg="8.999999846476552" vmax="10.0" tau_act="0.01" tau_deact="0.04" eps0_tendon="0.033" eps0_muscle="0.6" gamma="0.5" k_pe="4.0" a_f="0.3" flen="1.8">
    <point link="r_humerus" xyz="-0.00599 -0.12646 0.00428"/>
    <point link="r_humerus" xyz="-0.02344 -0.14528 0.00928"/>
    <point link="r_humerus" xyz="-0.03184 -0.22637 -0.01217"/>
    <point link="r_humerus" xyz="-0.01743 -0.26757 -0.01208"/>
    <point link="r_ulna_radius_hand" xyz="-0.0219 0.01046 -0.00078"/>
    <wrap surface="TRI"/>
  </muscle>
  <muscle name="TRImed" f0="624.3" l0="0.1138" tendon_slack="0.0908" pennation_deg="8.999999846476552" vmax="10.0" tau_act="0.01" tau_deact="0.04" eps0_tendon="0.033" eps0_muscle="0.6" gamma="0.5" k_pe="4.0" a_f="0.3" flen="1.8">
    <point link="r_humerus" xyz="-0.00838 -0.13695 -0.00906"/>
    <point link="r_humerus" xyz="-0.02601 -0.15139 -0.0108"/>
    <point link="r_humerus" xyz="-0.03184 -0.22637 -0.01217"/>
    <point link="r_humerus" xyz="-0.01743 -0.26757 -0.01208"/>
    <point link="r_ulna_radius_hand" xyz="-0.0219 0.01046 -0.00078"/>
    <wrap surface="TRI"/>
  </muscle>
  <muscle name="BIClong" f0="624.3" l0="0.1157" tendon_slack="0.2723" pennation_deg="0.0" vmax="10.0" tau_act="0.01" tau_deact="0.04" eps0_tendon="0.033" eps0_muscle="0.6" gamma="0.5" k_pe="4.0" a_f="0.3" flen="1.8">
    <point link="base" xyz="-0.039235 0.00347 0.14795"/>
    <point link="base" xyz="-0.028945 0.01391 0.15639"/>
    <point link="r_humerus" xyz="0.02131 0.01793 0.01028"/>
    <point link="r_humerus" xyz="0.02378 -0.00511 0.01201"/>
    <point link="r_humerus" xyz="0.01345 -0.02827 0.00136"/>
    <point link="r_humerus" xyz="0.01068 -0.07736 -0.00165"/>
    <point link="r_humerus" xyz="0.01703 -0.12125 0.00024"/>
    <point link="r_humerus" xyz="0.0228 -0.1754 -0.0063"/>
    <point link="r_ulna_radius_hand" xyz="0.00751 -0.04839 0.02179"/>
  </muscle>
  <muscle name="BICshort" f0="435.56" l0="0.1321" tendon_slack="0.1923" pennation_deg="0.0" vmax="10.0" tau_act="0.01" tau_deact="0.04" eps0_tendon="0.033" eps0_muscle="0.6" gamma="0.5" k_pe="4.0" a_f="0.3" flen="1.8">
    <point link="base" xyz="0.004675 -0.01231 0.13475"/>
    <point link="base" xyz="-0.007075 -0.04004 0.14507"/>
    <point link="r_humerus" xyz="0.01117 -0.07576 -0.01101"/>
    <point link="r_humerus" xyz="0.01703 -0.12125 -0.01079"/>
    <point link="r_humerus" xyz="0.0228 -0.1754 -0.0063"/>
    <point link="r_ulna_radius_hand" xyz="0.00751 -0.04839 0.02179"/>
  </muscle>
  <muscle name="BRA" f0="987.26" l0="0.0858" tendon_slack="0.0535" pennation_deg="0.0" vmax="10.0" tau_act="0.01" tau_deact="0.04" eps0_tendon="0.033" eps0_muscle="0.6" gamma="0.5" k_pe="4.0" a_f="0.3" flen="1.8">
    <point link="r_humerus" xyz="0.0068 -0.1739 -0.0036"/>
    <point link="r_ulna_radius_hand" xyz="-0.0032 -0.0239 0.0009"/>
    <wrap surface="TRI"/>
  </muscle>
</musclesim-model>
