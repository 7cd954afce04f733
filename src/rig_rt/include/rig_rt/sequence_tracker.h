// Classifies the sequence numbers of a packet stream (32-bit, wrapping): in order, after a gap,
// duplicate, or out of order (older than the newest one seen). Keeps a 64-packet history so that
// a late packet is told apart from a duplicate, and a lost packet that turns up late is no
// longer counted as lost. No allocation.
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

  explicit SequenceTracker(int resync_after = 3) : resync_after_(resync_after) {}

  Result update(std::uint32_t seq);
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
  std::uint32_t newest() const { return newest_; }
  bool started() const { return started_; }
  // lost / (unique received + lost); 0 before any packet.
  double lossRatio() const;

 private:
  int resync_after_;
  bool started_ = false;
  std::uint32_t newest_ = 0;
  std::uint64_t history_ = 0;  // bit k: newest_ - k was received
  int far_behind_ = 0;
  std::uint64_t received_ = 0, unique_ = 0, lost_ = 0, gaps_ = 0, duplicates_ = 0,
                out_of_order_ = 0, resyncs_ = 0;
};

}  // namespace rig_rt
