<?xml version="1.0"?>
<package format="2">
  <name>vsc_delay</name>
  <version>0.1.0</version>
  <description>Vehicle stability control with feedback delay (Lu, Stepan, Lu and Takacs, paper 003):
    bicycle model with linear and PAC2002 lateral tyre forces, delayed yaw-moment controller, closed
    forms and D-subdivision of the gain plane, decay-rate optimisation, delayed phase planes and
    the global-stability map; plant and controller nodes and the vsc_stability tool.</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <build_depend>libcli11-dev</build_depend>
  <build_depend>nlohmann-json3-dev</build_depend>
  <depend>delay_stability</depend>
  <depend>sim_core</depend>
  <depend>sim_ros</depend>
  <depend>trailer_msgs</depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>dynamic_reconfigure</depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>sim_testing</test_depend>
</package>
