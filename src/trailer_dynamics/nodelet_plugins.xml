<library path="lib/libtrailer_dynamics_nodelet">
  <class name="trailer_dynamics/PlantNodelet" type="trailer_dynamics::PlantNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Car-trailer plant simulation (paper 000) as a nodelet.</description>
  </class>
</library>
