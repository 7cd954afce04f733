<?xml version="1.0"?>
<!-- Vehicle stability control with feedback delay (paper 003): the closed loop of vsc_delay
     (plant + delayed yaw-moment controller, its perturbation scenarios of section 5.3) with
     run_info and optional recording, headless by default.
       roslaunch launch_configs vsc.launch vehicle:=$(rospack find launch_configs)/config/oversteer.yaml
       roslaunch launch_configs vsc.launch record:=true bag:=/tmp/vsc.bag -->
<launch>
  <arg name="scenario" default="vsc_understeer"/>
  <arg name="vehicle" default="$(find launch_configs)/config/understeer.yaml"
       doc="paper 003 vehicle: config/understeer.yaml or config/oversteer.yaml"/>
  <arg name="record" default="false"/>
  <arg name="bag" default=""/>
  <arg name="bag_dir" default="$(optenv HOME /tmp)"/>

  <include file="$(find vsc_delay)/launch/vsc_closed_loop.launch"/>

  <node pkg="launch_configs" type="run_info" name="run_info" output="screen">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="vehicle_file" value="$(arg vehicle)"/>
    <param name="namespaces" value="vsc_plant vsc_controller"/>
  </node>

  <include file="$(find launch_configs)/launch/record.launch" if="$(arg record)">
    <arg name="bag" value="$(arg bag)"/>
    <arg name="bag_dir" value="$(arg bag_dir)"/>
    <arg name="prefix" value="$(arg scenario)"/>
    <arg name="topics" value="state yaw_moment_cmd odom run_info /tf /diagnostics"/>
  </include>
</launch>
