<?xml version="1.0"?>
<package format="2">
  <name>launch_configs</name>
  <version>0.1.0</version>
  <description>One-command runs of the car-trailer and vehicle-stability-control setups (simulation,
    rig, rig emulator): launch files, vehicle and scenario parameter sets, a latched run-info
    publisher, the bag_report experiment-versus-theory tool, batch view and gain sweeps.</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>topic_tools</depend>

  <exec_depend>trailer_msgs</exec_depend>
  <exec_depend>trailer_dynamics</exec_depend>
  <exec_depend>trailer_control</exec_depend>
  <exec_depend>vsc_delay</exec_depend>
  <exec_depend>rig_driver</exec_depend>
  <exec_depend>trailer_description</exec_depend>
  <exec_depend>nodelet</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>roslaunch</test_depend>
  <test_depend>trailer_control</test_depend>
  <test_depend>trailer_msgs</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>python3-nose</test_depend>
  <test_depend>imagemagick</test_depend>
  <test_depend>mesa-utils</test_depend>
  <test_depend>python3-pil</test_depend>
  <test_depend>xvfb</test_depend>
  <exec_depend>delay_stability</exec_depend>
  <test_depend>delay_stability</test_depend>
  <test_depend>dynamic_reconfigure</test_depend>
  <test_depend>eigen</test_depend>
  <test_depend>nav_msgs</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>sim_core</test_depend>
  <test_depend>sim_ros</test_depend>
  <test_depend>sim_testing</test_depend>
  <test_depend>std_srvs</test_depend>
  <test_depend>trailer_control</test_depend>
  <test_depend>trailer_dynamics</test_depend>
  <test_depend>trailer_model</test_depend>
  <test_depend>trailer_msgs</test_depend>
</package>
