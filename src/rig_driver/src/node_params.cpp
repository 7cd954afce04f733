#include "rig_driver/node_params.h"

namespace rig_driver {

using trailer_dynamics::checkedInt;
using trailer_dynamics::checkedParam;
using trailer_dynamics::ParamMap;
using trailer_dynamics::Range;
using trailer_dynamics::textParam;

DriverNodeParams driverNodeParamsFromMap(const ParamMap& m) {
  DriverNodeParams p;
  p.core = driverConfigFromMap(m);
  p.local_host = textParam(m, "local_host", p.local_host);
  p.local_port = checkedInt(m, "local_port", 0, 65535, p.local_port);
  p.rig_host = textParam(m, "rig_host", p.rig_host);
  p.rig_port = checkedInt(m, "rig_port", 1, 65535, p.rig_port);
  p.keepalive_period =
      checkedParam(m, "keepalive_period", Range::closed(0.001, 0.1), p.keepalive_period);
  p.frame_id = textParam(m, "frame_id", p.frame_id);
  p.child_frame_id = textParam(m, "child_frame_id", p.child_frame_id);
  p.publish_tf = checkedParam(m, "publish_tf", Range::closed(0, 1), p.publish_tf) != 0.0;
  p.calibration_duration =
      checkedParam(m, "calibration_duration", Range::closed(0.05, 60.0), p.calibration_duration);
  p.calibration_max_spread =
      checkedParam(m, "calibration_max_spread", Range::positive(), p.calibration_max_spread);
  p.calibrate_y = checkedParam(m, "calibrate_y", Range::closed(0, 1), p.calibrate_y) != 0.0;
  p.loss_warn = checkedParam(m, "loss_warn", Range::closed(0.0, 1.0), p.loss_warn);
  p.latency_warn = checkedParam(m, "latency_warn", Range::positive(), p.latency_warn);
  return p;
}

EmulatorNodeParams emulatorNodeParamsFromMap(const ParamMap& m) {
  EmulatorNodeParams p;
  p.core = emulatorConfigFromMap(m);
  p.rig_host = textParam(m, "rig_host", p.rig_host);
  p.rig_port = checkedInt(m, "rig_port", 1, 65535, p.rig_port);
  p.driver_host = textParam(m, "driver_host", p.driver_host);
  p.driver_port = checkedInt(m, "driver_port", 1, 65535, p.driver_port);
  p.truth_every = checkedInt(m, "truth_every", 1, 100000, p.truth_every);
  return p;
}

}  // namespace rig_driver
