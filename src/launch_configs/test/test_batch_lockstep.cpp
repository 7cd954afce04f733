// rostest: sim.launch in lockstep (plant and controller nodes, sim time) against the batch run
// of the same scenario (trailer_control ClosedLoop, no ROS). Every state the plant publishes is
// received (unbounded queue; run_info starts the plant only once this node has subscribed, see
// start_after) and compared field by field with the batch run's state at the same stamp. The
// target is bit-identical: the batch run is made of the nodes' own objects, steps in their
// order and computes the controller's time from nanosecond stamps as ros::Time does.
//
// Private parameters: vehicle (file), scenario_file, duration [s], and optionally speed, P_Y,
// P_psi1, P_psi2, delay, filter, sample, psi2_0 (as given to sim.launch), reference_start (as
// set on the controller), timeout (wall s).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <trailer_msgs/CarTrailerState.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <vector>

#include "sim_testing/ros_test_main.h"
#include "trailer_control/batch.h"
#include "trailer_control/closed_loop.h"

namespace {

using trailer_control::LoopSample;

std::mutex g_mutex;
std::vector<trailer_msgs::CarTrailerState> g_states;

void onState(const trailer_msgs::CarTrailerState::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_states.push_back(*m);
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(BatchLockstep, EveryStateBitIdentical) {
  ros::NodeHandle nh, pnh("~");
  std::string vehicle, scenario;
  double duration = 10.0, timeout = 240.0;
  ASSERT_TRUE(pnh.getParam("vehicle", vehicle));
  ASSERT_TRUE(pnh.getParam("scenario_file", scenario));
  pnh.getParam("duration", duration);
  pnh.getParam("timeout", timeout);

  // The batch run of the same launch: the files as car_trailer_sim.launch loads them, then each
  // launch argument given to the test.
  trailer_control::LoopParamMaps maps = trailer_control::loopParamMaps(vehicle, scenario);
  maps.plant.numbers["duration"] = duration;
  const std::pair<const char*, const char*> args[] = {
      {"speed", "speed"}, {"P_Y", "PY"},        {"P_psi1", "Ppsi1"}, {"P_psi2", "Ppsi2"},
      {"delay", "delay"}, {"filter", "filter"}, {"sample", "sample"}};
  for (const auto& a : args) {
    double v;
    if (pnh.getParam(a.first, v)) trailer_control::setVariable(maps, a.second, v);
  }
  double psi2_0;
  if (pnh.getParam("psi2_0", psi2_0)) maps.plant.numbers["initial/psi2"] = psi2_0;
  double ref_start;
  if (pnh.getParam("reference_start", ref_start))
    maps.controller.numbers["reference/start"] = ref_start;
  trailer_control::ClosedLoop loop(trailer_control::closedLoopConfig(maps));
  std::vector<LoopSample> batch;
  trailer_control::runTrace(loop, [&](const LoopSample& s) { batch.push_back(s); });
  ASSERT_GT(batch.size(), 1000u);

  ros::Subscriber sub = nh.subscribe<trailer_msgs::CarTrailerState>(
      "state", 0, onState, ros::TransportHints().tcpNoDelay());  // 0: unbounded
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  const double t_last = batch.back().t;
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(g_mutex);
      if (!g_states.empty() && g_states.back().header.stamp.toSec() >= t_last) break;
    }
    ASSERT_LT(ros::WallTime::now(), deadline)
        << "the launched run did not reach t = " << t_last << " s within " << timeout << " s wall ("
        << g_states.size() << " states so far)";
    ros::WallDuration(0.05).sleep();
  }
  ros::WallDuration(0.5).sleep();  // nothing after the last state should come
  std::lock_guard<std::mutex> lock(g_mutex);
  ASSERT_EQ(g_states.size(), batch.size()) << "the launched run published " << g_states.size()
                                           << " states, the batch run " << batch.size();
  long mismatches = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const trailer_msgs::CarTrailerState& m = g_states[i];
    const LoopSample& b = batch[i];
    ASSERT_TRUE(sameBits(m.header.stamp.toSec(), b.t)) << "state " << i << " stamp";
    const double ros_v[] = {m.X, m.Y, m.psi1, m.psi2, m.sigma1, m.sigma2, m.sigma3, m.delta};
    const double bat_v[] = {b.x[0], b.x[1], b.x[2], b.x[3], b.x[4], b.x[5], b.x[6], b.delta};
    const char* names[] = {"X", "Y", "psi1", "psi2", "sigma1", "sigma2", "sigma3", "delta"};
    for (int j = 0; j < 8; ++j) {
      if (!sameBits(ros_v[j], bat_v[j])) {
        if (mismatches < 10)
          ADD_FAILURE() << "state " << i << " (t = " << b.t << " s): " << names[j] << " ROS "
                        << ros_v[j] << " batch " << bat_v[j] << " (difference "
                        << ros_v[j] - bat_v[j] << ")";
        ++mismatches;
        worst = std::max(worst, std::fabs(ros_v[j] - bat_v[j]));
      }
    }
    EXPECT_EQ(m.V, loop.config().plant.sim.V);
    EXPECT_EQ(static_cast<bool>(m.jackknifed), b.jackknifed) << "state " << i;
  }
  EXPECT_EQ(mismatches, 0) << "largest difference " << worst;
  std::printf("batch_lockstep: %zu states compared, %ld values differ (largest %g)\n", batch.size(),
              mismatches, worst);
}

}  // namespace

int main(int argc, char** argv) {
  return sim_testing::RosTestMain(argc, argv, "batch_lockstep").run(1);
}
