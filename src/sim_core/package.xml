<?xml version="1.0"?>
<package format="2">
  <name>sim_core</name>
  <version>0.1.0</version>
  <description>ROS-free core shared by the packages of the suite: validated parameter maps
    (ParamMap, Range, ParamError, checked*), the RK4 step and the time-true delay buffer (library
    sim_core, the standard library only), and YAML parameter files (library sim_core_yaml,
    yaml-cpp). No vehicle knowledge. Builds as this catkin package or as a plain CMake subproject
    (rig_rt's standalone build, without the YAML part).</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>pkg-config</build_depend>
  <depend>yaml-cpp</depend>
  <test_depend>rosunit</test_depend>
</package>
