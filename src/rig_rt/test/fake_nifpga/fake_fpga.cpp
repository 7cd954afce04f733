#include "fake_fpga.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "NiFpga_RigIo.h"

namespace rig_rt {
namespace fake_nifpga {

namespace td = trailer_model;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr long kMaxCatchUp = 10000;  // loops per access; more is dropped (a stopped process)

std::int64_t monotonicNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

bool flag(Config& m, const std::string& key) { return m.flag(key, false); }

// The register's declared type; false for an unknown offset.
bool registerKind(std::uint32_t reg, NiFpgaFake_Kind& kind) {
  switch (reg) {
    case NiFpga_RigIo_IndicatorBool_EstopPressed:
    case NiFpga_RigIo_IndicatorBool_ServoFault:
    case NiFpga_RigIo_IndicatorBool_EncoderFault:
    case NiFpga_RigIo_IndicatorBool_AngleFault:
    case NiFpga_RigIo_ControlBool_ServoEnable:
      kind = NiFpgaFake_Bool;
      return true;
    case NiFpga_RigIo_IndicatorU16_Psi1Raw:
    case NiFpga_RigIo_IndicatorU16_Psi2Raw:
    case NiFpga_RigIo_ControlU16_ServoPulse:
      kind = NiFpgaFake_U16;
      return true;
    case NiFpga_RigIo_IndicatorI32_EncoderCounts:
    case NiFpga_RigIo_IndicatorI32_BeltSpeed:
      kind = NiFpgaFake_I32;
      return true;
    case NiFpga_RigIo_IndicatorU32_FpgaTick:
    case NiFpga_RigIo_ControlU32_RtHeartbeat:
      kind = NiFpgaFake_U32;
      return true;
    default:
      return false;
  }
}

bool isControl(std::uint32_t reg) {
  return reg == NiFpga_RigIo_ControlBool_ServoEnable || reg == NiFpga_RigIo_ControlU16_ServoPulse ||
         reg == NiFpga_RigIo_ControlU32_RtHeartbeat;
}

// floor(v) mod cpr, in [0, cpr).
std::uint16_t angleCounts(double v, double cpr) {
  double r = std::fmod(std::floor(v), cpr);
  if (r < 0.0) r += cpr;
  return static_cast<std::uint16_t>(r);
}

// The registry of sessions (NI's driver keeps its own).
struct Registry {
  std::mutex m;
  int initialized = 0;
  NiFpga_Session next = 1;
  std::map<NiFpga_Session, std::shared_ptr<FakeFpga>> open;
  std::shared_ptr<FakeFpga> last;
};
Registry& registry() {
  static Registry r;
  return r;
}

std::shared_ptr<FakeFpga> find(NiFpga_Session s) {
  Registry& r = registry();
  std::lock_guard<std::mutex> l(r.m);
  const auto it = r.open.find(s);
  return it == r.open.end() ? nullptr : it->second;
}
}  // namespace

FakeFpgaConfig fakeFpgaConfigFrom(Config& m) {
  FakeFpgaConfig c;
  c.signature = m.text("signature", "");
  if (c.signature.empty()) throw ConfigError("signature", "config key 'signature' is required");
  c.resource = m.text("resource", c.resource);
  const std::string clock = m.text("clock", "stepped");
  if (clock != "stepped" && clock != "free")
    throw ConfigError("clock", "config key 'clock' = '" + clock + "': allowed stepped, free");
  c.free_running = clock == "free";
  c.heartbeat_timeout = m.number("heartbeat_timeout", c.heartbeat_timeout, 1e-4, 10.0);
  c.estop = flag(m, "inject/estop");
  c.servo_fault = flag(m, "inject/servo_fault");
  c.encoder_fault = flag(m, "inject/encoder_fault");
  c.angle_fault = flag(m, "inject/angle_fault");
  c.stall_after = m.integer("inject/stall_after", -1, -1, 2000000000L);
  c.encoder_stuck = flag(m, "inject/encoder_stuck");
  c.psi1_raw = static_cast<int>(m.integer("inject/psi1_raw", -1, -1, 65535));
  c.psi2_raw = static_cast<int>(m.integer("inject/psi2_raw", -1, -1, 65535));
  c.read_error = flag(m, "inject/read_error");
  c.enable_error = flag(m, "inject/enable_error");
  // The FPGA's counters have no noise of their own; the simulated rig's noise keys are read
  // (so that one file serves both HALs) but not used.
  c.rig = simulatedRigConfigFrom(m);
  m.checkAllUsed();
  return c;
}

FakeFpga::FakeFpga(const FakeFpgaConfig& c)
    : c_(c),
      rig_(c.rig),
      neutral_(static_cast<std::uint16_t>(std::lround(c.rig.servo_center * 10.0))),
      hb_timeout_loops_(std::max(1L, std::lround(c.heartbeat_timeout / c.rig.dt))),
      pulse_ctl_(neutral_) {
  stalled_ = c_.stall_after == 0;
  start_ns_ = monotonicNs();
  rig_.setServoFault(true);  // ServoEnable is false until the RT side sets it: limp
  sampleLocked();
}

void FakeFpga::sampleLocked() {
  if (stalled_) return;
  const SimulatedRigConfig& r = c_.rig;
  const td::State& x = rig_.state();
  const double k = r.angle_counts_per_rev / (2.0 * kPi);
  if (!(c_.encoder_stuck && encoder_frozen_)) {
    const double enc = std::floor(r.y_offset + r.y_sign * x[td::kY] * r.counts_per_metre);
    encoder_ = static_cast<std::int32_t>(std::clamp(enc, -2147483648.0, 2147483647.0));
    encoder_frozen_ = true;
  }
  psi1_ = c_.psi1_raw >= 0
              ? static_cast<std::uint16_t>(c_.psi1_raw)
              : angleCounts(r.psi1_offset + r.psi1_sign * x[td::kPsi1] * k, r.angle_counts_per_rev);
  psi2_ = c_.psi2_raw >= 0
              ? static_cast<std::uint16_t>(c_.psi2_raw)
              : angleCounts(r.psi2_offset + r.psi2_sign * x[td::kPsi2] * k, r.angle_counts_per_rev);
  belt_ = static_cast<std::int32_t>(std::lround(-r.V * 1e6));
}

void FakeFpga::loopLocked() {
  ++loops_;
  // The VI's heartbeat watchdog: a change of RtHeartbeat seen in this loop restarts it.
  if (hb_ != hb_seen_) {
    hb_seen_ = hb_;
    hb_change_loop_ = loops_;
  }
  fallback_ = loops_ - hb_change_loop_ >= hb_timeout_loops_;
  out_pulse_ = !enable_ ? 0 : fallback_ ? neutral_ : pulse_ctl_;
  rig_.setServoFault(out_pulse_ == 0);  // no pulses: the servo does not move
  rig_.writeServoPulse(static_cast<double>(loops_) * c_.rig.dt,
                       out_pulse_ == 0 ? neutral_ : out_pulse_);
  if (c_.stall_after >= 0 && loops_ >= c_.stall_after) stalled_ = true;
  if (stalled_) return;
  ++tick_;
  sampleLocked();
}

void FakeFpga::catchUpLocked() {
  if (!c_.free_running || closed_) return;
  const std::int64_t period_ns = std::llround(c_.rig.dt * 1e9);
  const std::int64_t due = (monotonicNs() - start_ns_) / period_ns;
  long owed = static_cast<long>(due - loops_);
  if (owed > kMaxCatchUp) {  // a stopped process: the FPGA's loop does not owe that time
    start_ns_ += static_cast<std::int64_t>(owed - kMaxCatchUp) * period_ns;
    owed = kMaxCatchUp;
  }
  for (long i = 0; i < owed; ++i) loopLocked();
}

void FakeFpga::reset(const td::State& x, double servo_position) {
  std::lock_guard<std::mutex> l(m_);
  rig_.reset(x, servo_position);
  sampleLocked();
}

void FakeFpga::step(int n) {
  std::lock_guard<std::mutex> l(m_);
  for (int i = 0; i < n; ++i) loopLocked();
}

void FakeFpga::setEstop(bool on) {
  std::lock_guard<std::mutex> l(m_);
  c_.estop = on;
}
void FakeFpga::setServoFault(bool on) {
  std::lock_guard<std::mutex> l(m_);
  c_.servo_fault = on;
}
void FakeFpga::setEncoderFault(bool on) {
  std::lock_guard<std::mutex> l(m_);
  c_.encoder_fault = on;
}
void FakeFpga::setAngleFault(bool on) {
  std::lock_guard<std::mutex> l(m_);
  c_.angle_fault = on;
}
void FakeFpga::setStalled(bool on) {
  std::lock_guard<std::mutex> l(m_);
  stalled_ = on;
  if (!on) c_.stall_after = -1;
}
void FakeFpga::setReadError(bool on) {
  std::lock_guard<std::mutex> l(m_);
  c_.read_error = on;
}

std::uint16_t FakeFpga::servoPulseControl() const {
  std::lock_guard<std::mutex> l(m_);
  return pulse_ctl_;
}
bool FakeFpga::servoEnable() const {
  std::lock_guard<std::mutex> l(m_);
  return enable_;
}
std::uint32_t FakeFpga::heartbeat() const {
  std::lock_guard<std::mutex> l(m_);
  return hb_;
}
std::uint32_t FakeFpga::tick() const {
  std::lock_guard<std::mutex> l(m_);
  return tick_;
}
std::uint16_t FakeFpga::outputPulse() const {
  std::lock_guard<std::mutex> l(m_);
  return out_pulse_;
}
bool FakeFpga::heartbeatFallback() const {
  std::lock_guard<std::mutex> l(m_);
  return fallback_;
}
long FakeFpga::loops() const {
  std::lock_guard<std::mutex> l(m_);
  return loops_;
}
double FakeFpga::time() const {
  std::lock_guard<std::mutex> l(m_);
  return static_cast<double>(loops_) * c_.rig.dt;
}
bool FakeFpga::closed() const {
  std::lock_guard<std::mutex> l(m_);
  return closed_;
}
std::uint16_t FakeFpga::pulseAtClose() const {
  std::lock_guard<std::mutex> l(m_);
  return pulse_at_close_;
}
bool FakeFpga::enableAtClose() const {
  std::lock_guard<std::mutex> l(m_);
  return enable_at_close_;
}
std::vector<std::pair<std::uint32_t, std::uint64_t>> FakeFpga::writes() const {
  std::lock_guard<std::mutex> l(m_);
  return writes_;
}

NiFpga_Status FakeFpga::read(std::uint32_t reg, NiFpgaFake_Kind kind, std::uint64_t* bits) {
  std::lock_guard<std::mutex> l(m_);
  NiFpgaFake_Kind k;
  if (!registerKind(reg, k) || k != kind) return NiFpga_Status_InvalidParameter;
  catchUpLocked();
  if (c_.read_error && !isControl(reg)) return NiFpga_Status_CommunicationTimeout;
  switch (reg) {
    case NiFpga_RigIo_IndicatorBool_EstopPressed:
      *bits = c_.estop;
      break;
    case NiFpga_RigIo_IndicatorBool_ServoFault:
      *bits = c_.servo_fault;
      break;
    case NiFpga_RigIo_IndicatorBool_EncoderFault:
      *bits = c_.encoder_fault;
      break;
    case NiFpga_RigIo_IndicatorBool_AngleFault:
      *bits = c_.angle_fault;
      break;
    case NiFpga_RigIo_IndicatorU16_Psi1Raw:
      *bits = psi1_;
      break;
    case NiFpga_RigIo_IndicatorU16_Psi2Raw:
      *bits = psi2_;
      break;
    case NiFpga_RigIo_IndicatorI32_EncoderCounts:
      *bits = static_cast<std::uint64_t>(static_cast<std::int64_t>(encoder_));
      break;
    case NiFpga_RigIo_IndicatorI32_BeltSpeed:
      *bits = static_cast<std::uint64_t>(static_cast<std::int64_t>(belt_));
      break;
    case NiFpga_RigIo_IndicatorU32_FpgaTick:
      *bits = tick_;
      break;
    case NiFpga_RigIo_ControlBool_ServoEnable:
      *bits = enable_;
      break;
    case NiFpga_RigIo_ControlU16_ServoPulse:
      *bits = pulse_ctl_;
      break;
    case NiFpga_RigIo_ControlU32_RtHeartbeat:
      *bits = hb_;
      break;
    default:
      return NiFpga_Status_InvalidParameter;
  }
  return NiFpga_Status_Success;
}

NiFpga_Status FakeFpga::write(std::uint32_t reg, NiFpgaFake_Kind kind, std::uint64_t bits) {
  std::lock_guard<std::mutex> l(m_);
  NiFpgaFake_Kind k;
  if (!registerKind(reg, k) || k != kind || !isControl(reg)) return NiFpga_Status_InvalidParameter;
  if (closed_) return NiFpga_Status_InvalidSession;
  catchUpLocked();
  if (reg == NiFpga_RigIo_ControlBool_ServoEnable && bits != 0 && c_.enable_error)
    return NiFpga_Status_HardwareFault;
  writes_.emplace_back(reg, bits);
  if (reg == NiFpga_RigIo_ControlBool_ServoEnable) enable_ = bits != 0;
  if (reg == NiFpga_RigIo_ControlU16_ServoPulse) pulse_ctl_ = static_cast<std::uint16_t>(bits);
  if (reg == NiFpga_RigIo_ControlU32_RtHeartbeat) hb_ = static_cast<std::uint32_t>(bits);
  return NiFpga_Status_Success;
}

void FakeFpga::close() {
  std::lock_guard<std::mutex> l(m_);
  catchUpLocked();
  closed_ = true;
  pulse_at_close_ = pulse_ctl_;
  enable_at_close_ = enable_;
  enable_ = false;  // the VI resets with the last session: no pulses
  out_pulse_ = 0;
}

std::shared_ptr<FakeFpga> lastDevice() {
  Registry& r = registry();
  std::lock_guard<std::mutex> l(r.m);
  return r.last;
}

int initializeCount() {
  Registry& r = registry();
  std::lock_guard<std::mutex> l(r.m);
  return r.initialized;
}

int openSessions() {
  Registry& r = registry();
  std::lock_guard<std::mutex> l(r.m);
  return static_cast<int>(r.open.size());
}

}  // namespace fake_nifpga
}  // namespace rig_rt

