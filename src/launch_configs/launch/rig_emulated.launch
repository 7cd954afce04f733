<?xml version="1.0"?>
<!-- rig.launch against the emulated rig: the rig's real-time program rig_rt with its simulated
     rig (Table 2 at 1 kHz, sensor quantisation and noise, exponential filtering, servo lag) as
     its own process on loopback. No hardware needed; otherwise identical to a rig run. The link
     uses OS-chosen ports (rig_rt writes its port to port_file for the driver), so two emulated
     rigs run side by side (each in its own namespace or with its own master). The link is
     authenticated (protocol v2) with a key generated fresh for this launch (port_file + .key).
       roslaunch launch_configs rig_emulated.launch record:=true bag:=/tmp/emulated.bag -->
<launch>
  <arg name="scenario" default="rig_straight"/>
  <arg name="speed" default=""/>
  <arg name="P_Y" default=""/>
  <arg name="P_psi1" default=""/>
  <arg name="P_psi2" default=""/>
  <arg name="delay" default=""/>
  <arg name="filter" default=""/>
  <arg name="sample" default=""/>
  <arg name="record" default="false"/>
  <arg name="bag" default=""/>
  <arg name="rviz" default="false"/>
  <arg name="software_gl" default="auto" doc="rviz OpenGL: auto (probe the display) | true (software) | false (the display's)"/>
  <arg name="port_file" default="$(optenv ROS_HOME /tmp)/rig_rt_$(anon rig_emulated).port"/>

  <include file="$(find rig_driver)/launch/emulator.launch">
    <arg name="port_file" value="$(arg port_file)"/>
  </include>
  <include file="$(find launch_configs)/launch/rig.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="P_Y" value="$(arg P_Y)"/>
    <arg name="P_psi1" value="$(arg P_psi1)"/>
    <arg name="P_psi2" value="$(arg P_psi2)"/>
    <arg name="delay" value="$(arg delay)"/>
    <arg name="filter" value="$(arg filter)"/>
    <arg name="sample" value="$(arg sample)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="software_gl" value="$(arg software_gl)"/>
    <arg name="rig_port" value="0"/>
    <arg name="local_port" value="0"/>
    <arg name="rig_port_file" value="$(arg port_file)"/>
    <arg name="key_file" value="$(arg port_file).key"/>
  </include>
</launch>
