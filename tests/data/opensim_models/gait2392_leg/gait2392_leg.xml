<?xml version="1.0" encoding="UTF-8"?>
<!-- gait2392's right leg (tests/data/opensim_models/gait2392_thelen2003muscle.osim, CC BY 3.0,
     credits in tests/data/opensim_models/README.md) with the pelvis welded at its default pose:
     a translation by tools/gait2392_leg.py until `musclesim import` exists. Massless links
     `<joint>_after_<axis>` carry the CustomJoints' successive axes (translations, then rotations). -->
<musclesim-model format="2" name="gait2392_leg" urdf="gait2392_leg.urdf">
  <gravity xyz="0.0 -9.80665 0.0"/>
  <coupling joint="knee_r_translation1" coordinate="knee_angle_r">
    <simm_spline x="-2.0944 -1.74533 -1.39626 -1.0472 -0.698132 -0.349066 -0.174533 0.197344 0.337395 0.490178 1.52146 2.0944" y="-0.0032 0.00179 0.00411 0.0041 0.00212 -0.001 -0.0031 -0.005227 -0.005435 -0.005574 -0.005435 -0.00525"/>
  </coupling>
  <coupling joint="knee_r_translation2" coordinate="knee_angle_r">
    <simm_spline x="-2.0944 -1.22173 -0.523599 -0.349066 -0.174533 0.159149 2.0944" y="-0.4226 -0.4082 -0.399 -0.3976 -0.3966 -0.395264 -0.396"/>
  </coupling>
</musclesim-model>
