#include "rig_rt/self_test.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#ifdef RIG_RT_HAVE_NIFPGA
#include "rig_rt/ni_fpga_hal.h"
#endif

namespace rig_rt {

namespace {
std::string fmt(double v, int precision = 3) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(precision);
  o << v;
  return o.str();
}

std::string of(long n, long total) { return std::to_string(n) + " of " + std::to_string(total); }
}  // namespace

void SelfTest::add(bool ok, const HalReadings& r, const SelfTestProbe& p) {
  ++reads_;
  if (p.has_tick) {
    if (has_tick_) {
      if (p.tick != last_tick_) ++tick_steps_;
      // Unsigned difference: a wrap of the U32 counter is not a step back.
      if (static_cast<std::uint32_t>(p.tick - last_tick_) > 0x80000000u) ++tick_backwards_;
    } else {
      first_tick_ = p.tick;
    }
    has_tick_ = true;
    last_tick_ = p.tick;
  }
  if (!ok) {
    ++failed_;
    if (p.stale) ++stale_;
    if (p.status < 0 && first_error_ == 0) {
      first_error_ = p.status;
      first_error_text_ = p.status_text;
    }
    return;
  }
  ++ok_reads_;
  const std::uint16_t psi[2] = {r.psi1_raw, r.psi2_raw};
  const double cpr = c_.angle_counts_per_rev;
  for (int i = 0; i < 2; ++i) {
    if (psi[i] >= cpr) ++psi_out_of_range_[i];
    if (have_) {
      // The step on the circle: the shorter way round.
      double d = std::fmod(std::abs(static_cast<double>(psi[i]) - psi_last_[i]), cpr);
      d = std::min(d, cpr - d);
      max_jump_[i] = std::max(max_jump_[i], d);
      if (d > c_.max_angle_step * cpr) ++psi_jumps_[i];
      psi_min_[i] = std::min(psi_min_[i], psi[i]);
      psi_max_[i] = std::max(psi_max_[i], psi[i]);
    } else {
      psi_min_[i] = psi_max_[i] = psi[i];
    }
    psi_last_[i] = psi[i];
  }
  if (have_) {
    enc_min_ = std::min(enc_min_, r.encoder_counts);
    enc_max_ = std::max(enc_max_, r.encoder_counts);
  } else {
    enc_min_ = enc_max_ = r.encoder_counts;
  }
  have_ = true;
  const double belt = 1e-6 * r.belt_speed_um_s;  // [m/s]
  belt_sum_ += belt;
  belt_max_abs_ = std::max(belt_max_abs_, std::abs(belt));
  if (std::abs(belt) >= c_.moving_belt) ++belt_moving_;
  estop_ += r.estop_pressed;
  servo_fault_ += r.servo_fault;
  encoder_fault_ += r.encoder_fault;
  angle_fault_ += r.angle_fault;
}

std::vector<SelfTest::Check> SelfTest::checks() const {
  std::vector<Check> v;
  // Reads.
  {
    std::string d = of(reads_ - failed_, reads_) + " reads ok";
    if (failed_ > 0) {
      d += "; " + std::to_string(failed_) + " failed";
      if (stale_ > 0) d += " (" + std::to_string(stale_) + " with a stalled FPGA tick)";
      if (first_error_ != 0) d += "; first error: " + first_error_text_;
    }
    v.push_back({"reads", reads_ > 0 && failed_ == 0, d});
  }
  // The FPGA's tick.
  if (has_tick_) {
    const std::uint32_t advanced = last_tick_ - first_tick_;
    const bool ok = tick_steps_ > 0 && tick_backwards_ == 0 && stale_ == 0;
    std::string d = "FpgaTick " + std::to_string(first_tick_) + " -> " +
                    std::to_string(last_tick_) + " (+" + std::to_string(advanced) + ")";
    if (tick_steps_ == 0)
      d += ": not increasing, the FPGA VI is not running (or its loop is stuck)";
    else if (stale_ > 0)
      d += ": stopped for fpga_stale_reads reads " + std::to_string(stale_) + " times";
    if (tick_backwards_ > 0) d += "; went back " + std::to_string(tick_backwards_) + " times";
    v.push_back({"fpga tick", ok, d});
  } else {
    v.push_back({"fpga tick", true, "this HAL has none"});
  }
  if (ok_reads_ == 0) {
    v.push_back({"inputs", false, "no successful read: nothing to check"});
    return v;
  }
  inputChecks(v);
  return v;
}

