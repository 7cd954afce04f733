<?xml version="1.0"?>
<!-- rig.launch against the emulated rig: the rig's real-time program rig_rt with its simulated
     rig (Table 2 at 1 kHz, sensor quantisation and noise, exponential filtering, servo lag) as
     its own process on loopback. No hardware needed; otherwise identical to a rig run. The link
     uses OS-chosen ports (rig_rt writes its port to port_file for the driver), so two emulated
     rigs run side by side (each in its own namespace or with its own master). The link is
     authenticated (protocol v2) with a key generated fresh for this launch (port_file + .key).
       roslaunch launch_configs rig_emulated.launch record:=true bag:=/tmp/emulated.bag
     Pushes without hardware (rig_perturb: psi2 by +-A every N s through rig_emulator/reset),
     5 % packet loss both ways, armed at once, the run (and its bag) ending after 40 s:
       roslaunch launch_configs rig_emulated.launch record:=true bag:=/tmp/pushed.bag \
         perturb:=0.1 perturb_every:=10 loss:=0.05 arm:=true duration:=40 -->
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
  <arg name="loss" default="0.0" doc="emulated packet loss probability, both directions"/>
  <arg name="seed" default="1" doc="the emulator's random seed (noise, loss)"/>
  <arg name="rt_priority" default="0" doc="rig_rt's SCHED_FIFO priority 1..99, 0 = normal scheduling"/>
  <arg name="perturb" default="0" doc="push amplitude A [rad] of psi2 (rig_perturb), 0 = no pushes"/>
  <arg name="perturb_every" default="10" doc="seconds between pushes"/>
  <arg name="perturb_first" default="$(arg perturb_every)" doc="seconds to the first push"/>
  <arg name="perturb_count" default="0" doc="number of pushes, 0 = until shut down"/>
  <arg name="arm" default="false" doc="arm the driver at the start (rig_perturb does it)"/>
  <arg name="duration" default="0" doc="> 0: the run ends after this many seconds (rig_perturb)"/>
  <arg name="_perturb_node" value="$(eval float(perturb) > 0 or str(arm).lower() in ('true', '1') or float(duration) > 0)"/>

  <include file="$(find rig_driver)/launch/emulator.launch">
    <arg name="port_file" value="$(arg port_file)"/>
    <arg name="loss" value="$(arg loss)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rt_priority" value="$(arg rt_priority)"/>
  </include>
  <node if="$(arg _perturb_node)" pkg="launch_configs" type="rig_perturb" name="rig_perturb"
        output="screen" required="$(eval float(duration) > 0)">
    <param name="amplitude" type="double" value="$(arg perturb)"/>
    <param name="every" type="double" value="$(arg perturb_every)"/>
    <param name="first" type="double" value="$(arg perturb_first)"/>
    <param name="count" type="int" value="$(arg perturb_count)"/>
    <param name="arm" type="bool" value="$(arg arm)"/>
    <param name="duration" type="double" value="$(arg duration)"/>
  </node>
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
