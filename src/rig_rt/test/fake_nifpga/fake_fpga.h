// The fake FPGA behind the fake NiFpga.c: the rig's FPGA VI (the register map of
// doc/rig_rt.md) over the simulated rig's physics, so that NiFpgaHal runs, and is tested, on
// any machine. Test code only: never installed, never linked into the installed rig_rt.
//
// The "bitfile" given to NiFpga_Open is a `key: value` file (rig_rt's Config) that says what
// the fake is:
//   signature: S          required; NiFpga_Open fails with NiFpga_Status_SignatureMismatch
//                         when it differs from the generated header's (a wrong bitfile)
//   resource: RIO0        the resource name it answers to (others: InvalidResourceName)
//   clock: stepped|free   stepped (default): the FPGA loop runs only when a test calls step();
//                         free: it keeps up with the monotonic wall clock, one loop per period
//                         passed, caught up at each register access (as rig_rt's loop reads)
//   heartbeat_timeout: 0.02   [s] the VI's own fallback: the neutral pulse when RtHeartbeat
//                         has not changed for this long
//   inject/estop, inject/servo_fault, inject/encoder_fault, inject/angle_fault: 0|1
//                         the indicator bits from the start
//   inject/stall_after: N FpgaTick (and every indicator) freezes after N loops, -1 = never
//   inject/encoder_stuck: 0|1   EncoderCounts stays at its first value (a broken wire)
//   inject/psi1_raw, inject/psi2_raw: N   the rotary indicator reads N (0..65535), -1 = physics
//   inject/read_error: 0|1     every indicator read fails (NiFpga_Status_CommunicationTimeout)
//   inject/enable_error: 0|1   writing ServoEnable = true fails (NiFpga_Status_HardwareFault)
//   and the simulated rig's keys (simulatedRigConfigFrom: vehicle, V, period = the FPGA
//   loop's period, initial/*, the sensors' mounting; its noise keys are not used).
// The sensors quantise as FPGA counters do: the encoder counts the edges it has passed,
// floor(y_offset + y_sign * Y * counts_per_metre); a rotary sensor gives
// floor(offset + sign * psi * counts_per_rev / 2 pi) mod counts_per_rev; the belt speed is
// lround(-V * 1e6) [um/s]. (The simulated rig rounds instead: the two differ by at most one
// count.) ServoPulse [0.1 us] drives the simulated servo while ServoEnable is true and the
// heartbeat is fresh; with ServoEnable false the servo is limp (it does not move).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "NiFpga.h"
#include "fake_fpga_backend.h"
#include "rig_rt/config.h"
#include "rig_rt/simulated_rig.h"

namespace rig_rt {
namespace fake_nifpga {

struct FakeFpgaConfig {
  std::string signature;
  std::string resource = "RIO0";
  bool free_running = false;
  double heartbeat_timeout = 0.02;  // [s]
  bool estop = false, servo_fault = false, encoder_fault = false, angle_fault = false;
  long stall_after = -1;  // [loops]
  bool encoder_stuck = false;
  int psi1_raw = -1, psi2_raw = -1;
  bool read_error = false, enable_error = false;
  SimulatedRigConfig rig;
};
// Throws ConfigError naming the key (unknown keys included).
FakeFpgaConfig fakeFpgaConfigFrom(Config& config);

class FakeFpga {
 public:
  explicit FakeFpga(const FakeFpgaConfig& c);

  // Runs n FPGA loops (the stepped clock; with the free clock, loops beyond the wall clock's).
  void step(int n = 1);

  // Indicator bits and failures, from now on.
  void setEstop(bool on);
  void setServoFault(bool on);
  void setEncoderFault(bool on);
  void setAngleFault(bool on);
  void setStalled(bool on);  // FpgaTick and the indicators stop changing
  void setReadError(bool on);

  // The controls as the VI sees them, and what it does with them.
  std::uint16_t servoPulseControl() const;  // [0.1 us]
  bool servoEnable() const;
  std::uint32_t heartbeat() const;
  std::uint32_t tick() const;
  // The pulse the VI generates in the newest loop [0.1 us]; 0 = none (ServoEnable false).
  std::uint16_t outputPulse() const;
  bool heartbeatFallback() const;  // the newest loop fell back to neutral
  std::uint16_t neutralPulse() const { return neutral_; }
  long loops() const;
  double time() const;  // FPGA time: loops x period [s]

  // Puts the physics at x with the servo at servo_position [rad], and samples the indicators at
  // once (as the VI's next loop would, without stepping the model).
  void reset(const trailer_model::State& x, double servo_position = 0.0);
  // The physics (the simulated rig: state, servo). Not locked: for stepped tests.
  SimulatedRig& rig() { return rig_; }
  const FakeFpgaConfig& config() const { return c_; }

  // Session bookkeeping (NiFpga_Close): the controls as they were when it was closed.
  bool closed() const;
  std::uint16_t pulseAtClose() const;
  bool enableAtClose() const;
  // Every write to a control, in order: (register, value).
  std::vector<std::pair<std::uint32_t, std::uint64_t>> writes() const;

  // The NiFpga entry points.
  NiFpga_Status read(std::uint32_t reg, NiFpgaFake_Kind kind, std::uint64_t* bits);
  NiFpga_Status write(std::uint32_t reg, NiFpgaFake_Kind kind, std::uint64_t bits);
  void close();

 private:
  void loopLocked();     // one FPGA loop
  void sampleLocked();   // the indicators from the physics
  void catchUpLocked();  // the free clock: the loops the wall clock owes

  mutable std::mutex m_;
  FakeFpgaConfig c_;
  SimulatedRig rig_;
  std::uint16_t neutral_;
  long loops_ = 0, hb_change_loop_ = 0, hb_timeout_loops_;
  std::int64_t start_ns_ = 0;
  // Indicators.
  std::int32_t encoder_ = 0, belt_ = 0;
  std::uint16_t psi1_ = 0, psi2_ = 0;
  std::uint32_t tick_ = 0;
  bool stalled_ = false, encoder_frozen_ = false;
  // Controls.
  std::uint16_t pulse_ctl_;
  bool enable_ = false;
  std::uint32_t hb_ = 0, hb_seen_ = 0;
  std::uint16_t out_pulse_ = 0;
  bool fallback_ = false;
  bool closed_ = false, enable_at_close_ = false;
  std::uint16_t pulse_at_close_ = 0;
  std::vector<std::pair<std::uint32_t, std::uint64_t>> writes_;
};

// The fake of the newest NiFpga_Open (kept after its NiFpga_Close for the tests' checks);
// nullptr before any.
std::shared_ptr<FakeFpga> lastDevice();
// NiFpga_Initialize calls minus NiFpga_Finalize calls.
int initializeCount();
// Sessions open now.
int openSessions();

}  // namespace fake_nifpga
}  // namespace rig_rt
