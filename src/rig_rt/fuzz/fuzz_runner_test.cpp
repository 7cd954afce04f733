// Runs a libFuzzer target (FUZZ_BIN, built with clang by rig_rt/fuzz/fuzz.cmake or
// rig_driver/fuzz/fuzz.cmake) for FUZZ_RUNS inputs from seed 1 on a fresh copy of its seed
// corpus: a fixed amount of work, the same whatever the machine's load (a time budget would
// test less on a busy machine), so it needs neither the wall clock nor the heavy-test lock. Any
// crash, sanitizer report, leak or abort() of a property makes the fuzzer exit non-zero and
// this test fail; its log is printed. FUZZ_MAX_SECONDS only bounds a hung fuzzer.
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
  cmd << "'" << FUZZ_BIN << "' -runs=" << FUZZ_RUNS << " -max_total_time=" << FUZZ_MAX_SECONDS
      << " -seed=1 -max_len=128 -print_final_stats=1 -artifact_prefix='" << work << "/' '" << corpus
      << "' '" << FUZZ_SEEDS << "' > '" << log << "' 2>&1";
  const int status = std::system(cmd.str().c_str());
  std::ifstream f(log);
  std::stringstream text;
  text << f.rdbuf();
  const std::string out = text.str();
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 0) << out.substr(out.size() > 6000 ? out.size() - 6000 : 0);
  // It really ran all its inputs: libFuzzer prints the number of executions.
  const std::string key = "stat::number_of_executed_units:";
  const auto at = out.find(key);
  ASSERT_NE(at, std::string::npos) << out;
  EXPECT_GE(std::stoll(out.substr(at + key.size())), static_cast<long long>(FUZZ_RUNS))
      << "stopped by FUZZ_MAX_SECONDS before FUZZ_RUNS inputs";
  std::cout << out.substr(out.rfind("stat::") == std::string::npos ? 0 : out.find("stat::"))
            << std::endl;
}
