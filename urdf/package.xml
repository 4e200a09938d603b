<?xml version="1.0"?>
<package format="2">
  <name>drake_tail</name>
  <version>0.1.0</version>
  <description>URDF models of the planar body + tail / reaction-wheel template (drake-tail).</description>
  <maintainer email="drake-tail@example.invalid">drake-tail developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
