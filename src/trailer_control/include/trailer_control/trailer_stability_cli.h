// The trailer_stability command-line tool as a library function (tools/trailer_stability.cpp is
// its main; the gtests call it in-process). Contract: doc/interfaces.md.
//
//   trailer_stability roots    --params F --speed V --gains PY,Ppsi1,Ppsi2 [--delay TAU]
//                              [--filter T_f] [--sample T_s] [--count K] [--json]
//   trailer_stability optimize --params F --speed V --ppsi2 P [--delay TAU] [--filter T_f]
//                              [--sample T_s] [--py A:B[:N]] [--ppsi1 A:B[:N]] [--json]
//   trailer_stability chart    --params F --speed V --ppsi2 P --py A:B:N --ppsi1 A:B:N
//                              [--delay TAU] [--filter T_f] [--sample T_s] --out chart.csv
//                              [--png chart.png] [--threads T] [--json]
//
// Values follow their flag (they may start with '-') or are attached with '='. Exit status 0 on
// success, 2 on bad arguments or parameters (the message names the flag or key), 1 on other
// failures. --json prints exactly one JSON object on `out`; progress and logs go to `err`.
#pragma once

#include <ostream>

namespace trailer_control {

int runTrailerStability(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace trailer_control
