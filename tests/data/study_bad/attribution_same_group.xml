<?xml version="1.0" encoding="UTF-8"?>
<!-- study_bad/attribution_same_group.xml: an attribution of a group against itself -->
<musclesim-study format="1">
  <model muscles="../../../models/thelen2003/muscles.xml" protocols="../../../models/thelen2003/protocols.xml"/>
  <attribution baseline="young" other="young"/>
</musclesim-study>
