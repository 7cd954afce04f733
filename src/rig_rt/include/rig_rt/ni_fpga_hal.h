// The cRIO's hardware layer: the rig's I/O through the FPGA registers of a LabVIEW FPGA VI,
// with NI's FPGA Interface C API (NiFpga.h and the bitfile header generated for the VI). Built
// only when CMake is given both (-DNIFPGA_DIR, -DNIFPGA_BITFILE_HEADER); the register map the
// VI must expose is in doc/rig_rt.md ("FPGA register map") and in ni_fpga_hal.cpp.
#pragma once

#include <cstdint>
#include <string>

#include "rig_rt/config.h"
#include "rig_rt/hal.h"

namespace rig_rt {

struct NiFpgaConfig {
  std::string bitfile;            // path of the .lvbitx on the cRIO
  std::string resource = "RIO0";  // FPGA resource name
  int stale_reads = 5;            // FpgaTick unchanged this many reads -> read failure
  double servo_center = 1500.0;   // neutral pulse written at start and stop [us]
  bool servo_enable = true;       // ServoEnable at start; false: the servo stays limp (self-test)
};
// Keys fpga_bitfile (required), fpga_resource, fpga_stale_reads; servo_center (shared).
NiFpgaConfig niFpgaConfigFrom(Config& config);

class NiFpgaHal : public Hal {
 public:
  // Opens and runs the VI, writes the neutral pulse and ServoEnable. Throws runtime_error naming
  // the call and the status (a wrong bitfile: its signature is not the generated header's);
  // when it throws after the session was opened, the neutral pulse and ServoEnable = false are
  // written and the session is closed first.
  explicit NiFpgaHal(const NiFpgaConfig& c);
  ~NiFpgaHal() override;  // neutral pulse, servo disabled, session closed
  // False when a register read failed or FpgaTick has not changed for stale_reads reads.
  bool read(double t, HalReadings& out) override;
  void writeServoPulse(double t, std::uint16_t pulse) override;
  const char* name() const override { return "nifpga"; }

  // Diagnostics of the last read (the self-test): FpgaTick, the first failed status (0: none)
  // and whether the tick was stale.
  std::uint32_t lastTick() const { return last_tick_; }
  std::int32_t lastStatus() const { return last_status_; }
  bool stale() const { return same_tick_ >= c_.stale_reads; }

 private:
  void shutdown();  // neutral, ServoEnable false, close, finalize (whatever fails)

  NiFpgaConfig c_;
  std::uint32_t session_ = 0;
  std::uint32_t last_tick_ = 0, rt_counter_ = 0;
  std::int32_t last_status_ = 0;
  int same_tick_ = 0;
  bool have_tick_ = false;
  bool initialized_ = false, open_ = false;
};

// NI's name of an NiFpga_Status and what it means for the rig, e.g.
// "NiFpga_Status_SignatureMismatch (-63106): ...".
std::string niFpgaStatusText(std::int32_t status);

}  // namespace rig_rt
