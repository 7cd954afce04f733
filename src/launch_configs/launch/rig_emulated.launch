<?xml version="1.0"?>
<!-- rig.launch against the rig emulator (rig_driver's software model of the rig's real-time
     controller: Table 2 at 1 kHz, sensor quantisation and noise, exponential filtering, servo
     lag) on loopback. No hardware needed; otherwise identical to a rig run.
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

  <include file="$(find rig_driver)/launch/emulator.launch"/>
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
  </include>
</launch>
