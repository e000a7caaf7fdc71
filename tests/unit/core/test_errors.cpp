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
