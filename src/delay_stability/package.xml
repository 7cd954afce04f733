<?xml version="1.0"?>
<package format="2">
  <name>delay_stability</name>
  <version>0.1.0</version>
  <description>ROS-free stability analysis of linear systems with one delayed scalar feedback: the
    rank-one Chebyshev collocation + Newton engine for the rightmost characteristic roots, the
    exact sampled-data spectrum, D-subdivision boundaries of a loop affine in two gains, delay
    margins and margin maps, their CSV/JSON writers and the margin plot, one grid axis, the
    Nelder-Mead / max-Re minimiser with tie and triple-root refinement, the helpers the
    analysis tools use to run their plot scripts, the several-delay engine, YAML system files
    (GiNaC derives, muparser evaluates) and the dde_stability tool on them. No vehicle
    knowledge.</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <build_depend>libcli11-dev</build_depend>
  <build_export_depend>libcli11-dev</build_export_depend>
  <build_depend>nlohmann-json3-dev</build_depend>
  <build_export_depend>nlohmann-json3-dev</build_export_depend>
  <build_depend>libginac-dev</build_depend>
  <build_depend>libmuparser-dev</build_depend>
  <build_depend>pybind11-dev</build_depend>
  <depend>sim_core</depend>
  <depend>yaml-cpp</depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>python3-scipy</test_depend>
</package>
