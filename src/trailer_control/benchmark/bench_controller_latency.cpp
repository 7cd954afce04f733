// Latency of the controller: a state is published, the controller answers with its command.
//   bench_controller_latency [benchmark flags]
// Starts its own ROS master on a free port. BM_StateToCommand/tcpros: the controller runs as its
// own process (rosrun trailer_control trailer_controller), messages are serialised over TCP
// (tcpNoDelay). /nodelet: the controller nodelet is loaded into this process (nodelet::Loader),
// messages pass as shared pointers (what a nodelet manager does). Counters: state_to_cmd_* =
// command's header stamp (taken by the controller just before it publishes) minus the time the
// state was published (transport of the state + computation); round_trip_* = until the command is
// received here (wall time).
#include <benchmark/benchmark.h>
#include <nodelet/loader.h>
#include <ros/ros.h>
#include <trailer_msgs/CarTrailerState.h>
#include <trailer_msgs/SteeringCommand.h>

#include <algorithm>
#include <condition_variable>
#include <memory>
#include <mutex>

#include "bench_common.h"

namespace {

std::mutex g_m;
std::condition_variable g_cv;
ros::Time g_answered;
ros::WallTime g_received;
ros::Time g_cmd_stamp;

void onCommand(const trailer_msgs::SteeringCommand::ConstPtr& c) {
  const ros::WallTime now = ros::WallTime::now();
  std::lock_guard<std::mutex> l(g_m);
  g_answered = c->state_stamp;
  g_received = now;
  g_cmd_stamp = c->header.stamp;
  g_cv.notify_all();
}

void BM_StateToCommand(benchmark::State& st, const std::string& transport) {
  ros::NodeHandle nh;
  ros::param::set("/bench_controller/state_timeout", 10.0);
  ros::param::set("/bench_controller/mode", std::string("event"));
  std::unique_ptr<trailer_control::bench::Child> child;
  std::unique_ptr<nodelet::Loader> loader;
  if (transport == "nodelet") {
    loader = std::make_unique<nodelet::Loader>(false);
    nodelet::M_string remap;
    nodelet::V_string args;
    if (!loader->load("/bench_controller", "trailer_control/ControllerNodelet", remap, args)) {
      st.SkipWithError("cannot load trailer_control/ControllerNodelet");
      return;
    }
  } else {
    child = std::make_unique<trailer_control::bench::Child>(std::vector<std::string>{
        "rosrun", "trailer_control", "trailer_controller", "__name:=bench_controller"});
  }
  ros::Publisher pub = nh.advertise<trailer_msgs::CarTrailerState>("state", 10);
  ros::Subscriber sub =
      nh.subscribe("steering_cmd", 10, &onCommand, ros::TransportHints().tcpNoDelay());
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(20.0);
  while ((pub.getNumSubscribers() == 0 || sub.getNumPublishers() == 0) &&
         ros::WallTime::now() < until) {
    ros::WallDuration(0.01).sleep();
  }
  if (pub.getNumSubscribers() == 0 || sub.getNumPublishers() == 0) {
    st.SkipWithError("controller not connected");
    return;
  }
  ros::WallDuration(0.5).sleep();
  std::vector<double> one_way, round;
  long i = 0;
  for (auto _ : st) {
    trailer_msgs::CarTrailerStatePtr s(new trailer_msgs::CarTrailerState);
    const ros::WallTime sent = ros::WallTime::now();
    s->header.stamp = ros::Time(sent.sec, sent.nsec);
    s->psi2 = 1e-3 * (i++ % 100);
    s->V = -1.0;
    pub.publish(s);
    std::unique_lock<std::mutex> l(g_m);
    const bool ok = g_cv.wait_for(l, std::chrono::seconds(2),
                                  [&] { return g_answered == ros::Time(sent.sec, sent.nsec); });
    if (!ok) {
      st.SkipWithError("no answer within 2 s");
      break;
    }
    const double rt = (g_received - sent).toSec();
    round.push_back(rt);
    one_way.push_back(g_cmd_stamp.toSec() - ros::Time(sent.sec, sent.nsec).toSec());
    st.SetIterationTime(rt);
  }
  using trailer_control::bench::percentile;
  st.counters["state_to_cmd_median_us"] = 1e6 * percentile(one_way, 0.5);
  st.counters["state_to_cmd_p99_us"] = 1e6 * percentile(one_way, 0.99);
  st.counters["round_trip_median_us"] = 1e6 * percentile(round, 0.5);
  st.counters["round_trip_p99_us"] = 1e6 * percentile(round, 0.99);
}
BENCHMARK_CAPTURE(BM_StateToCommand, tcpros, std::string("tcpros"))
    ->UseManualTime()
    ->Iterations(20000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StateToCommand, nodelet, std::string("nodelet"))
    ->UseManualTime()
    ->Iterations(20000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  return trailer_control::bench::runBenchmarks(argc, argv, "bench_controller_latency", false);
}
