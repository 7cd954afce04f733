<?xml version="1.0"?>
<package format="2">
  <name>trailer_control</name>
  <version>0.1.0</version>
  <description>Feedback controller of paper 000 (eq. 15) with a time-true feedback delay, measurement
    filter and sampling; the controller node; the car-trailer stability analysis on
    delay_stability's engine (stability charts, optimal gains, D-boundaries, delay margins,
    trailer_stability tool); closed-loop batch runs without ROS (trailer_batch).</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <build_depend>libcli11-dev</build_depend>
  <build_depend>nlohmann-json3-dev</build_depend>
  <build_export_depend>nlohmann-json3-dev</build_export_depend>
  <depend>delay_stability</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>nav_msgs</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>roscpp</depend>
  <depend>sim_core</depend>
  <depend>sim_ros</depend>
  <depend>trailer_dynamics</depend>
  <depend>trailer_model</depend>
  <depend>trailer_msgs</depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <test_depend>python3-nose</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>sim_testing</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
