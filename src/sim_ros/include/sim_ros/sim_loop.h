// Drives a fixed-step simulation under ROS: owns /clock with use_sim_time (as fast as possible or
// at a real-time factor), paces on the wall clock otherwise, pauses, and runs in lockstep with a
// controller (after publishing the state at t it does not step past t until the command computed
// from that state has arrived, or a wall-time timeout). Shared by the car-trailer and the vsc
// plants.
//
// The command subscription belongs on the loop's own callback queue (subscribeCommand): the loop
// thread serves it at each step boundary and while it waits in lockstep, so a command reaches the
// plant without a hand-off through a spinner thread (one thread wake-up less per step).
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace sim_ros {

class SimLoop {
 public:
  struct Options {
    double dt = 1e-3;               // integration step [s]
    int publish_every = 1;          // publish every N steps
    double real_time_factor = 0.0;  // with sim time: 0 = as fast as possible [-]
    bool lockstep = false;
    double lockstep_timeout = 1.0;  // wall [s]
    double duration = 0.0;          // stop at this sim time, 0 = never [s]
    bool paused = false;
  };
  struct Hooks {
    std::function<void()> at_boundary;              // apply pending changes (reconfigure, reset)
    std::function<void(const ros::Time&)> publish;  // publish the outputs of the state at t
    std::function<void(const ros::Time&)> step;     // advance the model from t by dt
    std::function<void()> finished;                 // duration reached
  };
  struct Stats {
    long steps = 0;
    long lockstep_timeouts = 0;
  };

  SimLoop(ros::NodeHandle& nh, const Options& options, Hooks hooks);
  ~SimLoop();

  // Starts the loop thread at sim time t0 (with use_sim_time) or at the wall clock's now.
  void start(double t0);
  void stop();

  // Subscribes the command topic on the loop's queue (TCP_NODELAY), served by the loop thread;
  // the callback runs between steps and calls notifyCommand.
  template <class M, class T>
  ros::Subscriber subscribeCommand(ros::NodeHandle& nh, const std::string& topic,
                                   void (T::*callback)(const boost::shared_ptr<const M>&),
                                   T* object) {
    ros::SubscribeOptions so;
    so.template init<M>(topic, 10, boost::bind(callback, object, boost::placeholders::_1));
    so.callback_queue = &command_queue_;
    so.transport_hints = ros::TransportHints().tcpNoDelay();
    return nh.subscribe(so);
  }

  // From the command callback (on the loop's queue, see subscribeCommand): the command computed
  // from the state stamped `state_stamp` has arrived (lockstep key).
  void notifyCommand(const ros::Time& state_stamp);

  void setPaused(bool paused);
  bool paused() const { return paused_; }
  void setRealTimeFactor(double factor);  // applied from the next step
  // The time base changes after a reset (t0 [s] with sim time); applied at the next boundary.
  void restartAt(double t0);

  ros::Time now() const;  // current sim time of the loop
  Stats stats() const;
  bool simTime() const { return sim_time_; }

 private:
  void run();
  void waitForCommand(const ros::Time& stamp);
  void publishClock(const ros::Time& t);

  Options opt_;
  Hooks hooks_;
  ros::CallbackQueue command_queue_;  // served by the loop thread only
  ros::Publisher clock_pub_;
  bool sim_time_ = false;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> paused_{false};
  std::atomic<double> real_time_factor_{0.0};

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  ros::Time last_ack_;   // newest state_stamp acknowledged by a command
  bool acked_ = false;   // a command arrived since the time base (the state at t = 0 waits too)
  long step_index_ = 0;  // steps since the time base
  double t0_ = 0.0;      // time base [s]
  double pending_t0_ = 0.0;
  bool pending_restart_ = false;
  ros::Time now_;
  Stats stats_;
};

}  // namespace sim_ros
