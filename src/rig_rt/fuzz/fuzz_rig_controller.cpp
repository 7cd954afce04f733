// libFuzzer target over RigController: the input is a sequence of events, each a datagram from
// the PC or a hardware reading, with the time advancing. Property, checked after every tick:
// the servo output is inside [servo_min_pulse, servo_max_pulse], changes by at most
// servo_max_rate while following the PC, and is neutral unless the rig is armed, not e-stopped,
// fresh (a command accepted less than command_timeout ago) and fault-free.
// Random bytes never carry a valid MAC, so command events are built from fuzzed fields and
// signed by the harness with a fixed test key, as the PC's link endpoint (which reads the
// controller's measurements, so its echo opens the session); a fraction is sent with flipped
// bytes or truncated (must be rejected), replayed (must not be accepted), from a second PC
// session, or raw.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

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

LinkConfig testLink() {
  std::uint8_t b[kKeyBytes];
  for (std::size_t i = 0; i < kKeyBytes; ++i) b[i] = static_cast<std::uint8_t>(0xA0 + i);
  LinkConfig c;
  c.key = makeKey(b);  // the fixed test key of the harness
  return c;
}

// The controller's configuration from the input's first bytes.
RigControllerConfig configFrom(Reader& r) {
  RigControllerConfig c;
  c.measurement_every = 1 + r.u8() % 8;
  c.command_timeout = 0.002 + 0.001 * (r.u8() % 200);
  c.servo_max_rate = 100.0 + 100.0 * r.u8();
  c.filter_tau = 0.001 * (r.u8() % 50);
  static const LinkConfig link = testLink();
  c.link = link;
  return c;
}

// One input's run: the controller, the PC and a restarted PC, and what the property needs.
// Each event aborts when the property fails.
struct Harness {
  explicit Harness(Reader& reader)
      : r(reader),
        c(configFrom(reader)),
        k(c),
        pc(c.link, LinkEndpoint::Receives::kMeasurements),
        pc2(c.link, LinkEndpoint::Receives::kMeasurements),
        lo(static_cast<std::uint16_t>(std::lround(c.servo_min_pulse * 10))),
        hi(static_cast<std::uint16_t>(std::lround(c.servo_max_pulse * 10))),
        prev(k.servoPulse()) {}

  void command() {  // a signed command with fuzzed fields
    CommandPacket p;
    p.flags = r.u16();
    p.heartbeat = r.u32();
    p.servo_pulse = r.u16();
    const std::uint8_t how = r.u8();
    std::uint8_t b[kMaxPacketSize];
    std::size_t n = (how % 8 == 4 ? pc2 : pc).seal(p, b);
    bool must_reject = false, must_not_accept = false;
    if (how % 8 == 2) {  // one flipped byte: must be rejected
      b[r.u8() % n] ^= static_cast<std::uint8_t>(1 + r.u8() % 255);
      must_reject = true;
    } else if (how % 8 == 3) {  // truncated or padded
      n = r.u8() % (kCommandSizeV2 + 8);
      must_reject = n != kCommandSizeV2;
    } else if (how % 8 == 5 && last_n > 0) {  // a replay of the previous command
      std::memcpy(b, last, last_n);
      n = last_n;
      must_not_accept = true;
    }
    const RigController::Input res = k.onDatagram(t, b, n);
    if (must_reject && res != RigController::Input::kRejected) std::abort();
    if (must_not_accept && res == RigController::Input::kAccepted) std::abort();
    if (res == RigController::Input::kAccepted) last_accept = t;
    std::memcpy(last, b, n);
    last_n = n;
  }

  void raw() {  // raw bytes as a datagram
    std::uint8_t b[kMaxPacketSize];
    const std::size_t n = r.u8() % (sizeof b + 1);
    for (std::size_t i = 0; i < n; ++i) b[i] = r.u8();
    if (k.onDatagram(t, b, n) == RigController::Input::kAccepted) std::abort();  // no key
  }

  void hardware() {  // hardware readings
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
  }

  void ticks() {  // ticks, with a fuzzed (also zero or large) step
    const int ticks = 1 + r.u8() % 16;
    const double step = 0.0005 * (r.u8() % 8);
    for (int i = 0; i < ticks; ++i) {
      t += step;
      const RigController::Tick tk = k.tick(t, in, ok, meas);
      const std::uint16_t out = tk.servo_pulse;
      if (tk.measurement) {  // both PCs read it (their echo opens their session)
        MeasurementPacket m;
        pc.receive(meas, tk.measurement_size, m);
        pc2.receive(meas, tk.measurement_size, m);
      }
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
  }

  Reader& r;
  const RigControllerConfig c;
  RigController k;
  LinkEndpoint pc, pc2;  // pc2: a restarted PC
  std::uint8_t last[kMaxPacketSize];
  std::size_t last_n = 0;
  const std::uint16_t lo, hi;
  HalReadings in;
  bool ok = true;
  double t = 0.0, last_accept = -1e9;
  std::uint16_t prev;
  bool ticked = false;
  std::uint8_t meas[kMaxPacketSize];
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader r{data, size};
  Harness h(r);
  while (r.more()) {
    switch (r.u8() % 6) {
      case 0:
      case 1:
        h.command();
        break;
      case 2:
        h.raw();
        break;
      case 3:
        h.hardware();
        break;
      default:
        h.ticks();
        break;
    }
  }
  return 0;
}
