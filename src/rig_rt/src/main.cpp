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
  return rig_rt::runProgram(o);
}
