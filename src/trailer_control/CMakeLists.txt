cmake_minimum_required(VERSION 3.10)
project(trailer_control)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# Owned by the controller work (delay buffer, control law, node); the stability engine and the
# trailer_stability tool are in stability.cmake, included at the end.
find_package(catkin REQUIRED COMPONENTS trailer_dynamics)
find_package(Eigen3 REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trailer_control_stability
  CATKIN_DEPENDS trailer_dynamics
  DEPENDS EIGEN3
)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})

install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

include(${PROJECT_SOURCE_DIR}/stability.cmake)
