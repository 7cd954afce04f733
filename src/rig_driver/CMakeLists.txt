cmake_minimum_required(VERSION 3.10)
project(rig_driver)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs
  diagnostic_updater
  dynamic_reconfigure
  geometry_msgs
  nav_msgs
  roscpp
  sensor_msgs
  std_srvs
  tf2_ros
  trailer_dynamics
  trailer_msgs
)
find_package(Eigen3 REQUIRED)

#DR generate_dynamic_reconfigure_options(cfg/Driver.cfg cfg/Emulator.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES rig_driver_core
  CATKIN_DEPENDS diagnostic_msgs diagnostic_updater dynamic_reconfigure geometry_msgs nav_msgs
    roscpp sensor_msgs std_srvs tf2_ros trailer_dynamics trailer_msgs
  DEPENDS EIGEN3
)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})

# Core: protocol codec, calibration, limits, watchdogs, estimator, emulator. No ROS.
set(RIG_CODEC_SOURCES src/protocol.cpp src/sequence_tracker.cpp)
add_library(rig_driver_core
  ${RIG_CODEC_SOURCES}
  src/calibration.cpp
  src/command_limiter.cpp
  src/safety_supervisor.cpp
  src/state_estimator.cpp
  src/rig_driver_core.cpp
  src/fault_injector.cpp
  src/rig_emulator.cpp
)
# trailer_dynamics only (no ROS libraries in the core).
find_package(trailer_dynamics REQUIRED)
target_link_libraries(rig_driver_core ${trailer_dynamics_LIBRARIES})

install(TARGETS rig_driver_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch doc DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# Benchmarks (Google Benchmark).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_rig_codec benchmark/bench_rig_codec.cpp)
  target_link_libraries(bench_rig_codec rig_driver_core benchmark::benchmark)
endif()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  foreach(t protocol sequence_tracker calibration safety emulator closed_loop rig_gains)
    catkin_add_gtest(test_rig_${t} test/test_${t}.cpp)
    target_link_libraries(test_rig_${t} rig_driver_core gtest_main)
  endforeach()
  target_compile_definitions(test_rig_rig_gains PRIVATE
    GAINS_FILE="${PROJECT_SOURCE_DIR}/config/rig_gains.yaml")
  target_link_libraries(test_rig_rig_gains trailer_dynamics_params)

endif()
