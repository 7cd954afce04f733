<?xml version="1.0"?>
<package format="2">
  <name>trailer_dynamics</name>
  <version>0.1.0</version>
  <description>Nonlinear single-track car-trailer model of Mihalyi and Takacs (paper 000, eqs. 1-14),
    forward and reverse; its linearisation; an RK4 simulator; and the plant-simulation node.</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_depend>pkg-config</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <depend>yaml-cpp</depend>
  <test_depend>rosunit</test_depend>
</package>
