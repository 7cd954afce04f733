// The rig_driver node (see rig_driver/driver_node.h): setup, the I/O loop, the callbacks and the
// diagnostics.
#include "rig_driver/driver_node.h"

#include <arpa/inet.h>

#include <chrono>
#include <cmath>
#include <fstream>

#include "sim_ros/ros_params.h"
#include "trailer_msgs/CarTrailerState.h"
#include "trailer_msgs/RigRaw.h"

namespace rig_driver {
namespace {

double monotonicNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// rig_port, or with rig_port 0 the port in rig_port_file, waited for (rig_rt writes it when it
// has bound its socket).
int rigPort(const DriverNodeParams& p) {
  if (p.rig_port != 0) return p.rig_port;
  for (int i = 0; ros::ok(); ++i) {
    const int port = readPortFile(p.rig_port_file);
    if (port != 0) return port;
    if (i % 50 == 0)
      ROS_INFO("rig_driver: waiting for the rig's port file %s", p.rig_port_file.c_str());
    ros::WallDuration(0.1).sleep();
  }
  return 0;
}

}  // namespace

DriverNode::DriverNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh),
      pnh_(pnh),
      p_(driverNodeParamsFromMap(sim_ros::loadParamMap<DriverReconfigureConfig>(pnh))),
      core_(p_.core),
      socket_(makeAddress(p_.local_host, p_.local_port, "local"),
              makeAddress(p_.rig_host, rigPort(p_), "rig")),
      outputs_(nh_, p_.child_frame_id, p_.publish_tf),
      updater_(nh, pnh, pnh.getNamespace()) {
  advertise();
  setupDiagnostics();
  setupReconfigure();
  reportLink();
  io_ = std::thread([this] { ioLoop(); });
}

DriverNode::~DriverNode() { shutdown(); }

void DriverNode::advertise() {
  raw_pub_ = nh_.advertise<trailer_msgs::RigRaw>("rig_raw", 100);
  cmd_sub_ = nh_.subscribe("steering_cmd", 10, &DriverNode::onSteering, this,
                           ros::TransportHints().tcpNoDelay());
  srv_arm_ = pnh_.advertiseService("arm", &DriverNode::onArm, this);
  srv_disarm_ = pnh_.advertiseService("disarm", &DriverNode::onDisarm, this);
  srv_estop_ = pnh_.advertiseService("estop", &DriverNode::onEstop, this);
  srv_reset_ = pnh_.advertiseService("reset_estop", &DriverNode::onResetEstop, this);
  srv_cal_ = pnh_.advertiseService("calibrate", &DriverNode::onCalibrate, this);
}

void DriverNode::setupDiagnostics() {
  updater_.setHardwareID("rig " + toString(socket_.peer()));
  updater_.add("rig link", this, &DriverNode::diagnose);
  diag_timer_ = nh_.createWallTimer(ros::WallDuration(0.1), [this](const ros::WallTimerEvent&) {
    if (force_diag_.exchange(false)) updater_.force_update();
    updater_.update();
  });
}

void DriverNode::setupReconfigure() {
  reconfigure_ = std::make_unique<dynamic_reconfigure::Server<rig_driver::DriverReconfigureConfig>>(
      reconfigure_mutex_, pnh_);
  rig_driver::DriverReconfigureConfig dc;
  dc.max_steering = p_.core.limits.max_steering;
  dc.max_rate = p_.core.limits.max_rate;
  dc.command_timeout = p_.core.safety.command_timeout;
  dc.link_timeout = p_.core.safety.link_timeout;
  reconfigure_->updateConfig(dc);
  reconfigure_->setCallback(
      [this](rig_driver::DriverReconfigureConfig& c, uint32_t level) { onReconfigure(c, level); });
}

void DriverNode::onReconfigure(rig_driver::DriverReconfigureConfig& c, uint32_t) {
  std::lock_guard<std::mutex> lock(pending_mutex_);
  pending_limits_ = CommandLimits{c.max_steering, c.max_rate};
  pending_safety_ = SafetyConfig{c.command_timeout, c.link_timeout};
}

