// The rig's real-time controller logic (protocol v2, or v1 when allowed: rig_rt/protocol.h,
// secure_link.h, rig_rt/doc/protocol.md). Pure logic: time [s] is passed in, no clock, no
// socket, no allocation after construction. Rules (the table in doc/rig_rt.md):
// - Commands go through the link endpoint (LinkEndpoint): only an authentic command (MAC under
//   the key) that is the newest of the PC's accepted session, or that opens a new PC session by
//   echoing the rig's fresh challenge, is accepted; duplicates, replays, late packets, forged or
//   undecodable datagrams change nothing.
// - The servo follows the PC's pulse only while armed, not e-stopped, fresh and fault-free:
//   armed = the newest accepted command carries kFlagArm (and not kFlagEstop);
//   fresh = it was received less than command_timeout ago (the watchdog trips exactly at it).
//   Otherwise the servo gets the neutral pulse servo_center, at once.
// - The e-stop latches, from the hardware input or from a command with kFlagEstop. It clears
//   only when the hardware input is released and a command arrives with neither kFlagArm nor
//   kFlagEstop (the PC has disarmed); arming then needs a further armed command.
// - A servo fault input, or a HAL that cannot be read, gives neutral while it lasts.
// - Whatever the PC sends, the output stays in [servo_min_pulse, servo_max_pulse] and changes
//   by at most servo_max_rate [us/s] while following the PC (clamps are counted).
// - Reserved fields and unknown flag bits are ignored.
// - Measurements carry the filtered readings (exponential filter, filter_tau; the angles are
//   unwrapped before filtering), the applied pulse, status bits and the echo of the newest
//   accepted command's sequence and heartbeat.
#pragma once

#include <cstddef>
#include <cstdint>

#include "rig_rt/config.h"
#include "rig_rt/hal.h"
#include "rig_rt/protocol.h"
#include "rig_rt/secure_link.h"

namespace rig_rt {

struct RigControllerConfig {
  double period = 0.001;                  // loop period [s]
  int measurement_every = 4;              // a measurement every N periods (250 Hz at 1 kHz)
  double command_timeout = 0.1;           // command watchdog [s]
  double filter_tau = 0.01;               // exponential filter of the readings, 0 = off [s]
  double angle_counts_per_rev = 16384.0;  // rotary sensors [counts/rev]
  double servo_center = 1500.0;           // neutral pulse [us]
  double servo_min_pulse = 1000.0;        // [us]
  double servo_max_pulse = 2000.0;        // [us]
  double servo_max_rate = 8000.0;         // [us/s]
  LinkConfig link;                        // key (v2) or allow_unauthenticated (v1)
};

// Keys period, measurement_every, command_timeout, filter_tau, angle_counts_per_rev,
// servo_center, servo_min_pulse, servo_max_pulse, servo_max_rate, key_file,
// allow_unauthenticated. Throws ConfigError (a key file problem names key_file).
RigControllerConfig controllerConfigFrom(Config& config);
void validate(const RigControllerConfig& c);  // throws ConfigError naming the key

class RigController {
 public:
  explicit RigController(const RigControllerConfig& c);

  enum class Input { kAccepted, kNotNewest, kRejected };
  // A datagram from the PC received at t [s].
  Input onDatagram(double t, const std::uint8_t* data, std::size_t n);

  struct Tick {
    std::uint16_t servo_pulse = 0;     // to write to the servo [0.1 us]
    bool measurement = false;          // a measurement packet was written to the buffer
    std::size_t measurement_size = 0;  // its size [bytes]
  };
  // One period at t [s]: readings in (ok = the HAL could be read), servo pulse out; every
  // measurement_every ticks writes a measurement (measurement_size bytes, at most
  // kMaxPacketSize) to meas_out.
  Tick tick(double t, const HalReadings& in, bool ok, std::uint8_t* meas_out);

  // State (after the last tick).
  bool armed() const { return armed_; }  // the PC's arm flag (not cleared by the watchdog)
  bool applying() const { return applying_; }
  bool estopLatched() const { return latched_; }
  bool watchdogTripped() const { return !fresh_; }
  std::uint16_t status() const { return status_; }
  std::uint16_t servoPulse() const { return out_pulse_; }
  std::uint16_t neutralPulse() const { return center_; }
  const RigControllerConfig& config() const { return c_; }
  const SequenceTracker& commandSequence() const { return link_.sequence(); }
  const LinkEndpoint& link() const { return link_; }
  // Whether a datagram would authenticate, without any state change (port learning).
  bool authentic(const std::uint8_t* d, std::size_t n) const { return link_.authentic(d, n); }

  struct Stats {
    std::uint64_t not_finite_time = 0;  // authentic commands dropped for a non-finite t
    std::uint64_t range_clamps = 0;     // accepted commands outside [min, max] pulse
    std::uint64_t rate_clamps = 0;      // ticks where the rate limit held the output back
    std::uint64_t watchdog_trips = 0, estop_latches = 0;
    std::uint64_t measurements = 0;
  };
  const Stats& stats() const { return stats_; }

 private:
  double filterAngle(double& f, std::uint16_t raw, double a);

  RigControllerConfig c_;
  std::uint16_t center_, min_, max_;  // [0.1 us]
  LinkEndpoint link_;
  Stats stats_;
  // Newest accepted command.
  bool have_cmd_ = false, armed_ = false;
  double last_cmd_t_ = 0.0;
  std::uint16_t cmd_pulse_ = 0;
  std::uint32_t last_seq_ = 0;
  std::uint64_t last_heartbeat_ = 0;
  bool pc_estop_ = false;       // the newest command asks for the e-stop
  bool clear_request_ = false;  // a command without arm/e-stop arrived (may clear the latch)
  // State.
  bool latched_ = false, fresh_ = false, applying_ = false;
  std::uint16_t status_ = kStatusCmdWatchdog;
  double out_ = 0.0;  // output pulse [us], continuous for the rate limit
  std::uint16_t out_pulse_ = 0;
  bool have_tick_ = false;
  double last_tick_t_ = 0.0;
  std::uint64_t ticks_ = 0;  // not long: 32 bits on the cRIO's ABI, past 2^31 after 24.9 days
  // Filter state (unwrapped counts).
  bool filt_init_ = false;
  double f_enc_ = 0.0, f_psi1_ = 0.0, f_psi2_ = 0.0;
  std::uint16_t last_psi1_ = 0, last_psi2_ = 0;
};

}  // namespace rig_rt
