#include "rig_rt/rig_runtime.h"

#include <cstring>

namespace rig_rt {

void RigRuntime::onDatagram(double t, const std::uint8_t* d, std::size_t n) {
  if (FaultInjector* f = hal_.commandLink())
    f->push(t, d, n);
  else
    ctrl_.onDatagram(t, d, n);
}

RigController::Tick RigRuntime::tick(double t) {
  hal_.poll(t);
  if (FaultInjector* f = hal_.commandLink()) {
    std::uint8_t buf[FaultInjector::kMaxBytes];
    for (std::size_t n; (n = f->pop(t, buf)) != 0;) ctrl_.onDatagram(t, buf, n);
  }
  const bool ok = hal_.read(t, in_);
  if (!ok) ++read_failures_;
  const RigController::Tick k = ctrl_.tick(t, in_, ok, meas_);
  hal_.writeServoPulse(t, k.servo_pulse);
  if (k.measurement) {
    meas_size_ = k.measurement_size;
    if (FaultInjector* f = hal_.measurementLink())
      f->push(t, meas_, meas_size_);
    else
      meas_pending_ = true;
  }
  hal_.afterTick(t, ctrl_.status(), ctrl_.armed(), k.measurement);
  return k;
}

std::size_t RigRuntime::popOutgoing(double t, std::uint8_t* out) {
  if (FaultInjector* f = hal_.measurementLink()) return f->pop(t, out);
  if (!meas_pending_) return 0;
  meas_pending_ = false;
  std::memcpy(out, meas_, meas_size_);
  return meas_size_;
}

}  // namespace rig_rt
