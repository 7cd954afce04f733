// The recorder's command line: bag naming as rosbag record's, duplicate topics once, and every
// bad argument refused with a message that names it.
#include <gtest/gtest.h>

#include <stdexcept>

#include "launch_configs/recorder_options.h"

using launch_configs::parseRecorderArgs;
using launch_configs::validTopicName;

namespace {

std::string errorOf(const std::vector<std::string>& args) {
  try {
    parseRecorderArgs(args, 0);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(RecorderOptions, NameWithAndWithoutSuffix) {
  EXPECT_EQ(parseRecorderArgs({"-O", "/tmp/run", "state"}, 0).bag, "/tmp/run.bag");
  EXPECT_EQ(parseRecorderArgs({"-O", "/tmp/run.bag", "state"}, 0).bag, "/tmp/run.bag");
}

TEST(RecorderOptions, PrefixGetsTheLocalDateAndTime) {
  std::tm tm{};
  tm.tm_year = 2026 - 1900;
  tm.tm_mon = 11;  // December
  tm.tm_mday = 13;
  tm.tm_hour = 4;
  tm.tm_min = 5;
  tm.tm_sec = 6;
  tm.tm_isdst = -1;
  const std::time_t t = std::mktime(&tm);  // local time, as the recorder names it
  EXPECT_EQ(parseRecorderArgs({"-o", "/data/lane", "state"}, t).bag,
            "/data/lane_2026-12-13-04-05-06.bag");
}

TEST(RecorderOptions, TopicsInOrderDuplicatesOnce) {
  const auto o = parseRecorderArgs({"state", "-O", "b", "/tf", "state", "~x", "a/b_2"}, 0);
  EXPECT_EQ(o.topics, (std::vector<std::string>{"state", "/tf", "~x", "a/b_2"}));
}

TEST(RecorderOptions, BadArgumentsAreNamed) {
  EXPECT_NE(errorOf({"state"}).find("-O NAME or -o PREFIX"), std::string::npos);
  EXPECT_NE(errorOf({"-O", "b"}).find("no topic"), std::string::npos);
  EXPECT_NE(errorOf({"-O"}).find("-O needs a bag name"), std::string::npos);
  EXPECT_NE(errorOf({"-o", "-O", "x", "s"}).find("-o needs a prefix"), std::string::npos);
  EXPECT_NE(errorOf({"-O", "a", "-o", "b", "s"}).find("once"), std::string::npos);
  EXPECT_NE(errorOf({"-O", "a", "--all"}).find("unknown option '--all'"), std::string::npos);
  EXPECT_NE(errorOf({"-O", "a", "bad topic"}).find("'bad topic' is not a topic name"),
            std::string::npos);
}

TEST(RecorderOptions, TopicNames) {
  for (const char* ok : {"state", "/state", "~state", "~/state", "a/b", "/a/b_c/d2", "_x"}) {
    EXPECT_TRUE(validTopicName(ok)) << ok;
  }
  for (const char* bad : {"", "/", "~", "a//b", "a/", "2a", "a/2b", "a b", "a-b", "/~a", "a.b"}) {
    EXPECT_FALSE(validTopicName(bad)) << bad;
  }
}
