cmake_minimum_required(VERSION 3.10)
project(delay_stability)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# ROS-free: Eigen, the standard library (POSIX for the helper processes) and sim_core
# (ParamError). The system file (library delay_stability_system) adds yaml-cpp, GiNaC and
# muparser, in its .cpp only; the dde_stability tool (library delay_stability_cli) sim_core's
# command-line and JSON layers.
find_package(catkin REQUIRED COMPONENTS sim_core)
find_package(Eigen3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GINAC REQUIRED ginac)
pkg_check_modules(MUPARSER REQUIRED muparser)
pkg_check_modules(YAMLCPP REQUIRED yaml-cpp)
# The Python module (import delay_stability): python/delay_stability (setup.py) and its compiled
# part delay_stability._delay_stability (pybind11, below), under the pinned /usr/bin/python3.
find_package(pybind11 CONFIG REQUIRED)
catkin_python_setup()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME} ${PROJECT_NAME}_system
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
  src/multi_delay_analysis.cpp
  src/multi_delay_dde.cpp
  src/parallel_for.cpp
  src/sampled_spectrum.cpp
  src/tool_process.cpp
)
add_dependencies(${PROJECT_NAME} ${catkin_EXPORTED_TARGETS})
target_link_libraries(${PROJECT_NAME} ${sim_core_LIBRARIES} Threads::Threads)

# The YAML system file: GiNaC derives, muparser evaluates (src/system_file.cpp).
add_library(${PROJECT_NAME}_system src/system_file.cpp)
target_include_directories(${PROJECT_NAME}_system SYSTEM PRIVATE ${GINAC_INCLUDE_DIRS}
  ${MUPARSER_INCLUDE_DIRS} ${YAMLCPP_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME}_system ${PROJECT_NAME} ${GINAC_LIBRARIES}
  ${MUPARSER_LIBRARIES} ${YAMLCPP_LIBRARIES})

# The dde_stability tool as library functions (one file per command, tested in-process) and its
# main.
add_library(${PROJECT_NAME}_cli
  src/dde_cli_boundary.cpp
  src/dde_cli_chart.cpp
  src/dde_cli_delay_margin.cpp
  src/dde_cli_margin_chart.cpp
  src/dde_cli_roots.cpp
  src/dde_stability_cli.cpp
)
target_link_libraries(${PROJECT_NAME}_cli ${PROJECT_NAME}_system ${sim_core_LIBRARIES})
add_executable(dde_stability tools/dde_stability.cpp)
target_link_libraries(dde_stability ${PROJECT_NAME}_cli)

install(TARGETS ${PROJECT_NAME} ${PROJECT_NAME}_cli ${PROJECT_NAME}_system
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
# The plots (found through findToolScript): the margin map of trailer_stability, vsc_stability
# and dde_stability margin-chart; the chart and boundary of dde_stability.
catkin_install_python(PROGRAMS scripts/plot_dde_chart.py scripts/plot_margin.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS dde_stability RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# The compiled part of the Python module, next to the package's __init__.py in the devel space
# (catkin's __init__.py there extends the package path to python/) and in the install space.
# (pybind11::module, as pybind11_add_module makes it, without link-time optimisation.)
add_library(${PROJECT_NAME}_python MODULE src/python_module.cpp)
target_link_libraries(${PROJECT_NAME}_python PRIVATE pybind11::module ${PROJECT_NAME}_system)
set_target_properties(${PROJECT_NAME}_python PROPERTIES
  PREFIX "" OUTPUT_NAME _${PROJECT_NAME} SUFFIX "${PYTHON_MODULE_EXTENSION}"
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(TARGETS ${PROJECT_NAME}_python LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
# The example: paper 003's Fig. 3 from Python (rosrun delay_stability paper003_fig3.py).
catkin_install_python(PROGRAMS examples/paper003_fig3.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# The example system files (rosrun delay_stability dde_stability roots --system ...).
install(DIRECTORY systems DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# Benchmark (Google Benchmark): the low-rank multi-delay engine against the full collocation.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_multi_delay_dde benchmark/bench_multi_delay_dde.cpp)
  target_link_libraries(bench_multi_delay_dde ${PROJECT_NAME}_system benchmark::benchmark)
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
  catkin_add_gtest(test_multi_delay_analysis test/test_multi_delay_analysis.cpp)
  target_link_libraries(test_multi_delay_analysis ${PROJECT_NAME} gtest_main)
  catkin_add_gtest(test_system_file test/test_system_file.cpp)
  target_compile_definitions(test_system_file PRIVATE
    SYSTEMS_DIR="${PROJECT_SOURCE_DIR}/systems")
  target_link_libraries(test_system_file ${PROJECT_NAME}_system gtest_main)
  catkin_add_gtest(test_dde_stability_cli test/test_dde_stability_cli.cpp)
  target_compile_definitions(test_dde_stability_cli PRIVATE
    SYSTEMS_DIR="${PROJECT_SOURCE_DIR}/systems")
  target_link_libraries(test_dde_stability_cli ${PROJECT_NAME}_cli gtest_main)
  catkin_add_nosetests(test/test_python_module.py DEPENDENCIES ${PROJECT_NAME}_python)
endif()
