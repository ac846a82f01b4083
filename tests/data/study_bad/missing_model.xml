<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/missing_model.xml: no <model> element -->
<musclesim-study format="1">
  <cohort subjects="4" seed="1">
  </cohort>
</musclesim-study>
