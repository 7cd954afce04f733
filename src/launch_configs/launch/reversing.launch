<?xml version="1.0"?>
<!-- Reversing along a straight line from an initial hitch-angle perturbation:
     sim.launch with scenario:=straight_perturbed. Every argument of sim.launch can be given, e.g.
       roslaunch launch_configs reversing.launch P_Y:=-0.5 delay:=0.1 record:=true rviz:=true -->
<launch>
  <arg name="scenario" default="straight_perturbed"/>
  <arg name="vehicle" default="$(find trailer_dynamics)/config/car_trailer_full.yaml"/>
  <arg name="speed" default=""/>
  <arg name="P_Y" default=""/>
  <arg name="P_psi1" default=""/>
  <arg name="P_psi2" default=""/>
  <arg name="delay" default=""/>
  <arg name="filter" default=""/>
  <arg name="sample" default=""/>
  <arg name="duration" default=""/>
  <arg name="real_time_factor" default="0"/>
  <arg name="record" default="false"/>
  <arg name="bag" default=""/>
  <arg name="rviz" default="false"/>
  <arg name="software_gl" default="auto" doc="rviz OpenGL: auto (probe the display) | true (software) | false (the display's)"/>
  <include file="$(find launch_configs)/launch/sim.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="vehicle" value="$(arg vehicle)"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="P_Y" value="$(arg P_Y)"/>
    <arg name="P_psi1" value="$(arg P_psi1)"/>
    <arg name="P_psi2" value="$(arg P_psi2)"/>
    <arg name="delay" value="$(arg delay)"/>
    <arg name="filter" value="$(arg filter)"/>
    <arg name="sample" value="$(arg sample)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="software_gl" value="$(arg software_gl)"/>
  </include>
</launch>
