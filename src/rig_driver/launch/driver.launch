<?xml version="1.0"?>
<!-- The rig driver (rig_driver/rig_driver): UDP link to the rig's real-time controller.
     Publishes state, joint_states, odom, tf, rig_raw like the simulation plant; subscribes
     steering_cmd. Disarmed at start: call  rosservice call /rig_driver/arm  to let commands
     through;  /rig_driver/estop  latches an e-stop (reset_estop clears it).
       <include file="$(find rig_driver)/launch/driver.launch">
         <arg name="rig_host" value="192.168.1.20"/> <arg name="local_host" value="0.0.0.0"/>
       </include> -->
<launch>
  <arg name="rig_host" default="127.0.0.1" doc="the rig's controller (only source accepted)"/>
  <arg name="rig_port" default="9871" doc="0: read it from rig_port_file"/>
  <arg name="rig_port_file" default="" doc="file with the rig's port (rig_rt --port-file)"/>
  <arg name="key_file" default=""
       doc="the link key (rig_keygen --out FILE, mode 0600; the rig has the same file)"/>
  <arg name="allow_unauthenticated" default="false"
       doc="true: protocol v1 without a key (anyone on the network can steer the rig)"/>
  <arg name="local_host" default="127.0.0.1" doc="address to bind (0.0.0.0 for a real rig)"/>
  <arg name="local_port" default="9870" doc="0: OS-chosen (set as ~bound_port)"/>
  <arg name="config" default="$(find rig_driver)/config/rig_calibration.yaml"
       doc="sensor calibration, servo calibration, limits and timeouts"/>
  <arg name="calibration_file" default="$(optenv HOME /tmp)/.ros/rig_calibration_offsets.yaml"
       doc="where ~calibrate writes the zero offsets"/>
  <arg name="offsets" default="" doc="offsets YAML written by an earlier calibration (optional)"/>
  <arg name="command_timeout" default="0.1"/>
  <arg name="link_timeout" default="0.2"/>
  <arg name="output" default="screen"/>

  <node pkg="rig_driver" type="rig_driver" name="rig_driver" output="$(arg output)" required="false">
    <rosparam command="load" file="$(arg config)"/>
    <rosparam if="$(eval offsets != '')" command="load" file="$(arg offsets)"/>
    <param name="rig_host" type="str" value="$(arg rig_host)"/>
    <param name="rig_port" type="int" value="$(arg rig_port)"/>
    <param name="rig_port_file" type="str" value="$(arg rig_port_file)"/>
    <param name="key_file" type="str" value="$(arg key_file)"/>
    <param name="allow_unauthenticated" type="bool" value="$(arg allow_unauthenticated)"/>
    <param name="local_host" type="str" value="$(arg local_host)"/>
    <param name="local_port" type="int" value="$(arg local_port)"/>
    <param name="calibration_file" type="str" value="$(arg calibration_file)"/>
    <param name="command_timeout" type="double" value="$(arg command_timeout)"/>
    <param name="link_timeout" type="double" value="$(arg link_timeout)"/>
  </node>
</launch>
