#include "trailer_control/closed_loop.h"

#include <cmath>
#include <cstdint>

#include "sim_core/param_file.h"

namespace trailer_control {

using sim_core::ParamError;
using sim_core::ParamMap;
using trailer_model::State;

double rosStampSeconds(double t) {
  // ros::TimeBase::fromSec: sec = floor(t), nsec = round((t - sec) 1e9), carry; toSec().
  const double s = std::floor(t);
  std::int64_t sec = static_cast<std::int64_t>(s);
  std::uint64_t nsec = static_cast<std::uint64_t>(std::round((t - static_cast<double>(sec)) * 1e9));
  sec += static_cast<std::int64_t>(nsec / 1000000000ull);
  nsec %= 1000000000ull;
  return static_cast<double>(static_cast<std::uint32_t>(sec)) +
         1e-9 * static_cast<double>(static_cast<std::uint32_t>(nsec));
}

namespace {

// Keys under `prefix/` of a flattened file, without the prefix, written over `out`.
void takeBlock(const ParamMap& from, const std::string& prefix, ParamMap& out) {
  const std::string p = prefix + "/";
  for (const auto& kv : from.numbers) {
    if (kv.first.rfind(p, 0) == 0) {
      out.numbers[kv.first.substr(p.size())] = kv.second;
      out.text.erase(kv.first.substr(p.size()));
    }
  }
  for (const auto& kv : from.text) {
    if (kv.first.rfind(p, 0) == 0) {
      out.text[kv.first.substr(p.size())] = kv.second;
      out.numbers.erase(kv.first.substr(p.size()));
    }
  }
}

}  // namespace

LoopParamMaps loopParamMaps(const std::string& vehicle_file, const std::string& scenario_file) {
  LoopParamMaps m;
  const std::string from =
      " (" + vehicle_file + (scenario_file.empty() ? "" : ", " + scenario_file) + ")";
  m.plant.origin = "trailer_plant" + from;
  m.controller.origin = "trailer_controller" + from;
  if (!scenario_file.empty()) {
    const ParamMap s = sim_core::loadParamFile(scenario_file);
    takeBlock(s, "trailer_plant", m.plant);
    takeBlock(s, "trailer_controller", m.controller);
    // A block for another node (or a misspelt node name) would be dropped without a word.
    s.declarePrefix("trailer_plant/");
    s.declarePrefix("trailer_controller/");
    sim_core::rejectUnknownKeys(s);
  }
  const ParamMap v = sim_core::loadParamFile(vehicle_file);
  for (const auto& kv : v.numbers) {
    m.plant.numbers[kv.first] = kv.second;
    m.plant.text.erase(kv.first);
  }
  for (const auto& kv : v.text) {
    m.plant.text[kv.first] = kv.second;
    m.plant.numbers.erase(kv.first);
  }
  // car_trailer_sim.launch: <param> dt, publish_every, real_time_factor, lockstep, start_paused
  // on the plant (sim.launch defaults), mode = event on the controller.
  m.plant.numbers["dt"] = 0.001;
  m.plant.numbers["publish_every"] = 1;
  m.plant.numbers["real_time_factor"] = 0;
  m.plant.numbers["lockstep"] = 1;
  m.plant.numbers["start_paused"] = 1;
  m.controller.text["mode"] = "event";
  m.controller.numbers.erase("mode");
  return m;
}

ClosedLoopConfig closedLoopConfig(const LoopParamMaps& maps) {
  ClosedLoopConfig c;
  c.plant = trailer_dynamics::plantConfigFromMap(maps.plant);
  if (c.plant.use_robot_description) {
    throw ParamError("use_robot_description",
                     "parameter 'use_robot_description' must be false for a batch run (the "
                     "geometry comes from the vehicle file)");
  }
  c.controller = controllerParamsFromMap(maps.controller);
  if (c.controller.mode != ControllerParams::Mode::kEvent) {
    throw ParamError("mode",
                     "parameter 'mode' must be 'event' for a closed loop in lockstep (one "
                     "command per state)");
  }
  return c;
}

ClosedLoop::ClosedLoop(const ClosedLoopConfig& c)
    : cfg_(c),
      sim_(c.plant.vehicle, c.plant.sim),
      law_(c.controller.settings, c.controller.tau_max, c.controller.min_state_period,
           c.controller.reference) {
  reset();
}

void ClosedLoop::reset() {
  sim_.reset(cfg_.plant.initial, 0.0);
  law_.reset();
  out_ = ControlOutput();
  k_ = 0;
  t_ = rosStampSeconds(0.0);
  command_ = 0.0;
  command_time_ = -1e300;
  dropped_ = 0;
}

bool ClosedLoop::finished() const {
  return cfg_.plant.duration > 0.0 && t_ >= cfg_.plant.duration - 1e-12;
}

bool ClosedLoop::advance() {
  if (cfg_.plant.publish_every == 1 || k_ % cfg_.plant.publish_every == 0) {  // (no division)
    const State& x = sim_.state();
    const double Y = x[trailer_model::kY], psi1 = x[trailer_model::kPsi1],
                 psi2 = x[trailer_model::kPsi2];
    if (std::isfinite(Y) && std::isfinite(psi1) && std::isfinite(psi2)) {
      // Controller time: (stamp - origin).toSec(), the origin being the first stamp, t_0 = 0.
      if (law_.addMeasurement(t_, {Y, psi1, psi2})) {
        out_ = law_.compute(t_);
        if (std::isfinite(out_.delta)) {
          command_ = out_.delta;
          command_time_ = t_;
        }
      }
    } else {
      ++dropped_;
    }
  }
  if (t_ - command_time_ > cfg_.plant.command_timeout) command_ = 0.0;
  const bool jackknife = sim_.step(command_);
  ++k_;
  t_ = rosStampSeconds(static_cast<double>(k_) * cfg_.plant.sim.dt);
  return jackknife;
}

LoopSample ClosedLoop::sample() const {
  LoopSample s;
  s.t = t_;
  s.x = sim_.state();
  s.delta = sim_.appliedSteering();
  s.jackknifed = sim_.jackknifed();
  return s;
}

void runTrace(ClosedLoop& loop, const std::function<void(const LoopSample&)>& record) {
  loop.reset();
  while (!loop.finished()) {
    if (loop.index() % loop.config().plant.publish_every == 0) record(loop.sample());
    loop.advance();
  }
  record(loop.sample());
}

}  // namespace trailer_control
