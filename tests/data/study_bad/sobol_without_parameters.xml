<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/sobol_without_parameters.xml: a Sobol analysis of nothing -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <sobol base="8" seed="1"/>
</musclesim-study>
