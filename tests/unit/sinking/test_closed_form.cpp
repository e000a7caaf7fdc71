// Closed forms: the damped oscillator solves its ODE, starts at rest, and its event time
// inverts it; the registry builds every integrator and refuses unknown names.
#include <gtest/gtest.h>

#include <cmath>

#include "liquefy/core/error.hpp"
#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/sink.hpp"

using namespace liquefy::sinking;

namespace {

// Residual of m x'' + c x' + k x = 0 by central differences of the closed form, relative
// to the size of the terms.
double ode_residual(const DampedOscillator& o, double m, double c, double k, double t) {
  const double d = 1e-3 * t;
  const double xpp = (o.ratio(t + d) - 2 * o.ratio(t) + o.ratio(t - d)) / (d * d);
  const double scale = std::abs(k * o.ratio(t)) + std::abs(c * o.velocity_ratio(t)) + 1e-300;
  return (m * xpp + c * o.velocity_ratio(t) + k * o.ratio(t)) / scale;
}

}  // namespace

TEST(DampedOscillator, SolvesItsOdeFromRest) {
  for (double c : {2.0001, 3.0, 30.0, 3000.0}) {  // critical is c = 2 for m = k = 1
    const double m = 1.0, k = 1.0;
    const auto o = DampedOscillator::make(m, c, k);
    EXPECT_DOUBLE_EQ(o.ratio(0.0), 1.0);
    EXPECT_NEAR(o.velocity_ratio(0.0), 0.0, 1e-15);
    for (double t : {0.1, 1.0, 3.0}) EXPECT_LT(std::abs(ode_residual(o, m, c, k, t)), 1e-5) << "c = " << c;
  }
}

TEST(DampedOscillator, CriticalCaseJoinsTheOverdampedOne) {
  const auto crit = DampedOscillator::make(1.0, 2.0, 1.0);
  const auto near = DampedOscillator::make(1.0, 2.0 * (1.0 + 1e-6), 1.0);
  EXPECT_TRUE(crit.critical);
  EXPECT_FALSE(near.critical);
  for (double t : {0.5, 2.0, 5.0}) EXPECT_NEAR(crit.ratio(t), near.ratio(t), 1e-5);
}

TEST(DampedOscillator, TimeToInvertsTheRatio) {
  for (double c : {2.0, 5.0, 500.0}) {
    const auto o = DampedOscillator::make(1.0, c, 1.0);
    for (double tol : {0.5, 1e-3, 1e-9}) {
      // tau = 0: the displacement alone decides.
      EXPECT_NEAR(o.ratio(o.time_to(tol, 0.0)), tol, 1e-9 * tol) << "c = " << c << " tol = " << tol;
      // With the velocity term the measure crosses tol there, and not before.
      const double tau = 1.0 / -o.r_slow, t = o.time_to(tol, tau);
      EXPECT_NEAR(std::max(o.ratio(t), tau * std::abs(o.velocity_ratio(t))), tol, 1e-9 * tol);
      EXPECT_GE(t, o.time_to(tol, 0.0) * (1 - 1e-12));
    }
  }
}

TEST(DampedOscillator, StronglyDampedTendsToTheOverdampedExponential) {
  // c >> sqrt(m k): x/x0 -> exp(-k t / c), the overdamped limit, with error ~ m k / c^2.
  const double c = 1e4;
  const auto o = DampedOscillator::make(1.0, c, 1.0);
  for (double t : {1e3, 1e4, 3e4}) EXPECT_NEAR(o.ratio(t), std::exp(-t / c), 1e-7);
}

TEST(Registry, BuildsEveryIntegratorByItsName) {
  for (const auto& e : integrator_registry()) {
    const auto integ = make_integrator(e.name, {});
    ASSERT_TRUE(integ);
    EXPECT_EQ(integ->name(), e.name);
    EXPECT_FALSE(e.description.empty());
  }
}

TEST(Registry, UnknownNameListsTheKnownOnes) {
  try {
    make_integrator("rk99", {});
    FAIL() << "no error for an unknown integrator";
  } catch (const liquefy::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("rk99"), std::string::npos);
    for (const auto& r : integrator_registry()) EXPECT_NE(msg.find(std::string(r.name)), std::string::npos);
  }
}

