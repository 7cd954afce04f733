// Contract of the vsc controller node (rostest; this node plays the plant and owns /clock): each
// state is answered once with the yaw moment of paper 003 eq. (7) with K = I_z k (19),
// M_z = I_z (k_v (v(t - tau) - v0) - k_r (r(t - tau) - r0)), computed here from the paper's
// formula and I_z of the vehicle file; reconfigured gains and delay apply from the next state;
// the delay is true in time; out-of-range values are refused; non-finite states and a disabled
// controller give M_z = 0.
#include <dynamic_reconfigure/Reconfigure.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <trailer_msgs/VehicleState.h>
#include <trailer_msgs/YawMoment.h>

#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include "sim_core/param_file.h"
#include "sim_testing/ros_test_main.h"
#include "sim_testing/wall_wait.h"

namespace {

// The launch file's settings.
const double kV0 = 0.1, kR0 = 0.2;  // manual desired state [m/s], [rad/s]
const double kKv0 = 0.5, kKr0 = 2.0;
const double kTauMax = 1.0;  // [s]
const double kDt = 0.01;     // period of the states sent here [s]

double g_Iz = 0.0;  // from the vehicle file [kg m^2]
double g_t = 1.0;   // sim time of the next state; increases through all tests [s]

std::mutex g_mutex;
std::vector<trailer_msgs::YawMoment> g_answers;

void onAnswer(const trailer_msgs::YawMoment::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_answers.push_back(*m);
}

std::vector<trailer_msgs::YawMoment> answersFor(const ros::Time& stamp) {
  std::lock_guard<std::mutex> l(g_mutex);
  std::vector<trailer_msgs::YawMoment> out;
  for (const auto& a : g_answers) {
    if (a.state_stamp == stamp) out.push_back(a);
  }
  return out;
}

double eq7(double kv, double kr, double v_delayed, double r_delayed) {
  return kv * g_Iz * (v_delayed - kV0) - kr * g_Iz * (r_delayed - kR0);
}

class VscControllerContract : public ::testing::Test {
 protected:
  void SetUp() override {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10, true);
    state_pub_ = nh_.advertise<trailer_msgs::VehicleState>("vsc/state", 100);
    ASSERT_TRUE(ros::service::waitForService("vsc_controller/set_parameters", ros::Duration(20.0)));
    ASSERT_TRUE(
        sim_testing::waitUntil([this] { return state_pub_.getNumSubscribers() > 0; }, 20.0, 0.01));
    ros::WallDuration(0.3).sleep();
  }

  // Sends the state (v, r) at the next sim time; returns the answers to it (waits for one).
  std::vector<trailer_msgs::YawMoment> send(double v, double r, double* t_out = nullptr) {
    const double t = g_t;
    g_t += kDt;
    rosgraph_msgs::Clock c;
    c.clock = ros::Time(t);
    clock_pub_.publish(c);
    trailer_msgs::VehicleState s;
    s.header.stamp = ros::Time(t);
    s.v = v;
    s.r = r;
    s.delta = 0.05;
    s.u = 15.0;
    state_pub_.publish(s);
    if (t_out) *t_out = t;
    sim_testing::waitUntil([t] { return !answersFor(ros::Time(t)).empty(); }, 5.0, 0.001);
    ros::WallDuration(0.02).sleep();  // a second answer would arrive now
    return answersFor(ros::Time(t));
  }

  // Sets double parameters through dynamic_reconfigure; returns the config the server reports.
  dynamic_reconfigure::Config reconfigure(const std::vector<std::pair<std::string, double>>& d,
                                          int enable = -1) {
    dynamic_reconfigure::Reconfigure srv;
    for (const auto& kv : d) {
      dynamic_reconfigure::DoubleParameter p;
      p.name = kv.first;
      p.value = kv.second;
      srv.request.config.doubles.push_back(p);
    }
    if (enable >= 0) {
      dynamic_reconfigure::BoolParameter b;
      b.name = "enable";
      b.value = enable != 0;
      srv.request.config.bools.push_back(b);
    }
    EXPECT_TRUE(ros::service::call("vsc_controller/set_parameters", srv));
    return srv.response.config;
  }

  static double value(const dynamic_reconfigure::Config& c, const std::string& name) {
    for (const auto& d : c.doubles) {
      if (d.name == name) return d.value;
    }
    ADD_FAILURE() << name << " not in the reported config";
    return std::nan("");
  }

  ros::NodeHandle nh_;
  ros::Publisher clock_pub_, state_pub_;
};

