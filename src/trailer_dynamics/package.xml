<?xml version="1.0"?>
<package format="2">
  <name>trailer_dynamics</name>
  <version>0.1.0</version>
  <description>The plant-simulation node and nodelet of the car-trailer model of paper 000
    (trailer_model) on sim_ros' SimLoop; the plant's configuration, the car-trailer state outputs
    (topics, TF), the geometry read from the URDF, the vehicle files of Tables 1 and 2 and the
    Python kinematics.</description>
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
  <depend>trailer_model</depend>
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
