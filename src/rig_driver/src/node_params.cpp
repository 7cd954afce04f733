#include "rig_driver/node_params.h"

#include <cstdio>
#include <fstream>

namespace rig_driver {

using sim_core::checkedInt;
using sim_core::checkedParam;
using sim_core::ParamMap;
using sim_core::Range;
using sim_core::textParam;

DriverNodeParams driverNodeParamsFromMap(const ParamMap& m) {
  DriverNodeParams p;
  p.core = driverConfigFromMap(m);
  p.local_host = textParam(m, "local_host", p.local_host);
  p.local_port = checkedInt(m, "local_port", 0, 65535, p.local_port);
  p.rig_host = textParam(m, "rig_host", p.rig_host);
  p.rig_port = checkedInt(m, "rig_port", 0, 65535, p.rig_port);
  p.rig_port_file = textParam(m, "rig_port_file", p.rig_port_file);
  if (p.rig_port == 0 && p.rig_port_file.empty())
    throw sim_core::ParamError(
        "rig_port",
        "parameter 'rig_port' = 0: needs 'rig_port_file' (the file rig_rt writes "
        "with --port-file), or a port in [1, 65535]");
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
  // Read (calibration_file) and set (bound_port, the offsets) by the node itself.
  m.declare({"calibration_file", "bound_port"});
  sim_core::rejectUnknownKeys(m);
  return p;
}

int readPortFile(const std::string& path) {
  std::ifstream f(path);
  long port = 0;
  std::string rest;
  if (!(f >> port) || (f >> rest) || port < 1 || port > 65535) return 0;
  return static_cast<int>(port);
}

namespace {
// The fault/* keys through rig_rt's one reader of them.
FaultConfig faultsFromMap(const ParamMap& m, const std::string& prefix) {
  rig_rt::Config c;
  for (const auto& kv : m.numbers) {
    if (kv.first.compare(0, prefix.size(), prefix) == 0) {
      char b[64];
      std::snprintf(b, sizeof b, "%.17g", kv.second);
      c.setValue(kv.first, b);
    }
  }
  for (const auto& kv : m.text)
    if (kv.first.compare(0, prefix.size(), prefix) == 0) c.setValue(kv.first, kv.second);
  try {
    const FaultConfig f = rig_rt::faultConfigFrom(c, prefix);
    c.checkAllUsed();
    return f;
  } catch (const rig_rt::ConfigError& e) {
    throw sim_core::ParamError(e.key(), e.what());
  }
}
}  // namespace

EmulatorNodeParams emulatorNodeParamsFromMap(const ParamMap& m) {
  EmulatorNodeParams p;
  p.control_socket = textParam(m, "control_socket", p.control_socket);
  if (p.control_socket.empty())
    throw sim_core::ParamError("control_socket",
                               "parameter 'control_socket' is required: rig_rt's "
                               "control_socket path");
  p.connect_timeout =
      checkedParam(m, "connect_timeout", Range::closed(0.1, 600.0), p.connect_timeout);
  p.truth_every = checkedInt(m, "truth_every", 1, 100000, p.truth_every);
  p.measurement_faults = faultsFromMap(m, "fault/");
  p.command_faults = faultsFromMap(m, "command_fault/");
  m.declarePrefix("fault/");  // checked key by key by rig_rt's reader (checkAllUsed)
  m.declarePrefix("command_fault/");
  m.declare({"port_file", "rig_port"});  // read and set by the node itself
  sim_core::rejectUnknownKeys(m);
  return p;
}

}  // namespace rig_driver
