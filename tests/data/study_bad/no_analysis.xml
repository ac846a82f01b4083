<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/no_analysis.xml: neither a cohort nor a sensitivity analysis -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
</musclesim-study>
