cmake_minimum_required(VERSION 3.10)
project(trailer_dynamics)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAMLCPP REQUIRED yaml-cpp)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES trailer_dynamics_core trailer_dynamics_params
  DEPENDS EIGEN3 YAMLCPP
)

include_directories(include ${EIGEN3_INCLUDE_DIRS})

# Core: the model, its linearisation and the simulator. Eigen and the standard library only.
add_library(trailer_dynamics_core
  src/param_map.cpp
  src/car_trailer_params.cpp
  src/car_trailer_model.cpp
  src/car_trailer_simulator.cpp
)

# Parameter files (YAML) for the command-line tools.
add_library(trailer_dynamics_params src/param_file.cpp)
target_include_directories(trailer_dynamics_params SYSTEM PRIVATE ${YAMLCPP_INCLUDE_DIRS})
target_link_libraries(trailer_dynamics_params trailer_dynamics_core ${YAMLCPP_LIBRARIES})

install(TARGETS trailer_dynamics_core trailer_dynamics_params
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# Benchmarks (Google Benchmark): built always, run by scripts/run_benchmarks.sh.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_car_trailer_model benchmark/bench_car_trailer_model.cpp)
  target_link_libraries(bench_car_trailer_model trailer_dynamics_core benchmark::benchmark)
endif()

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_car_trailer_model test/test_car_trailer_model.cpp)
  target_link_libraries(test_car_trailer_model trailer_dynamics_core gtest_main)
  catkin_add_gtest(test_param_file test/test_param_file.cpp)
  target_compile_definitions(test_param_file PRIVATE CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  target_link_libraries(test_param_file trailer_dynamics_params gtest_main)
endif()
