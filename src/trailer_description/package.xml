<?xml version="1.0"?>
<package format="2">
  <name>trailer_description</name>
  <version>0.1.0</version>
  <description>URDF of the car-trailer of paper 000 (Table 1 full scale, Table 2 1:10 rig),
    generated from the vehicle parameter YAML of trailer_dynamics; rviz configuration, display
    launch file and a marker publisher (driven path, reference lane, hitch-angle text).</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>dynamic_reconfigure</depend>

  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>joint_state_publisher</exec_depend>
  <exec_depend>joint_state_publisher_gui</exec_depend>
  <exec_depend>mesa-utils</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>trailer_dynamics</exec_depend>
  <exec_depend>trailer_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>

  <test_depend>imagemagick</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-pil</test_depend>
  <test_depend>rosgraph</test_depend>
  <test_depend>liburdfdom-tools</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>sim_core</test_depend>
  <test_depend>std_srvs</test_depend>
  <test_depend>tf2_msgs</test_depend>
  <test_depend>trailer_dynamics</test_depend>
  <test_depend>trailer_model</test_depend>
  <test_depend>urdfdom</test_depend>
  <test_depend>xvfb</test_depend>
</package>
