<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/elasticity_of_a_setting.xml: an elasticity to a modelling setting -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <elasticity>
    <parameter name="minimum_activation"/>
  </elasticity>
</musclesim-study>
