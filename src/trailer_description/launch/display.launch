<?xml version="1.0"?>
<!-- The car-trailer model alone in rviz, its joints driven by sliders
     (joint_state_publisher_gui through scripts/joint_sliders.py, which works around Debian's
     Python 3.11 crash of it) or held at fixed angles (gui:=false, joint_state_publisher).
       roslaunch trailer_description display.launch vehicle:=rig_1to10 hitch_angle:=0.4
     vehicle: car_trailer_full (paper 000, Table 1) or rig_1to10 (Table 2). -->
<launch>
  <arg name="vehicle" default="car_trailer_full"/>
  <arg name="gui" default="true" doc="joint sliders (joint_state_publisher_gui)"/>
  <arg name="rviz" default="true"/>
  <arg name="software_gl" default="auto"
       doc="auto | true | false: OpenGL of rviz (probed | software | the display's), see include/rviz.launch"/>
  <arg name="rviz_config" default="$(find trailer_description)/rviz/$(arg vehicle).rviz"/>
  <arg name="hitch_angle" default="0.0" doc="initial hitch angle psi2 [rad]"/>
  <arg name="steer_angle" default="0.0" doc="initial steering angle delta [rad]"/>

  <!-- The model alone: wall-clock time (no plant owns /clock). -->
  <param name="/use_sim_time" type="bool" value="false"/>
  <param name="robot_description"
         textfile="$(find trailer_description)/urdf/$(arg vehicle).urdf"/>

  <!-- The plant normally broadcasts odom -> base_link; here the car stands at the origin. -->
  <node pkg="tf2_ros" type="static_transform_publisher" name="odom_to_base_link"
        args="0 0 0 0 0 0 odom base_link"/>

  <node if="$(arg gui)" pkg="trailer_description" type="joint_sliders.py"
        name="joint_state_publisher">
    <param name="zeros/hitch_joint" type="double" value="$(arg hitch_angle)"/>
    <param name="zeros/front_left_steer_joint" type="double" value="$(arg steer_angle)"/>
    <param name="zeros/front_right_steer_joint" type="double" value="$(arg steer_angle)"/>
  </node>
  <node unless="$(arg gui)" pkg="joint_state_publisher" type="joint_state_publisher"
        name="joint_state_publisher">
    <param name="zeros/hitch_joint" type="double" value="$(arg hitch_angle)"/>
    <param name="zeros/front_left_steer_joint" type="double" value="$(arg steer_angle)"/>
    <param name="zeros/front_right_steer_joint" type="double" value="$(arg steer_angle)"/>
  </node>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>

  <include if="$(arg rviz)" file="$(find trailer_description)/launch/include/rviz.launch">
    <arg name="config" value="$(arg rviz_config)"/>
    <arg name="software_gl" value="$(arg software_gl)"/>
  </include>
</launch>
