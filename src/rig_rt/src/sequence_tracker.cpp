#include "rig_rt/sequence_tracker.h"

namespace rig_rt {

void SequenceTracker::reset() {
  started_ = false;
  newest_ = 0;
  history_ = 0;
  far_behind_ = 0;
}

double SequenceTracker::lossRatio() const {
  const double total = static_cast<double>(unique_ + lost_);
  return total > 0.0 ? static_cast<double>(lost_) / total : 0.0;
}

SequenceTracker::Result SequenceTracker::update(std::uint32_t seq) {
  ++received_;
  if (!started_) {
    started_ = true;
    newest_ = seq;
    history_ = 1;
    far_behind_ = 0;
    ++unique_;
    return Result::kFirst;
  }
  // Signed distance on the 32-bit circle.
  const std::int32_t d = static_cast<std::int32_t>(seq - newest_);
  if (d > 0) {
    far_behind_ = 0;
    const std::uint32_t ahead = static_cast<std::uint32_t>(d);
    history_ = ahead >= 64 ? 1u : ((history_ << ahead) | 1u);
    newest_ = seq;
    ++unique_;
    if (ahead == 1) return Result::kInOrder;
    lost_ += ahead - 1;
    ++gaps_;
    return Result::kGap;
  }
  const std::uint32_t behind = static_cast<std::uint32_t>(-static_cast<std::int64_t>(d));
  if (behind < kWindow) {
    far_behind_ = 0;
    const std::uint64_t bit = std::uint64_t{1} << behind;
    if (history_ & bit) {
      ++duplicates_;
      return Result::kDuplicate;
    }
    history_ |= bit;
    ++unique_;
    if (lost_ > 0) --lost_;
    ++out_of_order_;
    return Result::kOutOfOrder;
  }
  // Far behind: a very late packet, or the sender restarted its counter.
  if (++far_behind_ >= resync_after_) {
    ++resyncs_;
    newest_ = seq;
    history_ = 1;
    far_behind_ = 0;
    ++unique_;
    return Result::kFirst;
  }
  ++out_of_order_;
  return Result::kOutOfOrder;
}

}  // namespace rig_rt
