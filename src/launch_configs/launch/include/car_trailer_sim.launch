<?xml version="1.0"?>
<!-- Core of every car-trailer simulation of this package (included by sim.launch and its
     wrappers; not meant to be started alone): the plant (trailer_dynamics/trailer_plant) and the
     controller (trailer_control/trailer_controller) in sim time and lockstep, the run-info
     publisher that also starts the plant once the loop is closed, optional recording and rviz.
     Parameters: vehicle file -> plant; scenario file (top-level keys = node names) -> plant and
     controller; then each non-empty argument overrides one value. -->
<launch>
  <arg name="vehicle"/>
  <arg name="scenario"/>
  <arg name="scenario_file"/>
  <arg name="speed"/>
  <arg name="P_Y"/>
  <arg name="P_psi1"/>
  <arg name="P_psi2"/>
  <arg name="delay"/>
  <arg name="filter"/>
  <arg name="sample"/>
  <arg name="duration"/>
  <arg name="psi2_0"/>
  <arg name="dt"/>
  <arg name="publish_every"/>
  <arg name="real_time_factor"/>
  <arg name="lockstep"/>
  <arg name="record"/>
  <arg name="bag"/>
  <arg name="bag_dir"/>
  <arg name="record_topics"/>
  <arg name="rviz"/>
  <arg name="software_gl"/>
  <arg name="description"/>
  <arg name="required"/>
  <arg name="nodelets"/>
  <arg name="start_after" default=""/>
  <arg name="autostart" default="true"/>

  <param name="/use_sim_time" type="bool" value="true"/>

  <!-- scenario blocks trailer_plant: / trailer_controller: land in the nodes' private ns -->
  <rosparam command="load" file="$(arg scenario_file)"/>

  <node if="$(arg nodelets)" pkg="nodelet" type="nodelet" name="sim_manager" args="manager"
        output="screen" required="$(arg required)"/>

  <node pkg="$(eval 'nodelet' if nodelets else 'trailer_dynamics')"
        type="$(eval 'nodelet' if nodelets else 'trailer_plant')" name="trailer_plant"
        args="$(eval 'load trailer_dynamics/PlantNodelet sim_manager' if nodelets else '')"
        output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg vehicle)"/>
    <param name="dt" type="double" value="$(arg dt)"/>
    <param name="publish_every" type="int" value="$(arg publish_every)"/>
    <param name="real_time_factor" type="double" value="$(arg real_time_factor)"/>
    <param name="lockstep" type="bool" value="$(arg lockstep)"/>
    <param name="start_paused" type="bool" value="true"/>
    <param if="$(eval speed != '')" name="V" type="double" value="$(arg speed)"/>
    <param if="$(eval duration != '')" name="duration" type="double" value="$(arg duration)"/>
    <param if="$(eval psi2_0 != '')" name="initial/psi2" type="double" value="$(arg psi2_0)"/>
  </node>

  <node pkg="$(eval 'nodelet' if nodelets else 'trailer_control')"
        type="$(eval 'nodelet' if nodelets else 'trailer_controller')" name="trailer_controller"
        args="$(eval 'load trailer_control/ControllerNodelet sim_manager' if nodelets else '')"
        output="screen">
    <param name="mode" type="str" value="event"/>
    <param if="$(eval speed != '')" name="V" type="double" value="$(arg speed)"/>
    <param if="$(eval P_Y != '')" name="P_Y" type="double" value="$(arg P_Y)"/>
    <param if="$(eval P_psi1 != '')" name="P_psi1" type="double" value="$(arg P_psi1)"/>
    <param if="$(eval P_psi2 != '')" name="P_psi2" type="double" value="$(arg P_psi2)"/>
    <param if="$(eval delay != '')" name="tau" type="double" value="$(arg delay)"/>
    <param if="$(eval filter != '')" name="T_f" type="double" value="$(arg filter)"/>
    <param if="$(eval sample != '')" name="T_s" type="double" value="$(arg sample)"/>
  </node>

  <node pkg="launch_configs" type="run_info" name="run_info" output="screen"
        required="$(arg required)">
    <param name="scenario" type="str" value="$(arg scenario)"/>
    <param name="vehicle_file" type="str" value="$(arg vehicle)"/>
    <param name="scenario_file" type="str" value="$(arg scenario_file)"/>
    <param name="namespaces" type="str" value="trailer_plant trailer_controller"/>
    <param name="start_when_subscribed" type="str" value="$(eval '' if not autostart else
           ('trailer_controller recorder' if record else 'trailer_controller') + ' ' + start_after)"/>
    <param name="unpause_service" type="str" value="trailer_plant/pause"/>
    <rosparam subst_value="true">
      args: {speed: '$(arg speed)', P_Y: '$(arg P_Y)', P_psi1: '$(arg P_psi1)',
             P_psi2: '$(arg P_psi2)', delay: '$(arg delay)', filter: '$(arg filter)',
             sample: '$(arg sample)', duration: '$(arg duration)', psi2_0: '$(arg psi2_0)'}
    </rosparam>
  </node>

  <include file="$(find launch_configs)/launch/record.launch" if="$(arg record)">
    <arg name="bag" value="$(arg bag)"/>
    <arg name="bag_dir" value="$(arg bag_dir)"/>
    <arg name="prefix" value="$(arg scenario)"/>
    <arg name="topics" value="$(arg record_topics)"/>
  </include>

  <include file="$(find launch_configs)/launch/rviz.launch" if="$(arg rviz)">
    <arg name="description" value="$(arg description)"/>
    <arg name="software_gl" value="$(arg software_gl)"/>
  </include>
</launch>
