<?xml version="1.0"?>
<!-- The 1:10 treadmill rig (paper 000, section 4): the rig driver (UDP link to the rig's
     real-time controller), the steering controller (the same node as in simulation), run_info,
     optional rviz and recording. Wall time: the rig owns the time stamps.
       roslaunch launch_configs rig.launch record:=true bag:=/data/run1.bag P_Y:=-8
     The driver sends steering only after it has been armed (rig_driver's arm service). -->
<launch>
  <arg name="vehicle" default="$(find trailer_dynamics)/config/rig_1to10.yaml"
       doc="vehicle file of the rig (for run_info and the theory)"/>
  <arg name="gains_file" default="$(find rig_driver)/config/rig_gains.yaml"
       doc="P_Y, P_psi1, P_psi2, V of the rig"/>
  <arg name="scenario" default="rig_straight"/>
  <arg name="scenario_file" default="$(find launch_configs)/config/scenarios/$(arg scenario).yaml"/>
  <arg name="speed" default="" doc="treadmill speed as signed V [m/s]"/>
  <arg name="P_Y" default=""/>
  <arg name="P_psi1" default=""/>
  <arg name="P_psi2" default=""/>
  <arg name="delay" default="" doc="extra feedback delay tau [s]"/>
  <arg name="filter" default="" doc="measurement filter T_f [s]"/>
  <arg name="sample" default="" doc="sample-and-hold T_s [s]"/>
  <arg name="driver" default="true" doc="start rig_driver (false: it runs elsewhere)"/>
  <arg name="rig_port" default="9871" doc="the rig's fixed UDP port (0: from rig_port_file)"/>
  <arg name="local_port" default="9870" doc="the driver's fixed UDP port (0: OS-chosen)"/>
  <arg name="rig_port_file" default="" doc="file with the rig's port (an emulated rig)"/>
  <arg name="key_file" default="$(optenv HOME /tmp)/.ros/rig_link.key"
       doc="the rig link's key (rig_keygen --out FILE, mode 0600; the rig's rig_rt has a copy)"/>
  <arg name="record" default="false"/>
  <arg name="record_topics" default="state steering_cmd odom joint_states run_info /tf /diagnostics rig_raw rig_perturb/push"
       doc="topics of the bag (rig_raw: the raw readings and the command round trip)"/>
  <arg name="bag" default=""/>
  <arg name="bag_dir" default="$(optenv HOME /tmp)"/>
  <arg name="rviz" default="false"/>
  <arg name="software_gl" default="auto" doc="rviz OpenGL: auto (probe the display) | true (software) | false (the display's)"/>

  <param name="/use_sim_time" type="bool" value="false"/>

  <include if="$(arg driver)" file="$(find rig_driver)/launch/driver.launch">
    <arg name="rig_port" value="$(arg rig_port)"/>
    <arg name="local_port" value="$(arg local_port)"/>
    <arg name="rig_port_file" value="$(arg rig_port_file)"/>
    <arg name="key_file" value="$(arg key_file)"/>
  </include>

  <!-- the vehicle, so that the bag carries it (the rig has no plant node to hold it) -->
  <rosparam ns="vehicle" command="load" file="$(arg vehicle)"/>
  <rosparam ns="trailer_controller" command="load" file="$(arg gains_file)"/>
  <rosparam command="load" file="$(arg scenario_file)"/>

  <node pkg="trailer_control" type="trailer_controller" name="trailer_controller"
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

  <node pkg="launch_configs" type="run_info" name="run_info" output="screen">
    <param name="scenario" type="str" value="$(arg scenario)"/>
    <param name="vehicle_file" type="str" value="$(arg vehicle)"/>
    <param name="scenario_file" type="str" value="$(arg scenario_file)"/>
    <param name="namespaces" type="str" value="vehicle trailer_controller rig_driver rig_emulator"/>
  </node>

  <include file="$(find launch_configs)/launch/record.launch" if="$(arg record)">
    <arg name="bag" value="$(arg bag)"/>
    <arg name="bag_dir" value="$(arg bag_dir)"/>
    <arg name="prefix" value="$(arg scenario)"/>
    <arg name="topics" value="$(arg record_topics)"/>
  </include>

  <include file="$(find launch_configs)/launch/rviz.launch" if="$(arg rviz)">
    <arg name="description" value="rig_1to10"/>
    <arg name="software_gl" value="$(arg software_gl)"/>
  </include>
</launch>
