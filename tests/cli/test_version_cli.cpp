// `liquefy --version`: the version, the git commit captured at configure time ("unknown"
// without git) and the build type; and the top-level help.
#include <gtest/gtest.h>

#include <regex>

#include "run_binary.hpp"

namespace {

TEST(VersionCli, PrintsVersionCommitAndBuildType) {
  const auto r = liquefy::test::run_liquefy("--version");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::regex_match(
      r.out, std::regex("liquefy " LIQUEFY_VERSION R"( \(commit ([0-9a-f]{7,40}(-dirty)?|unknown), [A-Za-z]+\)\n)")))
      << r.out;
}

// The top-level help names every chart kind that `chart` accepts (issue 13: it lacked dem-cost). The
// kinds are read from the refusal of an unknown kind, so a new kind must reach the help too.
TEST(VersionCli, TopLevelHelpListsEveryChartKind) {
  const auto refused = liquefy::test::run_liquefy("chart no-such-kind");
  ASSERT_NE(refused.code, 0);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(refused.err, m, std::regex("one of ([a-z| -]+)"))) << refused.err;
  const auto help = liquefy::test::run_liquefy("--help");
  ASSERT_EQ(help.code, 0) << help.err;
  std::smatch line;
  ASSERT_TRUE(std::regex_search(help.out, line, std::regex("\n +chart +([^\n]*)"))) << help.out;
  const std::string kinds = m[1];
  std::size_t listed = 0;
  const std::regex word("[a-z-]+");
  for (auto it = std::sregex_iterator(kinds.begin(), kinds.end(), word); it != std::sregex_iterator(); ++it, ++listed)
    EXPECT_NE(line[1].str().find(it->str()), std::string::npos) << it->str() << " missing from: " << line[1];
  EXPECT_GE(listed, 3u);
}

}  // namespace
