<?xml version="1.0"?>
<package format="2">
  <name>trailer_model</name>
  <version>0.1.0</version>
  <description>ROS-free nonlinear single-track car-trailer model of Mihalyi and Takacs (paper 000,
    eqs. 1-14), forward and reverse; its parameters (Tables 1 and 2), its linearisation about
    straight motion (Appendix: M, D, B) and a fixed-step RK4 simulator with jackknife detection.
    Eigen and sim_core's yaml-free library only; builds as this catkin package or as a plain
    CMake subproject (rig_rt's standalone build).</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <depend>sim_core</depend>
  <test_depend>rosunit</test_depend>
</package>
