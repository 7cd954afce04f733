// What the 32-bit ABI of the ARM cRIOs (long and time_t of 32 bits) broke, and must keep
// working: run natively these pass on any ABI; the cross build runs them under qemu-arm.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "rig_rt/config.h"
#include "rig_rt/simulated_rig.h"

using namespace rig_rt;

// Config::integer was long: 2^53 - 1 (the largest seed) became -1 on a 32-bit long.
TEST(Abi32, ConfigIntegersHave64Bits) {
  Config c;
  const std::int64_t max53 = (std::int64_t{1} << 53) - 1;  // 9007199254740991
  c.setValue("n", "9007199254740991");
  EXPECT_EQ(c.integer("n", 0, 0, max53), max53);
  c.setValue("n", "4294967296");  // 2^32: beyond a 32-bit long
  EXPECT_EQ(c.integer("n", 0, 0, max53), std::int64_t{4294967296});
  c.setValue("n", "-3000000000");
  EXPECT_EQ(c.integer("n", 0, -max53, max53), std::int64_t{-3000000000});
  c.setValue("n", "9007199254740992");
  try {
    c.integer("n", 0, 0, max53);
    FAIL() << "2^53 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("9007199254740991"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
}

TEST(Abi32, EverySeedUpTo2To53) {
  for (const char* seed : {"0", "1", "4294967297", "9007199254740991"}) {
    Config c;
    c.setValue("seed", seed);
    EXPECT_EQ(simulatedRigConfigFrom(c).seed, std::stoull(seed)) << seed;
  }
}
