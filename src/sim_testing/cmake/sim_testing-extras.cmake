# sim_testing_add_heavy_rostest(<file.test> [DEPENDENCIES <targets>...])
#
# Registers a rostest like add_rostest(), run whole under the machine-wide lock of the heavy tests
# (flock on SIM_TESTING_HEAVY_LOCK): the master, the nodes and the test wait for the lock
# together. Two test runs on one machine then take turns for their timing-sensitive tests (the
# rig link's watchdog and e-stop timings, rig_rt's load test, the Slurm test, the long fuzzers)
# instead of starving each other. The lock file is the one those tests take themselves.
set(SIM_TESTING_HEAVY_LOCK "/tmp/trailer_suite_heavy.lock")

function(sim_testing_add_heavy_rostest file)
  cmake_parse_arguments(_heavy "" "" "DEPENDENCIES" ${ARGN})
  if(_heavy_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "sim_testing_add_heavy_rostest(${file}): unknown arguments "
      "'${_heavy_UNPARSED_ARGUMENTS}' (allowed: DEPENDENCIES <targets>)")
  endif()
  find_program(SIM_TESTING_FLOCK flock)
  find_program(SIM_TESTING_ROSTEST rostest)
  if(NOT SIM_TESTING_FLOCK OR NOT SIM_TESTING_ROSTEST)
    message(FATAL_ERROR "sim_testing_add_heavy_rostest needs flock (util-linux) and rostest "
      "(python3-rostest); found flock='${SIM_TESTING_FLOCK}' rostest='${SIM_TESTING_ROSTEST}'")
  endif()
  get_filename_component(_file ${file} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT EXISTS ${_file})
    message(FATAL_ERROR "sim_testing_add_heavy_rostest: no rostest file '${_file}'")
  endif()
  # The test name and result file as add_rostest() makes them (path below the package, '/' -> '_').
  file(RELATIVE_PATH _name ${PROJECT_SOURCE_DIR} ${_file})
  string(REPLACE "/" "_" _name ${_name})
  get_filename_component(_output_name ${_name} NAME_WE)
  set(_output_name "${_output_name}.xml")
  string(CONCAT cmd "${SIM_TESTING_FLOCK} ${SIM_TESTING_HEAVY_LOCK} ${PYTHON_EXECUTABLE} "
    "${SIM_TESTING_ROSTEST} --pkgdir=${PROJECT_SOURCE_DIR} --package=${PROJECT_NAME}"
    " --results-filename ${_output_name} --results-base-dir \"${CATKIN_TEST_RESULTS_DIR}\" ${_file}")
  catkin_run_tests_target("rostest" ${_name} "rostest-${_output_name}" COMMAND ${cmd}
    DEPENDENCIES ${_heavy_DEPENDENCIES})
endfunction()
