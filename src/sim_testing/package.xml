<?xml version="1.0"?>
<package format="2">
  <name>sim_testing</name>
  <version>0.1.0</version>
  <description>Test-only helpers of the suite's tests (header-only): waiting on the wall clock
    for connections, messages and states, the gtest main of a rostest node, the in-process
    runner of a command-line tool. Used only as a test_depend.</description>
  <maintainer email="maintainers@trailer-suite.org">Trailer suite maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <test_depend>python3-nose</test_depend>
</package>
