<?xml version="1.0"?>
<!-- The rviz node of display.launch and visualize.launch, run through scripts/rviz_gl.py so that
     it finds OpenGL that works on this display (virtual machines, remote desktops, Xvfb):
       software_gl:=auto   probe the display (glxinfo -B), software OpenGL when it has no
                           hardware OpenGL (says so once on the console)
       software_gl:=true   software OpenGL (LIBGL_ALWAYS_SOFTWARE=1 for rviz alone)
       software_gl:=false  the display's OpenGL, the environment as it is
     If rviz dies anyway, rviz_gl.py prints one line with the likely cause and the argument to
     try. -->
<launch>
  <arg name="config" default="$(find trailer_description)/rviz/car_trailer_full.rviz"/>
  <arg name="software_gl" default="auto" doc="auto | true | false"/>
  <!-- Normalised to auto | true | false, or the launch stops with the message below
       ($(eval) reads true/false in any case as booleans). -->
  <arg name="software_gl_mode"
       value="$(eval {'auto': 'auto', 'True': 'true', 'False': 'false'}.get(str(software_gl)) or {}['software_gl must be auto, true or false, not ' + str(software_gl)])"/>

  <node pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)"
        launch-prefix="rosrun trailer_description rviz_gl.py --software-gl $(arg software_gl_mode)">
    <env if="$(eval software_gl_mode == True)" name="LIBGL_ALWAYS_SOFTWARE" value="1"/>
  </node>
</launch>