void SelfTest::inputChecks(std::vector<Check>& v) const {
  // Rotary sensors.
  const char* names[2] = {"psi1 (car yaw)", "psi2 (hitch angle)"};
  const long cpr = std::lround(c_.angle_counts_per_rev);
  for (int i = 0; i < 2; ++i) {
    std::string d = "raw " + std::to_string(psi_min_[i]) + " .. " + std::to_string(psi_max_[i]) +
                    " of 0 .. " + std::to_string(cpr - 1) + ", largest step " +
                    fmt(max_jump_[i], 0) + " counts";
    bool ok = true;
    if (psi_out_of_range_[i] > 0) {
      ok = false;
      d += "; " + of(psi_out_of_range_[i], ok_reads_) +
           " reads >= angle_counts_per_rev: check the key or the sensor's resolution";
    }
    if (psi_jumps_[i] > 0) {
      ok = false;
      d += "; " + std::to_string(psi_jumps_[i]) + " jumps > " +
           fmt(c_.max_angle_step * c_.angle_counts_per_rev, 0) +
           " counts between reads: a loose wire or noise";
    }
    v.push_back({names[i], ok, d});
  }
  // Belt and encoder.
  const double mean_belt = belt_sum_ / static_cast<double>(ok_reads_);
  v.push_back(
      {"belt speed", belt_max_abs_ <= c_.max_belt,
       "mean " + fmt(mean_belt) + " m/s, largest |v| " + fmt(belt_max_abs_) + " m/s" +
           (belt_max_abs_ > c_.max_belt ? " (implausible: above " + fmt(c_.max_belt) + ")" : "")});
  const double travel = static_cast<double>(enc_max_) - static_cast<double>(enc_min_);
  std::string d = "counts " + std::to_string(enc_min_) + " .. " + std::to_string(enc_max_);
  bool enc_ok = true;
  if (belt_moving_ * 2 >= ok_reads_) {
    if (travel < c_.min_encoder_travel) {
      enc_ok = false;
      d += ": not moving while the belt runs (" + fmt(mean_belt) +
           " m/s): check the encoder's wiring and supply";
    } else {
      d += ": moving with the belt";
    }
  } else {
    d += ": belt stopped, movement not checked (run the belt, or move the car by hand, and "
         "repeat)";
  }
  v.push_back({"encoder", enc_ok, d});
  // Bits.
  auto bit = [&](const char* name, long n, const char* what) {
    v.push_back(
        {name, n == 0, n == 0 ? std::string("clear") : of(n, ok_reads_) + " reads: " + what});
  };
  bit("e-stop", estop_, "pressed or its loop open (release it; check the wiring)");
  bit("servo fault", servo_fault_, "the servo driver reports a fault");
  bit("encoder fault", encoder_fault_, "the encoder reports an error");
  bit("angle fault", angle_fault_, "a rotary sensor reports an error");
}

bool SelfTest::passed() const {
  for (const Check& c : checks())
    if (!c.ok) return false;
  return true;
}

std::string SelfTest::report(const std::string& hal_name, bool servo_limp) const {
  std::ostringstream o;
  o << "rig_rt selftest: hal " << hal_name << ", " << reads_ << " reads in "
    << fmt(static_cast<double>(reads_) * c_.period, 2) << " s, servo "
    << (servo_limp ? "limp (ServoEnable false)" : "at the neutral pulse") << "\n";
  std::vector<std::string> failed;
  for (const Check& c : checks()) {
    o << "  " << (c.ok ? "PASS" : "FAIL") << "  " << c.name << ": " << c.detail << "\n";
    if (!c.ok) failed.push_back(c.name);
  }
  if (failed.empty()) {
    o << "rig_rt selftest: passed\n";
  } else {
    o << "rig_rt selftest: FAILED:";
    for (std::size_t i = 0; i < failed.size(); ++i) o << (i ? ", " : " ") << failed[i];
    o << "\n";
  }
  return o.str();
}

SelfTestProbe probeHal(Hal& hal) {
  SelfTestProbe p;
#ifdef RIG_RT_HAVE_NIFPGA
  if (auto* f = dynamic_cast<NiFpgaHal*>(&hal)) {
    p.has_tick = true;
    p.tick = f->lastTick();
    p.status = f->lastStatus();
    p.stale = f->stale();
    if (p.status != 0) p.status_text = niFpgaStatusText(p.status);
  }
#else
  (void)hal;
#endif
  return p;
}

bool runSelfTest(Hal& hal, const SelfTestConfig& c, const std::function<double(long)>& wait,
                 const std::function<SelfTestProbe(Hal&)>& probe, std::FILE* out) {
  SelfTest st(c);
  const long n = std::max(1L, std::lround(c.duration / c.period));
  HalReadings r;
  for (long k = 0; k < n; ++k) {
    const double t = wait(k);
    hal.poll(t);
    const bool ok = hal.read(t, r);
    st.add(ok, r, probe ? probe(hal) : SelfTestProbe());
    hal.writeServoPulse(t, c.neutral_pulse);
  }
  const std::string text = st.report(hal.name(), std::string(hal.name()) == "nifpga");
  std::fputs(text.c_str(), out);
  std::fflush(out);
  return st.passed();
}

}  // namespace rig_rt

#include <time.h>

#include <cerrno>

namespace rig_rt {

int runSelfTestProgram(Hal& hal, double period, double angle_counts_per_rev,
                       std::uint16_t neutral_pulse, double duration) {
  SelfTestConfig c;
  c.period = period;
  c.angle_counts_per_rev = angle_counts_per_rev;
  c.neutral_pulse = neutral_pulse;
  if (duration > 0.0) c.duration = duration;
  auto now = [] {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
  };
  const std::int64_t period_ns = std::llround(period * 1e9);
  std::int64_t next = now();
  // Absolute deadlines on a grid; after missed ones (a loaded machine) the next one on the grid
  // ahead, as the program's loop does: never a burst of reads faster than the FPGA's loop,
  // which would look like a stalled FpgaTick.
  auto wait = [&](long) {
    next += period_ns;
    const std::int64_t late = now() - next;
    if (late >= period_ns) next += (late / period_ns) * period_ns;
    timespec dl;
    dl.tv_sec = static_cast<time_t>(next / 1000000000LL);
    dl.tv_nsec = static_cast<long>(next % 1000000000LL);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &dl, nullptr) == EINTR) {
    }
    return 1e-9 * static_cast<double>(next);
  };
  return runSelfTest(hal, c, wait, probeHal, stdout) ? 0 : 1;
}

}  // namespace rig_rt
