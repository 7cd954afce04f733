# Builds fuzz_decoder with clang (libFuzzer + AddressSanitizer + UBSan) from the codec and
# driver-core sources, and registers test_rig_fuzz_decoder: a gtest that runs it for a fixed
# number of inputs from seed 1 (cache variable rig_driver_FUZZ_RUNS) on a copy of the seed
# corpus. Skipped with a warning when
# clang or its fuzzer runtime is missing (scripts/deb-packages.txt lists clang and
# libclang-rt-14-dev).
sim_core_find_libfuzzer(RIG)  # sim_core's cmake/sim_core-extras.cmake (through catkin)
set(${PROJECT_NAME}_FUZZ_RUNS 2400000 CACHE STRING
  "inputs the decoder fuzzer runs in the tests (about 20 s alone on the 2-core machine)")

# sim_core's param_map.cpp and rig_rt's codec are compiled in from their source trees (same
# workspace).
if(RIG_FUZZ_FOUND AND EXISTS "${sim_core_SOURCE_PREFIX}/src/param_map.cpp"
   AND EXISTS "${rig_rt_SOURCE_PREFIX}/src/protocol.cpp")
  set(RIG_FUZZ_BIN ${CMAKE_CURRENT_BINARY_DIR}/fuzz_decoder)
  set(RIG_FUZZ_SOURCES
    ${PROJECT_SOURCE_DIR}/fuzz/fuzz_decoder.cpp
    ${rig_rt_SOURCE_PREFIX}/src/link_key.cpp
    ${rig_rt_SOURCE_PREFIX}/src/protocol.cpp
    ${rig_rt_SOURCE_PREFIX}/src/secure_link.cpp
    ${rig_rt_SOURCE_PREFIX}/src/sequence_tracker.cpp
    ${PROJECT_SOURCE_DIR}/src/calibration.cpp
    ${PROJECT_SOURCE_DIR}/src/command_limiter.cpp
    ${PROJECT_SOURCE_DIR}/src/safety_supervisor.cpp
    ${PROJECT_SOURCE_DIR}/src/state_estimator.cpp
    ${PROJECT_SOURCE_DIR}/src/${PROJECT_NAME}_core.cpp
    ${sim_core_SOURCE_PREFIX}/src/param_map.cpp)
  set(RIG_FUZZ_INCLUDES)
  foreach(dir ${PROJECT_SOURCE_DIR}/include ${rig_rt_SOURCE_PREFIX}/include ${sim_core_INCLUDE_DIRS})
    list(APPEND RIG_FUZZ_INCLUDES -I${dir})
  endforeach()
  add_custom_command(OUTPUT ${RIG_FUZZ_BIN}
    COMMAND ${RIG_CLANGXX} -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined
      -fno-sanitize-recover=undefined ${RIG_FUZZ_INCLUDES} ${RIG_FUZZ_SOURCES} -lsodium -o ${RIG_FUZZ_BIN}
    DEPENDS ${RIG_FUZZ_SOURCES}
    COMMENT "Building the decoder fuzzer with clang (libFuzzer, ASan, UBSan)"
    VERBATIM)
  add_custom_target(rig_fuzz_decoder DEPENDS ${RIG_FUZZ_BIN})

  catkin_add_gtest(test_rig_fuzz_decoder ${rig_rt_SOURCE_PREFIX}/fuzz/fuzz_runner_test.cpp)
  target_link_libraries(test_rig_fuzz_decoder gtest_main)
  add_dependencies(test_rig_fuzz_decoder rig_fuzz_decoder)
  target_compile_definitions(test_rig_fuzz_decoder PRIVATE
    FUZZ_BIN="${RIG_FUZZ_BIN}"
    FUZZ_SEEDS="${PROJECT_SOURCE_DIR}/fuzz/corpus"
    FUZZ_WORK="${CMAKE_CURRENT_BINARY_DIR}/fuzz_work"
    FUZZ_RUNS=${${PROJECT_NAME}_FUZZ_RUNS} FUZZ_MAX_SECONDS=600)
else()
  message(WARNING "${PROJECT_NAME}: clang++, libclang_rt.fuzzer or the sim_core sources not "
                  "found; the decoder fuzz test is not built (install clang and libclang-rt-14-dev)")
endif()
