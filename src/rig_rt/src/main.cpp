// rig_rt: the rig's real-time program (see rig_rt/rt_program.h and doc/rig_rt.md).
#include "rig_rt/rt_program.h"

int main(int argc, char** argv) { return rig_rt::programMain(argc, argv); }
