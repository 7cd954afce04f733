<?xml version="1.0"?>
<package format="2">
  <name>sim_ros</name>
  <version>0.1.0</version>
  <description>ROS helpers shared by the simulation and driver nodes of the suite: a node's private
    namespace read into a sim_core::ParamMap, and SimLoop (fixed-step loop that owns /clock, paces,
    pauses and runs in lockstep with a controller). No vehicle knowledge.</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>rosgraph_msgs</depend>
  <depend>sim_core</depend>
</package>
