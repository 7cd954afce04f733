// One rig: the controller, its HAL, and the HAL's link filters (fault injection of a simulated
// rig), advanced one period at a time. The program's loop feeds it from the UDP socket and the
// clock; tests and benchmarks feed it directly. Time [s] is passed in.
#pragma once

#include <cstddef>
#include <cstdint>

#include "rig_rt/hal.h"
#include "rig_rt/rig_controller.h"

namespace rig_rt {

class RigRuntime {
 public:
  RigRuntime(const RigControllerConfig& c, Hal& hal) : ctrl_(c), hal_(hal) {}

  // A datagram from the PC's address, received at t (through the HAL's command link filter).
  void onDatagram(double t, const std::uint8_t* data, std::size_t n);
  // One period at t: control inputs, due commands, HAL read, controller, servo write.
  RigController::Tick tick(double t);
  // Next datagram for the PC due at t; its size, or 0.
  std::size_t popOutgoing(double t, std::uint8_t* out);

  RigController& controller() { return ctrl_; }
  const RigController& controller() const { return ctrl_; }
  Hal& hal() { return hal_; }
  std::uint64_t halReadFailures() const { return read_failures_; }

 private:
  RigController ctrl_;
  Hal& hal_;
  HalReadings in_;
  std::uint8_t meas_[kMaxPacketSize] = {};
  std::size_t meas_size_ = 0;
  bool meas_pending_ = false;
  std::uint64_t read_failures_ = 0;
};

}  // namespace rig_rt
