<?xml version="1.0"?>
<package format="2">
  <name>rig_driver</name>
  <version>0.1.0</version>
  <description>Driver for the 1:10 car-trailer treadmill rig of paper 000, section 4: UDP link to the
    rig's real-time controller (protocol codec shared with rig_rt), driver node (calibration, command limiting, arming,
    latching e-stop, watchdogs, diagnostics), and the ROS side of the emulated rig (rig_rt's
    simulated rig: services and fault settings forwarded to it).</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>std_msgs</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>rig_rt</depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>sim_core</depend>
  <depend>sim_ros</depend>
  <depend>std_srvs</depend>
  <depend>tf2_ros</depend>
  <depend>trailer_dynamics</depend>
  <depend>trailer_model</depend>
  <depend>trailer_msgs</depend>
  <exec_depend>rospy</exec_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>sim_testing</test_depend>
  <test_depend>trailer_control</test_depend>
</package>
