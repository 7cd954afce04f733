<?xml version="1.0"?>
<package format="2">
  <name>fixture_good</name>
  <version>0.1.0</version>
  <description>Fixture of sim_testing's test_core_ros_free.py (scripts/check_core_ros_free.py);
    built only in that test's temporary workspace (CATKIN_IGNORE above it).</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
</package>
