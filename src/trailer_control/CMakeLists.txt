cmake_minimum_required(VERSION 3.10)
project(trailer_control)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# Owned by the controller work (delay buffer, control law, node); the stability engine and the
# trailer_stability tool are in stability.cmake, included at the end.
find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs
  diagnostic_updater
  dynamic_reconfigure
  nodelet
  pluginlib
  roscpp
  trailer_dynamics
  trailer_msgs
)
find_package(Eigen3 REQUIRED)

generate_dynamic_reconfigure_options(cfg/Controller.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trailer_control_core trailer_control_stability
  CATKIN_DEPENDS diagnostic_msgs diagnostic_updater dynamic_reconfigure nodelet roscpp
                 trailer_dynamics trailer_msgs
  DEPENDS EIGEN3
)

include_directories(include ${EIGEN3_INCLUDE_DIRS})
include_directories(SYSTEM ${catkin_INCLUDE_DIRS})

# Core: delay buffer, the control law of eq. (15), the node's parameter struct. Eigen and the
# standard library only; it links trailer_dynamics_core (ParamMap, Range), not the ROS libraries.
set(TRAILER_DYNAMICS_CORE_LIBS ${catkin_LIBRARIES})
list(FILTER TRAILER_DYNAMICS_CORE_LIBS INCLUDE REGEX "trailer_dynamics_core")
add_library(trailer_control_core src/delay_buffer.cpp src/control_law.cpp
  src/controller_params.cpp)
target_link_libraries(trailer_control_core ${TRAILER_DYNAMICS_CORE_LIBS})

# ROS side: the controller (node and nodelet share ControllerNode).
add_library(trailer_control_ros src/controller_node.cpp)
add_dependencies(trailer_control_ros ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})
target_link_libraries(trailer_control_ros trailer_control_core ${catkin_LIBRARIES})

add_executable(trailer_controller nodes/trailer_controller.cpp)
target_link_libraries(trailer_controller trailer_control_ros ${catkin_LIBRARIES})

add_library(trailer_control_nodelet src/controller_nodelet.cpp)
target_link_libraries(trailer_control_nodelet trailer_control_ros ${catkin_LIBRARIES})

install(TARGETS trailer_control_core trailer_control_ros trailer_control_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(TARGETS trailer_controller RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_delay_buffer test/test_delay_buffer.cpp)
  target_link_libraries(test_delay_buffer trailer_control_core gtest_main)
  catkin_add_gtest(test_control_law test/test_control_law.cpp)
  target_link_libraries(test_control_law trailer_control_core gtest_main)
  catkin_add_gtest(test_controller_params test/test_controller_params.cpp)
  target_link_libraries(test_controller_params trailer_control_core gtest_main)
  # Closed loop around the simulator; the delayed case uses the stability engine.
  catkin_add_gtest(test_closed_loop test/test_closed_loop.cpp)
  target_link_libraries(test_closed_loop trailer_control_core trailer_control_stability gtest_main)
endif()

include(${PROJECT_SOURCE_DIR}/stability.cmake)
