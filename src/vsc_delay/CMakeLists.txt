cmake_minimum_required(VERSION 3.10)
project(vsc_delay)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS trailer_dynamics trailer_control)
find_package(Eigen3 REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES vsc_delay_core
  CATKIN_DEPENDS trailer_dynamics trailer_control
  DEPENDS EIGEN3
)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})

# Core: tyres, bicycle model, equilibria, closed forms, D-subdivision, delayed simulation.
# Eigen and the standard library only (no ROS).
add_library(vsc_delay_core
  src/tyre.cpp
  src/vsc_params.cpp
  src/bicycle_model.cpp
  src/linear_analysis.cpp
  src/d_subdivision.cpp
  src/delayed_simulation.cpp
  src/decay_optimum.cpp
  src/gain_chart.cpp
)
find_package(Threads REQUIRED)
target_link_libraries(vsc_delay_core trailer_control_stability trailer_dynamics_core
  Threads::Threads)

# The vsc_stability tool as a library function (tested in-process) and its executable.
add_library(vsc_delay_cli src/vsc_stability_cli.cpp)
target_compile_definitions(vsc_delay_cli PRIVATE VSC_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
target_link_libraries(vsc_delay_cli vsc_delay_core trailer_dynamics_params)
add_executable(vsc_stability nodes/vsc_stability.cpp)
target_link_libraries(vsc_stability vsc_delay_cli)

install(TARGETS vsc_delay_core vsc_delay_cli vsc_stability
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_vsc_model test/test_vsc_model.cpp)
  target_compile_definitions(test_vsc_model PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  target_link_libraries(test_vsc_model vsc_delay_core trailer_dynamics_params gtest_main)
  catkin_add_gtest(test_vsc_analysis test/test_vsc_analysis.cpp)
  target_compile_definitions(test_vsc_analysis PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  target_link_libraries(test_vsc_analysis vsc_delay_core trailer_dynamics_params gtest_main)
  catkin_add_gtest(test_vsc_cli test/test_vsc_cli.cpp)
  target_compile_definitions(test_vsc_cli PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  target_link_libraries(test_vsc_cli vsc_delay_cli gtest_main)
endif()
