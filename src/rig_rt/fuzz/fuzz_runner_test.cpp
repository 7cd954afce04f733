// Runs a libFuzzer target (FUZZ_BIN, built with clang by rig_rt/fuzz/fuzz.cmake or
// rig_driver/fuzz/fuzz.cmake) for FUZZ_SECONDS on a fresh copy of its seed corpus, inside the
// machine-wide lock of the heavy tests (flock on /tmp/trailer_suite_heavy.lock), so that two
// test runs take turns. Any crash, sanitizer report, leak or abort() of a property makes the
// fuzzer exit non-zero and this test fail; its log is printed.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

TEST(Fuzz, BoundedRunFindsNothing) {
  const std::string work = FUZZ_WORK;
  const std::string corpus = work + "/corpus", log = work + "/fuzz.log";
  ASSERT_EQ(std::system(("rm -rf '" + work + "' && mkdir -p '" + corpus + "' && cp '" + FUZZ_SEEDS +
                         "'/* '" + corpus + "'/")
                            .c_str()),
            0);
  std::ostringstream cmd;
  cmd << "flock /tmp/trailer_suite_heavy.lock '" << FUZZ_BIN << "' -max_total_time=" << FUZZ_SECONDS
      << " -seed=1 -max_len=128 -print_final_stats=1 -artifact_prefix='" << work << "/' '" << corpus
      << "' '" << FUZZ_SEEDS << "' > '" << log << "' 2>&1";
  const int status = std::system(cmd.str().c_str());
  std::ifstream f(log);
  std::stringstream text;
  text << f.rdbuf();
  const std::string out = text.str();
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 0) << out.substr(out.size() > 6000 ? out.size() - 6000 : 0);
  // It really ran: libFuzzer prints the number of executions.
  EXPECT_NE(out.find("stat::number_of_executed_units"), std::string::npos) << out;
  std::cout << out.substr(out.rfind("stat::") == std::string::npos ? 0 : out.find("stat::"))
            << std::endl;
}
