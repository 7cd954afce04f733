cmake_minimum_required(VERSION 3.10)
project(delay_stability)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# ROS-free: Eigen, the standard library (POSIX for the helper processes) and sim_core
# (ParamError).
find_package(catkin REQUIRED COMPONENTS sim_core)
find_package(Eigen3 REQUIRED)
find_package(Threads REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}
  CATKIN_DEPENDS sim_core
  DEPENDS EIGEN3
)

include_directories(include)
include_directories(SYSTEM ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})

add_library(${PROJECT_NAME}
  src/boundary_io.cpp
  src/d_boundary.cpp
  src/dde_roots.cpp
  src/delay_margin.cpp
  src/eigenvalues.cpp
  src/grid_axis.cpp
  src/max_re_minimiser.cpp
  src/multi_delay_dde.cpp
  src/parallel_for.cpp
  src/sampled_spectrum.cpp
  src/tool_process.cpp
)
add_dependencies(${PROJECT_NAME} ${catkin_EXPORTED_TARGETS})
target_link_libraries(${PROJECT_NAME} ${sim_core_LIBRARIES} Threads::Threads)

install(TARGETS ${PROJECT_NAME}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
# The margin-map plot of trailer_stability and vsc_stability (found through findToolScript).
catkin_install_python(PROGRAMS scripts/plot_margin.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Benchmark (Google Benchmark): the low-rank multi-delay engine against the full collocation.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_multi_delay_dde benchmark/bench_multi_delay_dde.cpp)
  target_link_libraries(bench_multi_delay_dde ${PROJECT_NAME} benchmark::benchmark)
  install(TARGETS bench_multi_delay_dde RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_dde_roots test/test_dde_roots.cpp)
  target_link_libraries(test_dde_roots ${PROJECT_NAME} gtest_main)
  catkin_add_gtest(test_stability_kit test/test_stability_kit.cpp)
  target_link_libraries(test_stability_kit ${PROJECT_NAME} gtest_main)
  catkin_add_gtest(test_d_subdivision test/test_d_subdivision.cpp)
  target_link_libraries(test_d_subdivision ${PROJECT_NAME} gtest_main)
  catkin_add_gtest(test_multi_delay_dde test/test_multi_delay_dde.cpp)
  target_link_libraries(test_multi_delay_dde ${PROJECT_NAME} gtest_main)
  catkin_add_gtest(test_published_results test/test_published_results.cpp)
  target_link_libraries(test_published_results ${PROJECT_NAME} gtest_main)
endif()
