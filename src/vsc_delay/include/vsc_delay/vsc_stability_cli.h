// The vsc_stability command-line tool (doc/interfaces.md) as a library function, so that the tests
// run it in-process. No ROS.
//
//   vsc_stability linear      --params F --speed U --json
//   vsc_stability equilibria  --params F --speed U --steer DELTA [--linear] --json
//   vsc_stability roots       --params F --speed U [--steer D] [--linear] --gains KV,KR --delay TAU
//                             [--count K] --json
//   vsc_stability zeta-max    --params F --speed U [--steer D] [--linear] --delay TAU --json
//   vsc_stability chart       ... --delay TAU --kv A:B:N --kr A:B:N --out chart.csv [--png P]
//   vsc_stability dcurves     ... --delay TAU [--zeta Z1,Z2,..] --kv A:B --kr A:B [--omega-max W]
//                             --out dcurves.csv
//   vsc_stability zeta-curve  ... --tau A:B:N --out zeta.csv [--png P] [--json]
//   vsc_stability phase-plane ... --gains KV,KR --delay TAU [--beta A:B:N] [--yaw A:B:N]
//                             [--duration T] --out traj.csv [--png P]
//   vsc_stability global-map  ... --delay TAU --kv A:B:N --kr A:B:N --out map.csv [--png P]
//   vsc_stability simulate    ... --gains KV,KR --delay TAU [--history V,R] [--initial V,R]
//                             [--duration T] --out sim.csv
// Exit 0 on success, 2 on bad arguments or parameters (the message names the flag or key),
// 1 on a numerical failure.
#pragma once

#include <ostream>

namespace vsc_delay {

int runVscStability(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace vsc_delay
