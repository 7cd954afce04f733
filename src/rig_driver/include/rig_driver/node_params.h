// Parameters of the driver and emulator nodes beyond the core configurations: addresses,
// frames, periods. Filled from a ParamMap in one place each; errors name the key.
#pragma once

#include <string>

#include "rig_driver/rig_driver_core.h"
#include "rig_driver/rig_emulator.h"
#include "trailer_dynamics/param_map.h"

namespace rig_driver {

struct DriverNodeParams {
  DriverConfig core;
  std::string local_host = "127.0.0.1";  // address the driver binds
  int local_port = 9870;
  std::string rig_host = "127.0.0.1";  // the rig's controller: the only accepted source
  int rig_port = 9871;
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
DriverNodeParams driverNodeParamsFromMap(const trailer_dynamics::ParamMap& m);

struct EmulatorNodeParams {
  EmulatorConfig core;
  std::string rig_host = "127.0.0.1";  // address the emulator binds (loopback only)
  int rig_port = 9871;
  std::string driver_host = "127.0.0.1";  // where measurements go (loopback only)
  int driver_port = 9870;
  int truth_every = 1;  // publish ~truth every N measurements
};
EmulatorNodeParams emulatorNodeParamsFromMap(const trailer_dynamics::ParamMap& m);

}  // namespace rig_driver
