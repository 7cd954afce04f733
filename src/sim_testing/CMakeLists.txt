cmake_minimum_required(VERSION 3.10)
project(sim_testing)

# Header-only test helpers (include/sim_testing/) and a CMake function for rostests that take the
# heavy-test lock (cmake/sim_testing-extras.cmake), used by other packages' tests only.
find_package(catkin REQUIRED COMPONENTS roscpp)

catkin_package(
  INCLUDE_DIRS include
  CATKIN_DEPENDS roscpp
  CFG_EXTRAS ${PROJECT_NAME}-extras.cmake
)

install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # scripts/check_core_ros_free.py on the fixture packages of test/core_ros_free (built in
  # temporary workspaces; CATKIN_IGNORE keeps them out of this one).
  catkin_add_nosetests(test/test_core_ros_free.py TIMEOUT 600)
endif()
