// Error messages: a solver without a time (a root finder) does not claim one.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "liquefy/core/error.hpp"
#include "liquefy/core/root_find.hpp"

using liquefy::NumericalError;

TEST(NumericalError, RootFinderFailureStatesNoTime) {
  try {
    liquefy::find_root([](double x) { return x * x + 1.0; }, -1.0, 1.0, 1e-12);
    FAIL() << "an unbracketed root must throw";
  } catch (const NumericalError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find("t = "), std::string::npos) << msg;
    EXPECT_NE(msg.find("gsl brent"), std::string::npos) << msg;
    EXPECT_NE(msg.find("not bracketed"), std::string::npos) << msg;
    EXPECT_TRUE(std::isnan(e.t_reached()));
  }
}

TEST(NumericalError, TimeIntegratorFailureStatesItsTime) {
  const NumericalError e("cvode-bdf", "CVode", "CV_TOO_MUCH_WORK", 2.5, "500 steps");
  EXPECT_EQ(std::string(e.what()), "cvode-bdf: CVode returned CV_TOO_MUCH_WORK at t = 2.5 s (500 steps)");
  EXPECT_EQ(e.t_reached(), 2.5);
}

namespace liquefy {
namespace {

// An options struct keys its problems by its own fields; prefixed() names them as the caller
// knows them, and gives a place only to the problems that have none.
TEST(ConfigProblem, PrefixedKeysNestedProblemsUnderTheirCallersName) {
  const Problems ps = prefixed(
      {{"", "tolerance", "= 3 violates 1e-8 <= tolerance < 1"}, {"--set", "rtol", "= 0 violates 0 < rtol < 1"}},
      "solver.", "models/a.toml");
  ASSERT_EQ(ps.size(), 2u);
  EXPECT_EQ(ps[0].str(), "models/a.toml: solver.tolerance = 3 violates 1e-8 <= tolerance < 1");
  EXPECT_EQ(ps[1].str(), "--set: solver.rtol = 0 violates 0 < rtol < 1");
  EXPECT_EQ(ConfigError(prefixed({{"", "dt", "= 1 violates 0 < dt <= 0.05 (s)"}}, "--")).what(),
            std::string("--dt = 1 violates 0 < dt <= 0.05 (s)"));
}

}  // namespace
}  // namespace liquefy