void DriverNode::reportLink() {
  const int bound = ntohs(socket_.localAddress().sin_port);
  pnh_.setParam("bound_port", bound);
  std::fprintf(stderr, "rig_driver: bound %s (port %d)\n", toString(socket_.localAddress()).c_str(),
               bound);
  ROS_INFO(
      "rig_driver: bound %s, rig %s, command_timeout %g s, link_timeout %g s, "
      "max_steering %g rad, max_rate %g rad/s, protocol v%d, key id %s; disarmed until ~arm "
      "is called",
      toString(socket_.localAddress()).c_str(), toString(socket_.peer()).c_str(),
      p_.core.safety.command_timeout, p_.core.safety.link_timeout, p_.core.limits.max_steering,
      p_.core.limits.max_rate, core_.link().version(), core_.link().keyId().c_str());
  if (!core_.link().authenticated())
    ROS_WARN(
        "rig_driver: allow_unauthenticated: protocol v1 without authentication: anyone "
        "on the rig's network can forge the state and steer the rig");
}

void DriverNode::shutdown() {
  if (stop_.exchange(true)) return;
  if (io_.joinable()) io_.join();
  std::uint8_t b[kMaxPacketSize];
  for (int i = 0; i < 3; ++i) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      core_.makeNeutralDisarm(monotonicNow(), b);
    }
    socket_.send(b, core_.commandSize());
  }
  ROS_INFO("rig_driver: sent neutral steering and disarm to the rig");
}

void DriverNode::ioLoop() {
  std::uint8_t buf[kMaxDatagram];
  while (!stop_) {
    const UdpSocket::Datagram d = socket_.receive(buf, sizeof buf, 1);
    const double t = monotonicNow();
    followPortFile(t);
    const ros::Time now = ros::Time::now();
    applyPending();
    std::optional<RigSample> sample;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      sample = onDatagram(d, buf, t);
      // Answer every fresh measurement at once (lowest latency), else keep the link alive.
      if (sample || t - last_send_ >= p_.keepalive_period) sendCommand(t);
    }
    if (sample) publish(*sample, now);
  }
}

void DriverNode::followPortFile(double t) {
  if (link_was_up_ || p_.rig_port_file.empty() || t - last_port_check_ <= 0.5) return;
  // A rig that restarted on another OS-chosen port has written it again.
  last_port_check_ = t;
  const int port = readPortFile(p_.rig_port_file);
  if (port != 0 && port != ntohs(socket_.peer().sin_port)) {
    sockaddr_in peer = socket_.peer();
    peer.sin_port = htons(static_cast<std::uint16_t>(port));
    std::lock_guard<std::mutex> lock(mutex_);
    socket_.setPeer(peer);
    ROS_WARN("rig_driver: the rig is now at %s (port file %s)", toString(peer).c_str(),
             p_.rig_port_file.c_str());
  }
}

std::optional<RigSample> DriverNode::onDatagram(const UdpSocket::Datagram& d,
                                                const std::uint8_t* buf, double t) {
  if (d.size > 0 && !d.from_peer) {
    core_.onForeignDatagram();
  } else if (d.size > 0) {
    RigSample s;
    if (core_.onDatagram(t, buf, d.size, &s) == RigDriverCore::Input::kMeasurement) {
      if (calibrating_) calibrator_->add(s.raw.psi1_raw, s.raw.psi2_raw, s.raw.encoder_counts);
      return s;
    }
  }
  return std::nullopt;
}

void DriverNode::sendCommand(double t) {
  std::uint8_t cmd[kMaxPacketSize];
  const SafetySupervisor::Output o = core_.makeCommand(t, cmd);
  last_send_ = t;
  if (link_was_up_ && !o.link_up) {
    force_diag_ = true;
    ROS_ERROR("rig_driver: link lost (no measurement for %.3f s): disarmed",
              core_.safety().config().link_timeout);
  }
  link_was_up_ = o.link_up;
  socket_.send(cmd, core_.commandSize());
}

