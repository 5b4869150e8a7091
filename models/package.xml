<?xml version="1.0"?>
<package format="2">
  <name>drake_coop</name>
  <version>0.1.0</version>
  <description>Models of drake_coop: Abdallah's two-arm humanoid and object, Szewczyk's planar cell.</description>
  <maintainer email="drake-coop@example.org">drake_coop developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
