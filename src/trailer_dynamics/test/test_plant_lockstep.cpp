// Lockstep contract of the plant node (rostest; this node plays the controller): after
// publishing the state at t the plant does not step past t until a command answering that state
// (state_stamp >= t) has arrived; the answer releases the step at once and is applied to it; an
// answer to an older state does not release it; without an answer the plant steps on after
// lockstep_timeout (wall) with the last command.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <trailer_msgs/CarTrailerState.h>
#include <trailer_msgs/SteeringCommand.h>

#include <mutex>
#include <vector>

#include "sim_testing/ros_test_main.h"
#include "sim_testing/wall_wait.h"

namespace {

const double kTimeout = 1.0;  // lockstep_timeout of the launch file, wall [s]
const double kDt = 0.001;     // integration step of the launch file [s]

struct Received {
  trailer_msgs::CarTrailerState state;
  ros::WallTime wall;  // when it arrived
};

std::mutex g_mutex;
std::vector<Received> g_states;

void onState(const trailer_msgs::CarTrailerState::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_states.push_back({*m, ros::WallTime::now()});
}

std::size_t count() {
  std::lock_guard<std::mutex> l(g_mutex);
  return g_states.size();
}

Received at(std::size_t i) {
  std::lock_guard<std::mutex> l(g_mutex);
  return g_states.at(i);
}

// Waits (wall time) until more than n states have arrived.
bool waitForMoreThan(std::size_t n, double wall_seconds) {
  return sim_testing::waitUntil([n] { return count() > n; }, wall_seconds, 0.0005);
}

class PlantLockstep : public ::testing::Test {
 protected:
  void SetUp() override {
    pub_ = nh_.advertise<trailer_msgs::SteeringCommand>("steering_cmd", 10);
    for (int i = 0; i < 500 && pub_.getNumSubscribers() == 0; ++i) {
      ros::WallDuration(0.01).sleep();
    }
    ASSERT_GT(pub_.getNumSubscribers(), 0u) << "the plant does not subscribe steering_cmd";
    ASSERT_TRUE(waitForMoreThan(0, 10.0)) << "no state from the plant";
  }
  // Answers the state stamped `stamp` with steering `delta`.
  void answer(const ros::Time& stamp, double delta) {
    trailer_msgs::SteeringCommand c;
    c.header.stamp = stamp;
    c.state_stamp = stamp;
    c.steering_angle = delta;
    pub_.publish(c);
  }
  // Answers the newest state with `delta` and returns the state that follows: a fresh one, for
  // which the plant has just begun to wait.
  Received fresh(double delta) {
    const std::size_t n = count();
    answer(at(n - 1).state.header.stamp, delta);
    EXPECT_TRUE(waitForMoreThan(n, 2.0 * kTimeout));
    return at(count() - 1);
  }
  ros::NodeHandle nh_;
  ros::Publisher pub_;
};

TEST_F(PlantLockstep, AnswerReleasesTheStepAndIsApplied) {
  fresh(0.0);
  for (int k = 0; k < 5; ++k) {
    const std::size_t n = count();
    const Received last = at(n - 1);
    // Unanswered: no further state within a third of the timeout.
    ros::WallDuration(kTimeout / 3.0).sleep();
    ASSERT_EQ(count(), n) << "the plant stepped past t = " << last.state.header.stamp
                          << " without a command";
    const double delta = 0.001 * (k + 1);
    const ros::WallTime sent = ros::WallTime::now();
    answer(last.state.header.stamp, delta);
    ASSERT_TRUE(waitForMoreThan(n, kTimeout / 2.0)) << "the answer did not release the step";
    const Received next = at(n);
    EXPECT_LT((next.wall - sent).toSec(), kTimeout / 2.0);
    EXPECT_NEAR((next.state.header.stamp - last.state.header.stamp).toSec(), kDt, 1e-9);
    EXPECT_EQ(next.state.delta, delta) << "the step from t used the answer to the state at t";
  }
}

TEST_F(PlantLockstep, AnswerToAnOlderStateDoesNotRelease) {
  const Received last = fresh(0.0);
  const std::size_t n = count();
  answer(last.state.header.stamp - ros::Duration(kDt), 0.02);
  ros::WallDuration(kTimeout / 3.0).sleep();
  EXPECT_EQ(count(), n) << "an answer to the state before t released the step from t";
  answer(last.state.header.stamp, 0.0);
  EXPECT_TRUE(waitForMoreThan(n, kTimeout / 2.0));
}

TEST_F(PlantLockstep, WithoutAnAnswerThePlantStepsOnAfterTheTimeout) {
  const Received a = fresh(0.005);
  const std::size_t n = count();
  ASSERT_TRUE(waitForMoreThan(n, 3.0 * kTimeout)) << "the plant stopped for good";
  const Received b = at(n);
  // Each unanswered state holds the plant for the timeout, then one step follows.
  EXPECT_GT((b.wall - a.wall).toSec(), 0.8 * kTimeout);
  EXPECT_NEAR((b.state.header.stamp - a.state.header.stamp).toSec(), kDt, 1e-9);
  EXPECT_EQ(a.state.delta, 0.005);
  EXPECT_EQ(b.state.delta, 0.005) << "the last command is kept";
}

}  // namespace

int main(int argc, char** argv) {
  sim_testing::RosTestMain m(argc, argv, "test_plant_lockstep");
  ros::Subscriber sub =
      m.nh().subscribe("state", 100, &onState, ros::TransportHints().tcpNoDelay());
  return m.run(1);
}