TEST_F(VscControllerContract, EachStateIsAnsweredOnceWithEq7) {
  for (int k = 0; k < 10; ++k) {
    const double v = 0.05 * std::sin(0.7 * k), r = 0.2 + 0.03 * std::cos(1.3 * k);
    double t = 0.0;
    const auto a = send(v, r, &t);
    ASSERT_EQ(a.size(), 1u) << "at t = " << t;
    EXPECT_EQ(a[0].state_stamp, ros::Time(t));
    EXPECT_NEAR(a[0].M_z, eq7(kKv0, kKr0, v, r), 1e-9 * g_Iz);
  }
}

TEST_F(VscControllerContract, ReconfiguredGainsApplyFromTheNextState) {
  const dynamic_reconfigure::Config c = reconfigure({{"k_v", -0.3}, {"k_r", 3.5}});
  EXPECT_DOUBLE_EQ(value(c, "k_v"), -0.3);
  EXPECT_DOUBLE_EQ(value(c, "k_r"), 3.5);
  const auto a = send(0.04, 0.25);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_NEAR(a[0].M_z, eq7(-0.3, 3.5, 0.04, 0.25), 1e-9 * g_Iz);
  reconfigure({{"k_v", kKv0}, {"k_r", kKr0}});
  const auto b = send(0.04, 0.25);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_NEAR(b[0].M_z, eq7(kKv0, kKr0, 0.04, 0.25), 1e-9 * g_Iz);
}

TEST_F(VscControllerContract, DelayIsTrueInTime) {
  const double tau = 0.05, v = 0.02, r_a = 0.1, r_b = 0.3;
  reconfigure({{"tau", tau}});
  for (int k = 0; k < 10; ++k) send(v, r_a);  // history longer than tau
  // r steps from r_a to r_b at t_s: the answer at t uses r(t - tau).
  double t_s = 0.0;
  std::vector<std::pair<double, double>> answers;  // (t, M_z)
  for (int k = 0; k < 10; ++k) {
    double t = 0.0;
    const auto a = send(v, r_b, &t);
    if (k == 0) t_s = t;
    ASSERT_EQ(a.size(), 1u);
    answers.emplace_back(t, a[0].M_z);
  }
  for (const auto& ta : answers) {
    const double r_delayed = ta.first - tau < t_s - 1e-9 ? r_a : r_b;
    // on the 10 ms grid t - tau lands on a sample (to rounding): no interpolation in between
    EXPECT_NEAR(ta.second, eq7(kKv0, kKr0, v, r_delayed), 1e-6 * g_Iz)
        << "at t - t_s = " << ta.first - t_s;
  }
  reconfigure({{"tau", 0.0}});
}

TEST_F(VscControllerContract, OutOfRangeDelayIsRefused) {
  reconfigure({{"tau", 0.02}});
  const dynamic_reconfigure::Config c = reconfigure({{"tau", kTauMax + 0.5}});
  EXPECT_DOUBLE_EQ(value(c, "tau"), 0.02) << "tau beyond tau_max must be refused";
  reconfigure({{"tau", 0.0}});
  for (int k = 0; k < 3; ++k) send(0.0, 0.2);
  const auto a = send(0.01, 0.2);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_NEAR(a[0].M_z, eq7(kKv0, kKr0, 0.01, 0.2), 1e-9 * g_Iz);
}

TEST_F(VscControllerContract, NonFiniteStateAndDisabledControllerGiveZero) {
  double t = 0.0;
  const auto a = send(std::nan(""), 0.2, &t);
  ASSERT_EQ(a.size(), 1u) << "a non-finite state is answered (lockstep goes on)";
  EXPECT_EQ(a[0].M_z, 0.0);
  reconfigure({}, 0);
  const auto b = send(0.05, 0.4);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].M_z, 0.0);
  reconfigure({}, 1);
  const auto c = send(0.05, 0.4);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].M_z, eq7(kKv0, kKr0, 0.05, 0.4), 1e-9 * g_Iz);
}

}  // namespace

int main(int argc, char** argv) {
  sim_testing::RosTestMain m(argc, argv, "test_vsc_controller_node");
  std::string file;
  if (!ros::NodeHandle("~").getParam("vehicle", file)) {
    std::fprintf(stderr, "test_vsc_controller_node: ~vehicle (the vehicle file) is not set\n");
    return 2;
  }
  g_Iz = sim_core::loadParamFile(file).numbers.at("I_z");
  ros::Subscriber sub = m.nh().subscribe("vsc/yaw_moment", 1000, &onAnswer);
  return m.run(1);
}
