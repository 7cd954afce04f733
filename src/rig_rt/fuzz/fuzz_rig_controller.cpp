// libFuzzer target over RigController: the input is a sequence of events, each a datagram from
// the PC or a hardware reading, with the time advancing. Property, checked after every tick:
// the servo output is inside [servo_min_pulse, servo_max_pulse], changes by at most
// servo_max_rate while following the PC, and is neutral unless the rig is armed, not e-stopped,
// fresh (a command accepted less than command_timeout ago) and fault-free.
// Random bytes rarely carry a valid CRC, so command events are built from fuzzed fields and
// encoded (a fraction also sent raw, with flipped bytes, or with fuzzed reserved bytes); under
// protocol v2 the harness signs them with a fixed test key here, so the logic behind the MAC
// check is reached too.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "rig_rt/crc32.h"
#include "rig_rt/rig_controller.h"

using namespace rig_rt;

namespace {
struct Reader {
  const std::uint8_t* d;
  std::size_t n, i = 0;
  std::uint8_t u8() { return i < n ? d[i++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() { return u16() | (static_cast<std::uint32_t>(u16()) << 16); }
  bool more() const { return i < n; }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader r{data, size};
  RigControllerConfig c;
  c.measurement_every = 1 + r.u8() % 8;
  c.command_timeout = 0.002 + 0.001 * (r.u8() % 200);
  c.servo_max_rate = 100.0 + 100.0 * r.u8();
  c.filter_tau = 0.001 * (r.u8() % 50);
  RigController k(c);
  const std::uint16_t lo = static_cast<std::uint16_t>(std::lround(c.servo_min_pulse * 10));
  const std::uint16_t hi = static_cast<std::uint16_t>(std::lround(c.servo_max_pulse * 10));
  HalReadings in;
  bool ok = true;
  double t = 0.0, last_accept = -1e9;
  std::uint16_t prev = k.servoPulse();
  bool ticked = false;
  std::uint8_t meas[kMeasurementSize];
  while (r.more()) {
    const std::uint8_t op = r.u8();
    switch (op % 6) {
      case 0:
      case 1: {  // a well-formed command with fuzzed fields
        CommandPacket p;
        p.flags = r.u16();
        p.sequence = r.u32();
        p.heartbeat = r.u32();
        p.servo_pulse = r.u16();
        std::uint8_t b[kCommandSize];
        encode(p, b);
        const std::uint8_t how = r.u8();
        std::size_t n = kCommandSize;
        if (how % 8 == 1) {  // reserved bytes, CRC valid again
          b[22] = r.u8();
          b[23] = r.u8();
          wire::put32(b + 24, crc32(b, 24));
        } else if (how % 8 == 2) {  // one flipped byte: must be rejected
          b[r.u8() % kCommandSize] ^= static_cast<std::uint8_t>(1 + r.u8() % 255);
        } else if (how % 8 == 3) {
          n = r.u8() % (kCommandSize + 8);
        }
        const RigController::Input res = k.onDatagram(t, b, n);
        if (how % 8 == 2 && res == RigController::Input::kAccepted) std::abort();
        if (res == RigController::Input::kAccepted) last_accept = t;
        break;
      }
      case 2: {  // raw bytes as a datagram
        std::uint8_t b[64];
        const std::size_t n = r.u8() % sizeof b;
        for (std::size_t i = 0; i < n; ++i) b[i] = r.u8();
        if (k.onDatagram(t, b, n) == RigController::Input::kAccepted) last_accept = t;
        break;
      }
      case 3: {  // hardware readings
        const std::uint8_t bits = r.u8();
        in.estop_pressed = bits & 1;
        in.servo_fault = bits & 2;
        in.encoder_fault = bits & 4;
        in.angle_fault = bits & 8;
        ok = !(bits & 16);
        in.encoder_counts = static_cast<std::int32_t>(r.u32());
        in.psi1_raw = r.u16();
        in.psi2_raw = r.u16();
        in.belt_speed_um_s = static_cast<std::int32_t>(r.u32());
        break;
      }
      default: {  // ticks, with a fuzzed (also zero or large) step
        const int ticks = 1 + r.u8() % 16;
        const double step = 0.0005 * (r.u8() % 8);
        for (int i = 0; i < ticks; ++i) {
          t += step;
          const std::uint16_t out = k.tick(t, in, ok, meas).servo_pulse;
          if (out < lo || out > hi) std::abort();
          const bool fresh = t - last_accept < c.command_timeout;
          const bool may_follow =
              k.armed() && fresh && !k.estopLatched() && ok && !in.servo_fault && !in.estop_pressed;
          if (!may_follow && out != k.neutralPulse()) std::abort();
          if (k.applying() != may_follow) std::abort();
          // Rate: while following, at most servo_max_rate * step (+ rounding to 0.1 us) away
          // from the previous output (also when starting from neutral); neutral is at once.
          if (may_follow && ticked &&
              std::abs(0.1 * out - 0.1 * prev) > c.servo_max_rate * step + 0.1 + 1e-9)
            std::abort();
          prev = out;
          ticked = true;
        }
        break;
      }
    }
  }
  return 0;
}
