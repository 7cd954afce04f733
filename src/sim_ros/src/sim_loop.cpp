#include "sim_ros/sim_loop.h"

#include <rosgraph_msgs/Clock.h>

#include <chrono>

namespace sim_ros {

SimLoop::SimLoop(ros::NodeHandle& nh, const Options& options, Hooks hooks)
    : opt_(options), hooks_(std::move(hooks)) {
  sim_time_ = ros::Time::isSimTime();
  if (sim_time_) clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  paused_ = opt_.paused;
  real_time_factor_ = opt_.real_time_factor;
}

SimLoop::~SimLoop() { stop(); }

void SimLoop::start(double t0) {
  if (running_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    t0_ = sim_time_ ? t0 : ros::WallTime::now().toSec();
    step_index_ = 0;
    now_ = ros::Time(t0_);
  }
  running_ = true;
  command_queue_.enable();
  thread_ = std::thread(&SimLoop::run, this);
}

void SimLoop::stop() {
  running_ = false;
  cv_.notify_all();
  command_queue_.disable();  // wakes a lockstep wait
  if (thread_.joinable()) thread_.join();
}

void SimLoop::notifyCommand(const ros::Time& state_stamp) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!acked_ || state_stamp > last_ack_) last_ack_ = state_stamp;
    acked_ = true;
  }
}

void SimLoop::setPaused(bool paused) {
  paused_ = paused;
  cv_.notify_all();
}

void SimLoop::setRealTimeFactor(double factor) { real_time_factor_ = factor; }

void SimLoop::restartAt(double t0) {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_t0_ = t0;
  pending_restart_ = true;
}

ros::Time SimLoop::now() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return now_;
}

SimLoop::Stats SimLoop::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void SimLoop::publishClock(const ros::Time& t) {
  if (!sim_time_) return;
  rosgraph_msgs::Clock c;
  c.clock = t;
  clock_pub_.publish(c);
}

void SimLoop::waitForCommand(const ros::Time& stamp) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(opt_.lockstep_timeout);
  auto answered = [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    return !running_ || (acked_ && last_ack_ >= stamp);
  };
  // The command callback runs here, in this thread; the queue wakes this wait when it arrives.
  command_queue_.callAvailable();
  while (!answered()) {
    const ros::WallDuration left = deadline - ros::WallTime::now();
    if (left <= ros::WallDuration(0.0)) break;
    command_queue_.callAvailable(left);
  }
  if (!answered()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.lockstep_timeouts;
    }
    ROS_WARN_THROTTLE(5.0,
                      "lockstep: no command for the state at t = %.6f s within %.3f s (wall); "
                      "stepping on with the last command",
                      stamp.toSec(), opt_.lockstep_timeout);
  }
}

void SimLoop::run() {
  const auto wall_start = std::chrono::steady_clock::now();
  double wall_base = 0.0, sim_base = t0_;  // pacing reference [s]
  auto pace_reset = [&](double sim_t) {
    wall_base =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    sim_base = sim_t;
  };
  double last_factor = real_time_factor_;
  publishClock(ros::Time(t0_));
  while (running_ && ros::ok()) {
    command_queue_.callAvailable();  // commands that came while stepping (or paused)
    if (hooks_.at_boundary) hooks_.at_boundary();
    ros::Time t;
    long index;
    bool restarted = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (pending_restart_) {
        pending_restart_ = false;
        restarted = true;
        t0_ = sim_time_ ? pending_t0_ : now_.toSec();
        step_index_ = 0;
        last_ack_ = ros::Time();
        acked_ = false;
      }
      t = ros::Time(t0_ + static_cast<double>(step_index_) * opt_.dt);
      now_ = t;
      index = step_index_;
    }
    if (restarted) {
      pace_reset(t.toSec());
      publishClock(t);
    }
    if (opt_.duration > 0.0 && t.toSec() >= opt_.duration - 1e-12) {
      if (hooks_.publish) hooks_.publish(t);
      if (hooks_.finished) hooks_.finished();
      running_ = false;
      break;
    }
    if (paused_) {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(50));
      lock.unlock();
      pace_reset(t.toSec());
      continue;
    }
    if (index % opt_.publish_every == 0) {
      if (hooks_.publish) hooks_.publish(t);
      if (opt_.lockstep) waitForCommand(t);
    }
    if (!running_) break;
    hooks_.step(t);
    ros::Time next;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++step_index_;
      ++stats_.steps;
      next = ros::Time(t0_ + static_cast<double>(step_index_) * opt_.dt);
      now_ = next;
    }
    publishClock(next);
    // Pacing: with sim time at a factor > 0, or always on the wall clock without sim time.
    const double factor = sim_time_ ? static_cast<double>(real_time_factor_) : 1.0;
    if (factor != last_factor) {
      last_factor = factor;
      pace_reset(next.toSec());
    }
    if (factor > 0.0) {
      const double target = wall_base + (next.toSec() - sim_base) / factor;
      const auto wake =
          wall_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(target));
      std::this_thread::sleep_until(wake);
    }
  }
}

}  // namespace sim_ros
