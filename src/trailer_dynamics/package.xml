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
  <build_export_depend>eigen</build_export_depend>
  <depend>dynamic_reconfigure</depend>
  <depend>geometry_msgs</depend>
  <depend>urdfdom</depend>
  <depend>nav_msgs</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>rosgraph_msgs</depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>sim_core</depend>
  <depend>sim_ros</depend>
  <depend>std_srvs</depend>
  <depend>tf2_ros</depend>
  <depend>trailer_msgs</depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-nose</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>sim_testing</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
