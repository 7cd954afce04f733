// Contract of the controller node alone (test/controller_contract.test): this test owns /clock
// (sim time) and plays the plant. Checks: one answer per state with state_stamp = its stamp and
// eq. (15) on it; a repeated stamp answered again with the same command; a state with NaN
// dropped (no answer) and counted; no fresh state for ~state_timeout -> zero steering and an
// ERROR diagnostic; reconfigure out of range refused (the old value answered), in range applied
// from the next state; a time jump back (plant reset) restarts the controller; the diagnostics
// carry the configured tau and the measured delays.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <trailer_msgs/CarTrailerState.h>
#include <trailer_msgs/SteeringCommand.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

#include "sim_testing/ros_test_main.h"
#include "sim_testing/wall_wait.h"

namespace {

class Contract : public ::testing::Test {
 protected:
  void SetUp() override {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10, true);
    setClock(0.0);
    state_pub_ = nh_.advertise<trailer_msgs::CarTrailerState>("state", 10);
    cmd_sub_ = nh_.subscribe("steering_cmd", 1000, &Contract::onCommand, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 100, &Contract::onDiag, this);
    ASSERT_TRUE(
        ros::service::waitForService("trailer_controller/set_parameters", ros::Duration(20.0)));
    sim_testing::waitUntil(
        [this] { return state_pub_.getNumSubscribers() > 0 && cmd_sub_.getNumPublishers() > 0; },
        20.0, 0.01);
    ASSERT_GT(state_pub_.getNumSubscribers(), 0u);
    ros::WallDuration(0.3).sleep();
  }

  void setClock(double t) {
    rosgraph_msgs::Clock c;
    c.clock = ros::Time(t);
    clock_pub_.publish(c);
  }

  void onCommand(const trailer_msgs::SteeringCommand::ConstPtr& c) {
    std::lock_guard<std::mutex> l(m_);
    cmds_.push_back(*c);
  }
  void onDiag(const diagnostic_msgs::DiagnosticArray::ConstPtr& d) {
    std::lock_guard<std::mutex> l(m_);
    for (const auto& s : d->status) {
      if (s.name.find("control loop") != std::string::npos) diags_.push_back(s);
    }
  }

  // Publishes a state at t (clock first, as the plant does) and waits for its answer.
  std::vector<trailer_msgs::SteeringCommand> send(double t, double Y, double psi1, double psi2,
                                                  double wait = 2.0) {
    setClock(t);
    ros::WallDuration(0.01).sleep();
    trailer_msgs::CarTrailerState s;
    s.header.stamp = ros::Time(t);
    s.Y = Y;
    s.psi1 = psi1;
    s.psi2 = psi2;
    s.V = -1.0;
    state_pub_.publish(s);
    return answersFor(ros::Time(t), wait);
  }

  std::vector<trailer_msgs::SteeringCommand> answersFor(const ros::Time& stamp, double wait) {
    std::vector<trailer_msgs::SteeringCommand> out;
    if (wait <= 0.0) {  // what has arrived so far
      std::lock_guard<std::mutex> l(m_);
      for (const auto& c : cmds_) {
        if (c.state_stamp == stamp) out.push_back(c);
      }
      return out;
    }
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(wait);
    while (ros::WallTime::now() < until) {
      {
        std::lock_guard<std::mutex> l(m_);
        out.clear();
        for (const auto& c : cmds_) {
          if (c.state_stamp == stamp) out.push_back(c);
        }
      }
      if (!out.empty() && wait > 0.3) {
        ros::WallDuration(0.05).sleep();  // a second answer would arrive now
        std::lock_guard<std::mutex> l(m_);
        out.clear();
        for (const auto& c : cmds_) {
          if (c.state_stamp == stamp) out.push_back(c);
        }
        return out;
      }
      ros::WallDuration(0.005).sleep();
    }
    return out;
  }

  bool reconfigure(const std::string& name, double value, double* answered) {
    dynamic_reconfigure::Reconfigure srv;
    dynamic_reconfigure::DoubleParameter d;
    d.name = name;
    d.value = value;
    srv.request.config.doubles.push_back(d);
    if (!ros::service::call("trailer_controller/set_parameters", srv)) return false;
    for (const auto& x : srv.response.config.doubles) {
      if (x.name == name) *answered = x.value;
    }
    return true;
  }

