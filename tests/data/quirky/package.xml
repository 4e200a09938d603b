<?xml version="1.0"?>
<package format="2">
  <name>quirky_bot</name>
  <version>0.0.1</version>
  <description>A deliberately quirky robot model for drake-tail's import tests.</description>
  <maintainer email="drake-tail@example.invalid">drake-tail developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
