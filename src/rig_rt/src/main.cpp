// rig_rt: the rig's real-time program (see rig_rt/rt_program.h and doc/rig_rt.md).
#include <cstdio>
#include <exception>

#include "rig_rt/rt_program.h"

int main(int argc, char** argv) {
  try {
    return rig_rt::programMain(argc, argv);
  } catch (const std::exception& e) {
    // Caught so that the stack unwinds: the HAL's destructor leaves the servo at neutral and
    // (NiFpgaHal) limp. An uncaught exception may end the program without unwinding.
    std::fprintf(stderr, "rig_rt: runtime failure: %s\n", e.what());
    return 1;
  }
}
