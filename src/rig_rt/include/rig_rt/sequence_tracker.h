// Classifies the sequence numbers of a packet stream: in order, after a gap, duplicate, or out
// of order (older than the newest one seen). Keeps a 64-packet history so that a late packet is
// told apart from a duplicate, and a lost packet that turns up late is no longer counted as
// lost. No allocation. Two modes:
// - kWrapping32 (protocol v1): 32-bit numbers on a circle; several packets in a row far behind
//   are taken as a restart of the sender (resync).
// - kMonotonic64 (protocol v2 counters within one session): 64-bit, never wraps, never resyncs:
//   only a number above the newest is new; the history only classifies what is dropped.
#pragma once

#include <cstdint>

namespace rig_rt {

class SequenceTracker {
 public:
  enum class Result {
    kFirst,       // first packet (or first after reset/resync)
    kInOrder,     // newest + 1
    kGap,         // newer than newest + 1: the packets in between are counted as lost
    kDuplicate,   // seen before
    kOutOfOrder,  // older than the newest, not seen before (late)
  };

  // Packets that are this far behind the newest several times in a row (resync_after) are
  // taken as a restart of the sender's counter.
  static constexpr std::uint32_t kWindow = 64;

  enum class Mode { kWrapping32, kMonotonic64 };

  explicit SequenceTracker(int resync_after = 3, Mode mode = Mode::kWrapping32)
      : resync_after_(resync_after), mode_(mode) {}

  Result update(std::uint64_t seq);
  void reset();

  // Only kFirst, kInOrder and kGap are newer than everything accepted so far.
  static bool isNewest(Result r) {
    return r == Result::kFirst || r == Result::kInOrder || r == Result::kGap;
  }

  std::uint64_t received() const { return received_; }  // every update()
  std::uint64_t lost() const { return lost_; }          // missing, net of late arrivals
  std::uint64_t gaps() const { return gaps_; }          // gap events
  std::uint64_t duplicates() const { return duplicates_; }
  std::uint64_t outOfOrder() const { return out_of_order_; }
  std::uint64_t resyncs() const { return resyncs_; }
  std::uint64_t newest() const { return newest_; }
  Mode mode() const { return mode_; }
  bool started() const { return started_; }
  // lost / (unique received + lost); 0 before any packet.
  double lossRatio() const;

 private:
  int resync_after_;
  Mode mode_;
  bool started_ = false;
  std::uint64_t newest_ = 0;
  std::uint64_t history_ = 0;  // bit k: newest_ - k was received
  int far_behind_ = 0;
  std::uint64_t received_ = 0, unique_ = 0, lost_ = 0, gaps_ = 0, duplicates_ = 0,
                out_of_order_ = 0, resyncs_ = 0;
};

}  // namespace rig_rt
