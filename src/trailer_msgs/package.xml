<?xml version="1.0"?>
<package format="2">
  <name>trailer_msgs</name>
  <version>0.1.0</version>
  <description>Messages shared by the car-trailer and vehicle-stability packages: plant state,
    steering and yaw-moment commands, run metadata. Enough to read every bag of the suite.</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
