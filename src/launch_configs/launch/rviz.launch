<?xml version="1.0"?>
<!-- rviz on a running plant or rig (this machine or, with ROS_MASTER_URI, the rig computer):
     robot_description, robot_state_publisher, markers and rviz from trailer_description.
       roslaunch launch_configs rviz.launch description:=rig_1to10 -->
<launch>
  <arg name="description" default="car_trailer_full" doc="car_trailer_full | rig_1to10"/>
  <arg name="Y_ref" default="0.0" doc="reference lane drawn [m]"/>
  <arg name="rviz" default="true" doc="false: description and markers only"/>
  <arg name="software_gl" default="auto" doc="rviz OpenGL: auto (probe the display) | true (software) | false (the display's)"/>
  <include file="$(find trailer_description)/launch/visualize.launch">
    <arg name="vehicle" value="$(arg description)"/>
    <arg name="Y_ref" value="$(arg Y_ref)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="software_gl" value="$(arg software_gl)"/>
  </include>
</launch>
