// Shared by the tests over the fake FPGA: a fake bitfile in a temporary file, NiFpgaHal's
// configuration for it, and v1 commands (the link's v2 is test_secure_link's subject).
#pragma once

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "NiFpga_RigIo.h"
#include "fake_fpga.h"
#include "rig_rt/ni_fpga_hal.h"
#include "rig_rt/protocol.h"
#include "rig_rt/rig_controller.h"

namespace rig_rt {
namespace test {

// A fake bitfile: the generated header's signature, noise-free sensors, then `extra` lines.
class FakeBitfile {
 public:
  explicit FakeBitfile(const std::string& extra = "") {
    char tmpl[] = "/tmp/rig_rt_fake_XXXXXX";
    const int fd = mkstemp(tmpl);
    if (fd >= 0) ::close(fd);
    path_ = tmpl;
    std::ofstream f(path_);
    f << "signature: " << NiFpga_RigIo_Signature << "\n"
      << "encoder_noise: 0\nangle_noise: 0\n"
      << extra << "\n";
  }
  ~FakeBitfile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline NiFpgaConfig halConfig(const FakeBitfile& b, int stale_reads = 5) {
  NiFpgaConfig c;
  c.bitfile = b.path();
  c.stale_reads = stale_reads;
  return c;
}

inline RigControllerConfig controllerConfig() {
  RigControllerConfig c;
  c.link.allow_unauthenticated = true;
  return c;
}

inline std::array<std::uint8_t, kCommandSize> command(std::uint32_t seq, double pulse_us,
                                                      std::uint16_t flags) {
  CommandPacket p;
  p.sequence = seq;
  p.heartbeat = 1000 + seq;
  p.servo_pulse = static_cast<std::uint16_t>(std::lround(pulse_us * 10));
  p.flags = flags;
  std::array<std::uint8_t, kCommandSize> b;
  encode(p, b.data());
  return b;
}

}  // namespace test
}  // namespace rig_rt
