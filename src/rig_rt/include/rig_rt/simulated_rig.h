// The simulated rig: a Hal whose "hardware" is the car-trailer model of paper 000 (Table 2 by
// default, trailer_model's CarTrailerSimulator) stepped by the period in step with the wall
// clock (a loop overrun does not slow its physics) at the treadmill speed,
// the sensors as mounted (encoder and rotary sensor offsets, signs, quantisation, Gaussian
// noise), the steering servo (first-order lag, rate limit, dead band, mechanical stop), the
// hardware e-stop and servo-fault inputs, and fault injection on both directions of the link.
// The controller logic (arming, watchdog, filter, clamps) is RigController's, as on the real
// rig. Built wherever trailer_model is found (the workspace; not a cRIO build).
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include "rig_rt/config.h"
#include "rig_rt/fault_injector.h"
#include "rig_rt/hal.h"
#include "trailer_model/car_trailer_simulator.h"

namespace rig_rt {

struct SimulatedRigConfig {
  trailer_model::CarTrailerParams vehicle = trailer_model::CarTrailerParams::table2();
  double V = -0.3;               // signed speed, treadmill 0.3 m/s reversing [m/s]
  double dt = 0.001;             // model step = the loop period [s]
  double steering_limit = 0.5;   // mechanical steering stop [rad]
  double jackknife_limit = 1.4;  // hitch stop: the model is not trusted beyond [rad]
  trailer_model::State initial = trailer_model::State::Zero();

  // Sensors as mounted (the "hardware truth" the driver's calibration has to find).
  double counts_per_metre = 100000.0;  // encoder [counts/m]
  double y_offset = 0.0;               // encoder reading at Y = 0 [counts]
  double y_sign = 1.0;
  double angle_counts_per_rev = 16384.0;  // rotary sensors [counts/rev]
  double psi1_offset = 0.0;               // reading at psi1 = 0 [counts]
  double psi1_sign = 1.0;
  double psi2_offset = 0.0;  // reading at psi2 = 0 [counts]
  double psi2_sign = 1.0;
  double encoder_noise = 0.5;  // std. dev. before quantisation [counts]
  double angle_noise = 1.0;    // std. dev. before quantisation [counts]

  // Servo.
  double servo_center = 1500.0;     // pulse at delta = 0 [us]
  double servo_us_per_rad = 800.0;  // [us/rad]
  double servo_sign = 1.0;
  double servo_tau = 0.03;        // first-order lag [s]
  double servo_rate = 6.0;        // rate limit [rad/s]
  double servo_deadband = 0.002;  // no motion while |target - position| <= this [rad]

  FaultConfig measurement_faults;  // rig -> PC
  FaultConfig command_faults;      // PC -> rig
  std::uint64_t seed = 1;
  std::string control_socket;  // AF_UNIX datagram path of the emulator's control socket ("": none)
};

// Keys: the vehicle keys (m1 ... C_T, Table 2 by default), V, steering_limit, jackknife_limit,
// initial/{X,Y,psi1,psi2,sigma1,sigma2,sigma3}, the sensor and servo keys above, fault/*
// (measurements), command_fault/* (commands), seed, control_socket; dt = period (shared with
// the controller, as are servo_center and angle_counts_per_rev). Throws ConfigError.
SimulatedRigConfig simulatedRigConfigFrom(Config& config);
void validate(const SimulatedRigConfig& c);

class SimControlServer;

class SimulatedRig : public Hal {
 public:
  explicit SimulatedRig(const SimulatedRigConfig& c);
  ~SimulatedRig() override;

  bool read(double t, HalReadings& out) override;
  // Applies the pulse, then moves the servo and steps the model by dt once per period of
  // the wall clock t [s] since the last call (a late tick catches up, kMaxStepsPerTick at a
  // time), so that the physics keep to real time when the loop overruns.
  void writeServoPulse(double t, std::uint16_t pulse) override;
  void poll(double t) override;  // the control socket, when configured
  void afterTick(double t, std::uint16_t status, bool armed, bool measurement) override;
  FaultInjector* commandLink() override { return &cmd_faults_; }
  FaultInjector* measurementLink() override { return &meas_faults_; }
  const char* name() const override { return "sim"; }

  void reset(const trailer_model::State& x, double servo_position = 0.0);
  void setFaults(const FaultConfig& measurement, const FaultConfig& command);
  void setLinkDrop(bool drop);
  void setHardwareEstop(bool pressed) { hw_estop_ = pressed; }
  void setServoFault(bool fault) { servo_fault_ = fault; }

  double time() const { return sim_.time(); }  // model time [s]
  double behind() const { return behind_; }    // wall time the model has still to step [s]
  const trailer_model::State& state() const { return sim_.state(); }
  double servoPosition() const { return servo_pos_; }   // steering applied [rad]
  double servoTarget() const { return servo_target_; }  // [rad]
  bool jackknifed() const;
  const SimulatedRigConfig& config() const { return c_; }
  const FaultInjector& measurementFaults() const { return meas_faults_; }
  const FaultInjector& commandFaults() const { return cmd_faults_; }
  // Control-socket text command (the protocol of sim_control.h); returns the reply.
  std::string handleControl(const std::string& line);

 private:
  void step();  // the servo and the model by dt
  void sampleSensors();

  static constexpr int kMaxStepsPerTick = 100;  // catch-up steps in one call
  static constexpr double kMaxBehind = 10.0;    // most wall time owed; more is dropped [s]

  SimulatedRigConfig c_;
  trailer_model::CarTrailerSimulator sim_;
  FaultInjector meas_faults_, cmd_faults_;
  std::mt19937_64 noise_rng_;
  bool hw_estop_ = false, servo_fault_ = false;
  double servo_pos_ = 0.0, servo_target_ = 0.0;  // [rad]
  bool started_ = false;
  double last_t_ = 0.0, behind_ = 0.0;  // the last call's wall time, and steps owed [s]
  HalReadings sample_;
  std::uint16_t status_ = 0;
  bool armed_ = false;
  SimControlServer* control_ = nullptr;
};

}  // namespace rig_rt
