# extra catkin-only tests (fuzzer, standalone build, load)
