#include <gtest/gtest.h>

#include "trailer_dynamics/plant_config.h"

using namespace trailer_dynamics;
using namespace trailer_model;

TEST(PlantConfig, DefaultsAndVehicle) {
  sim_core::ParamMap m = toParamMap(CarTrailerParams::table2());
  m.numbers["initial/psi2"] = 0.1;
  const PlantConfig c = plantConfigFromMap(m);
  EXPECT_DOUBLE_EQ(c.vehicle.l_2, 0.02);
  EXPECT_DOUBLE_EQ(c.sim.V, -1.0);
  EXPECT_DOUBLE_EQ(c.sim.dt, 1e-3);
  EXPECT_DOUBLE_EQ(c.initial[kPsi2], 0.1);
  EXPECT_FALSE(c.lockstep);
}

TEST(PlantConfig, BadValuesNameTheKey) {
  const sim_core::ParamMap good = toParamMap(CarTrailerParams::table1());
  struct Bad {
    const char* key;
    double value;
  } bad[] = {{"V", 0.0},
             {"dt", -1.0},
             {"dt", 1.0},
             {"publish_every", 0.0},
             {"publish_every", 2.5},
             {"jackknife_limit", 0.0},
             {"initial/psi2", 2.0},
             {"lockstep", 3.0},
             {"m2", 0.0}};
  for (const Bad& b : bad) {
    sim_core::ParamMap m = good;
    m.numbers[b.key] = b.value;
    try {
      plantConfigFromMap(m);
      ADD_FAILURE() << b.key << " = " << b.value << " accepted";
    } catch (const sim_core::ParamError& e) {
      EXPECT_EQ(e.key(), b.key);
    }
  }
  sim_core::ParamMap m = good;
  m.text["V"] = "fast";
  m.numbers.erase("V");
  EXPECT_THROW(plantConfigFromMap(m), sim_core::ParamError);
}

TEST(PlantConfig, RobotDescriptionNeedsOnlyTyres) {
  sim_core::ParamMap m;
  m.numbers["use_robot_description"] = 1;
  m.numbers["C_F"] = m.numbers["C_R"] = m.numbers["C_T"] = 50;
  EXPECT_TRUE(plantConfigFromMap(m).use_robot_description);
  m.numbers.erase("C_T");
  EXPECT_THROW(plantConfigFromMap(m), sim_core::ParamError);
}

TEST(PlantConfig, UnknownKeysAreErrorsKeysOfOtherModesAreNot) {
  sim_core::ParamMap m = toParamMap(CarTrailerParams::table1());
  m.origin = "/trailer_plant";
  m.numbers["lockstepp"] = 1;
  try {
    plantConfigFromMap(m);
    ADD_FAILURE() << "lockstepp accepted";
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), "lockstepp");
    EXPECT_STREQ(e.what(),
                 "unknown parameter key 'lockstepp' in /trailer_plant (did you mean 'lockstep'?)");
  }
  // With the geometry from the URDF the vehicle file's keys are still known; declared keys too.
  m = toParamMap(CarTrailerParams::table1());
  m.numbers["use_robot_description"] = 1;
  m.numbers["reconfigure_only"] = 1;
  m.declare("reconfigure_only");
  EXPECT_TRUE(plantConfigFromMap(m).use_robot_description);
}
