#include <gtest/gtest.h>

#include <cmath>

#include "sim_core/param_file.h"
#include "trailer_dynamics/car_trailer_params.h"

using namespace trailer_dynamics;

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

TEST(ParamFile, NestedMapsAreFlattenedAndTextIsKept) {
  const sim_core::ParamMap m =
      sim_core::parseParamYaml("m: 1475\ntyre:\n  p_Cy1: 1.27\nname: suv\n");
  EXPECT_DOUBLE_EQ(m.numbers.at("m"), 1475);
  EXPECT_DOUBLE_EQ(m.numbers.at("tyre/p_Cy1"), 1.27);
  EXPECT_EQ(m.text.at("name"), "suv");
  try {
    sim_core::checkedParam(m, "name", sim_core::Range::positive());
    FAIL();
  } catch (const sim_core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("not a number"), std::string::npos);
  }
}

TEST(ParamFile, BadFilesAreClearErrors) {
  EXPECT_THROW(sim_core::loadParamFile("/nonexistent/file.yaml"), sim_core::ParamError);
  EXPECT_THROW(sim_core::parseParamYaml("[1, 2"), sim_core::ParamError);
  EXPECT_THROW(sim_core::parseParamYaml("- 1\n- 2\n"), sim_core::ParamError);
}

TEST(sim_core::ParamMap, RangesDescribeThemselves) {
  EXPECT_EQ(sim_core::Range::positive().describe(), "(0, inf)");
  EXPECT_EQ(sim_core::Range::closed(-1, 2).describe(), "[-1, 2]");
  EXPECT_FALSE(sim_core::Range::positive().contains(0.0));
  EXPECT_TRUE(sim_core::Range::nonNegative().contains(0.0));
  EXPECT_THROW(sim_core::checkValue("x", std::nan(""), sim_core::Range::any()),
               sim_core::ParamError);
}

namespace {
// The message of the ParamError that f throws (and that it names `key`), or "" if none.
template <class F>
std::string errorOf(const std::string& key, F f) {
  try {
    f();
  } catch (const sim_core::ParamError& e) {
    EXPECT_EQ(e.key(), key);
    return e.what();
  }
  return "";
}
}  // namespace

TEST(sim_core::ParamMap, WholeNumbers) {
  sim_core::ParamMap m;
  m.numbers = {{"n", 4.0}, {"half", 2.5}, {"big", 11.0}};
  m.text = {{"word", "four"}};
  EXPECT_EQ(sim_core::checkedInt(m, "n", 1, 10, 7), 4);
  EXPECT_EQ(sim_core::checkedInt(m, "absent", 1, 10, 7), 7);
  EXPECT_NE(errorOf("half", [&] { sim_core::checkedInt(m, "half", 1, 10, 1); })
                .find("not a whole number"),
            std::string::npos);
  EXPECT_NE(
      errorOf("big", [&] { sim_core::checkedInt(m, "big", 1, 10, 1); }).find("allowed: [1, 10]"),
      std::string::npos);
  EXPECT_NE(
      errorOf("word", [&] { sim_core::checkedInt(m, "word", 1, 10, 1); }).find("not a number"),
      std::string::npos);
}

TEST(sim_core::ParamMap, ChoicesAndText) {
  sim_core::ParamMap m;
  m.numbers = {{"num", 3.0}};
  m.text = {{"mode", "timer"}, {"bad", "sometimes"}, {"host", "rig.local"}};
  EXPECT_EQ(sim_core::checkedChoice(m, "mode", {"event", "timer"}, "event"), "timer");
  EXPECT_EQ(sim_core::checkedChoice(m, "absent", {"event", "timer"}, "event"), "event");
  EXPECT_EQ(errorOf("bad",
                    [&] {
                      sim_core::checkedChoice(m, "bad", {"event", "timer"}, "event");
                    }),
            "parameter 'bad' = 'sometimes' is not allowed; allowed: 'event', 'timer'");
  EXPECT_EQ(errorOf("num",
                    [&] {
                      sim_core::checkedChoice(m, "num", {"event", "timer"}, "event");
                    }),
            "parameter 'num' = 3 is a number; allowed: 'event', 'timer'");
  EXPECT_EQ(sim_core::textParam(m, "host", "localhost"), "rig.local");
  EXPECT_EQ(sim_core::textParam(m, "absent", "localhost"), "localhost");
  EXPECT_NE(errorOf("num", [&] { sim_core::textParam(m, "num", ""); }).find("is a number"),
            std::string::npos);
}
