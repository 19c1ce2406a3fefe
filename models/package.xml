<?xml version="1.0"?>
<package format="2">
  <name>drake_landing_models</name>
  <version>0.1.0</version>
  <description>Models for drake_landing: the checkerboard cue, the landing platform, the UAV.</description>
  <maintainer email="drake-landing@users.noreply.github.com">drake_landing developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
