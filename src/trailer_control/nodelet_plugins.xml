<library path="lib/libtrailer_control_nodelet">
  <class name="trailer_control/ControllerNodelet" type="trailer_control::ControllerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Car-trailer steering controller (paper 000 eq. 15 with feedback delay, filter,
      sample-and-hold, limits); answers every state once (lockstep).</description>
  </class>
</library>