void DriverNode::applyPending() {
  std::lock_guard<std::mutex> plock(pending_mutex_);
  if (!pending_limits_ && !pending_safety_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (pending_limits_) core_.setLimits(*pending_limits_);
  if (pending_safety_) core_.setSafety(*pending_safety_);
  pending_limits_.reset();
  pending_safety_.reset();
}

void DriverNode::publish(const RigSample& s, const ros::Time& now) {
  const double stamp_s = clock_.update(now.toSec(), s.t_ctrl);
  ros::Time stamp;
  stamp.fromSec(stamp_s > 0.0 ? stamp_s : now.toSec());
  trailer_msgs::CarTrailerState m;
  m.header.stamp = stamp;
  m.header.frame_id = p_.frame_id;
  m.X = s.est.X;
  m.Y = s.Y;
  m.psi1 = s.psi1;
  m.psi2 = s.psi2;
  m.sigma1 = s.est.sigma1;
  m.sigma2 = s.est.sigma2;
  m.sigma3 = s.est.sigma3;
  m.delta = s.delta;
  m.V = s.V;
  m.jackknifed = s.jackknifed;
  outputs_.publish(m);  // state, odom, joint_states, tf: the same as the simulation
  publishRaw(s, stamp);
}

void DriverNode::publishRaw(const RigSample& s, const ros::Time& stamp) {
  trailer_msgs::RigRaw r;
  r.header.stamp = stamp;
  r.sequence = s.raw.sequence;
  r.controller_time_us = s.raw.controller_time_us;
  r.encoder_counts = s.raw.encoder_counts;
  r.psi1_raw = s.raw.psi1_raw;
  r.psi2_raw = s.raw.psi2_raw;
  r.belt_speed_um_s = s.raw.belt_speed_um_s;
  r.servo_pulse = s.raw.servo_pulse;
  r.status = s.raw.status;
  r.last_command_sequence = s.raw.last_command_sequence;
  r.latency = s.latency;
  raw_pub_.publish(r);
}

void DriverNode::onSteering(const trailer_msgs::SteeringCommand::ConstPtr& msg) {
  bool ok;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ok = core_.onSteering(monotonicNow(), msg->steering_angle);
  }
  if (!ok)
    ROS_WARN_THROTTLE(1.0,
                      "rig_driver: rejected a non-finite steering command (%f); "
                      "the previous one keeps ageing towards command_timeout",
                      msg->steering_angle);
}

bool DriverNode::onArm(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::string why;
  std::lock_guard<std::mutex> lock(mutex_);
  if (calibrating_) {
    res.success = false;
    res.message = "calibration in progress";
    return true;
  }
  res.success = core_.arm(monotonicNow(), &why);
  res.message = why;
  if (res.success)
    ROS_WARN("rig_driver: ARMED: steering commands now reach the rig");
  else
    ROS_WARN("rig_driver: arm refused: %s", why.c_str());
  force_diag_ = true;
  return true;
}

bool DriverNode::onDisarm(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  core_.disarm("disarm service");
  res.success = true;
  res.message = "disarmed";
  ROS_INFO("rig_driver: disarmed by service");
  force_diag_ = true;
  return true;
}

bool DriverNode::onEstop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  core_.estop("estop service");
  // Tell the rig at once (not at the next measurement): it holds neutral from its next period.
  std::uint8_t b[kMaxPacketSize];
  core_.makeCommand(monotonicNow(), b);
  socket_.send(b, core_.commandSize());
  res.success = true;
  res.message = "e-stop latched: disarmed, neutral steering; reset_estop, then arm to resume";
  ROS_ERROR("rig_driver: E-STOP latched");
  force_diag_ = true;
  return true;
}

bool DriverNode::onResetEstop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  core_.resetEstop();
  res.success = true;
  res.message = "e-stop latch cleared; still disarmed";
  ROS_WARN("rig_driver: e-stop latch cleared (still disarmed)");
  force_diag_ = true;
  return true;
}

