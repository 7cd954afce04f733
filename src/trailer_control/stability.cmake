# Stability engine (rank-one delayed roots, car-trailer stability analysis) and the
# trailer_stability command-line tool. Included from CMakeLists.txt.

# Engine: no ROS. Eigen, the standard library and trailer_dynamics' core (model, ParamMap) and
# parameter-file libraries only (filtered out of catkin_LIBRARIES, which also holds roscpp).
set(TRAILER_STABILITY_DEP_LIBS ${catkin_LIBRARIES})
list(FILTER TRAILER_STABILITY_DEP_LIBS INCLUDE REGEX "trailer_dynamics_(core|params)")
add_library(trailer_control_stability
  src/dde_roots.cpp
  src/trailer_stability.cpp
)
target_link_libraries(trailer_control_stability ${TRAILER_STABILITY_DEP_LIBS})
add_dependencies(trailer_control_stability ${catkin_EXPORTED_TARGETS})
find_package(Threads REQUIRED)
target_link_libraries(trailer_control_stability Threads::Threads)

install(TARGETS trailer_control_stability
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_dde_roots test/test_dde_roots.cpp)
  target_link_libraries(test_dde_roots trailer_control_stability gtest_main)
endif()
