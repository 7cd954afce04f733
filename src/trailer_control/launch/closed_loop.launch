<?xml version="1.0"?>
<!-- Closed loop of paper 000 in simulation: the plant (trailer_dynamics) and the steering
     controller (this package) in sim time and lockstep, as separate nodes or as nodelets in one
     manager, optionally robot_state_publisher (when a URDF is given), a rosbag of all topics and
     rviz. Headless by default.
       roslaunch trailer_control closed_loop.launch
       roslaunch trailer_control closed_loop.launch scenario:=lane_change duration:=60
       roslaunch trailer_control closed_loop.launch vehicle:=rig_1to10 speed:=-0.3 delay:=0.05
       roslaunch trailer_control closed_loop.launch nodelets:=true record:=true
     The plant starts paused; start_plant unpauses it once the controller is connected. -->
<launch>
  <arg name="vehicle" default="car_trailer_full" doc="car_trailer_full (Table 1) | rig_1to10 (Table 2)"/>
  <arg name="vehicle_file" default="$(find trailer_dynamics)/config/$(arg vehicle).yaml"
       doc="vehicle parameter file (keys of interfaces.md)"/>
  <arg name="gains_file" default="$(find trailer_control)/config/gains_$(arg vehicle).yaml"
       doc="P_Y, P_psi1, P_psi2 (middle of the stable region for the vehicle)"/>
  <arg name="speed" default="$(eval -0.3 if vehicle == 'rig_1to10' else -1.0)"
       doc="signed speed V [m/s], V &lt; 0 reversing"/>
  <arg name="P_Y" default="" doc="[rad/m]; empty: from gains_file"/>
  <arg name="P_psi1" default="" doc="[-]; empty: from gains_file"/>
  <arg name="P_psi2" default="" doc="[-]; empty: from gains_file"/>
  <arg name="delay" default="0.0" doc="feedback delay tau [s]"/>
  <arg name="tau_max" default="1.0" doc="largest delay the controller accepts [s]"/>
  <arg name="filter" default="0.0" doc="measurement filter time constant T_f [s]"/>
  <arg name="sample" default="0.0" doc="sample-and-hold period T_s [s]"/>
  <arg name="scenario" default="straight" doc="straight (initial perturbation) | lane_change"/>
  <arg name="psi2_0" default="$(eval 0.05 if scenario == 'straight' else 0.0)"
       doc="initial hitch angle [rad]"/>
  <arg name="Y_0" default="0.0" doc="initial lateral position [m]"/>
  <arg name="lane_width" default="3.5" doc="lane change: offset of the target lane [m]"/>
  <arg name="lane_start" default="5.0" doc="lane change: start [s]"/>
  <arg name="lane_duration" default="20.0" doc="lane change: duration [s]"/>
  <arg name="duration" default="0.0" doc="stop at this sim time [s]; 0 = run until killed"/>
  <arg name="dt" default="0.001" doc="integration step [s]"/>
  <arg name="publish_every" default="1" doc="the plant publishes (and the loop closes) every N steps"/>
  <arg name="lockstep" default="true"/>
  <arg name="real_time_factor" default="0.0" doc="0 = as fast as possible"/>
  <arg name="nodelets" default="false" doc="plant and controller as nodelets in one manager"/>
  <arg name="description" default="" doc="URDF file: robot_description + robot_state_publisher"/>
  <arg name="record" default="false" doc="rosbag record -a"/>
  <arg name="bag_dir" default="$(optenv HOME /tmp)"/>
  <arg name="rviz" default="false" doc="headless by default"/>
  <arg name="autostart" default="true" doc="unpause the plant once the loop is closed (tests: false)"/>
  <arg name="rviz_config" default=""/>

  <param name="/use_sim_time" value="true"/>

  <node if="$(arg nodelets)" pkg="nodelet" type="nodelet" name="closed_loop_manager"
        args="manager" output="screen"/>

  <node pkg="$(eval 'nodelet' if nodelets else 'trailer_dynamics')"
        type="$(eval 'nodelet' if nodelets else 'trailer_plant')" name="trailer_plant"
        args="$(eval 'load trailer_dynamics/PlantNodelet closed_loop_manager' if nodelets else '')"
        output="screen" required="$(eval duration != 0)">
    <rosparam command="load" file="$(arg vehicle_file)"/>
    <param name="V" value="$(arg speed)"/>
    <param name="dt" value="$(arg dt)"/>
    <param name="publish_every" value="$(arg publish_every)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="initial/psi2" value="$(arg psi2_0)"/>
    <param name="initial/Y" value="$(arg Y_0)"/>
    <param name="start_paused" value="true"/>
  </node>

  <node pkg="$(eval 'nodelet' if nodelets else 'trailer_control')"
        type="$(eval 'nodelet' if nodelets else 'trailer_controller')" name="trailer_controller"
        args="$(eval 'load trailer_control/ControllerNodelet closed_loop_manager' if nodelets else '')"
        output="screen">
    <rosparam command="load" file="$(arg gains_file)"/>
    <param if="$(eval P_Y != '')" name="P_Y" value="$(arg P_Y)"/>
    <param if="$(eval P_psi1 != '')" name="P_psi1" value="$(arg P_psi1)"/>
    <param if="$(eval P_psi2 != '')" name="P_psi2" value="$(arg P_psi2)"/>
    <param name="tau" value="$(arg delay)"/>
    <param name="tau_max" value="$(arg tau_max)"/>
    <param name="T_f" value="$(arg filter)"/>
    <param name="T_s" value="$(arg sample)"/>
    <param name="V" value="$(arg speed)"/>
    <param name="mode" value="event"/>
    <param name="reference/type" value="$(arg scenario)"/>
    <param if="$(eval scenario == 'lane_change')" name="reference/width" value="$(arg lane_width)"/>
    <param if="$(eval scenario == 'lane_change')" name="reference/start" value="$(arg lane_start)"/>
    <param if="$(eval scenario == 'lane_change')" name="reference/duration"
           value="$(arg lane_duration)"/>
  </node>

  <node if="$(arg autostart)" pkg="trailer_control" type="start_plant" name="start_plant"
        output="screen"/>

  <group if="$(eval description != '')">
    <param name="robot_description" textfile="$(arg description)"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
  </group>

  <node if="$(arg record)" pkg="rosbag" type="record" name="recorder"
        args="-a -o $(arg bag_dir)/closed_loop_$(arg scenario)"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="$(eval '-d ' + rviz_config if rviz_config != '' else '')"/>
</launch>
