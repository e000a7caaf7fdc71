// The command line in-process (run_cli, src/cli/app.hpp): the same bytes and exit codes as the
// real binary, without a process per call. The binary's own tests keep signals and the
// environment (PATH, kills) honest; these make a command cheap enough to call in a loop.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "app.hpp"
#include "run_binary.hpp"

namespace {

struct InProcess {
  int code = -1;
  std::string out, err;
};

InProcess run_in_process(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  InProcess r;
  r.code = liquefy::cli::run_cli(args, out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

const std::string lab = std::string(LIQUEFY_SOURCE_DIR) + "/models/lab_experiment.toml";

TEST(InProcessCli, GivesTheBinarysBytesAndExitCodes) {
  const std::vector<std::vector<std::string>> cases = {
      {"thresholds", lab, "--json"},
      {"sink", lab},
      {"sink", lab, "--set", "medium.porosity=1.3"},                          // bad input: 2
      {"sink", lab, "--outt", "x.csv"},                                       // a typo: 2, with the did-you-mean
      {"thresholds", std::string(LIQUEFY_SOURCE_DIR) + "/models/none.toml"},  // unreadable: 4
      {"no-such-command"},
  };
  for (const auto& args : cases) {
    std::string shell;
    for (const auto& a : args) shell += "'" + a + "' ";
    const auto binary = liquefy::test::run_liquefy(shell);
    const auto in = run_in_process(args);
    EXPECT_EQ(in.code, binary.code) << shell << "\n" << in.err;
    EXPECT_EQ(in.out, binary.out) << shell;
    EXPECT_EQ(in.err, binary.err) << shell;
  }
}

// Cheap enough for a loop: a hundred thresholds calls, each the same report.
TEST(InProcessCli, RunsRepeatedlyWithNoStateCarriedOver) {
  const auto first = run_in_process({"thresholds", lab, "--set", "shaking.frequency=2.5"});
  ASSERT_EQ(first.code, 0) << first.err;
  for (int i = 0; i < 100; ++i) {
    const auto again = run_in_process({"thresholds", lab, "--set", "shaking.frequency=2.5"});
    ASSERT_EQ(again.out, first.out) << i;
  }
  const auto other = run_in_process({"thresholds", lab});
  EXPECT_NE(other.out, first.out) << "the override of an earlier call must not stick";
}

}  // namespace