TEST(Registry, ChoicesListEveryRegisteredNameOnce) {
  const std::string choices = integrator_choices();
  std::string expected;
  for (const auto& e : integrator_registry()) expected += (expected.empty() ? "" : " | ") + std::string(e.name);
  EXPECT_EQ(choices, expected);
  EXPECT_EQ(choices,
            "cvode-bdf | cvode-adams | arkode-erk | arkode-dirk | gsl-rk8pd | gsl-rkf45 | gsl-msbdf | euler | "
            "rk4 | exact-overdamped | closed-form");
  // SinkOptions quotes the same list after "auto".
  liquefy::sinking::SinkOptions o;
  o.integrator = "rk99";
  const auto ps = o.problems();
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].key, "integrator");
  EXPECT_NE(ps[0].message.find("one of auto | " + choices), std::string::npos) << ps[0].str();
}

TEST(SinkOptions, RunSizesAreBounded) {
  liquefy::sinking::SinkOptions o;
  EXPECT_TRUE(o.problems().empty());
  o.output_points = liquefy::sinking::max_output_points;
  o.max_time_factor = liquefy::sinking::max_max_time_factor;
  EXPECT_TRUE(o.problems().empty());
  o.output_points = liquefy::sinking::max_output_points + 1;
  o.max_time_factor = 1e300;
  const auto ps = o.problems();
  ASSERT_EQ(ps.size(), 2u);
  EXPECT_EQ(ps[0].key, "output_points") << ps[0].str();
  EXPECT_EQ(ps[1].key, "max_time_factor") << ps[1].str();
}

TEST(IntegratorOptions, RejectsToleranceOutsideZeroOne) {
  IntegratorOptions o;
  EXPECT_TRUE(o.problems().empty());
  o.rtol = 0.0;
  o.max_steps = 0;
  EXPECT_EQ(o.problems().size(), 2u);
  o = {};
  o.fixed_step = -1e-3;  // s
  ASSERT_EQ(o.problems().size(), 1u);
  EXPECT_EQ(o.problems()[0].key, "fixed_step") << o.problems()[0].str();
}

namespace {

// The linear model of a unit box relaxing to h_eq = 0.5 m with tau = 1 s: the smallest
// problem every integrator can solve, for schedule checks.
SinkingProblem linear_box_problem() {
  SinkingProblem prob;
  prob.model = Model::linear;
  prob.p.shape = liquefy::physics::Shape::box(1, 1, 1);
  prob.p.h_eq = 0.5;
  prob.p.tau = 1.0;
  return prob;
}

}  // namespace

TEST(Schedule, EveryIntegratorRefusesAZeroOutputInterval) {
  const SinkingProblem prob = linear_box_problem();
  Schedule s;  // output_interval = 0: would divide by zero
  s.t_end = 1.0;
  for (const auto& e : integrator_registry())
    EXPECT_THROW(e.make({})->integrate(prob, s), liquefy::ConfigError) << e.name;
}

TEST(Schedule, EveryIntegratorRefusesMoreOutputPointsThanALongCanCount) {
  // t_end / output_interval = 1e300: casting that count to long was undefined behaviour.
  const SinkingProblem prob = linear_box_problem();
  Schedule s;
  s.t_end = 1e300;
  s.output_interval = 1.0;
  for (const auto& e : integrator_registry())
    EXPECT_THROW(e.make({})->integrate(prob, s), liquefy::ConfigError) << e.name;
  s.t_end = 1e5;
  s.output_interval = 1e-5;  // 1e10 points: over max_schedule_points
  for (const auto& e : integrator_registry())
    EXPECT_THROW(e.make({})->integrate(prob, s), liquefy::ConfigError) << e.name;
  s.output_interval = 1.0;
  for (const auto& e : integrator_registry()) EXPECT_NO_THROW(e.make({})->integrate(prob, s)) << e.name;
}

TEST(Schedule, ACappedEndIsReportedAsTheTimeCap) {
  const SinkingProblem prob = linear_box_problem();
  Schedule s;
  s.h0 = 0.1;
  s.t_end = 2.0;
  s.output_interval = 0.1;
  for (const auto& e : integrator_registry()) {
    s.t_end_is_cap = false;
    EXPECT_EQ(e.make({})->integrate(prob, s).status, IntegrationStatus::reached_end) << e.name;
    s.t_end_is_cap = true;
    EXPECT_EQ(e.make({})->integrate(prob, s).status, IntegrationStatus::time_cap) << e.name;
  }
}
