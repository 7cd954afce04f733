// libFuzzer target: the driver's whole receive path for one datagram (decode, sequence
// tracking, conversion, estimator, watchdogs, command encoding), plus codec properties:
// anything that decodes re-encodes to the same bytes (the reserved fields are zero in valid
// packets), and nothing that fails decoding touches the output.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "rig_driver/crc32.h"
#include "rig_driver/protocol.h"
#include "rig_driver/rig_driver_core.h"

using namespace rig_driver;

namespace {
RigDriverCore& core() {
  static RigDriverCore c{DriverConfig{}};
  return c;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  MeasurementPacket m, m0;
  m.sequence = m0.sequence = 0xA5A5A5A5u;
  const DecodeStatus sm = decode(data, size, m);
  if (sm == DecodeStatus::kOk) {
    std::uint8_t b[kMeasurementSize];
    encode(m, b);
    // Reserved bytes 34-35 are not decoded; everything else must come back identical.
    std::uint8_t in[kMeasurementSize];
    std::memcpy(in, data, kMeasurementSize);
    in[34] = in[35] = 0;
    wire::put32(in + 48, 0);
    wire::put32(b + 48, 0);
    if (std::memcmp(in, b, kMeasurementSize) != 0) std::abort();
  } else if (m.sequence != m0.sequence) {
    std::abort();
  }
  CommandPacket c;
  c.heartbeat = 77;
  const DecodeStatus sc = decode(data, size, c);
  if (sc == DecodeStatus::kOk) {
    std::uint8_t b[kCommandSize];
    encode(c, b);
    std::uint8_t in[kCommandSize];
    std::memcpy(in, data, kCommandSize);
    in[22] = in[23] = 0;
    wire::put32(in + 24, 0);
    wire::put32(b + 24, 0);
    if (std::memcmp(in, b, kCommandSize) != 0) std::abort();
  } else if (c.heartbeat != 77) {
    std::abort();
  }
  if (sm == DecodeStatus::kOk && sc == DecodeStatus::kOk) std::abort();  // sizes differ

  // The driver's receive and send path must take any datagram.
  static double t = 0.0;
  t += 0.001;
  RigSample s;
  RigDriverCore& d = core();
  if (d.onDatagram(t, data, size, &s) == RigDriverCore::Input::kMeasurement) {
    if (!(s.psi1 > -3.15 && s.psi1 <= 3.15) || !(s.psi2 > -3.15 && s.psi2 <= 3.15)) std::abort();
    d.arm(t);
    d.onSteering(t, s.psi1);
  }
  // Random payloads rarely carry a valid CRC: stamp one on a measurement-sized input so that
  // arbitrary field values reach conversion, estimator, watchdogs and limiter.
  if (size == kMeasurementSize) {
    std::uint8_t fixed[kMeasurementSize];
    std::memcpy(fixed, data, size);
    wire::put32(fixed, kMeasurementMagic);
    wire::put16(fixed + 4, kProtocolVersion);
    wire::put32(fixed + 48, crc32(fixed, 48));
    t += 0.001;
    RigSample f;
    if (d.onDatagram(t, fixed, size, &f) == RigDriverCore::Input::kMeasurement) {
      if (!(f.psi1 > -3.15 && f.psi1 <= 3.15) || !std::isfinite(f.Y) || !std::isfinite(f.V) ||
          !std::isfinite(f.delta) || !std::isfinite(f.est.sigma1) || !std::isfinite(f.est.X))
        std::abort();
      d.onSteering(t, f.delta);
    }
  }
  std::uint8_t cmd[kCommandSize];
  d.makeCommand(t, cmd);
  CommandPacket back;
  if (decode(cmd, sizeof cmd, back) != DecodeStatus::kOk) std::abort();
  const double us = 0.1 * back.servo_pulse;
  if (us < d.config().calibration.servo_min_pulse - 0.05 ||
      us > d.config().calibration.servo_max_pulse + 0.05)
    std::abort();
  return 0;
}
