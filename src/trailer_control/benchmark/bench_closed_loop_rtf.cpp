// Real-time factor of the lockstep closed loop (plant + controller, sim time, 1 kHz: dt = 1 ms,
// a state and a command every step).
//   bench_closed_loop_rtf [--vehicle FILE] [--sim 10] [benchmark flags]
// Starts its own ROS master on a free port. BM_ClosedLoopRtf/nodes: plant and controller as
// separate processes (rosrun, TCPROS); /nodelets: both loaded into this process (nodelet::Loader,
// shared-pointer messages). RTF = simulated seconds / wall seconds, timed from sim time 1 s (after
// start-up) over --sim seconds. Vehicle: Table 1 file.
#include <benchmark/benchmark.h>
#include <nodelet/loader.h>
#include <ros/ros.h>
#include <std_srvs/SetBool.h>

#include <atomic>
#include <memory>

#include "bench_common.h"
#include "delay_stability/tool_process.h"

namespace {

// Found at run time (source tree or install space), unless --vehicle is given.
std::string g_vehicle;
double g_sim = 10.0;

// Sim time of this process (use_sim_time: roscpp follows /clock). Polled every millisecond of
// wall time, so that the benchmark adds no per-step work of its own to the loop it measures.
double simNow() { return ros::Time::now().toSec(); }
void pollUntil(double sim_t) {
  while (simNow() < sim_t && ros::ok()) ros::WallDuration(0.001).sleep();
}

void BM_ClosedLoopRtf(benchmark::State& st, const std::string& mode) {
  ros::NodeHandle nh;
  trailer_control::bench::setVehicleParams(g_vehicle, "/trailer_plant");
  ros::param::set("/trailer_plant/V", -1.0);
  ros::param::set("/trailer_plant/dt", 0.001);
  ros::param::set("/trailer_plant/publish_every", 1);
  ros::param::set("/trailer_plant/lockstep", true);
  ros::param::set("/trailer_plant/start_paused", true);
  ros::param::set("/trailer_plant/initial/psi2", 0.05);
  ros::param::set("/trailer_controller/mode", std::string("event"));
  std::vector<std::unique_ptr<trailer_control::bench::Child>> children;
  std::unique_ptr<nodelet::Loader> loader;
  if (mode == "nodelets") {
    loader = std::make_unique<nodelet::Loader>(false);
    nodelet::M_string remap;
    nodelet::V_string args;
    if (!loader->load("/trailer_controller", "trailer_control/ControllerNodelet", remap, args) ||
        !loader->load("/trailer_plant", "trailer_dynamics/PlantNodelet", remap, args)) {
      st.SkipWithError("cannot load the nodelets");
      return;
    }
  } else {
    children.push_back(std::make_unique<trailer_control::bench::Child>(std::vector<std::string>{
        "rosrun", "trailer_control", "trailer_controller", "__name:=trailer_controller"}));
    children.push_back(std::make_unique<trailer_control::bench::Child>(std::vector<std::string>{
        "rosrun", "trailer_dynamics", "trailer_plant", "__name:=trailer_plant"}));
  }
  if (!ros::service::waitForService("/trailer_plant/pause", ros::Duration(20.0)) ||
      !ros::service::waitForService("/trailer_controller/set_parameters", ros::Duration(20.0))) {
    st.SkipWithError("plant or controller did not come up");
    return;
  }
  ros::WallDuration(1.0).sleep();  // connections
  for (auto _ : st) {
    // The plant starts paused at sim time 0, but this process may still hold the previous case's
    // sim time (the plant's first /clock can come before this process is connected): restart it.
    ros::Time::setNow(ros::Time(0.0));
    std_srvs::SetBool run;
    run.request.data = false;
    ros::service::call("/trailer_plant/pause", run);
    pollUntil(1.0);
    const ros::WallTime w0 = ros::WallTime::now();
    const double s0 = simNow();
    pollUntil(s0 + g_sim);
    const double sim = simNow() - s0, wall = (ros::WallTime::now() - w0).toSec();
    st.SetIterationTime(wall);
    st.counters["real_time_factor"] = sim / wall;
    st.counters["steps_per_s"] = sim / 0.001 / wall;
    run.request.data = true;
    ros::service::call("/trailer_plant/pause", run);
  }
}
BENCHMARK_CAPTURE(BM_ClosedLoopRtf, nodes, std::string("nodes"))
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ClosedLoopRtf, nodelets, std::string("nodelets"))
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  g_vehicle = trailer_control::bench::takeFlag(&argc, argv, "vehicle", "");
  try {
    if (g_vehicle.empty())
      g_vehicle =
          delay_stability::findPackageFile("trailer_dynamics", "config/car_trailer_full.yaml");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_closed_loop_rtf: %s; give --vehicle FILE\n", e.what());
    return 2;
  }
  const std::string sim = trailer_control::bench::takeFlag(&argc, argv, "sim", "10");
  g_sim = std::atof(sim.c_str());
  if (!(g_sim > 0.0)) {
    std::fprintf(stderr,
                 "bench_closed_loop_rtf: --sim must be a positive number of seconds, got '%s'\n",
                 sim.c_str());
    return 2;
  }
  return trailer_control::bench::runBenchmarks(argc, argv, "bench_closed_loop_rtf", true);
}
