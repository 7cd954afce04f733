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

SequenceTracker::Result SequenceTracker::update(std::uint64_t seq) {
  ++received_;
  if (mode_ == Mode::kWrapping32) seq = static_cast<std::uint32_t>(seq);
  if (!started_) {
    started_ = true;
    newest_ = seq;
    history_ = 1;
    far_behind_ = 0;
    ++unique_;
    return Result::kFirst;
  }
  // Signed distance: on the 32-bit circle, or on the line.
  const bool wraps = mode_ == Mode::kWrapping32;
  if (wraps ? static_cast<std::int32_t>(static_cast<std::uint32_t>(seq - newest_)) > 0
            : seq > newest_) {
    far_behind_ = 0;
    const std::uint64_t ahead = wraps ? static_cast<std::uint32_t>(seq - newest_) : seq - newest_;
    history_ = ahead >= 64 ? 1u : ((history_ << ahead) | 1u);
    newest_ = seq;
    ++unique_;
    if (ahead == 1) return Result::kInOrder;
    lost_ += ahead - 1;
    ++gaps_;
    return Result::kGap;
  }
  const std::uint64_t behind = wraps ? static_cast<std::uint32_t>(newest_ - seq) : newest_ - seq;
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
  // Far behind: a very late packet, or (v1 only) the sender restarted its counter.
  if (wraps && resync_after_ > 0 && ++far_behind_ >= resync_after_) {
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
