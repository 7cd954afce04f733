// The flat `key: value` configuration: parsing, overrides, checked readers, unknown keys.
#include <gtest/gtest.h>

#include <functional>

#include "rig_rt/config.h"

using namespace rig_rt;

namespace {
std::string keyOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "";
}
}  // namespace

TEST(Config, ParsesFlatYamlWithComments) {
  Config c;
  c.loadText("# a comment\nm1: 0.92   # mass [kg]\n\nname: 'RIO0'\nfault/loss: 0.05\n---\n", "x");
  EXPECT_EQ(c.number("m1", 0, 0, 10), 0.92);
  EXPECT_EQ(c.text("name", ""), "RIO0");
  EXPECT_EQ(c.number("fault/loss", 0, 0, 1), 0.05);
  EXPECT_EQ(c.number("absent", 7, 0, 10), 7);
  c.checkAllUsed();
}

TEST(Config, LaterValuesAndSetsWin) {
  Config c;
  c.loadText("a: 1\nb: 2\n", "x");
  c.loadText("a: 3\n", "y");
  c.set("b=4");
  EXPECT_EQ(c.integer("a", 0, 0, 10), 3);
  EXPECT_EQ(c.integer("b", 0, 0, 10), 4);
  EXPECT_THROW(c.set("novalue"), ConfigError);
}

TEST(Config, ErrorsNameTheKey) {
  Config c;
  c.loadText("x: 1e999\ny: nan\nz: 5\nw: 1.5\nf: maybe\ns: 0\n", "x");
  EXPECT_EQ(keyOf([&] { c.number("x", 0, -1e9, 1e9); }), "x");
  EXPECT_EQ(keyOf([&] { c.number("y", 0, -1e9, 1e9); }), "y");
  EXPECT_EQ(keyOf([&] { c.number("z", 0, 0, 1); }), "z");
  EXPECT_EQ(keyOf([&] { c.integer("w", 0, 0, 10); }), "w");
  EXPECT_EQ(keyOf([&] { c.flag("f", false); }), "f");
  EXPECT_EQ(keyOf([&] { c.sign("s", 1); }), "s");
  try {
    c.number("z", 0, 0, 1);
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("allowed [0, 1]"), std::string::npos) << e.what();
  }
}

TEST(Config, MalformedLinesAndUnknownKeys) {
  Config c;
  EXPECT_EQ(keyOf([&] { c.loadText("just words\n", "f"); }), "config");
  EXPECT_EQ(keyOf([&] { c.loadText("nested:\n  child: 1\n", "f"); }), "nested");
  EXPECT_EQ(keyOf([&] { c.loadFile("/nonexistent/rig.conf"); }), "config");
  Config d;
  d.loadText("servo_centre: 1500\n", "f");  // misspelt
  EXPECT_EQ(keyOf([&] { d.checkAllUsed(); }), "servo_centre");
}
