// The shipped vehicle files hold the paper's tables (read through sim_core::loadParamFile).
#include <gtest/gtest.h>

#include <string>

#include "sim_core/param_file.h"
#include "trailer_model/car_trailer_params.h"

using namespace trailer_model;
using sim_core::loadParamFile;
using sim_core::ParamMap;

TEST(ParamFile, ShippedFilesHoldThePaperTables) {
  // Table 1 and Table 2 of paper 000, typed here from the paper.
  const double t1[] = {1300, 400, 1500, 160, 1.4, 1.6, 1.8, 0.7, 1.3, 20000, 20000, 20000};
  const double t2[] = {0.92, 0.4, 0.009, 0.0013, 0.1, 0.14, 0.19, 0.2, 0.02, 50, 50, 50};
  const sim_core::ParamMap f1 =
      sim_core::loadParamFile(std::string(CONFIG_DIR) + "/car_trailer_full.yaml");
  const sim_core::ParamMap f2 =
      sim_core::loadParamFile(std::string(CONFIG_DIR) + "/rig_1to10.yaml");
  const char* const* keys = carTrailerParamKeys();
  for (int i = 0; keys[i]; ++i) {
    EXPECT_DOUBLE_EQ(f1.numbers.at(keys[i]), t1[i]) << keys[i];
    EXPECT_DOUBLE_EQ(f2.numbers.at(keys[i]), t2[i]) << keys[i];
  }
  const CarTrailerParams p = carTrailerParamsFromMap(f2);
  EXPECT_DOUBLE_EQ(p.l_2, 0.02);
}
