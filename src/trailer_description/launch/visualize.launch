<?xml version="1.0"?>
<!-- Visualisation of a running plant or rig: robot_description, robot_state_publisher on the
     plant's joint_states, the marker publisher (driven path, reference lane, hitch angle) and
     rviz. Include it next to the plant, in the same namespace:
       <include file="$(find trailer_description)/launch/visualize.launch">
         <arg name="vehicle" value="rig_1to10"/> <arg name="Y_ref" value="0.0"/>
       </include>
     The plant must publish odom -> base_link (tf), joint_states and state. Marker sizes come
     from config/viz_<vehicle>.yaml; the arguments left empty keep them. -->
<launch>
  <arg name="vehicle" default="car_trailer_full" doc="car_trailer_full | rig_1to10"/>
  <arg name="rviz" default="true"/>
  <arg name="software_gl" default="auto"
       doc="auto | true | false: OpenGL of rviz (probed | software | the display's), see include/rviz.launch"/>
  <arg name="rviz_config" default="$(find trailer_description)/rviz/$(arg vehicle).rviz"/>
  <arg name="load_description" default="true"
       doc="set robot_description here (false if the caller already did)"/>
  <arg name="Y_ref" default=""
       doc="straight lane drawn until the controller's reference_path arrives [m]"/>
  <arg name="lane_width" default="" doc="[m]"/>
  <arg name="text_height" default="" doc="hitch-angle text height [m]"/>

  <param if="$(arg load_description)" name="robot_description"
         textfile="$(find trailer_description)/urdf/$(arg vehicle).urdf"/>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>

  <node pkg="trailer_description" type="viz_markers.py" name="viz_markers">
    <rosparam command="load" file="$(find trailer_description)/config/viz_$(arg vehicle).yaml"/>
    <param if="$(eval Y_ref != '')" name="Y_ref" type="double" value="$(arg Y_ref)"/>
    <param if="$(eval lane_width != '')" name="lane_width" type="double" value="$(arg lane_width)"/>
    <param if="$(eval text_height != '')" name="text_height" type="double" value="$(arg text_height)"/>
  </node>

  <include if="$(arg rviz)" file="$(find trailer_description)/launch/include/rviz.launch">
    <arg name="config" value="$(arg rviz_config)"/>
    <arg name="software_gl" value="$(arg software_gl)"/>
  </include>
</launch>
