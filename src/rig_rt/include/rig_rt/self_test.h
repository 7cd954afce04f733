// The bring-up self-test (rig_rt --selftest): reads the rig's inputs for a few seconds with the
// servo limp (NiFpgaHal: ServoEnable false; every period the neutral pulse, so the heartbeat
// stays fresh) and says of each input whether it is alive and plausible: the FPGA's tick
// increasing, the angles in range and without jumps, the encoder moving while the belt moves,
// no fault bits, the e-stop released. std only (the clock is passed in).
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "rig_rt/hal.h"

namespace rig_rt {

struct SelfTestConfig {
  double duration = 3.0;                  // reading time [s]
  double period = 0.001;                  // between reads [s]
  double angle_counts_per_rev = 16384.0;  // rotary sensors [counts/rev]
  double moving_belt = 0.01;              // |belt speed| from which the belt runs [m/s]
  double max_belt = 5.0;                  // |belt speed| above this is implausible [m/s]
  double min_encoder_travel = 2.0;        // counts the encoder must move while the belt runs
  double max_angle_step = 1.0 / 16.0;     // larger jumps between reads are implausible [rev]
  std::uint16_t neutral_pulse = 15000;    // written every period [0.1 us]
};

// What a HAL can say beyond its readings (NiFpgaHal: the FPGA's tick and the read's status).
struct SelfTestProbe {
  bool has_tick = false;
  std::uint32_t tick = 0;   // FpgaTick of the read
  std::int32_t status = 0;  // the read's NiFpga_Status, 0 = success
  bool stale = false;       // the tick had not changed for fpga_stale_reads reads
  std::string status_text;  // what the status means
};

class SelfTest {
 public:
  explicit SelfTest(const SelfTestConfig& c) : c_(c) {}
  // One read: ok = Hal::read's result, r its readings (used only when ok).
  void add(bool ok, const HalReadings& r, const SelfTestProbe& p);

  struct Check {
    std::string name;
    bool ok;
    std::string detail;
  };
  std::vector<Check> checks() const;
  bool passed() const;
  // "  PASS  name: detail" lines and the verdict line.
  std::string report(const std::string& hal_name, bool servo_limp) const;

 private:
  void inputChecks(std::vector<Check>& v) const;  // angles, belt, encoder, fault bits

  SelfTestConfig c_;
  long reads_ = 0, failed_ = 0, stale_ = 0;
  std::int32_t first_error_ = 0;
  std::string first_error_text_;
  bool have_ = false, has_tick_ = false;
  std::uint32_t first_tick_ = 0, last_tick_ = 0;
  long tick_steps_ = 0, tick_backwards_ = 0;
  std::int32_t enc_min_ = 0, enc_max_ = 0;
  std::uint16_t psi_min_[2] = {0, 0}, psi_max_[2] = {0, 0}, psi_last_[2] = {0, 0};
  long psi_out_of_range_[2] = {0, 0}, psi_jumps_[2] = {0, 0};
  double max_jump_[2] = {0.0, 0.0};             // [counts]
  double belt_sum_ = 0.0, belt_max_abs_ = 0.0;  // [m/s]
  long belt_moving_ = 0;
  long estop_ = 0, servo_fault_ = 0, encoder_fault_ = 0, angle_fault_ = 0;
  long ok_reads_ = 0;
};

// Reads `hal` every c.period for c.duration and writes the neutral pulse after each read.
// wait(k) blocks until read k is due and returns its time [s] (the program: clock_nanosleep;
// tests: one step of a fake); probe(hal) adds what the HAL can say (may be empty). Prints the
// report to `out`; returns whether every check passed.
bool runSelfTest(Hal& hal, const SelfTestConfig& c, const std::function<double(long)>& wait,
                 const std::function<SelfTestProbe(Hal&)>& probe, std::FILE* out);

// The probe of the HALs of this build (NiFpgaHal's tick and status when it is built in).
SelfTestProbe probeHal(Hal& hal);

}  // namespace rig_rt

namespace rig_rt {
// rig_rt --selftest: runSelfTest on the monotonic wall clock at `period` for `duration` [s]
// (0: SelfTestConfig's), the report on stdout. Returns the exit status: 0 passed, 1 failed.
int runSelfTestProgram(Hal& hal, double period, double angle_counts_per_rev,
                       std::uint16_t neutral_pulse, double duration);
}  // namespace rig_rt
