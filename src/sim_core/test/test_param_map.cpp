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

TEST(UnknownKeys, EditDistanceIgnoresCaseAndCountsTranspositions) {
  EXPECT_EQ(keyDistance("lockstep", "lockstep"), 0u);
  EXPECT_EQ(keyDistance("lockstepp", "lockstep"), 1u);  // an insertion
  EXPECT_EQ(keyDistance("lokcstep", "lockstep"), 1u);   // two neighbours swapped
  EXPECT_EQ(keyDistance("c_f", "C_F"), 0u);             // case is ignored
  EXPECT_EQ(keyDistance("dt", "tau"), 3u);
  EXPECT_EQ(keyDistance("", "abc"), 3u);
  EXPECT_EQ(keyDistance("kitten", "sitting"), 3u);
}

TEST(UnknownKeys, NearestKeyOnlyWhenReasonablyClose) {
  const std::set<std::string> keys = {"dt", "duration", "lockstep", "lockstep_timeout", "V"};
  EXPECT_EQ(nearestKey("lockstepp", keys), "lockstep");
  EXPECT_EQ(nearestKey("lockstep_timout", keys), "lockstep_timeout");
  EXPECT_EQ(nearestKey("durtaion", keys), "duration");
  EXPECT_EQ(nearestKey("DT", keys), "dt");
  EXPECT_EQ(nearestKey("v", keys), "V");
  // Far from every key: no suggestion. ("dx" is 1 edit from "dt", allowed for 2 characters.)
  EXPECT_EQ(nearestKey("publish_every", keys), "");
  EXPECT_EQ(nearestKey("xyz", keys), "");
  EXPECT_EQ(nearestKey("dx", keys), "dt");
  EXPECT_EQ(nearestKey("lxxxstep", keys), "");  // 3 edits, 8 characters allow 2
  EXPECT_EQ(nearestKey("lockstepp", {}), "");
}

TEST(UnknownKeys, EveryReadRecordsItsKeyPresentOrNot) {
  ParamMap m;
  m.origin = "/trailer_plant";
  m.numbers = {{"lockstepp", 1.0}, {"dt", 0.001}};
  EXPECT_EQ(m.unknownKeys(), (std::vector<std::string>{"dt", "lockstepp"}));
  checkedParam(m, "dt", Range::positive(), 0.001);
  checkedParam(m, "lockstep", Range::closed(0, 1), 0.0);  // absent: known all the same
  EXPECT_EQ(m.knownKeys(), (std::set<std::string>{"dt", "lockstep"}));
  EXPECT_EQ(m.unknownKeys(), (std::vector<std::string>{"lockstepp"}));
  EXPECT_EQ(errorOf("lockstepp", [&] { rejectUnknownKeys(m); }),
            "unknown parameter key 'lockstepp' in /trailer_plant (did you mean 'lockstep'?)");
}

TEST(UnknownKeys, FarKeysListTheAllowedOnes) {
  ParamMap m;
  m.origin = "vehicle.yaml";
  m.numbers = {{"m1", 1.0}, {"wheelbase", 2.7}};
  checkedParam(m, "m1", Range::positive());
  checkedParam(m, "m2", Range::positive(), 1.0);
  EXPECT_EQ(errorOf("wheelbase", [&] { rejectUnknownKeys(m); }),
            "unknown parameter key 'wheelbase' in vehicle.yaml; allowed: 'm1', 'm2'");
}

TEST(UnknownKeys, DeclaredForeignKeysAndPrefixesAreAccepted) {
  ParamMap m;
  m.numbers = {{"m1", 1.0}, {"fault/loss", 0.1}, {"bound_port", 0.0}};
  m.text = {{"calibration_file", "/tmp/c.yaml"}, {"mode", "event"}, {"faults/loss", "x"}};
  checkedParam(m, "m1", Range::positive());
  checkedChoice(m, "mode", {"event", "timer"}, "event");
  m.declare({"calibration_file", "bound_port"});
  m.declarePrefix("fault/");
  // "faults/loss" is not under "fault/"; with no origin the message says "the parameters".
  EXPECT_EQ(m.unknownKeys(), (std::vector<std::string>{"faults/loss"}));
  const std::string e = errorOf("faults/loss", [&] { rejectUnknownKeys(m); });
  EXPECT_EQ(e.rfind("unknown parameter key 'faults/loss' in the parameters; allowed: ", 0), 0u)
      << e;
  EXPECT_NE(e.find("'fault/...'"), std::string::npos) << e;
  m.declare("faults/loss");
  EXPECT_NO_THROW(rejectUnknownKeys(m));
}

TEST(UnknownKeys, TextKeysAndSeveralUnknownKeysInOneMessage) {
  ParamMap m;
  m.origin = "/trailer_controller";
  m.numbers = {{"P_YY", 1.0}};
  m.text = {{"moed", "timer"}};
  checkedParam(m, "P_Y", Range::any(), 0.0);
  checkedChoice(m, "mode", {"event", "timer"}, "event");
  EXPECT_EQ(errorOf("P_YY", [&] { rejectUnknownKeys(m); }),
            "unknown parameter key 'P_YY' in /trailer_controller (did you mean 'P_Y'?); "
            "unknown parameter key 'moed' in /trailer_controller (did you mean 'mode'?)");
}

TEST(UnknownKeys, FilesNameThemselvesAndHasRecordsTheKey) {
  const ParamMap f = parseParamYaml("m1: 1\ntyre:\n  p_Cy1: 1.2\n", "car.yaml");
  EXPECT_EQ(f.origin, "car.yaml");
  EXPECT_FALSE(f.has("absent"));
  EXPECT_TRUE(f.isKnown("absent"));
  f.declarePrefix("tyre/");
  EXPECT_EQ(f.unknownKeys(), (std::vector<std::string>{"m1"}));
}
