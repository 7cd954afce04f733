// libFuzzer target: the v2 decoder and the driver's whole receive path for one datagram (MAC
// check, session and counter rules, conversion, estimator, watchdogs, command sealing).
// - Raw input: decodeV2 must reject it unless it authenticates (it never does by chance), and
//   must leave its outputs untouched when it rejects; the driver must take it.
// - Signed input: the harness stamps magic, version, the test key's id and the MAC onto a
//   measurement-sized input (and sets its echo to the driver's current challenge, read from the
//   driver's own last command, half of the time), so the code behind the MAC check is reached:
//   it must decode, re-encode to the same bytes (bar the reserved field), and its values must
//   come out finite and in range.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "rig_driver/protocol.h"
#include "rig_driver/rig_driver_core.h"

using namespace rig_driver;

namespace {
const rig_rt::LinkKey& testKey() {
  static const rig_rt::LinkKey k = [] {
    std::uint8_t b[rig_rt::kKeyBytes];
    for (std::size_t i = 0; i < rig_rt::kKeyBytes; ++i) b[i] = static_cast<std::uint8_t>(0xA0 + i);
    return rig_rt::makeKey(b);
  }();
  return k;
}
RigDriverCore& core() {
  static RigDriverCore c{[] {
    DriverConfig d;
    d.link.key = testKey();
    return d;
  }()};
  return c;
}
std::uint64_t driverChallenge = 0;  // from the driver's newest command
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const rig_rt::LinkKey& key = testKey();
  static double t = 0.0;
  RigDriverCore& d = core();
  {  // raw
    MeasurementPacket m, m0;
    m.sequence = m0.sequence = 0xA5A5A5A5u;
    rig_rt::AuthFields a;
    a.counter = 77;
    if (decodeV2(data, size, key, m, a) == DecodeStatus::kOk) std::abort();  // a forged MAC
    if (m.sequence != m0.sequence || a.counter != 77) std::abort();
    CommandPacket c;
    c.heartbeat = 5;
    if (decodeV2(data, size, key, c, a) == DecodeStatus::kOk || c.heartbeat != 5) std::abort();
    t += 0.001;
    RigSample s;
    if (d.onDatagram(t, data, size, &s) == RigDriverCore::Input::kMeasurement) std::abort();
  }
  if (size >= kMeasurementSizeV2) {  // signed
    std::uint8_t b[kMeasurementSizeV2];
    std::memcpy(b, data, sizeof b);
    wire::put32(b, kMeasurementMagic);
    wire::put16(b + 4, kProtocolVersion2);
    std::memcpy(b + 8, key.id.data(), kKeyIdBytes);
    if (data[size - 1] & 1) wire::put64(b + 36, driverChallenge);
    macTag(key, b, sizeof b - kMacBytes, b + sizeof b - kMacBytes);
    MeasurementPacket m;
    rig_rt::AuthFields a;
    if (decodeV2(b, sizeof b, key, m, a) != DecodeStatus::kOk) std::abort();
    std::uint8_t again[kMeasurementSizeV2];
    encodeV2(m, a, key, again);
    std::uint8_t in[kMeasurementSizeV2];
    std::memcpy(in, b, sizeof in);
    in[kAuthHeaderSize + 22] = in[kAuthHeaderSize + 23] = 0;  // reserved: not decoded
    macTag(key, in, sizeof in - kMacBytes, in + sizeof in - kMacBytes);
    if (std::memcmp(in, again, sizeof in) != 0) std::abort();
    t += 0.001;
    RigSample f;
    if (d.onDatagram(t, b, sizeof b, &f) == RigDriverCore::Input::kMeasurement) {
      if (!(f.psi1 > -3.15 && f.psi1 <= 3.15) || !(f.psi2 > -3.15 && f.psi2 <= 3.15) ||
          !std::isfinite(f.Y) || !std::isfinite(f.V) || !std::isfinite(f.delta) ||
          !std::isfinite(f.est.sigma1) || !std::isfinite(f.est.X))
        std::abort();
      d.arm(t);
      d.onSteering(t, f.delta);
      // The same packet again is a replay.
      if (d.onDatagram(t, b, sizeof b, &f) == RigDriverCore::Input::kMeasurement) std::abort();
    }
  }
  std::uint8_t cmd[kMaxPacketSize];
  d.makeCommand(t, cmd);
  CommandPacket back;
  rig_rt::AuthFields a;
  if (decodeV2(cmd, d.commandSize(), key, back, a) != DecodeStatus::kOk) std::abort();
  driverChallenge = a.challenge;
  const double us = 0.1 * back.servo_pulse;
  if (us < d.config().calibration.servo_min_pulse - 0.05 ||
      us > d.config().calibration.servo_max_pulse + 0.05)
    std::abort();
  return 0;
}
