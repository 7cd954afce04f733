cmake_minimum_required(VERSION 3.10)
project(vsc_delay)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS
  delay_stability
  dynamic_reconfigure
  geometry_msgs
  nav_msgs
  roscpp
  sim_core
  sim_ros
  std_msgs
  std_srvs
  tf2_ros
  trailer_msgs
)
find_package(Eigen3 REQUIRED)
find_package(Threads REQUIRED)

generate_dynamic_reconfigure_options(cfg/VscPlant.cfg cfg/VscController.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_cli ${PROJECT_NAME}_core ${PROJECT_NAME}_ros
  CATKIN_DEPENDS delay_stability dynamic_reconfigure geometry_msgs nav_msgs roscpp sim_core sim_ros
                 std_msgs std_srvs tf2_ros trailer_msgs
  DEPENDS EIGEN3
)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})

# Core: tyres, bicycle model, equilibria, closed forms, D-subdivision, delayed simulation, decay
# optimum, charts, the delayed controller and the plant model. Eigen and the standard library only
# (no ROS includes); delay_stability's root engine and sim_core's parameters and delay buffer.
add_library(${PROJECT_NAME}_core
  src/bicycle_model.cpp
  src/d_subdivision.cpp
  src/decay_optimum.cpp
  src/delayed_simulation.cpp
  src/gain_chart.cpp
  src/linear_analysis.cpp
  src/tyre.cpp
  src/vsc_margin.cpp
  src/vsc_params.cpp
  src/vsc_plant.cpp
  src/yaw_moment_controller.cpp
)
target_link_libraries(${PROJECT_NAME}_core ${delay_stability_LIBRARIES} ${sim_core_LIBRARIES}
  Threads::Threads)

# The vsc_stability tool as a library function (tested in-process) and its executable.
add_library(${PROJECT_NAME}_cli src/vsc_stability_cli.cpp)
# The plot scripts (plot_vsc.py here, delay_stability's generic plot_margin.py) are found beside
# the installed tool at run time (delay_stability/tool_process.h).
target_link_libraries(${PROJECT_NAME}_cli ${PROJECT_NAME}_core ${sim_core_YAML_LIBRARIES})
add_executable(vsc_stability nodes/vsc_stability.cpp)
target_link_libraries(vsc_stability ${PROJECT_NAME}_cli)

# ROS side: the plant and controller node classes (parameters, topics, dynamic_reconfigure; the
# work is in the core), and their thin mains in nodes/.
add_library(${PROJECT_NAME}_ros src/controller_node.cpp src/plant_node.cpp)
add_dependencies(${PROJECT_NAME}_ros ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})
target_link_libraries(${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES})
add_executable(vsc_plant nodes/vsc_plant.cpp)
target_link_libraries(vsc_plant ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
add_executable(vsc_controller nodes/vsc_controller.cpp)
target_link_libraries(vsc_controller ${PROJECT_NAME}_ros ${catkin_LIBRARIES})

install(TARGETS ${PROJECT_NAME}_cli ${PROJECT_NAME}_core ${PROJECT_NAME}_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(TARGETS vsc_controller vsc_plant vsc_stability
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
catkin_install_python(PROGRAMS scripts/plot_vsc.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(PROGRAMS scripts/make_figures.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Benchmarks (Google Benchmark): plain executables bench_*.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_vsc_chart benchmark/bench_vsc_chart.cpp)
  target_link_libraries(bench_vsc_chart ${PROJECT_NAME}_core ${sim_core_YAML_LIBRARIES}
    benchmark::benchmark)
  add_executable(bench_vsc_phase_plane benchmark/bench_vsc_phase_plane.cpp)
  target_link_libraries(bench_vsc_phase_plane ${PROJECT_NAME}_core ${sim_core_YAML_LIBRARIES}
    benchmark::benchmark)
  install(TARGETS bench_vsc_chart bench_vsc_phase_plane RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_vsc_model test/test_vsc_model.cpp)
  target_compile_definitions(test_vsc_model PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  target_link_libraries(test_vsc_model ${PROJECT_NAME}_core ${sim_core_YAML_LIBRARIES} gtest_main)
  catkin_add_gtest(test_vsc_analysis test/test_vsc_analysis.cpp)
  target_compile_definitions(test_vsc_analysis PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
    SYSTEMS_DIR="${PROJECT_SOURCE_DIR}/../delay_stability/systems")
  target_link_libraries(test_vsc_analysis ${PROJECT_NAME}_core ${sim_core_YAML_LIBRARIES} gtest_main)
  catkin_add_gtest(test_vsc_controller test/test_vsc_controller.cpp)
  target_link_libraries(test_vsc_controller ${PROJECT_NAME}_core ${sim_core_YAML_LIBRARIES} gtest_main)
  target_compile_definitions(test_vsc_controller PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  catkin_add_gtest(test_vsc_cli test/test_vsc_cli.cpp)
  target_compile_definitions(test_vsc_cli PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  target_link_libraries(test_vsc_cli ${PROJECT_NAME}_cli gtest_main)

  find_package(rostest REQUIRED)
  find_package(sim_testing REQUIRED)
  target_include_directories(test_vsc_cli SYSTEM PRIVATE ${sim_testing_INCLUDE_DIRS})
  add_rostest_gtest(test_vsc_closed_loop test/vsc_closed_loop_decay.test test/test_vsc_closed_loop.cpp)
  target_include_directories(test_vsc_closed_loop SYSTEM PRIVATE ${sim_testing_INCLUDE_DIRS})
  target_link_libraries(test_vsc_closed_loop ${PROJECT_NAME}_core ${sim_core_YAML_LIBRARIES}
    ${catkin_LIBRARIES})
  add_dependencies(test_vsc_closed_loop vsc_plant vsc_controller)
  add_rostest_gtest(test_vsc_plant_node test/vsc_plant_contract.test test/test_vsc_plant_node.cpp)
  target_include_directories(test_vsc_plant_node SYSTEM PRIVATE ${sim_testing_INCLUDE_DIRS})
  target_link_libraries(test_vsc_plant_node ${catkin_LIBRARIES})
  add_dependencies(test_vsc_plant_node vsc_plant)
  add_rostest_gtest(test_vsc_controller_node test/vsc_controller_contract.test
    test/test_vsc_controller_node.cpp)
  target_include_directories(test_vsc_controller_node SYSTEM PRIVATE ${sim_testing_INCLUDE_DIRS})
  target_link_libraries(test_vsc_controller_node ${PROJECT_NAME}_core ${sim_core_YAML_LIBRARIES}
    ${catkin_LIBRARIES})
  add_dependencies(test_vsc_controller_node vsc_controller)
endif()

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_vsc_margin test/test_vsc_margin.cpp)
  target_compile_definitions(test_vsc_margin PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  target_include_directories(test_vsc_margin SYSTEM PRIVATE ${sim_testing_INCLUDE_DIRS})
  target_link_libraries(test_vsc_margin ${PROJECT_NAME}_cli gtest_main)
endif()
