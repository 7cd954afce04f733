// The rig's hardware layer: what the real-time loop reads from the rig's sensors and writes to
// its servo, once per period. Implementations: SimulatedRig (the car-trailer model, sensors and
// servo in software), NiFpgaHal (the cRIO's FPGA registers, doc/rig_rt.md). std only.
#pragma once

#include <cstdint>

#include "rig_rt/fault_injector.h"

namespace rig_rt {

// One sample of the rig's inputs, in the units the hardware gives (the PC calibrates them).
struct HalReadings {
  std::int32_t encoder_counts = 0;   // linear encoder, lateral position Y [counts]
  std::uint16_t psi1_raw = 0;        // rotary sensor, car yaw [counts, 0..counts_per_rev-1]
  std::uint16_t psi2_raw = 0;        // rotary sensor, hitch angle [counts]
  std::int32_t belt_speed_um_s = 0;  // treadmill belt speed [um/s]
  bool estop_pressed = false;        // hardware e-stop input (true = pressed / loop open)
  bool servo_fault = false;          // servo driver's fault output
  bool encoder_fault = false;        // linear encoder reports a fault
  bool angle_fault = false;          // a rotary sensor reports a fault
};

class Hal {
 public:
  virtual ~Hal() = default;
  // Reads the inputs at time t [s]. Returns false when the hardware could not be read (the
  // controller then holds neutral and reports sensor faults).
  virtual bool read(double t, HalReadings& out) = 0;
  // Drives the servo with a pulse [0.1 us] from t [s] until the next call. The controller has
  // already clamped it to [servo_min_pulse, servo_max_pulse].
  virtual void writeServoPulse(double t, std::uint16_t pulse) = 0;
  // Called once per period before read(), outside the controller (e.g. the simulated rig's
  // control socket). Must not block.
  virtual void poll(double /*t*/) {}
  // After each period, with the controller's status bits and arm flag, and whether a
  // measurement went out in it (telemetry of a simulated rig).
  virtual void afterTick(double /*t*/, std::uint16_t /*status*/, bool /*armed*/,
                         bool /*measurement*/) {}
  // Fault injection between the socket and the controller (a simulated rig only); nullptr:
  // datagrams pass directly.
  virtual FaultInjector* commandLink() { return nullptr; }
  virtual FaultInjector* measurementLink() { return nullptr; }
  virtual const char* name() const = 0;
};

}  // namespace rig_rt
