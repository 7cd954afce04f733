<?xml version="1.0"?>
<package format="2">
  <name>trailer_control</name>
  <version>0.1.0</version>
  <description>Feedback controller of paper 000 (eq. 15) with a time-true feedback delay, measurement
    filter and sampling; the controller node; and the stability-analysis engine (rightmost
    characteristic roots with delay, stability charts, optimal gains, trailer_stability tool).</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <depend>trailer_dynamics</depend>
</package>
