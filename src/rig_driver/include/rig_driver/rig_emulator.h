// The rig's real-time controller in software: the car-trailer model of paper 000 (Table 2 by
// default) stepped at 1 kHz at the treadmill speed, sensors (encoder and rotary sensor
// quantisation, Gaussian noise, the controller's exponential filter of the measured signals),
// the steering servo (first-order lag, rate limit, dead band), the controller's own command
// watchdog, and fault injection on both directions of the link. Speaks protocol version 1.
// Time [s] is passed in: step() advances the emulator by one dt.
#pragma once

#include <cstdint>
#include <random>

#include "rig_driver/fault_injector.h"
#include "rig_driver/protocol.h"
#include "rig_driver/sequence_tracker.h"
#include "trailer_dynamics/car_trailer_simulator.h"
#include "trailer_dynamics/param_map.h"

namespace rig_driver {

struct EmulatorConfig {
  trailer_dynamics::CarTrailerParams vehicle = trailer_dynamics::CarTrailerParams::table2();
  double V = -0.3;               // signed speed, treadmill 0.3 m/s reversing [m/s]
  double dt = 0.001;             // model and controller step [s]
  int measurement_every = 4;     // send a measurement every N steps (250 Hz at 1 kHz)
  double steering_limit = 0.5;   // mechanical steering stop [rad]
  double jackknife_limit = 1.4;  // hitch stop: the model is not trusted beyond [rad]
  trailer_dynamics::State initial = trailer_dynamics::State::Zero();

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
  double filter_tau = 0.01;    // controller's exponential filter, 0 = off [s]

  // Servo.
  double servo_center = 1500.0;     // pulse at delta = 0 [us]
  double servo_us_per_rad = 800.0;  // [us/rad]
  double servo_sign = 1.0;
  double servo_tau = 0.03;        // first-order lag [s]
  double servo_rate = 6.0;        // rate limit [rad/s]
  double servo_deadband = 0.002;  // no motion while |target - position| <= this [rad]

  double command_timeout = 0.1;    // controller's own watchdog [s]
  FaultConfig measurement_faults;  // controller -> PC
  FaultConfig command_faults;      // PC -> controller
  std::uint64_t seed = 1;
};

// Keys: the vehicle keys (m1 ... C_T, all optional: Table 2 by default), V, dt,
// measurement_every, steering_limit, jackknife_limit, initial/{Y,psi1,psi2,sigma1,sigma2,sigma3},
// the sensor and servo keys above, command_timeout, fault/* (measurements), command_fault/*
// (commands), seed. Throws ParamError naming the key.
EmulatorConfig emulatorConfigFromMap(const trailer_dynamics::ParamMap& map);
void validate(const EmulatorConfig& c);

class RigEmulator {
 public:
  explicit RigEmulator(const EmulatorConfig& c);

  // A datagram from the driver's address, received at t (goes through the command faults).
  void onDatagram(double t, const std::uint8_t* data, std::size_t n);
  // One step of dt ending at time() + dt; queues a measurement every measurement_every steps.
  void step();
  // Next datagram for the driver due at t (measurement faults applied); size or 0.
  std::size_t popOutgoing(double t, std::uint8_t* out);

  void reset(const trailer_dynamics::State& x, double servo_position = 0.0);
  void setMeasurementFaults(const FaultConfig& f) { meas_faults_.setConfig(f); }
  void setCommandFaults(const FaultConfig& f) { cmd_faults_.setConfig(f); }
  void setLinkDrop(bool drop);
  void setHardwareEstop(bool pressed) { hw_estop_ = pressed; }
  void setServoFault(bool fault) { servo_fault_ = fault; }

  double time() const { return sim_.time(); }  // [s]
  const trailer_dynamics::State& state() const { return sim_.state(); }
  double servoPosition() const { return servo_pos_; }   // steering applied [rad]
  double servoTarget() const { return servo_target_; }  // [rad]
  bool armed() const { return armed_; }
  bool watchdogTripped() const { return watchdog_; }
  std::uint16_t status() const;
  const EmulatorConfig& config() const { return c_; }
  const SequenceTracker& commandSequence() const { return cmd_seq_; }
  std::uint64_t commandsAccepted() const { return cmds_accepted_; }
  std::uint64_t commandsRejected() const { return cmds_rejected_; }
  const FaultInjector& measurementFaults() const { return meas_faults_; }

 private:
  void processCommand(double t, const std::uint8_t* data, std::size_t n);
  void sampleSensors();

  EmulatorConfig c_;
  trailer_dynamics::CarTrailerSimulator sim_;
  FaultInjector meas_faults_, cmd_faults_;
  std::mt19937_64 noise_rng_;
  SequenceTracker cmd_seq_;
  long steps_ = 0;
  std::uint32_t meas_seq_ = 0;
  // Command state.
  bool armed_ = false, pc_estop_ = false, hw_estop_ = false, servo_fault_ = false;
  bool watchdog_ = true, have_cmd_ = false;
  double last_cmd_t_ = 0.0;
  std::uint16_t cmd_pulse_ = 0, applied_pulse_ = 0;
  std::uint32_t last_cmd_seq_ = 0;
  std::uint64_t last_cmd_heartbeat_ = 0;
  std::uint64_t cmds_accepted_ = 0, cmds_rejected_ = 0;
  // Servo.
  double servo_pos_ = 0.0, servo_target_ = 0.0;  // [rad]
  // Filtered readings (unwrapped counts).
  bool filt_init_ = false;
  double f_enc_ = 0.0, f_psi1_ = 0.0, f_psi2_ = 0.0;
};

}  // namespace rig_driver
