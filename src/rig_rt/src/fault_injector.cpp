#include "rig_rt/fault_injector.h"

#include <algorithm>
#include <cstring>
#include <limits>

namespace rig_rt {

namespace {
void checkProbability(const char* key, double v, double hi = 1.0) {
  if (!(v >= 0.0 && v <= hi)) throw ConfigError(key, rangeMessage(key, std::to_string(v), 0.0, hi));
}
}  // namespace

void validate(const FaultConfig& c) {
  checkProbability("fault/loss", c.loss);
  checkProbability("fault/duplicate", c.duplicate);
  checkProbability("fault/reorder", c.reorder);
  checkProbability("fault/corrupt", c.corrupt);
  checkProbability("fault/extra_delay", c.extra_delay);
  checkProbability("fault/jitter", c.jitter);
}

FaultConfig faultConfigFrom(Config& m, const std::string& p) {
  FaultConfig c;
  c.loss = m.number(p + "loss", c.loss, 0.0, 1.0);
  c.duplicate = m.number(p + "duplicate", c.duplicate, 0.0, 1.0);
  c.reorder = m.number(p + "reorder", c.reorder, 0.0, 1.0);
  c.corrupt = m.number(p + "corrupt", c.corrupt, 0.0, 1.0);
  c.extra_delay = m.number(p + "extra_delay", c.extra_delay, 0.0, 1.0);  // [s]
  c.jitter = m.number(p + "jitter", c.jitter, 0.0, 1.0);                 // [s]
  c.link_drop = m.flag(p + "link_drop", false);
  return c;
}

void FaultInjector::setConfig(const FaultConfig& c) {
  validate(c);
  c_ = c;
}

std::size_t FaultInjector::pending() const {
  return static_cast<std::size_t>(
      std::count_if(slots_.begin(), slots_.end(), [](const Slot& s) { return s.used; }));
}

bool FaultInjector::insert(double due, bool held, const std::uint8_t* d, std::size_t n) {
  for (Slot& s : slots_) {
    if (s.used) continue;
    s.used = true;
    s.held = held;
    s.due = due;
    s.order = order_++;
    s.n = n;
    std::memcpy(s.bytes.data(), d, n);
    return true;
  }
  ++overflows_;
  return false;
}

void FaultInjector::push(double t, const std::uint8_t* d, std::size_t n) {
  if (n > kMaxBytes || c_.link_drop) {
    ++dropped_;
    return;
  }
  // Draw every random number for every datagram so that one setting does not shift the others.
  const double u_loss = uniform(), u_dup = uniform(), u_reo = uniform(), u_cor = uniform();
  const double u_jit = uniform(), u_pos = uniform(), u_val = uniform();
  if (u_loss < c_.loss) {
    ++dropped_;
    return;
  }
  std::array<std::uint8_t, kMaxBytes> b{};
  std::memcpy(b.data(), d, n);
  if (u_cor < c_.corrupt && n > 0) {
    const std::size_t i = std::min(n - 1, static_cast<std::size_t>(u_pos * n));
    b[i] ^= static_cast<std::uint8_t>(1 + static_cast<int>(u_val * 255.0));  // never 0
    ++corrupted_;
  }
  const double due = t + c_.extra_delay + u_jit * c_.jitter;
  // A datagram held back earlier goes out right after this one.
  Slot* held = nullptr;
  for (Slot& s : slots_) {
    if (s.used && s.held) held = &s;
  }
  const bool hold = u_reo < c_.reorder;
  if (hold) ++reordered_;
  insert(due, hold, b.data(), n);
  if (u_dup < c_.duplicate) {
    ++duplicated_;
    insert(due, false, b.data(), n);
  }
  if (held) {
    held->held = false;
    held->due = std::max(held->due, due);
    held->order = order_++;
  }
}

std::size_t FaultInjector::pop(double t, std::uint8_t* out) {
  Slot* best = nullptr;
  for (Slot& s : slots_) {
    if (!s.used || s.held || s.due > t) continue;
    if (!best || s.due < best->due || (s.due == best->due && s.order < best->order)) best = &s;
  }
  if (!best) return 0;
  std::memcpy(out, best->bytes.data(), best->n);
  best->used = false;
  return best->n;
}

}  // namespace rig_rt
