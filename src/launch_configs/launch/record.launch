<?xml version="1.0"?>
<!-- rosbag of a car-trailer run (simulation or rig): state, commands, odometry, joints, run_info,
     tf and diagnostics, relative to the namespace it is included in. Written by this package's
     lossless `recorder` (rosbag record drops messages when it falls behind a fast simulation);
     the bag is NAME.bag.active until the recorder has drained and closed it.
       roslaunch launch_configs record.launch bag:=/data/run1.bag
     Without bag:=, the bag is bag_dir/prefix_YYYY-MM-DD-HH-MM-SS.bag (never overwritten).
     The node is called `recorder`; run_info waits for it before starting a simulation. -->
<launch>
  <arg name="bag" default="" doc="exact bag path (-O)"/>
  <arg name="bag_dir" default="$(optenv HOME /tmp)" doc="directory for the time-stamped default name"/>
  <arg name="prefix" default="trailer_run"/>
  <arg name="topics" default="state steering_cmd odom joint_states run_info /tf /diagnostics"/>
  <arg name="output" value="$(eval ('-O ' + bag) if bag else ('-o ' + bag_dir + '/' + prefix))"/>
  <node pkg="launch_configs" type="recorder" name="recorder" output="screen"
        args="$(arg output) $(arg topics)"/>
</launch>
