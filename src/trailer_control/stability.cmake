# The car-trailer stability assembly (paper 000's loop on delay_stability's engine: spectra,
# charts, optimal gains, D-boundaries and delay margins) and the trailer_stability command-line
# tool. Included from CMakeLists.txt. No ROS includes.
# ROS-free (checked by scripts/check_core_ros_free.py): delay_stability, trailer_model, sim_core.
add_library(${PROJECT_NAME}_stability
  src/trailer_boundary.cpp
  src/trailer_stability.cpp
)
find_package(Threads REQUIRED)
target_link_libraries(${PROJECT_NAME}_stability ${delay_stability_LIBRARIES}
  ${trailer_model_LIBRARIES} ${sim_core_LIBRARIES} Threads::Threads)

# The command-line tool as a library function (tested in-process) and its main; it reads the
# vehicle files (sim_core's YAML library).
add_library(${PROJECT_NAME}_stability_cli src/trailer_stability_cli.cpp)
target_link_libraries(${PROJECT_NAME}_stability_cli ${PROJECT_NAME}_stability
  ${sim_core_YAML_LIBRARIES})
add_executable(trailer_stability tools/trailer_stability.cpp)
target_link_libraries(trailer_stability ${PROJECT_NAME}_stability_cli)

install(TARGETS ${PROJECT_NAME}_stability ${PROJECT_NAME}_stability_cli
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(TARGETS trailer_stability RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS scripts/plot_chart.py scripts/stability_figures.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Benchmarks (Google Benchmark), printed figures; built when the library is found
# (CMakeLists.txt runs find_package(benchmark QUIET) before including this file).
if(benchmark_FOUND)
  add_executable(bench_dde_roots benchmark/bench_dde_roots.cpp)
  target_link_libraries(bench_dde_roots ${PROJECT_NAME}_stability benchmark::benchmark)
  add_executable(bench_stability_chart benchmark/bench_stability_chart.cpp)
  target_link_libraries(bench_stability_chart ${PROJECT_NAME}_stability benchmark::benchmark)
  add_executable(bench_boundary benchmark/bench_boundary.cpp)
  target_link_libraries(bench_boundary ${PROJECT_NAME}_stability benchmark::benchmark)
  install(TARGETS bench_boundary bench_dde_roots bench_stability_chart
    RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_dde_roots_trailer test/test_dde_roots_trailer.cpp)
  target_link_libraries(test_dde_roots_trailer ${PROJECT_NAME}_stability gtest_main)
  catkin_add_gtest(test_trailer_stability test/test_trailer_stability.cpp)
  target_compile_definitions(test_trailer_stability PRIVATE
    VEHICLE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/../trailer_dynamics/config"
    SYSTEMS_DIR="${PROJECT_SOURCE_DIR}/../delay_stability/systems")
  target_include_directories(test_trailer_stability SYSTEM PRIVATE ${sim_testing_INCLUDE_DIRS})
  target_link_libraries(test_trailer_stability ${PROJECT_NAME}_stability_cli gtest_main)
endif()

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_d_boundary test/test_d_boundary.cpp)
  target_compile_definitions(test_d_boundary PRIVATE
    VEHICLE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/../trailer_dynamics/config")
  target_include_directories(test_d_boundary SYSTEM PRIVATE ${sim_testing_INCLUDE_DIRS})
  target_link_libraries(test_d_boundary ${PROJECT_NAME}_stability_cli gtest_main)
endif()
