// rig_rt: the rig's real-time program (see rig_rt/rt_program.h and doc/rig_rt.md).
#include <cstdio>
#include <stdexcept>

#include "rig_rt/rt_program.h"

int main(int argc, char** argv) {
  rig_rt::ProgramOptions o;
  try {
    o = rig_rt::parseOptions(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "rig_rt: %s\n\n%s", e.what(), rig_rt::usage());
    return 2;
  }
  if (o.help) {
    std::fputs(rig_rt::usage(), stdout);
    return 0;
  }
  try {
    return rig_rt::runProgram(o);
  } catch (const std::exception& e) {
    // Caught so that the stack unwinds: the HAL's destructor leaves the servo at neutral and
    // (NiFpgaHal) limp. An uncaught exception may end the program without unwinding.
    std::fprintf(stderr, "rig_rt: runtime failure: %s\n", e.what());
    return 1;
  }
}