bool DriverNode::onCalibrate(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (!startCalibration(res)) return true;
  ros::WallDuration(p_.calibration_duration).sleep();
  const ZeroCalibrator::Result r = finishCalibration();
  if (!r.ok) {
    res.success = false;
    res.message = "calibration failed: " + r.message;
    ROS_ERROR("rig_driver: %s", res.message.c_str());
    return true;
  }
  storeCalibration(r, res);
  ROS_INFO("rig_driver: calibration: %s", res.message.c_str());
  return true;
}

bool DriverNode::startCalibration(std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (core_.safety().armed()) {
    res.success = false;
    res.message = "refused while armed: disarm and stand the vehicle straight first";
    return false;
  }
  calibrator_.emplace(core_.config().calibration.angle_counts_per_rev);
  calibrating_ = true;
  return true;
}

ZeroCalibrator::Result DriverNode::finishCalibration() {
  std::lock_guard<std::mutex> lock(mutex_);
  calibrating_ = false;
  const std::size_t min_samples = 10;
  const ZeroCalibrator::Result r = calibrator_->result(min_samples, p_.calibration_max_spread);
  if (r.ok) {
    RigCalibration c = core_.config().calibration;
    c.psi1_offset = r.psi1_offset;
    c.psi2_offset = r.psi2_offset;
    if (p_.calibrate_y) c.y_offset = r.y_offset;
    core_.setCalibration(c);
  }
  return r;
}

// The offsets as private parameters and, with ~calibration_file, in that file.
void DriverNode::storeCalibration(const ZeroCalibrator::Result& r,
                                  std_srvs::Trigger::Response& res) {
  pnh_.setParam("psi1_offset", r.psi1_offset);
  pnh_.setParam("psi2_offset", r.psi2_offset);
  if (p_.calibrate_y) pnh_.setParam("y_offset", r.y_offset);
  std::string file;
  pnh_.param<std::string>("calibration_file", file, "");
  char msg[256];
  std::snprintf(msg, sizeof msg, "psi1_offset %.3f, psi2_offset %.3f counts (spread %.2f, %.2f)",
                r.psi1_offset, r.psi2_offset, r.psi1_spread, r.psi2_spread);
  res.message = msg;
  res.success = true;
  if (!file.empty()) {
    std::ofstream f(file);
    f << calibrationYaml(r, p_.calibrate_y, "vehicle straight");
    if (!f) {
      res.success = false;
      res.message += "; applied, but cannot write " + file;
    } else {
      res.message += "; written to " + file;
    }
  }
}

void DriverNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& st) {
  std::lock_guard<std::mutex> lock(mutex_);
  const PeriodStats ps = periodStats();
  diagnoseSummary(st, ps);
  diagnoseDetails(st, ps);
}

DriverNode::PeriodStats DriverNode::periodStats() {
  const double t = monotonicNow();
  const rig_rt::LinkStats& ls = core_.link().stats();
  const SequenceTracker& q = core_.sequence();
  PeriodStats ps;
  const double dt = last_diag_t_ > 0.0 ? t - last_diag_t_ : 0.0;
  ps.rate = dt > 0.0 ? (ls.accepted - last_accepted_) / dt : 0.0;
  const std::uint64_t d_lost = q.lost() - std::min(q.lost(), last_lost_);
  const std::uint64_t d_got = ls.accepted - last_accepted_;
  ps.auth_failing = ls.authFailures() != last_auth_failures_;
  last_auth_failures_ = ls.authFailures();
  ps.recent_loss = d_got + d_lost > 0 ? double(d_lost) / double(d_got + d_lost) : 0.0;
  LatencyWindow& lw = core_.latencies();
  ps.lat_med = lw.quantile(0.5);
  ps.lat_p99 = lw.quantile(0.99);
  ps.lat_max = lw.max();
  lw.clear();
  last_diag_t_ = t;
  last_accepted_ = ls.accepted;
  last_lost_ = q.lost();
  return ps;
}

