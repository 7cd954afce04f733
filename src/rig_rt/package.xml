<?xml version="1.0"?>
<package format="2">
  <name>rig_rt</name>
  <version>0.1.0</version>
  <description>The real-time side of the 1:10 car-trailer treadmill rig (paper 000, section 4):
    a portable C++17 program (rig_rt) for the rig's computer (NI CompactRIO or any Linux box)
    with the rig link's protocol library (v2: HMAC-SHA-256 with replay protection and fresh sessions; v1 on request) shared with rig_driver, rig_keygen, the controller logic (arming, latching
    e-stop, command watchdog, servo pulse clamps, measurement filter), a hardware layer with an
    NI FPGA implementation and a simulated rig (the emulator), and a 1 kHz loop that measures
    its own jitter. Builds standalone (no ROS) or as this catkin package.</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <build_depend>libcli11-dev</build_depend>
  <depend>libsodium-dev</depend>
  <depend>sim_core</depend>
  <depend>trailer_model</depend>
</package>