  // Newest diagnostic status after advancing the clock past the updater's period.
  diagnostic_msgs::DiagnosticStatus diagnostics(double t_from) {
    {
      std::lock_guard<std::mutex> l(m_);
      diags_.clear();
    }
    for (int i = 1; i <= 30; ++i) {  // 1.5 s of sim time in 0.05 s steps
      setClock(t_from + 0.05 * i);
      ros::WallDuration(0.02).sleep();
    }
    sim_testing::waitUntil(
        [this] {
          std::lock_guard<std::mutex> l(m_);
          return !diags_.empty();
        },
        3.0, 0.01);
    std::lock_guard<std::mutex> l(m_);
    return diags_.empty() ? diagnostic_msgs::DiagnosticStatus() : diags_.back();
  }

  static std::string value(const diagnostic_msgs::DiagnosticStatus& s, const std::string& key) {
    for (const auto& kv : s.values) {
      if (kv.key == key) return kv.value;
    }
    return "<missing>";
  }

  // Steps of NodeContract, each with its own assertions (run under ASSERT_NO_FATAL_FAILURE).
  // Reconfigure at state time t: out of range refused, in range applied (then reset).
  void checkReconfigure(double t);
  // After a jump back in time the controller answers, and with fresh states the diagnostics
  // are OK with the measured delays.
  void checkTimeJumpBack();

  ros::NodeHandle nh_;
  ros::Publisher clock_pub_, state_pub_;
  ros::Subscriber cmd_sub_, diag_sub_;
  std::mutex m_;
  std::vector<trailer_msgs::SteeringCommand> cmds_;
  std::vector<diagnostic_msgs::DiagnosticStatus> diags_;
};

// Gains of controller_contract.test.
const double kPY = -0.5, kP1 = 2.0, kP2 = 10.0;
double law(double Y, double psi1, double psi2, double PY = kPY) {
  return -(kP1 * psi1 + kP2 * psi2 + PY * Y);
}

void Contract::checkReconfigure(double t) {
  // Out of range refused (the answer keeps the old value); in range applied.
  double answered = NAN;
  ASSERT_TRUE(reconfigure("steering_limit", 5.0, &answered));
  EXPECT_DOUBLE_EQ(answered, 0.6);
  ASSERT_TRUE(reconfigure("tau", 3.0, &answered));  // tau_max = 0.5 in the .test file
  EXPECT_DOUBLE_EQ(answered, 0.0);
  ASSERT_TRUE(reconfigure("P_Y", -1.0, &answered));
  EXPECT_DOUBLE_EQ(answered, -1.0);
  {
    const auto a = send(t, 0.1, 0.0, 0.0);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_NEAR(a[0].steering_angle, law(0.1, 0.0, 0.0, -1.0), 1e-12);
  }
  ASSERT_TRUE(reconfigure("P_Y", kPY, &answered));
}

void Contract::checkTimeJumpBack() {
  // Time jumps back (a plant reset restarts at 0): the controller restarts and answers.
  {
    const auto a = send(0.5, 0.0, 0.0, 0.01);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_NEAR(a[0].steering_angle, law(0.0, 0.0, 0.01), 1e-12);
  }
  // Keep states coming while the clock passes the diagnostics period.
  double tt = 0.5;
  {
    std::lock_guard<std::mutex> l(m_);
    diags_.clear();
  }
  diagnostic_msgs::DiagnosticStatus d;
  for (int i = 0; i < 60 && d.name.empty(); ++i) {
    tt += 0.05;
    send(tt, 0.0, 0.0, 0.0);
    std::lock_guard<std::mutex> l(m_);
    for (const auto& s : diags_) {
      if (s.level == diagnostic_msgs::DiagnosticStatus::OK) d = s;
    }
  }
  ASSERT_FALSE(d.name.empty()) << "no OK diagnostics while states are fresh";
  EXPECT_NE(value(d, "measured total delay mean [s]"), "<missing>");
  EXPECT_NE(value(d, "loop period mean [s]"), "<missing>");
  EXPECT_EQ(value(d, "time jumps back"), "1");
}

