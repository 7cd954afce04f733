<launch>
  <!-- Closed loop of paper 003: vsc_plant (bicycle model, PAC2002 tyres) + vsc_controller (eq. 7
       with delay tau) on sim time, in lockstep. Scenarios of section 5.3: a steady cornering
       state hit by an impact-like yaw-rate perturbation at perturb_time.
         scenario:=us  understeer, u = 15 m/s, delta = 0.2 rad, r -> r - 0.168 rad/s (paper:
                       r from 0.568 to 0.4 rad/s)
         scenario:=os  oversteer, u = 15 m/s, delta = 0.07 rad (the paper's 0.1 rad is beyond the
                       saddle-node of the stable state with this tyre data, see README),
                       r -> r + 0.131 rad/s (paper: 0.369 to 0.5 rad/s)
       Default gains: the decay-rate optimum for tau = 0.2 s of `vsc_stability zeta-max` (D1/D2 of
       Figs. 5(b)/6(b)); give k_v, k_r, tau to try others. record:=true writes a bag. -->
  <arg name="scenario" default="us"/>
  <arg name="tau" default="0.2"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env HOME)/vsc_$(arg scenario).bag"/>
  <arg name="duration" default="10.0"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="lockstep" default="true"/>
  <arg name="perturb_time" default="1.0"/>
  <arg name="start_paused" default="false" doc="hold the plant until ~pause is called with false"/>

  <arg name="us" value="$(eval scenario == 'us')"/>
  <arg name="vehicle" default="$(find vsc_delay)/config/vsc_understeer.yaml" if="$(arg us)"/>
  <arg name="vehicle" default="$(find vsc_delay)/config/vsc_oversteer.yaml" unless="$(arg us)"/>
  <arg name="delta" default="0.2" if="$(arg us)"/>
  <arg name="delta" default="0.07" unless="$(arg us)"/>
  <arg name="perturb_dr" default="-0.168" if="$(arg us)"/>
  <arg name="perturb_dr" default="0.131" unless="$(arg us)"/>
  <arg name="k_v" default="-0.2733" if="$(arg us)"/>
  <arg name="k_v" default="0.1414" unless="$(arg us)"/>
  <arg name="k_r" default="1.2918" if="$(arg us)"/>
  <arg name="k_r" default="0.9940" unless="$(arg us)"/>
  <arg name="u" default="15.0"/>

  <param name="/use_sim_time" type="bool" value="true"/>

  <node pkg="vsc_delay" type="vsc_plant" name="vsc_plant" output="screen" required="true">
    <rosparam command="load" file="$(arg vehicle)"/>
    <param name="u" type="double" value="$(arg u)"/>
    <param name="delta" type="double" value="$(arg delta)"/>
    <param name="dt" type="double" value="0.001"/>
    <param name="publish_every" type="int" value="1"/>
    <param name="real_time_factor" type="double" value="$(arg real_time_factor)"/>
    <param name="lockstep" type="bool" value="$(arg lockstep)"/>
    <param name="duration" type="double" value="$(arg duration)"/>
    <param name="perturb/time" type="double" value="$(arg perturb_time)"/>
    <param name="start_paused" type="bool" value="$(arg start_paused)"/>
    <param name="perturb/dr" type="double" value="$(arg perturb_dr)"/>
  </node>

  <node pkg="vsc_delay" type="vsc_controller" name="vsc_controller" output="screen">
    <rosparam command="load" file="$(arg vehicle)"/>
    <param name="k_v" type="double" value="$(arg k_v)"/>
    <param name="k_r" type="double" value="$(arg k_r)"/>
    <param name="tau" type="double" value="$(arg tau)"/>
  </node>

  <node if="$(arg record)" pkg="rosbag" type="record" name="vsc_record"
        args="-O $(arg bag) vsc/state vsc/yaw_moment vsc/odom /tf"/>
</launch>
