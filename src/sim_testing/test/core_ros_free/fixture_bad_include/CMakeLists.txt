cmake_minimum_required(VERSION 3.10)
project(fixture_bad_include)
# Bad: a core library that links nothing of ROS but includes a ROS header through its own header.
find_package(catkin REQUIRED COMPONENTS roscpp)
catkin_package()
include_directories(include)
include_directories(SYSTEM ${catkin_INCLUDE_DIRS})
add_library(${PROJECT_NAME}_core src/stamp.cpp)
