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
};
// Keys fpga_bitfile (required), fpga_resource, fpga_stale_reads; servo_center (shared).
NiFpgaConfig niFpgaConfigFrom(Config& config);

class NiFpgaHal : public Hal {
 public:
  explicit NiFpgaHal(const NiFpgaConfig& c);  // opens and runs the VI; throws runtime_error
  ~NiFpgaHal() override;                      // neutral pulse, servo disabled, session closed
  bool read(double t, HalReadings& out) override;
  void writeServoPulse(double t, std::uint16_t pulse) override;
  const char* name() const override { return "nifpga"; }

 private:
  NiFpgaConfig c_;
  std::uint32_t session_ = 0;
  std::uint32_t last_tick_ = 0, rt_counter_ = 0;
  int same_tick_ = 0;
  bool open_ = false;
};

}  // namespace rig_rt
