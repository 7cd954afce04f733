<?xml version="1.0"?>
<!-- Vehicle stability control with feedback delay (paper 003): vsc_delay's closed loop (plant +
     delayed yaw-moment controller, the perturbation scenarios of section 5.3) in sim time and
     lockstep, headless, with run_info and optional recording.
       roslaunch launch_configs vsc.launch                                  (understeer, PAC2002)
       roslaunch launch_configs vsc.launch scenario:=vsc_oversteer_linear tau:=0.1 record:=true
     scenario: vsc_{understeer,oversteer}_{pac2002,linear} (config/scenarios/). Empty gains and
     speed keep vsc_closed_loop.launch's values (decay-rate optimum for tau = 0.2 s). -->
<launch>
  <arg name="scenario" default="vsc_understeer_pac2002"/>
  <arg name="scenario_file" default="$(find launch_configs)/config/scenarios/$(arg scenario).yaml"/>
  <arg name="side" default="$(eval 'us' if 'understeer' in scenario else 'os')"/>
  <arg name="vehicle" default="$(eval find('vsc_delay') + '/config/vsc_' + ('understeer' if side == 'us' else 'oversteer') + '.yaml')"
       doc="paper 003 vehicle file"/>
  <arg name="tau" default="0.2" doc="feedback delay [s]"/>
  <arg name="k_v" default="" doc="scaled gain k_v = K_v / I_z; empty: the launch file's"/>
  <arg name="k_r" default="" doc="scaled gain k_r = K_r / I_z; empty: the launch file's"/>
  <arg name="speed" default="15.0" doc="longitudinal speed u [m/s]"/>
  <arg name="steer" default="" doc="steering angle delta [rad]; empty: the scenario's"/>
  <arg name="duration" default="10.0" doc="sim time [s]"/>
  <arg name="perturb_time" default="3.0" doc="yaw-rate perturbation at this sim time [s]"/>
  <!-- The plant starts paused; run_info starts it once the controller (and the recorder) listen,
       so in lockstep a bag holds the whole run from t = 0, as fast as possible. -->
  <arg name="real_time_factor" default="0.0" doc="0 = as fast as possible"/>
  <arg name="record" default="false"/>
  <arg name="bag" default=""/>
  <arg name="bag_dir" default="$(optenv HOME /tmp)"/>

  <include file="$(find vsc_delay)/launch/vsc_closed_loop.launch">
    <arg name="scenario" value="$(arg side)"/>
    <arg name="vehicle" value="$(arg vehicle)"/>
    <arg name="tau" value="$(arg tau)"/>
    <arg name="u" value="$(arg speed)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="perturb_time" value="$(arg perturb_time)"/>
    <arg name="record" value="false"/>
    <arg name="start_paused" value="true"/>
  </include>
  <!-- after the include: the scenario file, then the non-empty arguments, win -->
  <rosparam command="load" file="$(arg scenario_file)"/>
  <param if="$(eval k_v != '')" name="vsc_controller/k_v" type="double" value="$(arg k_v)"/>
  <param if="$(eval k_r != '')" name="vsc_controller/k_r" type="double" value="$(arg k_r)"/>
  <param if="$(eval steer != '')" name="vsc_plant/delta" type="double" value="$(arg steer)"/>

  <node pkg="launch_configs" type="run_info" name="run_info" output="screen">
    <param name="scenario" type="str" value="$(arg scenario)"/>
    <param name="vehicle_file" type="str" value="$(arg vehicle)"/>
    <param name="scenario_file" type="str" value="$(arg scenario_file)"/>
    <param name="namespaces" type="str" value="vsc_plant vsc_controller"/>
    <param name="state_topic" type="str" value="vsc/state"/>
    <param name="start_when_subscribed" type="str"
           value="$(eval 'vsc_controller recorder' if record else 'vsc_controller')"/>
    <param name="unpause_service" type="str" value="vsc_plant/pause"/>
  </node>

  <include file="$(find launch_configs)/launch/record.launch" if="$(arg record)">
    <arg name="bag" value="$(arg bag)"/>
    <arg name="bag_dir" value="$(arg bag_dir)"/>
    <arg name="prefix" value="$(arg scenario)"/>
    <arg name="topics" value="vsc/state vsc/yaw_moment vsc/odom run_info /tf /diagnostics"/>
  </include>
</launch>