using rig_rt::fake_nifpga::FakeFpga;

extern "C" {

NiFpga_Status NiFpgaFake_Initialize(void) {
  auto& r = rig_rt::fake_nifpga::registry();
  std::lock_guard<std::mutex> l(r.m);
  ++r.initialized;
  return NiFpga_Status_Success;
}

NiFpga_Status NiFpgaFake_Finalize(void) {
  auto& r = rig_rt::fake_nifpga::registry();
  std::lock_guard<std::mutex> l(r.m);
  if (r.initialized <= 0) return NiFpga_Status_ResourceNotInitialized;
  --r.initialized;
  return NiFpga_Status_Success;
}

NiFpga_Status NiFpgaFake_Open(const char* bitfile, const char* signature, const char* resource,
                              uint32_t attribute, NiFpga_Session* session) {
  (void)attribute;  // NoRun: the fake's VI always runs
  if (!bitfile || !signature || !resource || !session) return NiFpga_Status_InvalidParameter;
  auto& r = rig_rt::fake_nifpga::registry();
  {
    std::lock_guard<std::mutex> l(r.m);
    if (r.initialized <= 0) return NiFpga_Status_ResourceNotInitialized;
  }
  rig_rt::fake_nifpga::FakeFpgaConfig c;
  try {
    rig_rt::Config m;
    m.loadFile(bitfile);
    c = rig_rt::fake_nifpga::fakeFpgaConfigFrom(m);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fake FPGA: bitfile '%s': %s\n", bitfile, e.what());
    return NiFpga_Status_BitfileReadError;
  }
  if (c.signature != signature) return NiFpga_Status_SignatureMismatch;
  if (c.resource != resource) return NiFpga_Status_InvalidResourceName;
  auto dev = std::make_shared<FakeFpga>(c);
  std::lock_guard<std::mutex> l(r.m);
  *session = r.next++;
  r.open[*session] = dev;
  r.last = dev;
  return NiFpga_Status_Success;
}

NiFpga_Status NiFpgaFake_Close(NiFpga_Session session, uint32_t attribute) {
  (void)attribute;
  std::shared_ptr<FakeFpga> dev;
  {
    auto& r = rig_rt::fake_nifpga::registry();
    std::lock_guard<std::mutex> l(r.m);
    const auto it = r.open.find(session);
    if (it == r.open.end()) return NiFpga_Status_InvalidSession;
    dev = it->second;
    r.open.erase(it);
  }
  dev->close();
  return NiFpga_Status_Success;
}

NiFpga_Status NiFpgaFake_Run(NiFpga_Session session, uint32_t) {
  return rig_rt::fake_nifpga::find(session) ? NiFpga_Status_Success : NiFpga_Status_InvalidSession;
}

NiFpga_Status NiFpgaFake_Abort(NiFpga_Session session) { return NiFpgaFake_Run(session, 0); }

NiFpga_Status NiFpgaFake_Reset(NiFpga_Session session) { return NiFpgaFake_Run(session, 0); }

NiFpga_Status NiFpgaFake_Read(NiFpga_Session session, uint32_t reg, NiFpgaFake_Kind kind,
                              uint64_t* bits) {
  const auto dev = rig_rt::fake_nifpga::find(session);
  if (!dev) return NiFpga_Status_InvalidSession;
  return dev->read(reg, kind, bits);
}

NiFpga_Status NiFpgaFake_Write(NiFpga_Session session, uint32_t reg, NiFpgaFake_Kind kind,
                               uint64_t bits) {
  const auto dev = rig_rt::fake_nifpga::find(session);
  if (!dev) return NiFpga_Status_InvalidSession;
  return dev->write(reg, kind, bits);
}

}  // extern "C"
