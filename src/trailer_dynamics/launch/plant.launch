<launch>
  <!-- The car-trailer plant alone (paper 000). Include it with the arguments below. -->
  <arg name="vehicle" default="$(find trailer_dynamics)/config/car_trailer_full.yaml"
       doc="vehicle parameter file (keys of doc/interfaces.md)"/>
  <arg name="speed" default="-1.0" doc="signed speed V [m/s], V &lt; 0 reversing"/>
  <arg name="dt" default="0.001" doc="integration step [s]"/>
  <arg name="publish_every" default="1" doc="publish every N steps"/>
  <arg name="real_time_factor" default="0.0" doc="with sim time: 0 = as fast as possible"/>
  <arg name="lockstep" default="false" doc="wait for the command computed from each state"/>
  <arg name="duration" default="0.0" doc="stop at this sim time [s]; 0 = forever"/>
  <arg name="initial_psi2" default="0.0" doc="initial hitch angle [rad]"/>
  <arg name="initial_Y" default="0.0" doc="initial lateral position [m]"/>
  <arg name="use_sim_time" default="true" doc="the plant owns /clock"/>
  <arg name="required" default="false" doc="end the launch when the plant stops"/>

  <param name="/use_sim_time" type="bool" value="$(arg use_sim_time)"/>
  <node pkg="trailer_dynamics" type="trailer_plant" name="trailer_plant" output="screen"
        required="$(arg required)">
    <rosparam command="load" file="$(arg vehicle)"/>
    <param name="V" type="double" value="$(arg speed)"/>
    <param name="dt" type="double" value="$(arg dt)"/>
    <param name="publish_every" type="int" value="$(arg publish_every)"/>
    <param name="real_time_factor" type="double" value="$(arg real_time_factor)"/>
    <param name="lockstep" type="bool" value="$(arg lockstep)"/>
    <param name="duration" type="double" value="$(arg duration)"/>
    <param name="initial/psi2" type="double" value="$(arg initial_psi2)"/>
    <param name="initial/Y" type="double" value="$(arg initial_Y)"/>
  </node>
</launch>