void DriverNode::diagnoseSummary(diagnostic_updater::DiagnosticStatusWrapper& st,
                                 const PeriodStats& ps) {
  const rig_rt::LinkStats& ls = core_.link().stats();
  const SafetySupervisor& sv = core_.safety();
  const bool link = sv.linkUp();
  if (!link && ps.auth_failing) {
    // A key mismatch (or a v1 rig) shows as what it is, not as a timeout.
    st.summary(diagnostic_msgs::DiagnosticStatus::ERROR, core_.link().authError());
  } else if (!link) {
    st.summary(
        diagnostic_msgs::DiagnosticStatus::ERROR,
        ls.accepted == 0 ? "no link: no measurement from the rig yet" : "link lost: disarmed");
  } else if (!core_.link().authenticated()) {
    st.summary(diagnostic_msgs::DiagnosticStatus::WARN,
               "UNAUTHENTICATED link (protocol v1, allow_unauthenticated)");
  } else if (sv.estopLatched()) {
    st.summary(diagnostic_msgs::DiagnosticStatus::WARN, "e-stop latched");
  } else if (ps.recent_loss > p_.loss_warn) {
    st.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "packet loss %.1f %%",
                100.0 * ps.recent_loss);
  } else if (ps.lat_med > p_.latency_warn) {
    st.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "round trip %.2f ms", 1e3 * ps.lat_med);
  } else {
    st.summary(diagnostic_msgs::DiagnosticStatus::OK, sv.armed() ? "armed" : "disarmed");
  }
}

void DriverNode::diagnoseDetails(diagnostic_updater::DiagnosticStatusWrapper& st,
                                 const PeriodStats& ps) {
  const DriverStats& s = core_.stats();
  const rig_rt::LinkStats& ls = core_.link().stats();
  const SequenceTracker& q = core_.sequence();
  const SafetySupervisor& sv = core_.safety();
  st.add("link up", sv.linkUp());
  st.add("armed", sv.armed());
  st.add("e-stop latched", sv.estopLatched());
  st.add("last disarm reason", sv.lastDisarmReason());
  st.addf("measurement rate [Hz]", "%.1f", ps.rate);
  st.addf("loss (last period)", "%.4f", ps.recent_loss);
  st.addf("loss (total)", "%.4f", q.lossRatio());
  st.add("lost packets", q.lost());
  st.add("duplicates", q.duplicates());
  st.add("out of order", q.outOfOrder());
  st.add("protocol version", core_.link().version());
  st.add("key id", core_.link().keyId());
  st.add("authentication",
         core_.link().authError().empty() ? std::string("ok") : core_.link().authError());
  st.add("rig sessions", ls.sessions);
  st.add("stale session packets", ls.stale_session);
  st.add("replayed or old packets", ls.not_newest);
  st.add("bad MAC", ls.bad_mac);
  st.add("wrong key id", ls.wrong_key);
  st.add("unauthenticated (v1) packets", ls.unauthenticated);
  st.add("CRC errors", ls.bad_crc);
  st.add("wrong size", ls.wrong_size);
  st.add("wrong magic", ls.wrong_magic);
  st.add("wrong version", ls.wrong_version);
  st.add("foreign datagrams", s.foreign);
  st.addf("round trip median [ms]", "%.3f", 1e3 * ps.lat_med);
  st.addf("round trip p99 [ms]", "%.3f", 1e3 * ps.lat_p99);
  st.addf("round trip max [ms]", "%.3f", 1e3 * ps.lat_max);
  st.add("rejected commands (non-finite)", sv.rejectedCommands());
  st.add("stale command events", sv.staleEvents());
  st.add("link loss events", sv.linkLossEvents());
  st.addf("setpoint [rad]", "%.4f", core_.lastSetpoint());
  st.add("commands sent", s.commands_sent);
}

}  // namespace rig_driver
