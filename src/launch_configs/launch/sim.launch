<?xml version="1.0"?>
<!-- Car-trailer closed loop in simulation, headless by default, sim time and lockstep:
       roslaunch launch_configs sim.launch scenario:=straight_perturbed
       roslaunch launch_configs sim.launch scenario:=lane_change P_Y:=-0.5 delay:=0.1 rviz:=true
       roslaunch launch_configs sim.launch record:=true bag:=/tmp/run.bag
     The run ends (and roslaunch with it) at the scenario's duration.
     Scenario files: config/scenarios/<scenario>.yaml (gains, delay, filter, initial
     perturbation, lane change, duration); each argument below left empty keeps its value. -->
<launch>
  <arg name="scenario" default="straight_perturbed"
       doc="straight_perturbed | lane_change | perturbed_lane_change | delayed_filtered"/>
  <arg name="scenario_file" default="$(find launch_configs)/config/scenarios/$(arg scenario).yaml"/>
  <arg name="vehicle" default="$(find trailer_dynamics)/config/car_trailer_full.yaml"
       doc="vehicle parameter file (keys m1 ... C_T)"/>
  <arg name="speed" default="" doc="signed speed V [m/s], V &lt; 0 reversing"/>
  <arg name="P_Y" default="" doc="gain of Y [rad/m]"/>
  <arg name="P_psi1" default="" doc="gain of psi1 [-]"/>
  <arg name="P_psi2" default="" doc="gain of psi2 [-]"/>
  <arg name="delay" default="" doc="feedback delay tau [s]"/>
  <arg name="filter" default="" doc="measurement filter time constant T_f [s]"/>
  <arg name="sample" default="" doc="sample-and-hold period T_s [s]"/>
  <arg name="duration" default="" doc="sim time of the run [s]; 0 = forever"/>
  <arg name="psi2_0" default="" doc="initial hitch angle [rad]"/>
  <arg name="dt" default="0.001" doc="integration step [s]"/>
  <arg name="publish_every" default="1" doc="state (and control) every N steps"/>
  <arg name="real_time_factor" default="0" doc="0 = as fast as possible"/>
  <arg name="lockstep" default="true"/>
  <arg name="record" default="false" doc="rosbag of the run"/>
  <arg name="bag" default="" doc="bag file (default: bag_dir/scenario_DATE.bag)"/>
  <arg name="bag_dir" default="$(optenv HOME /tmp)"/>
  <arg name="record_topics" default="state steering_cmd odom joint_states run_info /tf /diagnostics"
       doc="topics recorded (relative to ns)"/>
  <arg name="rviz" default="false"/>
  <arg name="software_gl" default="auto" doc="rviz OpenGL: auto (probe the display) | true (software) | false (the display's)"/>
  <arg name="description" default="$(eval vehicle.split('/')[-1].rsplit('.', 1)[0])"
       doc="trailer_description model: car_trailer_full | rig_1to10"/>
  <arg name="required" default="true" doc="end the launch when the plant ends"/>
  <arg name="nodelets" default="false" doc="plant and controller as nodelets in one manager"/>
  <arg name="ns" default="/" doc="namespace of the whole setup"/>
  <arg name="start_after" default=""
       doc="more node names (relative) that must subscribe to state before the run starts"/>
  <arg name="autostart" default="true"
       doc="run_info starts the paused plant once the loop is closed (false: a test starts it)"/>

  <group ns="$(arg ns)">
    <include file="$(find launch_configs)/launch/include/car_trailer_sim.launch">
      <arg name="vehicle" value="$(arg vehicle)"/>
      <arg name="scenario" value="$(arg scenario)"/>
      <arg name="scenario_file" value="$(arg scenario_file)"/>
      <arg name="speed" value="$(arg speed)"/>
      <arg name="P_Y" value="$(arg P_Y)"/>
      <arg name="P_psi1" value="$(arg P_psi1)"/>
      <arg name="P_psi2" value="$(arg P_psi2)"/>
      <arg name="delay" value="$(arg delay)"/>
      <arg name="filter" value="$(arg filter)"/>
      <arg name="sample" value="$(arg sample)"/>
      <arg name="duration" value="$(arg duration)"/>
      <arg name="psi2_0" value="$(arg psi2_0)"/>
      <arg name="dt" value="$(arg dt)"/>
      <arg name="publish_every" value="$(arg publish_every)"/>
      <arg name="real_time_factor" value="$(arg real_time_factor)"/>
      <arg name="lockstep" value="$(arg lockstep)"/>
      <arg name="record" value="$(arg record)"/>
      <arg name="bag" value="$(arg bag)"/>
      <arg name="bag_dir" value="$(arg bag_dir)"/>
      <arg name="record_topics" value="$(arg record_topics)"/>
      <arg name="rviz" value="$(arg rviz)"/>
      <arg name="software_gl" value="$(arg software_gl)"/>
      <arg name="description" value="$(arg description)"/>
      <arg name="required" value="$(arg required)"/>
      <arg name="nodelets" value="$(arg nodelets)"/>
      <arg name="start_after" value="$(arg start_after)"/>
      <arg name="autostart" value="$(arg autostart)"/>
    </include>
  </group>
</launch>
