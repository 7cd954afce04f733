// The driver's logic without ROS or sockets: decodes the controller's datagrams, converts them to
// SI, estimates the unmeasured speeds, supervises arming and the watchdogs, limits the steering
// and encodes the command packets. Time is passed in [s] (a monotonic clock). Not thread-safe:
// the node serialises calls.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "rig_driver/calibration.h"
#include "rig_driver/command_limiter.h"
#include "rig_driver/protocol.h"
#include "rig_driver/safety_supervisor.h"
#include "rig_driver/sequence_tracker.h"
#include "rig_driver/state_estimator.h"
#include "rig_rt/secure_link.h"
#include "sim_core/param_map.h"

namespace rig_driver {

struct DriverConfig {
  RigCalibration calibration;
  CommandLimits limits;
  SafetyConfig safety;
  double estimator_tau = 0.02;   // filter of the finite-difference speeds [s]
  double jackknife_limit = 1.2;  // |psi2| beyond this latches the jackknife flag [rad]
  rig_rt::LinkConfig link;       // key (protocol v2) or allow_unauthenticated (v1)
};

// Every key of the parts above plus estimator_tau [0, 1], jackknife_limit (0, pi], key_file
// (the rig link's key, loaded and checked here) and allow_unauthenticated.
DriverConfig driverConfigFromMap(const sim_core::ParamMap& map);

// One measurement in SI units.
struct RigSample {
  MeasurementPacket raw;
  double t_ctrl = 0.0;  // controller time [s]
  double Y = 0.0;       // [m]
  double psi1 = 0.0;    // [rad]
  double psi2 = 0.0;    // [rad]
  double V = 0.0;       // signed speed [m/s]
  double delta = 0.0;   // steering the rig applies (servo setpoint it reports) [rad]
  StateEstimator::Estimate est;
  bool jackknifed = false;
  double latency = -1.0;  // round trip command -> echo in this packet [s], < 0 if none new
};

// What the driver counts beyond the link's own counters (link().stats(): accepted, dropped by
// reason).
struct DriverStats {
  std::uint64_t datagrams = 0;  // every datagram handed to onDatagram
  std::uint64_t foreign = 0;    // from an address other than the rig (node counts)
  std::uint64_t commands_sent = 0;
  double latency_last = -1.0;  // [s]
};

// Fixed-size window of latencies for median / p99 / max without allocation.
class LatencyWindow {
 public:
  void add(double v);
  void clear() { n_ = 0; }
  std::size_t size() const { return n_; }
  // Quantile q in [0, 1] of the samples since clear(); -1 when empty. Copies into a scratch
  // array (no allocation).
  double quantile(double q) const;
  double max() const;

 private:
  static constexpr std::size_t kSize = 1024;
  std::array<double, kSize> v_{};
  std::size_t n_ = 0, head_ = 0;
  mutable std::array<double, kSize> scratch_{};
};

class RigDriverCore {
 public:
  explicit RigDriverCore(const DriverConfig& c);

  enum class Input { kMeasurement, kNotNewest, kRejected };
  // A datagram from the rig's address arrived at t. kMeasurement fills out (when not null).
  Input onDatagram(double t, const std::uint8_t* data, std::size_t n, RigSample* out);
  void onForeignDatagram() { ++stats_.foreign; }

  // Steering command [rad] arriving at t. False (rejected, counted) when not finite.
  bool onSteering(double t, double delta);

  bool arm(double t, std::string* reason = nullptr);
  void disarm(const std::string& reason) { safety_.disarm(reason); }
  void estop(const std::string& reason) { safety_.estop(reason); }
  void resetEstop() { safety_.resetEstop(); }

  // Runs the watchdogs and the limiter at t and writes a command packet (commandSize() bytes,
  // at most kMaxPacketSize).
  // Returns the supervisor's output (what was decided).
  SafetySupervisor::Output makeCommand(double t, std::uint8_t* out);
  // A neutral, disarmed command (shutdown).
  void makeNeutralDisarm(double t, std::uint8_t* out);

  // Applies new limits / timeouts at a step boundary.
  void setLimits(const CommandLimits& l) { limiter_.setLimits(l); }
  void setSafety(const SafetyConfig& s) { safety_.setConfig(s); }
  void setCalibration(const RigCalibration& c) { c_.calibration = c; }

  const DriverConfig& config() const { return c_; }
  const DriverStats& stats() const { return stats_; }
  const SequenceTracker& sequence() const { return link_.sequence(); }
  const rig_rt::LinkEndpoint& link() const { return link_; }
  std::size_t commandSize() const { return link_.packetSize(); }
  const SafetySupervisor& safety() const { return safety_; }
  LatencyWindow& latencies() { return lat_; }
  double lastSetpoint() const { return limiter_.output(); }  // [rad], after limiting
  bool jackknifed() const { return jackknifed_; }
  void clearJackknife() { jackknifed_ = false; }

 private:
  DriverConfig c_;
  rig_rt::LinkEndpoint link_;
  SafetySupervisor safety_;
  CommandLimiter limiter_;
  StateEstimator est_;
  DriverStats stats_;
  LatencyWindow lat_;
  std::uint64_t last_echo_ = 0;
  bool jackknifed_ = false;
};

}  // namespace rig_driver
