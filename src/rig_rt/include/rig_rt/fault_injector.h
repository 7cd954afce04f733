// Fault injection on a datagram stream (used by the simulated rig): loss, duplication, reordering,
// extra delay with jitter, corrupted bytes, link drop. Seeded, so a run is repeatable. Time [s]
// is passed in. Fixed capacity, no allocation after construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <random>
#include <string>

#include "rig_rt/config.h"
#include "rig_rt/protocol.h"

namespace rig_rt {

struct FaultConfig {
  double loss = 0.0;         // probability that a datagram is dropped [0, 1]
  double duplicate = 0.0;    // probability that it is sent twice [0, 1]
  double reorder = 0.0;      // probability that it is held back behind the next one [0, 1]
  double corrupt = 0.0;      // probability that one byte is flipped [0, 1]
  double extra_delay = 0.0;  // added latency [s], [0, 1]
  double jitter = 0.0;       // extra uniform random latency in [0, jitter] [s], [0, 1]
  bool link_drop = false;    // nothing gets through
};

// Keys with the given prefix (e.g. "fault/"): loss, duplicate, reorder, corrupt, extra_delay,
// jitter, link_drop (0/1). Throws ConfigError naming the key.
FaultConfig faultConfigFrom(Config& config, const std::string& prefix);
// Throws ConfigError naming the field (with the prefix "fault/").
void validate(const FaultConfig& c);

class FaultInjector {
 public:
  static constexpr std::size_t kSlots = 256;
  static constexpr std::size_t kMaxBytes = 128;

  FaultInjector(const FaultConfig& c, std::uint64_t seed) : c_(c), rng_(seed) {}

  // Offers a datagram sent at t. Datagrams longer than kMaxBytes are dropped (counted).
  void push(double t, const std::uint8_t* data, std::size_t n);
  // Copies the next datagram due at or before t into out (kMaxBytes) and returns its size; 0
  // when none is due.
  std::size_t pop(double t, std::uint8_t* out);

  void setConfig(const FaultConfig& c);
  const FaultConfig& config() const { return c_; }
  std::size_t pending() const;

  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t duplicated() const { return duplicated_; }
  std::uint64_t reordered() const { return reordered_; }
  std::uint64_t corrupted() const { return corrupted_; }
  std::uint64_t overflows() const { return overflows_; }

 private:
  struct Slot {
    bool used = false;
    bool held = false;  // waiting for the next datagram (reordering)
    double due = 0.0;   // [s]
    std::uint64_t order = 0;
    std::size_t n = 0;
    std::array<std::uint8_t, kMaxBytes> bytes{};
  };
  bool insert(double due, bool held, const std::uint8_t* d, std::size_t n);
  double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }

  FaultConfig c_;
  std::mt19937_64 rng_;
  std::array<Slot, kSlots> slots_{};
  std::uint64_t order_ = 0;
  std::uint64_t dropped_ = 0, duplicated_ = 0, reordered_ = 0, corrupted_ = 0, overflows_ = 0;
};

}  // namespace rig_rt