TEST_F(Contract, NodeContract) {
  std::string mode;
  ros::param::param<std::string>("trailer_controller/mode", mode, "event");
  if (mode != "event") GTEST_SKIP() << "event mode only";
  // Answers: one per state, eq. (15), the state's stamp.
  double t = 1.0;
  for (int i = 0; i < 20; ++i, t += 0.01) {
    const double Y = 0.01 * i, psi1 = -0.002 * i, psi2 = 0.003 * (i % 5);
    const auto a = send(t, Y, psi1, psi2);
    ASSERT_EQ(a.size(), 1u) << "state at " << t;
    EXPECT_NEAR(a[0].steering_angle, law(Y, psi1, psi2), 1e-12);
    EXPECT_EQ(a[0].header.frame_id, "base_link");
    EXPECT_GE(a[0].header.stamp, a[0].state_stamp);
  }
  // The same stamp again: the same command once more (lockstep must not stall).
  const double t_last = t - 0.01;
  {
    trailer_msgs::CarTrailerState s;
    s.header.stamp = ros::Time(t_last);
    state_pub_.publish(s);
    sim_testing::waitUntil([&] { return answersFor(ros::Time(t_last), 0.0).size() >= 2; }, 2.0,
                           0.01);
    const auto a = answersFor(ros::Time(t_last), 0.0);
    ASSERT_EQ(a.size(), 2u);
    EXPECT_DOUBLE_EQ(a[1].steering_angle, a[0].steering_angle);
  }
  // NaN and Inf: dropped, no answer.
  EXPECT_TRUE(send(t, std::nan(""), 0.0, 0.0, 0.5).empty());
  t += 0.01;
  EXPECT_TRUE(send(t, 0.0, std::numeric_limits<double>::infinity(), 0.0, 0.5).empty());
  t += 0.01;
  // Still working afterwards.
  {
    const auto a = send(t, 0.1, 0.0, 0.0);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_NEAR(a[0].steering_angle, law(0.1, 0.0, 0.0), 1e-12);
  }
  t += 0.01;
  ASSERT_NO_FATAL_FAILURE(checkReconfigure(t));
  // Diagnostics while running.
  {
    const auto d = diagnostics(t);
    EXPECT_EQ(d.level, diagnostic_msgs::DiagnosticStatus::ERROR)
        << "1.5 s without a state > state_timeout: " << d.message;
    EXPECT_EQ(value(d, "configured tau [s]"), "0");
    EXPECT_NE(value(d, "dropped non-finite states"), "0");
    EXPECT_EQ(value(d, "refused reconfigures"), "2");
    t += 1.5;
  }
  // Stale: zero steering has been commanded (state_stamp of the newest state used).
  {
    std::lock_guard<std::mutex> l(m_);
    bool zero_after_stale = false;
    for (const auto& c : cmds_) {
      if (c.header.stamp.toSec() > t - 1.5 + 0.5 && c.steering_angle == 0.0) {
        zero_after_stale = true;
      }
    }
    EXPECT_TRUE(zero_after_stale);
  }
  // Fresh states again: feedback resumes, diagnostics OK with the measured delays.
  for (int i = 0; i < 5; ++i) {
    t += 0.01;
    const auto a = send(t, 0.2, 0.0, 0.0);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_NEAR(a[0].steering_angle, law(0.2, 0.0, 0.0), 1e-12);
  }
  ASSERT_NO_FATAL_FAILURE(checkTimeJumpBack());
}

// Timer mode (controller_contract_timer.test, control_rate 50 Hz): commands come at the control
// rate from the newest state (state_stamp = its stamp), not once per state.
TEST_F(Contract, TimerMode) {
  std::string mode;
  ros::param::param<std::string>("trailer_controller/mode", mode, "event");
  if (mode != "timer") GTEST_SKIP() << "timer mode only";
  send(1.0, 0.1, 0.0, 0.0, 0.0);
  for (int i = 1; i <= 40; ++i) {  // 0.2 s of sim time in 5 ms steps, no new state
    setClock(1.0 + 0.005 * i);
    ros::WallDuration(0.01).sleep();
  }
  ros::WallDuration(0.2).sleep();
  const auto a = answersFor(ros::Time(1.0), 0.0);
  EXPECT_GE(a.size(), 7u);  // 0.2 s at 50 Hz: 10 commands
  EXPECT_LE(a.size(), 13u);
  for (const auto& c : a) EXPECT_NEAR(c.steering_angle, law(0.1, 0.0, 0.0), 1e-12);
  send(1.2, 0.2, 0.0, 0.0, 0.0);
  for (int i = 1; i <= 20; ++i) {
    setClock(1.2 + 0.005 * i);
    ros::WallDuration(0.01).sleep();
  }
  ros::WallDuration(0.2).sleep();
  const auto b = answersFor(ros::Time(1.2), 0.0);
  EXPECT_GE(b.size(), 3u);
  for (const auto& c : b) EXPECT_NEAR(c.steering_angle, law(0.2, 0.0, 0.0), 1e-12);
}

}  // namespace

int main(int argc, char** argv) {
  return sim_testing::RosTestMain(argc, argv, "test_controller_contract").run(2);
}
