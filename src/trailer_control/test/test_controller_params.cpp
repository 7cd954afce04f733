// The controller node's parameters, read from a ParamMap in one place.
#include <gtest/gtest.h>

#include "trailer_control/controller_params.h"

namespace trailer_control {
namespace {

using sim_core::ParamError;
using sim_core::ParamMap;

std::string keyOf(const ParamMap& m) {
  try {
    controllerParamsFromMap(m);
  } catch (const ParamError& e) {
    return e.key();
  }
  return "";
}

TEST(ControllerParams, DefaultsArePaperPoint) {
  const ControllerParams p = controllerParamsFromMap(ParamMap());
  EXPECT_DOUBLE_EQ(p.settings.P_psi2, 10.0);
  EXPECT_DOUBLE_EQ(p.settings.P_Y, -0.6566);
  EXPECT_DOUBLE_EQ(p.settings.P_psi1, 6.182);
  EXPECT_EQ(p.mode, ControllerParams::Mode::kEvent);
  EXPECT_EQ(p.reference.kind, ReferencePath::Kind::kStraight);
}

TEST(ControllerParams, ReadsAndChecks) {
  ParamMap m;
  m.numbers["tau_max"] = 0.2;
  m.numbers["tau"] = 0.1;
  m.text["mode"] = "timer";
  m.numbers["control_rate"] = 50.0;
  m.numbers["state_timeout"] = 0.25;
  m.text["reference/type"] = "lane_change";
  m.numbers["reference/width"] = 3.5;
  m.numbers["reference/length"] = 30.0;
  m.numbers["V"] = -1.5;
  const ControllerParams p = controllerParamsFromMap(m);
  EXPECT_DOUBLE_EQ(p.tau_max, 0.2);
  EXPECT_DOUBLE_EQ(p.settings.tau, 0.1);
  EXPECT_EQ(p.mode, ControllerParams::Mode::kTimer);
  EXPECT_DOUBLE_EQ(p.control_rate, 50.0);
  EXPECT_DOUBLE_EQ(p.reference.duration, 20.0);

  ParamMap bad = m;
  bad.numbers["tau"] = 0.3;  // > tau_max
  EXPECT_EQ(keyOf(bad), "tau");
  bad = m;
  bad.text["mode"] = "sometimes";
  EXPECT_EQ(keyOf(bad), "mode");
  bad = m;
  bad.numbers["control_rate"] = 0.0;
  EXPECT_EQ(keyOf(bad), "control_rate");
  bad = m;
  bad.numbers["state_timeout"] = -1.0;
  EXPECT_EQ(keyOf(bad), "state_timeout");
  bad = m;
  bad.numbers.erase("V");  // length without a speed
  EXPECT_EQ(keyOf(bad), "reference/length");
  bad = m;
  bad.numbers["min_state_period"] = 1e-9;
  EXPECT_EQ(keyOf(bad), "min_state_period");
  bad = m;
  bad.numbers["steering_limit"] = 2.0;
  EXPECT_EQ(keyOf(bad), "steering_limit");
  bad = m;
  bad.text["P_Y"] = "fast";
  EXPECT_EQ(keyOf(bad), "P_Y");
}

TEST(ControllerParams, UnknownKeysAreErrorsLaneChangeKeysAreKnownForAStraightRoad) {
  ParamMap m;
  m.text["reference/type"] = "straight";
  m.numbers["reference/width"] = 3.5;  // read only for a lane change, known all the same
  m.numbers["reference/duration"] = 20.0;
  EXPECT_EQ(keyOf(m), "");
  m.origin = "/trailer_controller";
  m.numbers["reference/widht"] = 3.5;
  try {
    controllerParamsFromMap(m);
    ADD_FAILURE() << "reference/widht accepted";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.key(), "reference/widht");
    EXPECT_STREQ(e.what(),
                 "unknown parameter key 'reference/widht' in /trailer_controller (did you mean "
                 "'reference/width'?)");
  }
}

}  // namespace
}  // namespace trailer_control
