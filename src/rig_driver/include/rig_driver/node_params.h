// Parameters of the driver and emulator nodes beyond the core configurations: addresses,
// frames, periods. Filled from a ParamMap in one place each; errors name the key. Each loader
// reads the node's whole namespace: a key it does not know is an error
// (sim_core::rejectUnknownKeys).
#pragma once

#include <string>

#include "rig_driver/rig_driver_core.h"
#include "rig_rt/fault_injector.h"
#include "sim_core/param_map.h"

namespace rig_driver {

struct DriverNodeParams {
  DriverConfig core;
  std::string local_host = "127.0.0.1";  // address the driver binds
  int local_port = 9870;                 // 0: an OS-chosen port (set as ~bound_port)
  std::string rig_host = "127.0.0.1";    // the rig's controller: the only accepted source
  int rig_port = 9871;                   // 0: read from rig_port_file
  std::string rig_port_file;       // file with the rig's port (rig_rt --port-file): waited for,
                                   // read again while the link is down (a restarted rig)
  double keepalive_period = 0.01;  // send a command at least this often [s]
  std::string frame_id = "odom";
  std::string child_frame_id = "base_link";
  bool publish_tf = true;
  double calibration_duration = 1.0;    // samples collected by ~calibrate [s]
  double calibration_max_spread = 8.0;  // allowed circular std. dev. of the readings [counts]
  bool calibrate_y = false;             // ~calibrate also zeroes the encoder
  double loss_warn = 0.02;              // diagnostics WARN above this loss ratio
  double latency_warn = 0.01;           // diagnostics WARN above this median round trip [s]
};
DriverNodeParams driverNodeParamsFromMap(const sim_core::ParamMap& m);

// The port in a port file (one integer in [1, 65535], as rig_rt --port-file writes it); 0 when
// the file is missing or holds anything else.
int readPortFile(const std::string& path);

// The ROS side of the emulated rig (rig_emulator): rig_rt --hal sim runs the rig; this node
// forwards services and fault settings over its control socket and publishes its telemetry.
struct EmulatorNodeParams {
  std::string control_socket;      // rig_rt's control_socket path (required)
  double connect_timeout = 30.0;   // wait this long for rig_rt to answer [s]
  int truth_every = 1;             // publish ~truth every N telemetry messages
  FaultConfig measurement_faults;  // fault/*: rig -> PC, applied when rig_rt answers
  FaultConfig command_faults;      // command_fault/*: PC -> rig
};
EmulatorNodeParams emulatorNodeParamsFromMap(const sim_core::ParamMap& m);

}  // namespace rig_driver
