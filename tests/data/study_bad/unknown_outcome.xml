<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/unknown_outcome.xml: a misspelt outcome key -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <outcome key="twitch.df.contraction_tme"/>
  <cohort subjects="4" seed="1">
  </cohort>
</musclesim-study>
