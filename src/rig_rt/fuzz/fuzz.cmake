# Builds fuzz_rig_controller with clang (libFuzzer + AddressSanitizer + UBSan) from rig_rt's
# portable sources and registers ${PROJECT_NAME}_test_fuzz_controller: a gtest that runs it for a
# fixed number of inputs from seed 1 (cache variable rig_rt_FUZZ_RUNS) on a copy of the seed
# corpus: the same work under any load, so no heavy-test lock. Skipped with a warning when clang or its fuzzer runtime is missing
# (scripts/deb-packages.txt lists clang and libclang-rt-14-dev).
# sim_core_find_libfuzzer (sim_core's cmake/sim_core-extras.cmake, plain CMake): through catkin
# here, by path where sim_core is not a catkin package of the build.
if(NOT COMMAND sim_core_find_libfuzzer)
  include(${RIG_RT_SIM_CORE_DIR}/cmake/sim_core-extras.cmake)
endif()
sim_core_find_libfuzzer(RIG_RT)
set(${PROJECT_NAME}_FUZZ_RUNS 150000 CACHE STRING
  "inputs the RigController fuzzer runs in the tests (about 20 s alone on the 2-core machine)")

if(RIG_RT_FUZZ_FOUND)
  set(RIG_RT_FUZZ_BIN ${CMAKE_CURRENT_BINARY_DIR}/fuzz_rig_controller)
  set(RIG_RT_FUZZ_SOURCES
    ${PROJECT_SOURCE_DIR}/fuzz/fuzz_rig_controller.cpp
    ${PROJECT_SOURCE_DIR}/src/config.cpp
    ${PROJECT_SOURCE_DIR}/src/link_key.cpp
    ${PROJECT_SOURCE_DIR}/src/protocol.cpp
    ${PROJECT_SOURCE_DIR}/src/rig_controller.cpp
    ${PROJECT_SOURCE_DIR}/src/secure_link.cpp
    ${PROJECT_SOURCE_DIR}/src/sequence_tracker.cpp)
  add_custom_command(OUTPUT ${RIG_RT_FUZZ_BIN}
    COMMAND ${RIG_RT_CLANGXX} -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined
      -fno-sanitize-recover=undefined -I${PROJECT_SOURCE_DIR}/include ${RIG_RT_FUZZ_SOURCES}
      ${RIG_RT_SODIUM_LIBRARY} -o ${RIG_RT_FUZZ_BIN}
    DEPENDS ${RIG_RT_FUZZ_SOURCES}
    COMMENT "Building the RigController fuzzer with clang (libFuzzer, ASan, UBSan)"
    VERBATIM)
  add_custom_target(${PROJECT_NAME}_fuzz_controller DEPENDS ${RIG_RT_FUZZ_BIN})

  catkin_add_gtest(${PROJECT_NAME}_test_fuzz_controller fuzz/fuzz_runner_test.cpp)
  target_link_libraries(${PROJECT_NAME}_test_fuzz_controller gtest_main)
  add_dependencies(${PROJECT_NAME}_test_fuzz_controller ${PROJECT_NAME}_fuzz_controller)
  target_compile_definitions(${PROJECT_NAME}_test_fuzz_controller PRIVATE
    FUZZ_BIN="${RIG_RT_FUZZ_BIN}"
    FUZZ_SEEDS="${PROJECT_SOURCE_DIR}/fuzz/corpus"
    FUZZ_WORK="${CMAKE_CURRENT_BINARY_DIR}/fuzz_work"
    FUZZ_RUNS=${${PROJECT_NAME}_FUZZ_RUNS} FUZZ_MAX_SECONDS=600)
else()
  message(WARNING "${PROJECT_NAME}: clang++ or libclang_rt.fuzzer not found; the RigController "
                  "fuzz test is not built (install clang and libclang-rt-14-dev)")
endif()
