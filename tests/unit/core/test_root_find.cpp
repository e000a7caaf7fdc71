// find_root and exceptions: GSL's Brent solver is C, and an exception must not unwind through
// it. What the function throws reaches find_root's caller unchanged (type and message), GSL
// calls the function no more after it threw, and GSL's error handler is never reached for it.
#include <gsl/gsl_errno.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "liquefy/core/error.hpp"
#include "liquefy/core/root_find.hpp"

using liquefy::ConfigError;
using liquefy::find_root;
using liquefy::NumericalError;

namespace {

// GSL's error handler, counted: a throwing function must not reach it (under GSL's default
// handler, which a program embedding liquefy may keep, it would abort()).
int gsl_handler_calls = 0;
void counting_handler(const char*, const char*, int, int) { ++gsl_handler_calls; }

struct HandlerGuard {
  gsl_error_handler_t* old = gsl_set_error_handler(&counting_handler);
  HandlerGuard() { gsl_handler_calls = 0; }
  ~HandlerGuard() { gsl_set_error_handler(old); }
};

}  // namespace

TEST(RootFind, AnErrorInsideTheFunctionSurfacesAsItsOriginalTypeAndMessage) {
  // f(x) = e^x - 2 on [0, 1] takes Brent about 8 iterations to 1e-12. find_root evaluates
  // f(lo) and f(hi) itself (calls 1, 2); then GSL's gsl_root_fsolver_set evaluates both again
  // (calls 3, 4) and each gsl_root_fsolver_iterate once (calls 5, ...): a throw at call n >= 3
  // is from inside GSL, with GSL's frames between it and the catch below.
  int solve_calls = 0;
  EXPECT_NEAR(find_root([&](double x) { return ++solve_calls, std::exp(x) - 2.0; }, 0.0, 1.0, 1e-12), std::log(2.0),
              1e-11);
  ASSERT_GT(solve_calls, 8) << "the solve ends before the last throw below is reached";
  for (int thrower : {3, 4, 5, 8}) {
    const HandlerGuard guard;
    int calls = 0;
    const auto f = [&](double x) {
      if (++calls == thrower) throw ConfigError("scene.toml:3:1", "intruder.mass", "= -1 violates mass > 0");
      return std::exp(x) - 2.0;
    };
    try {
      find_root(f, 0.0, 1.0, 1e-12);
      FAIL() << "call " << thrower << ": the function's exception was lost";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()), "scene.toml:3:1: intruder.mass = -1 violates mass > 0") << thrower;
      ASSERT_EQ(e.problems().size(), 1u);
      EXPECT_EQ(e.problems()[0].key, "intruder.mass");
    } catch (const std::exception& e) {
      FAIL() << "call " << thrower << ": became another exception: " << e.what();
    }
    EXPECT_EQ(calls, thrower) << "the function was called again after it threw";
    EXPECT_EQ(gsl_handler_calls, 0) << "GSL's error handler was reached for call " << thrower;
  }
}

TEST(RootFind, ANonLiquefyExceptionIsNotTurnedIntoANumericalError) {
  // The type is preserved, not mapped to find_root's own NumericalError.
  struct Custom : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  int calls = 0;
  const auto f = [&](double x) {
    if (++calls == 6) throw Custom("thrown at call 6");
    return std::exp(x) - 2.0;
  };
  EXPECT_THROW(find_root(f, 0.0, 1.0, 1e-12), Custom);
  EXPECT_EQ(calls, 6);
}

TEST(RootFind, ANestedRootFinderFailureKeepsItsMessageByteForByte) {
  // As in exact-overdamped: the outer function (a travel time) runs another solver, which
  // fails with a NumericalError; the outer find_root hands on that exact error.
  const HandlerGuard guard;
  const auto inner = [](double) { return find_root([](double y) { return y * y + 1.0; }, -1.0, 1.0, 1e-12); };
  int calls = 0;
  const auto outer = [&](double x) { return ++calls >= 3 ? inner(x) : x - 0.5; };
  try {
    find_root(outer, 0.0, 1.0, 1e-12);
    FAIL() << "the inner solver's failure was lost";
  } catch (const NumericalError& e) {
    EXPECT_EQ(std::string(e.what()), "gsl brent: gsl_root_fsolver_set returned GSL_EINVAL (root not bracketed)");
    EXPECT_TRUE(std::isnan(e.t_reached()));
  }
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(gsl_handler_calls, 0);
}

TEST(RootFind, AfterAThrowTheNextCallSolvesNormally) {
  // Nothing of the failed call is left behind: the next one converges on the root.
  EXPECT_THROW(find_root(
                   [](double x) -> double {
                     if (x > 0.0 && x < 1.0) throw std::runtime_error("inner");
                     return x - 0.25;
                   },
                   0.0, 1.0, 1e-12),
               std::runtime_error);
  EXPECT_NEAR(find_root([](double x) { return x - 0.25; }, 0.0, 1.0, 1e-14), 0.25, 1e-13);
}
