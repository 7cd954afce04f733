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
  std_msgs
  std_srvs
  tf2_ros
  trailer_dynamics
  trailer_msgs
)
find_package(Eigen3 REQUIRED)

generate_dynamic_reconfigure_options(cfg/DriverReconfigure.cfg cfg/EmulatorReconfigure.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES rig_driver_core rig_driver_udp
  CATKIN_DEPENDS diagnostic_msgs diagnostic_updater dynamic_reconfigure geometry_msgs nav_msgs
    roscpp sensor_msgs std_msgs std_srvs tf2_ros trailer_dynamics trailer_msgs
  DEPENDS EIGEN3
)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})

# The core links trailer_dynamics' core only (no ROS library), whichever way it was found.
set(TD_CORE "")
set(TD_PARAMS "")
foreach(lib ${trailer_dynamics_LIBRARIES})
  if(lib MATCHES "trailer_dynamics_core")
    set(TD_CORE ${lib})
  elseif(lib MATCHES "trailer_dynamics_params")
    set(TD_PARAMS ${lib})
  endif()
endforeach()

# Core: protocol codec, calibration, limits, watchdogs, estimator, emulator, node parameter
# structs. Eigen and std only.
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
  src/node_params.cpp
)
target_link_libraries(rig_driver_core ${TD_CORE})

# POSIX UDP socket (no ROS).
add_library(rig_driver_udp src/udp_socket.cpp)

add_executable(rig_driver_node src/rig_driver_node.cpp)
set_target_properties(rig_driver_node PROPERTIES OUTPUT_NAME rig_driver PREFIX "")
target_link_libraries(rig_driver_node rig_driver_core rig_driver_udp ${catkin_LIBRARIES})
add_dependencies(rig_driver_node ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})

add_executable(rig_emulator_node src/rig_emulator_node.cpp)
set_target_properties(rig_emulator_node PROPERTIES OUTPUT_NAME rig_emulator PREFIX "")
target_link_libraries(rig_emulator_node rig_driver_core rig_driver_udp ${catkin_LIBRARIES})
add_dependencies(rig_emulator_node ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})

catkin_install_python(PROGRAMS scripts/rig_calibrate
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(TARGETS rig_driver_core rig_driver_udp rig_driver_node rig_emulator_node
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch doc DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# Benchmarks (Google Benchmark): decoder throughput; loopback round trip.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_rig_codec benchmark/bench_rig_codec.cpp)
  target_link_libraries(bench_rig_codec rig_driver_core benchmark::benchmark)
  add_executable(bench_rig_round_trip benchmark/bench_rig_round_trip.cpp)
  target_link_libraries(bench_rig_round_trip rig_driver_core rig_driver_udp benchmark::benchmark
    pthread)
endif()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  foreach(t protocol sequence_tracker calibration safety emulator closed_loop rig_gains)
    catkin_add_gtest(test_rig_${t} test/test_${t}.cpp)
    target_link_libraries(test_rig_${t} rig_driver_core gtest_main)
  endforeach()
  target_compile_definitions(test_rig_rig_gains PRIVATE
    GAINS_FILE="${PROJECT_SOURCE_DIR}/config/rig_gains.yaml")
  target_link_libraries(test_rig_rig_gains ${TD_PARAMS})

  # libFuzzer target for the decoder, built with clang and run for a bounded time by a gtest.
  include(${PROJECT_SOURCE_DIR}/fuzz/fuzz.cmake)

  add_rostest(test/rig_closed_loop.test)
  add_rostest(test/rig_loss.test)
  add_rostest(test/rig_link_drop.test)
  #RT add_rostest(test/rig_calibrate.test)
endif()
