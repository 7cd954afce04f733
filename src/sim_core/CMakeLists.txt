cmake_minimum_required(VERSION 3.10)
project(sim_core)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# ROS-free: the standard library and yaml-cpp only.
find_package(catkin REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAMLCPP REQUIRED yaml-cpp)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}
)

include_directories(include)

# Parameter maps and YAML parameter files, the delay buffer (rk4.h is header-only).
add_library(${PROJECT_NAME} src/delay_buffer.cpp src/param_file.cpp src/param_map.cpp)
target_include_directories(${PROJECT_NAME} SYSTEM PRIVATE ${YAMLCPP_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME} ${YAMLCPP_LIBRARIES})

install(TARGETS ${PROJECT_NAME}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_delay_buffer test/test_delay_buffer.cpp)
  target_link_libraries(test_delay_buffer ${PROJECT_NAME} gtest_main)
  catkin_add_gtest(test_param_map test/test_param_map.cpp)
  target_link_libraries(test_param_map ${PROJECT_NAME} gtest_main)
  # The header-only command-line and JSON layers (cli.h on CLI11, json.h on nlohmann-json).
  catkin_add_gtest(test_cli test/test_cli.cpp)
  target_link_libraries(test_cli gtest_main)
  catkin_add_gtest(test_json test/test_json.cpp)
  target_link_libraries(test_json gtest_main)
endif()
