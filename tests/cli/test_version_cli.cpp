// `liquefy --version`: the version, the git commit captured at configure time ("unknown"
// without git) and the build type.
#include <gtest/gtest.h>

#include <regex>

#include "run_binary.hpp"

namespace {

TEST(VersionCli, PrintsVersionCommitAndBuildType) {
  const auto r = liquefy::test::run_liquefy("--version");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::regex_match(r.out, std::regex("liquefy " LIQUEFY_VERSION
                                                 R"( \(commit ([0-9a-f]{7,40}(-dirty)?|unknown), [A-Za-z]+\)\n)")))
      << r.out;
}

}  // namespace
