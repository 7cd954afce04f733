#include <gtest/gtest.h>

#include <cmath>

#include "sim_core/param_file.h"

using namespace sim_core;

TEST(ParamFile, NestedMapsAreFlattenedAndTextIsKept) {
  const ParamMap m = parseParamYaml("m: 1475\ntyre:\n  p_Cy1: 1.27\nname: suv\n");
  EXPECT_DOUBLE_EQ(m.numbers.at("m"), 1475);
  EXPECT_DOUBLE_EQ(m.numbers.at("tyre/p_Cy1"), 1.27);
  EXPECT_EQ(m.text.at("name"), "suv");
  try {
    checkedParam(m, "name", Range::positive());
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("not a number"), std::string::npos);
  }
}

TEST(ParamFile, BadFilesAreClearErrors) {
  EXPECT_THROW(loadParamFile("/nonexistent/file.yaml"), ParamError);
  EXPECT_THROW(parseParamYaml("[1, 2"), ParamError);
  EXPECT_THROW(parseParamYaml("- 1\n- 2\n"), ParamError);
}

TEST(ParamMap, RangesDescribeThemselves) {
  EXPECT_EQ(Range::positive().describe(), "(0, inf)");
  EXPECT_EQ(Range::closed(-1, 2).describe(), "[-1, 2]");
  EXPECT_FALSE(Range::positive().contains(0.0));
  EXPECT_TRUE(Range::nonNegative().contains(0.0));
  EXPECT_THROW(checkValue("x", std::nan(""), Range::any()), ParamError);
}

namespace {
// The message of the ParamError that f throws (and that it names `key`), or "" if none.
template <class F>
std::string errorOf(const std::string& key, F f) {
  try {
    f();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.key(), key);
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ParamMap, WholeNumbers) {
  ParamMap m;
  m.numbers = {{"n", 4.0}, {"half", 2.5}, {"big", 11.0}};
  m.text = {{"word", "four"}};
  EXPECT_EQ(checkedInt(m, "n", 1, 10, 7), 4);
  EXPECT_EQ(checkedInt(m, "absent", 1, 10, 7), 7);
  EXPECT_NE(errorOf("half", [&] { checkedInt(m, "half", 1, 10, 1); }).find("not a whole number"),
            std::string::npos);
  EXPECT_NE(errorOf("big", [&] { checkedInt(m, "big", 1, 10, 1); }).find("allowed: [1, 10]"),
            std::string::npos);
  EXPECT_NE(errorOf("word", [&] { checkedInt(m, "word", 1, 10, 1); }).find("not a number"),
            std::string::npos);
}

TEST(ParamMap, ChoicesAndText) {
  ParamMap m;
  m.numbers = {{"num", 3.0}};
  m.text = {{"mode", "timer"}, {"bad", "sometimes"}, {"host", "rig.local"}};
  EXPECT_EQ(checkedChoice(m, "mode", {"event", "timer"}, "event"), "timer");
  EXPECT_EQ(checkedChoice(m, "absent", {"event", "timer"}, "event"), "event");
  EXPECT_EQ(errorOf("bad",
                    [&] {
                      checkedChoice(m, "bad", {"event", "timer"}, "event");
                    }),
            "parameter 'bad' = 'sometimes' is not allowed; allowed: 'event', 'timer'");
  EXPECT_EQ(errorOf("num",
                    [&] {
                      checkedChoice(m, "num", {"event", "timer"}, "event");
                    }),
            "parameter 'num' = 3 is a number; allowed: 'event', 'timer'");
  EXPECT_EQ(textParam(m, "host", "localhost"), "rig.local");
  EXPECT_EQ(textParam(m, "absent", "localhost"), "localhost");
  EXPECT_NE(errorOf("num", [&] { textParam(m, "num", ""); }).find("is a number"),
            std::string::npos);
}
