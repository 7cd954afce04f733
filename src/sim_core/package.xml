<?xml version="1.0"?>
<package format="2">
  <name>sim_core</name>
  <version>0.1.0</version>
  <description>ROS-free core shared by the packages of the suite: validated parameter maps
    (ParamMap, Range, ParamError, checked*), the RK4 step and the time-true delay buffer (library
    sim_core, the standard library only), YAML parameter files (library sim_core_yaml,
    yaml-cpp), and the command-line layer of the tools (cli.h, on CLI11) and their JSON layer
    (json.h, on nlohmann-json), both header-only. No vehicle knowledge. Builds as this catkin
    package or as a plain CMake subproject (rig_rt's standalone build, without the YAML part).</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>pkg-config</build_depend>
  <depend>yaml-cpp</depend>
  <!-- header-only: cli.h and json.h include them -->
  <build_depend>libcli11-dev</build_depend>
  <build_export_depend>libcli11-dev</build_export_depend>
  <build_depend>nlohmann-json3-dev</build_depend>
  <build_export_depend>nlohmann-json3-dev</build_export_depend>
  <test_depend>rosunit</test_depend>
</package>
