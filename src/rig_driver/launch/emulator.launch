<?xml version="1.0"?>
<!-- The rig emulator (rig_driver/rig_emulator): the rig's real-time controller in software on
     loopback (Table 2 model at 1 kHz, V = -0.3 m/s, sensors, filter, servo, watchdog).
     Its sensors are mounted with the offsets of config/emulator.yaml, which
     config/rig_calibration.yaml (the driver's default) matches. Fault injection:
       roslaunch rig_driver emulator.launch loss:=0.05
       rosrun dynamic_reconfigure dynparam set /rig_emulator link_drop true -->
<launch>
  <arg name="config" default="$(find rig_driver)/config/emulator.yaml"/>
  <arg name="vehicle" default="$(find trailer_dynamics)/config/rig_1to10.yaml"/>
  <arg name="rig_port" default="9871"/>
  <arg name="driver_port" default="9870"/>
  <arg name="V" default="-0.3" doc="signed speed: treadmill 0.3 m/s reversing"/>
  <arg name="loss" default="0.0" doc="measurement and command loss probability"/>
  <arg name="seed" default="1"/>
  <arg name="output" default="screen"/>

  <node pkg="rig_driver" type="rig_emulator" name="rig_emulator" output="$(arg output)">
    <rosparam command="load" file="$(arg vehicle)"/>
    <rosparam command="load" file="$(arg config)"/>
    <param name="rig_host" value="127.0.0.1"/>
    <param name="rig_port" value="$(arg rig_port)"/>
    <param name="driver_host" value="127.0.0.1"/>
    <param name="driver_port" value="$(arg driver_port)"/>
    <param name="V" value="$(arg V)"/>
    <param name="fault/loss" value="$(arg loss)"/>
    <param name="command_fault/loss" value="$(arg loss)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>
</launch>
